/* test_bricks.c — the pieces of spec §15 on synthetic data: the k-d split
 * (disjoint bricks on block faces that cover the volume, balanced by
 * weight), vdi_merge_pixel (depth interleave, Eq. 5 across brick faces and
 * never within one brick, early ray termination, the cap, codes kept bit
 * for bit), the partial meta round trip and vdi_tf_visible. */
#include "check.h"
#include "vdi_encoder.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define LIMIT 1.5

static void test_split(void)
{
    uint32_t dim[3] = { 129, 97, 65 }, nb[3], lo[16][3], hi[16][3], n, i, a;
    unsigned char *w;
    uint64_t k;
    for (a = 0; a < 3; a++)
        nb[a] = (dim[a] - 1 + 7) / 8;
    w = (unsigned char *)malloc((size_t)nb[0] * nb[1] * nb[2]);
    /* An ellipsoid of heavy blocks, off centre, in an empty volume. */
    for (k = 0; k < (uint64_t)nb[0] * nb[1] * nb[2]; k++) {
        double x = ((double)(k % nb[0]) - 9.0) / 6.5, y = ((double)(k / nb[0] % nb[1]) - 6.0) / 5.0,
               z = ((double)(k / nb[0] / nb[1]) - 3.5) / 3.5;
        w[k] = x * x + y * y + z * z < 1.0;
    }
    for (n = 1; n <= 16; n++) {
        uint64_t vol = 0, wsum = 0, wmax = 0, total = 0;
        CHECK(vdi_brick_split(dim, 8, nb, w, n, lo, hi, NULL) == VDI_ENC_OK, "split %u", n);
        for (k = 0; k < (uint64_t)nb[0] * nb[1] * nb[2]; k++)
            total += w[k] ? 1024 : 1;
        for (i = 0; i < n; i++) {
            uint64_t bw = 0, x, y, z;
            uint32_t j;
            for (a = 0; a < 3; a++) {
                CHECK(lo[i][a] < hi[i][a] && hi[i][a] <= dim[a], "n %u brick %u axis %u", n, i, a);
                CHECK(lo[i][a] % 8 == 0 && (hi[i][a] % 8 == 0 || hi[i][a] == dim[a]),
                      "n %u brick %u not on block faces", n, i);
            }
            vol += (uint64_t)(hi[i][0] - lo[i][0]) * (hi[i][1] - lo[i][1]) * (hi[i][2] - lo[i][2]);
            for (j = 0; j < i; j++) {
                int apart = 0;
                for (a = 0; a < 3; a++)
                    apart |= hi[i][a] <= lo[j][a] || hi[j][a] <= lo[i][a];
                CHECK(apart, "n %u: bricks %u and %u overlap", n, i, j);
            }
            for (z = lo[i][2] / 8; z < (hi[i][2] + 7) / 8 && z < nb[2]; z++)
                for (y = lo[i][1] / 8; y < (hi[i][1] + 7) / 8 && y < nb[1]; y++)
                    for (x = lo[i][0] / 8; x < (hi[i][0] + 7) / 8 && x < nb[0]; x++)
                        bw += w[(z * nb[1] + y) * nb[0] + x] ? 1024 : 1;
            wsum += bw;
            if (bw > wmax)
                wmax = bw;
        }
        CHECK(vol == (uint64_t)dim[0] * dim[1] * dim[2], "n %u: bricks cover %llu voxels", n,
              (unsigned long long)vol);
        CHECK(wsum == total, "n %u: weights %llu of %llu", n, (unsigned long long)wsum,
              (unsigned long long)total);
        /* Balanced by weight, not by voxels: the heaviest brick within
         * LIMIT times the mean (cuts lie on whole blocks). */
        CHECK((double)wmax <= LIMIT * (double)total / n, "n %u: heaviest %llu, mean %.0f", n,
              (unsigned long long)wmax, (double)total / n);
    }
    CHECK(vdi_brick_split(dim, 8, nb, w, 16 * 12 * 8 + 1, lo, hi, NULL) == VDI_ENC_ERR_ARG,
          "more bricks than blocks");
    free(w);
}

static vdi_header camera(void)
{
    vdi_orbit o;
    vdi_header h;
    double bmin[3] = { -10, -10, -10 }, bmax[3] = { 10, 10, 10 };
    vdi_orbit_defaults(&o);
    o.ortho = 1;   /* cos(theta) = 1: depth lengths are ray lengths */
    memset(&h, 0, sizeof h);
    vdi_camera_orbit(&o, bmin, bmax, 8, 8, &h);
    h.width = h.height = 8;
    return h;
}

