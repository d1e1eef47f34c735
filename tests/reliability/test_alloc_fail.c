/* test_alloc_fail.c — every allocation of the format library is made to
 * fail in turn, once each, over the conformance files (read + validate +
 * tile decode + write): each failure must come back as an error, with no
 * leak (allocations and frees are counted) and no crash. zlib's allocations
 * go through the same hooks, so they fail too. */
#include "../format/testutil.h"

#include <dirent.h>

typedef struct counter {
    long calls;      /* allocations so far in this run */
    long fail_at;    /* the allocation that fails (1-based), 0: none */
    long live;       /* blocks not yet freed */
    int failed;      /* the failure was reached */
} counter;

static void *c_alloc(void *user, size_t size)
{
    counter *c = (counter *)user;
    void *p;
    if (++c->calls == c->fail_at) {
        c->failed = 1;
        return NULL;
    }
    p = malloc(size);
    if (p)
        c->live++;
    return p;
}

static void *c_realloc(void *user, void *ptr, size_t size)
{
    counter *c = (counter *)user;
    void *p;
    if (++c->calls == c->fail_at) {
        c->failed = 1;
        return NULL;
    }
    p = realloc(ptr, size);
    if (p && !ptr)
        c->live++;
    return p;
}

static void c_free(void *user, void *ptr)
{
    counter *c = (counter *)user;
    if (ptr)
        c->live--;
    free(ptr);
}

/* Everything a user does with a file; returns the first error. */
static vdi_result exercise(const unsigned char *data, size_t size, const vdi_allocator *a)
{
    vdi_read_options o;
    vdi_write_options wo;
    vdi_image *img;
    vdi_reader *rd;
    vdi_error err;
    vdi_result r;
    size_t n;
    memset(&o, 0, sizeof o);
    o.alloc = *a;
    o.want_float = 1;
    r = vdi_reader_open(data, size, &o, &rd, &err);
    if (r != VDI_OK)
        return r;
    {
        uint32_t t;
        for (t = 0; t < vdi_reader_tile_count(rd) && r == VDI_OK; t++) {
            vdi_tile tile;
            r = vdi_reader_decode_tile(rd, t, &tile, &err);
        }
    }
    vdi_reader_close(rd);
    if (r != VDI_OK)
        return r;
    r = vdi_read_memory(data, size, &o, &img, &err);
    if (r != VDI_OK)
        return r;
    r = vdi_validate(img, &err);
    if (r == VDI_OK) {
        vdi_image *copy;
        memset(&wo, 0, sizeof wo);
        wo.alloc = *a;
        r = vdi_write_size(img, &wo, &n, &err);
        if (r == VDI_OK) {
            unsigned char *buf = (unsigned char *)malloc(n);
            r = vdi_write_memory(img, &wo, buf, n, &n, &err);
            free(buf);
        }
        if (r == VDI_OK) {
            r = vdi_image_clone(img, &copy);
            if (r == VDI_OK) {
                r = vdi_image_set_meta(copy, "k", "v");
                vdi_image_destroy(copy);
            }
        }
    }
    vdi_image_destroy(img);
    return r;
}

int main(void)
{
    const char *dir = "spec/conformance/files";
    DIR *d = opendir(dir);
    struct dirent *e;
    long files = 0, runs = 0;
    if (!d) {
        fprintf(stderr, "cannot open %s\n", dir);
        return 1;
    }
    while ((e = readdir(d)) != NULL) {
        char path[1024];
        unsigned char *data;
        size_t size, l = strlen(e->d_name);
        vdi_result clean;
        counter c;
        vdi_allocator a;
        long n;
        if (l < 5 || strcmp(e->d_name + l - 4, ".vdi") != 0)
            continue;
        /* The big files cost much and add no new allocation sites. */
        if (strstr(e->d_name, "longest_list") || strstr(e->d_name, "bomb"))
            continue;
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        TU_CHECK(tu_slurp(path, &data, &size) == 0);
        a.alloc = c_alloc;
        a.realloc = c_realloc;
        a.free = c_free;
        a.user = &c;
        memset(&c, 0, sizeof c);
        clean = exercise(data, size, &a);
        TU_CHECK(c.live == 0);
        for (n = 1; n <= c.calls; n++) {
            counter k;
            vdi_result r;
            memset(&k, 0, sizeof k);
            k.fail_at = n;
            a.user = &k;
            r = exercise(data, size, &a);
            runs++;
            if (k.live != 0) {
                fprintf(stderr, "%s: %ld blocks leaked when allocation %ld failed\n",
                        e->d_name, k.live, n);
                return 1;
            }
            if (k.failed && r == VDI_OK) {
                fprintf(stderr, "%s: allocation %ld failed but the calls succeeded\n",
                        e->d_name, n);
                return 1;
            }
            if (!k.failed && r != clean) {
                fprintf(stderr, "%s: result changed without a failure\n", e->d_name);
                return 1;
            }
        }
        free(data);
        files++;
    }
    closedir(d);
    printf("alloc failures: %ld files, %ld failing runs, no leak, no crash\n", files, runs);
    return files > 100 ? 0 : 1;
}
