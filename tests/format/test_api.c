/* test_api.c — the format library's API contracts beyond the round trip:
 * result strings, the error callback, caller-set limits (R-0705, R-0706,
 * R-0701, R-0703), the writer's refusal of invalid images, float-form
 * validation, write_path never leaving a half-written file, the tile
 * reader's bounds, and the pixel-centre ray of the camera model. */
#include "testutil.h"

#include <math.h>
#include <sys/stat.h>
#include <unistd.h>

static int calls;
static char last_rule[8];

static void on_error(void *user, const vdi_error *e)
{
    (void)user;
    calls++;
    memcpy(last_rule, e->rule, sizeof last_rule);
}

static unsigned char *write_mem(const vdi_image *img, size_t *n)
{
    vdi_error err;
    unsigned char *b;
    TU_CHECK(vdi_write_size(img, NULL, n, &err) == VDI_OK);
    b = (unsigned char *)malloc(*n);
    TU_CHECK(vdi_write_memory(img, NULL, b, *n, n, &err) == VDI_OK);
    return b;
}

static void results(void)
{
    int i;
    for (i = 0; i < VDI_RESULT_COUNT; i++)
        TU_CHECK(strcmp(vdi_result_string((vdi_result)i), "unknown result code") != 0);
    TU_CHECK(strcmp(vdi_result_string(VDI_RESULT_COUNT), "unknown result code") == 0);
    TU_CHECK(strcmp(vdi_result_string((vdi_result)-1), "unknown result code") == 0);
    TU_CHECK(strcmp(vdi_result_string(VDI_OK), "ok") == 0);
}

static void limits_and_callback(void)
{
    vdi_image *img = tu_random(20, 10, 8, 8, TU_RGBA, 5, 3), *back;
    vdi_read_options o;
    vdi_error err;
    size_t n;
    unsigned char *b;
    char big[2000];
    TU_CHECK(img != NULL);
    memset(big, 'x', sizeof big - 1);
    big[sizeof big - 1] = 0;
    TU_CHECK(vdi_image_set_meta(img, "note", big) == VDI_OK);
    b = write_mem(img, &n);

    memset(&o, 0, sizeof o);
    o.on_error = on_error;
    o.limits.max_per_list = 4;
    calls = 0;
    TU_CHECK(vdi_read_memory(b, n, &o, &back, &err) == VDI_ERR_LIMIT);
    TU_CHECK(strcmp(err.rule, "R-0705") == 0 && calls == 1 &&
             strcmp(last_rule, "R-0705") == 0);
    /* without a vdi_error the callback still gets the detail */
    calls = 0;
    TU_CHECK(vdi_read_memory(b, n, &o, &back, NULL) == VDI_ERR_LIMIT && calls == 1);

    memset(&o, 0, sizeof o);
    o.limits.max_meta_bytes = 1000;
    TU_CHECK(vdi_read_memory(b, n, &o, &back, &err) == VDI_ERR_LIMIT);
    TU_CHECK(strcmp(err.rule, "R-0706") == 0);
    memset(&o, 0, sizeof o);
    o.limits.max_width = 19;
    TU_CHECK(vdi_read_memory(b, n, &o, &back, &err) == VDI_ERR_LIMIT &&
             strcmp(err.rule, "R-0701") == 0);
    memset(&o, 0, sizeof o);
    o.limits.max_pixels = 199;
    TU_CHECK(vdi_read_memory(b, n, &o, &back, &err) == VDI_ERR_LIMIT &&
             strcmp(err.rule, "R-0701") == 0);
    memset(&o, 0, sizeof o);
    o.limits.max_unpacked_bytes = 100;
    TU_CHECK(vdi_read_memory(b, n, &o, &back, &err) == VDI_ERR_LIMIT &&
             strcmp(err.rule, "R-0703") == 0);
    memset(&o, 0, sizeof o);
    o.limits.max_supersegments = img->count - 1;
    TU_CHECK(vdi_read_memory(b, n, &o, &back, &err) == VDI_ERR_LIMIT &&
             strcmp(err.rule, "R-0704") == 0);
    /* exactly at the limits: loads */
    memset(&o, 0, sizeof o);
    o.limits.max_supersegments = img->count;
    o.limits.max_width = 20;
    o.limits.max_height = 10;
    o.limits.max_pixels = 200;
    TU_CHECK(vdi_read_memory(b, n, &o, &back, &err) == VDI_OK);
    vdi_image_destroy(back);
    free(b);
    vdi_image_destroy(img);
}

