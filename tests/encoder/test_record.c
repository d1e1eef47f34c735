/* test_record.c — the global budget's recorded rays (encoder/record.c):
 * replaying a recording through a segmenter counts exactly the lists that
 * feeding the same rays gives, at every gamma and cap; and a raycast with a
 * global budget gives, to the bit, the VDI of a plain encode at the gamma it
 * chose (the bisection's replays leave the final pass untouched). */
#include "vdi_encoder.h"
#include "../../encoder/internal.h" /* the raycaster's table path, record.c */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

#define NLUT 8
#define NRAYS 300
#define MAXHITS 400

static uint32_t lcg(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}

typedef struct ray {
    vdi__hit h[MAXHITS];
    size_t n;
    double dnear, sc;
} ray;

/* Rays of runs of one colour and opacity (from lut), with gaps of empty
 * space between some. */
static void make_rays(ray *rays, const float (*lut)[4], uint32_t seed)
{
    int r;
    for (r = 0; r < NRAYS; r++) {
        ray *y = &rays[r];
        int64_t k = (int64_t)(lcg(&seed) % 50);
        y->n = 0;
        y->dnear = 1.0 + (double)(lcg(&seed) % 1000) / 1000.0;
        y->sc = 0.01 + (double)(lcg(&seed) % 100) / 10000.0;
        if (r % 7 == 3)
            continue;   /* an empty ray */
        while (y->n < MAXHITS - 20) {
            int li = (int)(lcg(&seed) % NLUT);
            size_t m = 1 + lcg(&seed) % 12, i;
            for (i = 0; i < m; i++, k++) {
                y->h[y->n].k = k;
                memcpy(y->h[y->n].c, lut[li], sizeof y->h[y->n].c);
                y->n++;
            }
            if (lcg(&seed) % 4 == 0)
                k += 1 + lcg(&seed) % 9;
            if (lcg(&seed) % 16 == 0)
                break;
        }
    }
}

static vdi_segmenter *make(double gamma, uint32_t k, vdi_cap_strategy cap)
{
    vdi_segmenter_options o;
    vdi_segmenter *s = NULL;
    memset(&o, 0, sizeof o);
    o.gamma = gamma;
    o.max_per_list = k;
    o.cap = cap;
    CHECK(vdi_segmenter_create(&o, &s) == VDI_ENC_OK, "create");
    return s;
}

static void test_replay_counts(void)
{
    static ray rays[NRAYS];
    static const double gammas[] = { 0.0, 0.01, 0.05, 0.3, 1.0 + 1e-6 };
    static const uint32_t ks[] = { 0, 3, 3 };
    static const vdi_cap_strategy caps[] = { VDI_CAP_RESEGMENT, VDI_CAP_RESEGMENT, VDI_CAP_MERGE };
    float lut[NLUT][4];
    const double step = 0.5;
    vdi__recording rec;
    vdi_segmenter *rs;
    size_t total = 0, nonempty_rays = 0;
    uint32_t seed = 12345u;
    int i, r, g, c;
    for (i = 0; i < NLUT; i++) {
        lut[i][0] = (float)(lcg(&seed) % 256) / 255.0f;
        lut[i][1] = (float)(lcg(&seed) % 256) / 255.0f;
        lut[i][2] = (float)(lcg(&seed) % 256) / 255.0f;
        lut[i][3] = i == NLUT - 1 ? 1.0f : (float)(1 + lcg(&seed) % 200) / 255.0f;
    }
    make_rays(rays, (const float (*)[4])lut, 777u);
    /* Record at gamma 0, as choose_gamma's first pass does. */
    memset(&rec, 0, sizeof rec);
    rs = make(0.0, 0, VDI_CAP_RESEGMENT);
    vdi__segmenter_record(rs, &rec);
    for (r = 0; r < NRAYS; r++) {
        const vdi_segment *o;
        uint32_t n;
        vdi_segmenter_begin(rs);
        if (rays[r].n) {
            vdi__segmenter_feed_hits(rs, rays[r].h, rays[r].n, rays[r].dnear, rays[r].sc, step);
            total += rays[r].n;
            nonempty_rays++;
        }
        CHECK(vdi_segmenter_end(rs, &o, &n) == VDI_ENC_OK, "end");
    }
    vdi__segmenter_record(rs, NULL);
    vdi_segmenter_destroy(rs);
    CHECK(!rec.failed && rec.nr == nonempty_rays && rec.nh == total,
          "recorded %zu rays of %zu hits, fed %zu of %zu", rec.nr, rec.nh, nonempty_rays, total);
    for (c = 0; c < 3; c++)
        for (g = 0; g < (int)(sizeof gammas / sizeof gammas[0]); g++) {
            vdi_segmenter *a = make(gammas[g], ks[c], caps[c]), *b = make(gammas[g], ks[c], caps[c]);
            uint64_t segs = 0, ne = 0, rsegs = 0, rne = 0;
            for (r = 0; r < NRAYS; r++) {
                const vdi_segment *o;
                uint32_t n;
                vdi_segmenter_begin(a);
                if (rays[r].n)
                    vdi__segmenter_feed_hits(a, rays[r].h, rays[r].n, rays[r].dnear,
                                             rays[r].sc, step);
                CHECK(vdi_segmenter_end(a, &o, &n) == VDI_ENC_OK, "end");
                segs += n;
                ne += n > 0;
            }
            CHECK(vdi__recording_replay(&rec, b, &rsegs, &rne) == VDI_ENC_OK, "replay");
            CHECK(segs == rsegs && ne == rne,
                  "gamma %g, K %u, cap %d: fed %llu lists in %llu, replayed %llu in %llu",
                  gammas[g], ks[c], (int)caps[c], (unsigned long long)segs,
                  (unsigned long long)ne, (unsigned long long)rsegs, (unsigned long long)rne);
            CHECK(segs > 0 && ne == nonempty_rays, "gamma %g: %llu lists", gammas[g],
                  (unsigned long long)segs);
            vdi_segmenter_destroy(a);
            vdi_segmenter_destroy(b);
        }
    vdi__recording_free(&rec);
    CHECK(rec.hits == NULL && rec.nr == 0, "free");
}