static vdi_qsegment q(uint16_t f, uint16_t b, uint8_t r, uint8_t a)
{
    vdi_qsegment s;
    s.front = f;
    s.back = b;
    s.r = s.g = s.b = r;
    s.a = a;
    return s;
}

static int same(const vdi_qsegment *a, const vdi_qsegment *b)
{
    return a->front == b->front && a->back == b->back && a->r == b->r && a->g == b->g &&
           a->b == b->b && a->a == b->a;
}

static void test_merge(void)
{
    vdi_header h = camera();
    vdi_partial p;
    vdi_merger *m;
    const vdi_qsegment *out, *lists[2];
    uint32_t n, counts[2];
    vdi_qsegment a[3], b[3];
    double unit;
    uint16_t step;

    memset(&p, 0, sizeof p);
    p.gamma = 0.1;
    p.ert = 0.999;
    /* One sample spans `step` depth codes. */
    unit = (h.depth_far - h.depth_near) / 65535.0;
    step = 100;
    p.sample_length = step * unit;
    CHECK(vdi_merger_create(&h, &p, &m) == VDI_ENC_OK, "merger");

    /* Interleave: disjoint pieces keep their codes, sorted by depth. */
    a[0] = q(1000, 1100, 200, 50);
    a[1] = q(3000, 3100, 10, 60);
    b[0] = q(2000, 2100, 100, 70);
    lists[0] = a; counts[0] = 2;
    lists[1] = b; counts[1] = 1;
    CHECK(vdi_merge_pixel(m, 3, 3, lists, counts, 2, &out, &n) == VDI_ENC_OK && n == 3 &&
          same(&out[0], &a[0]) && same(&out[1], &b[0]) && same(&out[2], &a[1]),
          "interleave: %u", n);

    /* Touching pieces of two bricks with the same colour and the same
     * opacity per sample merge (Eq. 5 at distance 0); of one brick, never. */
    a[0] = q(1000, 1100, 200, 100);
    b[0] = q(1100, 1200, 200, 100);
    counts[0] = 1;
    counts[1] = 1;
    CHECK(vdi_merge_pixel(m, 3, 3, lists, counts, 2, &out, &n) == VDI_ENC_OK && n == 1 &&
          out[0].front == 1000 && out[0].back == 1200 && out[0].r == 200,
          "brick face: %u pieces", n);
    if (n == 1) {
        double al = vdi_alpha_decode(100), want = 1.0 - (1.0 - al) * (1.0 - al);
        CHECK(out[0].a == vdi_alpha_encode(want), "composited opacity: code %u", out[0].a);
    }
    a[1] = q(1100, 1200, 200, 100);
    counts[0] = 2;
    counts[1] = 0;
    CHECK(vdi_merge_pixel(m, 3, 3, lists, counts, 2, &out, &n) == VDI_ENC_OK && n == 2,
          "one brick's touching pieces stay apart: %u", n);
    /* Different colours (|200 - 20| / 255 > gamma) stay apart. */
    b[0] = q(1100, 1200, 20, 100);
    counts[0] = 1;
    counts[1] = 1;
    CHECK(vdi_merge_pixel(m, 3, 3, lists, counts, 2, &out, &n) == VDI_ENC_OK && n == 2,
          "unlike pieces stay apart: %u", n);
    /* The same for either order of the bricks. */
    lists[0] = b;
    lists[1] = a;
    CHECK(vdi_merge_pixel(m, 3, 3, lists, counts, 2, &out, &n) == VDI_ENC_OK && n == 2 &&
          out[0].front == 1000 && out[1].front == 1100, "order");

    /* Early ray termination: an opaque piece of brick 0 in front drops
     * brick 1's pieces behind it. */
    a[0] = q(1000, 1100, 200, 255);
    b[0] = q(2000, 2100, 100, 70);
    b[1] = q(3000, 3100, 100, 70);
    lists[0] = a; counts[0] = 1;
    lists[1] = b; counts[1] = 2;
    CHECK(vdi_merge_pixel(m, 3, 3, lists, counts, 2, &out, &n) == VDI_ENC_OK && n == 1 &&
          same(&out[0], &a[0]), "early ray termination: %u", n);
    /* ... and a long piece of brick 1 (10 samples) that reaches ert behind
     * brick 0's piece is cut where it does. */
    a[0] = q(1000, 1100, 200, 230);   /* alpha 0.949 */
    b[0] = q(1100, 2100, 100, 240);   /* alpha 0.9896 over 10 samples */
    counts[1] = 1;
    CHECK(vdi_merge_pixel(m, 3, 3, lists, counts, 2, &out, &n) == VDI_ENC_OK && n == 2 &&
          out[1].back == 2000 && out[1].a < 240,
          "cut at ert: %u pieces, back %u, a %u", n, n == 2 ? out[1].back : 0,
          n == 2 ? out[1].a : 0);
    vdi_merger_destroy(m);

    /* The cap: 4 separate pieces into 2. */
    p.max_per_list = 2;
    CHECK(vdi_merger_create(&h, &p, &m) == VDI_ENC_OK, "merger");
    a[0] = q(1000, 1100, 200, 50);
    a[1] = q(1200, 1300, 200, 50);
    b[0] = q(5000, 5100, 10, 50);
    b[1] = q(5200, 5300, 10, 50);
    lists[0] = a; counts[0] = 2;
    lists[1] = b; counts[1] = 2;
    CHECK(vdi_merge_pixel(m, 3, 3, lists, counts, 2, &out, &n) == VDI_ENC_OK && n == 2 &&
          out[0].front == 1000 && out[0].back == 1300 && out[1].front == 5000 &&
          out[1].back == 5300, "cap 2: %u", n);
    vdi_merger_destroy(m);
}

