/* test_hostile.c — issue #16 on the format library: what hostile or
 * careless input may cost and what a write may change.
 *   - writes keep an existing file's mode and honour the umask (item 5);
 * Each check names the bound it holds the library to. */
#include "testutil.h"
#include "check.h"

#include <sys/stat.h>
#include <unistd.h>

static char dir[] = "/tmp/vdi_hostile_XXXXXX";

static unsigned mode_of(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (unsigned)(st.st_mode & 07777) : 0xFFFFu;
}

/* Item 5: the writer keeps an existing file's mode; a new file gets 0666
 * less the umask (format/vdi.h, vdi_write_path). */
static void write_modes(void)
{
    vdi_image *img = tu_random(8, 8, 0, 0, TU_RGBA, 2, 9);
    vdi_error err;
    char path[256];
    mode_t old;
    snprintf(path, sizeof path, "%s/m.vdi", dir);
    old = umask(077);
    CHECK(vdi_write_path(img, NULL, path, &err) == VDI_OK, "%s", err.message);
    CHECK(mode_of(path) == 0600, "new file under umask 077: %o", mode_of(path));
    umask(022);
    CHECK(vdi_write_path(img, NULL, path, &err) == VDI_OK, "%s", err.message);
    CHECK(mode_of(path) == 0600, "existing 0600 file became %o", mode_of(path));
    chmod(path, 0640);
    CHECK(vdi_write_path(img, NULL, path, &err) == VDI_OK, "%s", err.message);
    CHECK(mode_of(path) == 0640, "existing 0640 file became %o", mode_of(path));
    remove(path);
    CHECK(vdi_write_path(img, NULL, path, &err) == VDI_OK, "%s", err.message);
    CHECK(mode_of(path) == 0644, "new file under umask 022: %o", mode_of(path));
    umask(old);
    remove(path);
    vdi_image_destroy(img);
}

int main(void)
{
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    write_modes();
    rmdir(dir);
    if (!failures)
        printf("hostile ok\n");
    return failures != 0;
}
