/* test_hostile.c — issue #16 on the format library: what hostile or
 * careless input may cost and what a write may change.
 *   - writes keep an existing file's mode and honour the umask (item 5);
 *   - the writer refuses what the reader's limits refuse (item 7);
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

/* Item 7: one limit set. An image the default reader refuses (R-0701 for a
 * 20000 x 16 image, R-0706 for 2 MiB of meta, R-0705 past a caller's list
 * limit) is refused by the writer with the same rule. */
static void writer_limits(void)
{
    vdi_header h;
    vdi_image *img;
    vdi_write_options wo;
    vdi_error err;
    size_t n;
    char *big;
    tu_camera(&h, 20000, 16, 0);
    CHECK(vdi_image_create(&h, NULL, &img) == VDI_OK, "create");
    CHECK(vdi_write_size(img, NULL, &n, &err) == VDI_ERR_LIMIT &&
              strcmp(err.rule, "R-0701") == 0,
          "20000x16: %s %s", err.rule, err.message);
    memset(&wo, 0, sizeof wo);
    wo.limits.max_width = 20000;
    CHECK(vdi_write_size(img, &wo, &n, &err) == VDI_OK, "raised width: %s", err.message);
    vdi_image_destroy(img);

    img = tu_random(8, 8, 0, 0, TU_RGBA, 3, 5);
    big = (char *)malloc((1u << 21) + 1);
    memset(big, 'v', 1u << 21);
    big[1u << 21] = 0;
    CHECK(vdi_image_set_meta(img, "big", big) == VDI_OK, "set_meta");
    CHECK(vdi_write_size(img, NULL, &n, &err) == VDI_ERR_LIMIT &&
              strcmp(err.rule, "R-0706") == 0,
          "2 MiB meta: %s %s", err.rule, err.message);
    wo.no_meta = 1;
    wo.limits.max_per_list = 2;
    CHECK(vdi_write_size(img, &wo, &n, &err) == VDI_ERR_LIMIT &&
              strcmp(err.rule, "R-0705") == 0,
          "lists of 3, limit 2: %s %s", err.rule, err.message);
    wo.limits.max_per_list = 0;
    wo.limits.max_unpacked_bytes = 16;
    CHECK(vdi_write_size(img, &wo, &n, &err) == VDI_ERR_LIMIT &&
              strcmp(err.rule, "R-0703") == 0,
          "16 unpacked bytes: %s %s", err.rule, err.message);
    free(big);
    vdi_image_destroy(img);
}

int main(void)
{
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    write_modes();
    writer_limits();
    rmdir(dir);
    if (!failures)
        printf("hostile ok\n");
    return failures != 0;
}