static void writer_refuses(void)
{
    vdi_image *img = tu_random(6, 6, 0, 0, TU_RGBA, 3, 5);
    vdi_write_options wo;
    vdi_error err;
    size_t n;
    uint64_t p;
    int seen = 0;
    memset(&wo, 0, sizeof wo);
    wo.on_error = on_error;
    for (p = 0; p < 36 && !seen; p++)
        if (img->offsets[p + 1] > img->offsets[p]) {
            vdi_qsegment *q = &img->qseg[img->offsets[p]];
            uint16_t t = q->front;
            q->front = (uint16_t)(q->back + 1);
            calls = 0;
            TU_CHECK(vdi_write_size(img, &wo, &n, &err) == VDI_ERR_INVALID);
            TU_CHECK(strcmp(err.rule, "R-0301") == 0 && err.pixel == (int64_t)p && calls == 1);
            q->front = t;
            seen = 1;
        }
    TU_CHECK(seen);
    img->offsets[36] += 1; /* offsets disagree with count */
    TU_CHECK(vdi_write_size(img, NULL, &n, &err) == VDI_ERR_INVALID &&
             strcmp(err.rule, "R-0409") == 0);
    img->offsets[36] -= 1;
    img->h.proj[0] = NAN;
    TU_CHECK(vdi_write_size(img, NULL, &n, &err) == VDI_ERR_HEADER &&
             strcmp(err.rule, "R-0206") == 0);
    img->h.proj[0] = 1.0;
    TU_CHECK(vdi_write_size(img, NULL, &n, &err) == VDI_OK);
    TU_CHECK(vdi_image_set_meta(img, "bad", "\xC3\x28") == VDI_OK);
    TU_CHECK(vdi_write_size(img, NULL, &n, &err) == VDI_ERR_INVALID &&
             strcmp(err.rule, "R-0602") == 0);
    wo.level = 12;
    TU_CHECK(vdi_write_size(img, &wo, &n, &err) == VDI_ERR_ARG);
    vdi_image_destroy(img);
}

static void float_form(void)
{
    vdi_image *img = tu_random(5, 5, 0, 0, TU_RGBA, 3, 8), *back;
    vdi_error err;
    vdi_allocator a;
    size_t n;
    unsigned char *b;
    TU_CHECK(vdi_image_dequantize(img) == VDI_OK);
    a = img->alloc;
    a.free(a.user, img->qseg);
    img->qseg = NULL;
    TU_CHECK(vdi_validate(img, &err) == VDI_OK);
    if (img->count) {
        float keep = img->seg[0].a;
        img->seg[0].a = 1.5f;
        TU_CHECK(vdi_validate(img, &err) == VDI_ERR_INVALID && strcmp(err.rule, "R-0303") == 0);
        img->seg[0].a = NAN;
        TU_CHECK(vdi_validate(img, &err) == VDI_ERR_INVALID && strcmp(err.rule, "R-0303") == 0);
        img->seg[0].a = keep;
    }
    b = write_mem(img, &n);
    TU_CHECK(vdi_read_memory(b, n, NULL, &back, &err) == VDI_OK);
    TU_CHECK(vdi_image_quantize(img) == VDI_OK);
    TU_CHECK(back->count == img->count &&
             (img->count == 0 ||
              memcmp(back->qseg, img->qseg, (size_t)img->count * sizeof *img->qseg) == 0));
    vdi_image_destroy(back);
    free(b);
    vdi_image_destroy(img);
}

/* A failed write leaves the previous file as it was and no temporary. */
static void path_atomic(void)
{
    vdi_image *img = tu_random(8, 8, 0, 0, TU_RGBA, 2, 9);
    vdi_error err;
    char dir[] = "/tmp/vdi_api_XXXXXX", path[256], cmd[300];
    unsigned char *before, *after;
    size_t nb, na;
    TU_CHECK(mkdtemp(dir) != NULL);
    snprintf(path, sizeof path, "%s/a.vdi", dir);
    TU_CHECK(vdi_write_path(img, NULL, path, &err) == VDI_OK);
    TU_CHECK(tu_slurp(path, &before, &nb) == 0);
    img->h.view[0] = NAN; /* invalid: the write must fail */
    TU_CHECK(vdi_write_path(img, NULL, path, &err) != VDI_OK);
    TU_CHECK(tu_slurp(path, &after, &na) == 0);
    TU_CHECK(na == nb && memcmp(before, after, nb) == 0);
    snprintf(cmd, sizeof cmd, "test $(ls -A %s | wc -l) -eq 1", dir);
    TU_CHECK(system(cmd) == 0);
    TU_CHECK(vdi_write_path(img, NULL, "/nonexistent-dir/x.vdi", &err) != VDI_OK);
    remove(path);
    rmdir(dir);
    free(before);
    free(after);
    vdi_image_destroy(img);
}