static void test_meta(void)
{
    vdi_header h = camera();
    vdi_image *img;
    vdi_partial p, r;
    vdi_enc_error e;
    memset(&p, 0, sizeof p);
    p.lo[0] = 1; p.lo[1] = 2; p.lo[2] = 3;
    p.hi[0] = 10; p.hi[1] = 20; p.hi[2] = 30;
    p.full[0] = 10; p.full[1] = 40; p.full[2] = 30;
    p.vmin = -1024;
    p.vmax = 3071;
    p.sample_length = 0.3125;
    p.ert = 0.999;
    p.gamma = 0.05;
    p.max_per_list = 7;
    CHECK(vdi_image_create(&h, NULL, &img) == VDI_OK, "image");
    CHECK(vdi_partial_set_meta(img, &p) == VDI_ENC_OK, "set");
    CHECK(vdi_partial_get_meta(img->meta, img->meta_count, "x.vdi", &r, &e) == VDI_ENC_ERR_ARG &&
          strstr(e.message, "'gamma'"), "gamma is the encoder's key: %s", e.message);
    vdi_image_set_meta(img, "gamma", "0.05");
    CHECK(vdi_partial_get_meta(img->meta, img->meta_count, "x.vdi", &r, &e) == VDI_ENC_OK &&
          memcmp(r.lo, p.lo, sizeof p.lo) == 0 && memcmp(r.hi, p.hi, sizeof p.hi) == 0 &&
          memcmp(r.full, p.full, sizeof p.full) == 0 && r.vmin == p.vmin && r.vmax == p.vmax &&
          r.sample_length == p.sample_length && r.ert == p.ert && r.gamma == p.gamma &&
          r.max_per_list == 7, "round trip");
    vdi_image_set_meta(img, "brick", "1,2,3,10,20");
    CHECK(vdi_partial_get_meta(img->meta, img->meta_count, "x.vdi", &r, &e) == VDI_ENC_ERR_ARG &&
          strstr(e.message, "x.vdi: meta key 'brick' is malformed"), "%s", e.message);
    vdi_image_set_meta(img, "brick", "1,2,3,11,20,30");
    CHECK(vdi_partial_get_meta(img->meta, img->meta_count, "x.vdi", &r, &e) == VDI_ENC_ERR_ARG,
          "a brick past the volume");
    vdi_image_destroy(img);
}

static void test_visible(void)
{
    vdi_tf tf;
    memset(&tf, 0, sizeof tf);
    tf.count = 3;
    tf.points[0].value = 0.0;
    tf.points[1].value = 0.5;
    tf.points[1].opacity = 0.5f;
    tf.points[2].value = 0.6;
    /* Normalised over 0..100: opacity > 0 only strictly inside (0, 60). */
    CHECK(!vdi_tf_visible(&tf, 60, 100, 0, 100), "above");
    CHECK(vdi_tf_visible(&tf, 55, 100, 0, 100), "an end inside");
    CHECK(vdi_tf_visible(&tf, 40, 45, 0, 100), "both ends inside");
    CHECK(!vdi_tf_visible(&tf, -10, 0, 0, 100), "below");
    tf.points[1].value = 0.5;
    tf.points[0].value = 0.45;
    tf.points[2].value = 0.55;
    CHECK(vdi_tf_visible(&tf, 0, 100, 0, 100), "a control point inside, ends empty");
}

int main(void)
{
    test_split();
    test_merge();
    test_meta();
    test_visible();
    printf("test_bricks: %s\n", failures ? "FAILED" : "ok");
    return failures != 0;
}