/* The budget's chosen gamma, then a plain encode at that gamma: the same
 * lists and supersegments, bit for bit. */
static void test_budget_final_pass(void)
{
    vdi_volume *vol = NULL;
    vdi_tf tf;
    vdi_header cam;
    vdi_orbit orb;
    vdi_enc_error ee;
    double bmin[3], bmax[3];
    static const double budgets[] = { 2.0, 5.0 };
    int t, bi;
    CHECK(vdi_volume_phantom(VDI_PHANTOM_SHEPP_LOGAN, 48, &vol, &ee) == VDI_ENC_OK, "phantom");
    CHECK(vdi_tf_preset("phantom", &tf) == VDI_ENC_OK, "tf");
    if (!vol)
        return;
    vdi_volume_bounds(vol, bmin, bmax);
    vdi_orbit_defaults(&orb);
    memset(&cam, 0, sizeof cam);
    CHECK(vdi_camera_orbit(&orb, bmin, bmax, 61, 47, &cam) == VDI_OK, "camera");
    cam.width = 61;
    cam.height = 47;
    for (bi = 0; bi < 2; bi++)
        for (t = 1; t <= 3; t += 2) {
            vdi_raycast_options o;
            vdi_raycast_output a, b;
            memset(&o, 0, sizeof o);
            memset(&a, 0, sizeof a);
            memset(&b, 0, sizeof b);
            o.want_vdi = 1;
            o.threads = t;
            o.budget = budgets[bi];
            CHECK(vdi_raycast(vol, &tf, &cam, &o, &a, &ee) == VDI_ENC_OK, "budget: %s", ee.message);
            o.budget = 0.0;
            o.seg.gamma = a.gamma;
            CHECK(vdi_raycast(vol, &tf, &cam, &o, &b, &ee) == VDI_ENC_OK, "gamma: %s", ee.message);
            CHECK(a.gamma > 0.0 && a.gamma <= 1.0 + 1e-6, "budget %g: gamma %g", budgets[bi],
                  a.gamma);
            if (a.vdi && b.vdi) {
                uint64_t p, np = (uint64_t)cam.width * cam.height;
                CHECK(a.vdi->count == b.vdi->count && a.vdi->count > 0,
                      "budget %g, %d threads: %llu supersegments, at its gamma %llu",
                      budgets[bi], t, (unsigned long long)a.vdi->count,
                      (unsigned long long)b.vdi->count);
                for (p = 0; p <= np; p++)
                    if (a.vdi->offsets[p] != b.vdi->offsets[p])
                        break;
                CHECK(p > np, "budget %g: list %llu differs", budgets[bi], (unsigned long long)p);
                CHECK(a.vdi->count == b.vdi->count && p > np &&
                          memcmp(a.vdi->seg, b.vdi->seg, a.vdi->count * sizeof *a.vdi->seg) == 0,
                      "budget %g: supersegments differ", budgets[bi]);
                CHECK(memcmp(a.rgba, b.rgba, np * 4 * sizeof(float)) == 0,
                      "budget %g: images differ", budgets[bi]);
            }
            vdi_raycast_output_free(&a);
            vdi_raycast_output_free(&b);
        }
    vdi_volume_destroy(vol);
}

int main(void)
{
    test_replay_counts();
    test_budget_final_pass();
    if (failures)
        fprintf(stderr, "test_record: %d failures\n", failures);
    return failures != 0;
}