static void reader_bounds(void)
{
    vdi_image *img = tu_random(9, 9, 4, 4, TU_RGBA, 2, 1);
    vdi_reader *rd;
    vdi_tile t;
    vdi_tile_info ti;
    vdi_error err;
    size_t n;
    unsigned char *b = write_mem(img, &n);
    TU_CHECK(vdi_reader_open(b, n, NULL, &rd, &err) == VDI_OK);
    TU_CHECK(vdi_reader_decode_tile(rd, vdi_reader_tile_count(rd), &t, &err) == VDI_ERR_ARG);
    TU_CHECK(vdi_reader_tile_info(rd, vdi_reader_tile_count(rd), &ti) == VDI_ERR_ARG);
    TU_CHECK(vdi_reader_chunk(rd, vdi_reader_chunk_count(rd)) == NULL);
    TU_CHECK(vdi_reader_meta(rd, 0) == NULL);
    TU_CHECK(vdi_reader_header(rd)->width == 9);
    TU_CHECK(vdi_reader_supersegments(rd) == img->count);
    vdi_reader_close(rd);
    TU_CHECK(vdi_reader_open(NULL, 5, NULL, &rd, &err) == VDI_ERR_ARG);
    free(b);
    vdi_image_destroy(img);
}

/* vdi_pixel_ray(): through the pixel centre, near plane to far plane. */
static void pixel_ray(void)
{
    const double bmin[3] = { -1, -2, -0.5 }, bmax[3] = { 1, 2, 0.5 };
    vdi_orbit o;
    vdi_header cam;
    double pv[16], inv[16], A[3], u[3], len, zero[16] = { 0 };
    int ortho;
    uint32_t x, y;
    for (ortho = 0; ortho < 2; ortho++) {
        vdi_orbit_defaults(&o);
        o.ortho = ortho;
        memset(&cam, 0, sizeof cam);
        TU_CHECK(vdi_camera_orbit(&o, bmin, bmax, 5, 3, &cam) == VDI_OK);
        vdi_mat4_mul(cam.proj, cam.view, pv);
        TU_CHECK(vdi_mat4_invert(pv, inv));
        for (y = 0; y < 3; y++)
            for (x = 0; x < 5; x++) {
                double ndc[2], e[4], p[4], c[4], axis;
                int i, k;
                ndc[0] = -1.0 + (2.0 * x + 1.0) / 5.0;
                ndc[1] = 1.0 - (2.0 * y + 1.0) / 3.0;
                TU_CHECK(vdi_pixel_ray(inv, 5, 3, x, y, A, u, &len));
                TU_CHECK(fabs(u[0] * u[0] + u[1] * u[1] + u[2] * u[2] - 1.0) < 1e-12);
                /* Every point of the ray projects to the pixel centre. */
                for (k = 0; k <= 4; k++) {
                    for (i = 0; i < 3; i++)
                        p[i] = A[i] + 0.25 * k * len * u[i];
                    p[3] = 1.0;
                    vdi_mat4_transform(pv, p, c);
                    TU_CHECK(fabs(c[0] / c[3] - ndc[0]) < 1e-9 &&
                             fabs(c[1] / c[3] - ndc[1]) < 1e-9);
                    /* From NDC z = -1 at the origin to +1 at length. */
                    if (k == 0)
                        TU_CHECK(fabs(c[2] / c[3] + 1.0) < 1e-9);
                    if (k == 4)
                        TU_CHECK(fabs(c[2] / c[3] - 1.0) < 1e-9);
                }
                /* The centre pixel of an odd image, and every pixel of an
                 * orthographic camera, looks along the view axis. */
                p[0] = u[0]; p[1] = u[1]; p[2] = u[2]; p[3] = 0.0;
                vdi_mat4_transform(cam.view, p, e);
                axis = -e[2];
                if (ortho || (x == 2 && y == 1))
                    TU_CHECK(fabs(axis - 1.0) < 1e-12);
                else
                    TU_CHECK(axis < 1.0 - 1e-6 && axis > 0.8);
            }
    }
    TU_CHECK(!vdi_pixel_ray(zero, 5, 3, 0, 0, A, u, &len));
    TU_CHECK(!vdi_pixel_ray(inv, 0, 3, 0, 0, A, u, &len));
    TU_CHECK(!vdi_pixel_ray(NULL, 5, 3, 0, 0, A, u, &len));
}

int main(void)
{
    results();
    limits_and_callback();
    writer_refuses();
    float_form();
    path_atomic();
    reader_bounds();
    pixel_ray();
    printf("api ok\n");
    return 0;
}
