/* test_segmenter.c — the streaming segmenter on synthetic rays with known
 * answers (issue 3, §4): constant medium, two media, gamma = 0, the cap
 * strategies (never smear), per-ray budget, divisibility under merging. */
#include "vdi_encoder.h"
#include "../../encoder/internal.h" /* the raycaster's table path */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

typedef struct medium {
    int n;                 /* samples; 0 = n empty samples of length `len` */
    float r, g, b, alpha;  /* per sample */
} medium;

/* Feeds media one after the other; samples of length `len` from depth 0.
 * Depths are k * len so that touching samples share a depth exactly. */
static uint32_t run(vdi_segmenter *s, const medium *m, int nm, double len, int empty_gap,
                    const vdi_segment **out)
{
    int i, j, k = 0;
    uint32_t n = 0;
    vdi_segmenter_begin(s);
    for (i = 0; i < nm; i++) {
        for (j = 0; j < m[i].n; j++, k++)
            vdi_segmenter_push(s, k * len, (k + 1) * len, len, m[i].r, m[i].g, m[i].b,
                               m[i].alpha);
        for (j = 0; j < empty_gap && i + 1 < nm; j++, k++)
            vdi_segmenter_push(s, k * len, (k + 1) * len, len, 0, 0, 0, 0);
    }
    CHECK(vdi_segmenter_end(s, out, &n) == VDI_ENC_OK, "end failed");
    return n;
}

/* Front-to-back composite of a list (Eq. 4), and of the raw media. */
static void composite(const vdi_segment *s, uint32_t n, double c[4])
{
    uint32_t i;
    c[0] = c[1] = c[2] = c[3] = 0.0;
    for (i = 0; i < n; i++) {
        double w = (1.0 - c[3]) * s[i].a;
        c[0] += w * s[i].r;
        c[1] += w * s[i].g;
        c[2] += w * s[i].b;
        c[3] += w;
    }
}

static void composite_media(const medium *m, int nm, double c[4])
{
    int i, j;
    c[0] = c[1] = c[2] = c[3] = 0.0;
    for (i = 0; i < nm; i++)
        for (j = 0; j < m[i].n; j++) {
            double w = (1.0 - c[3]) * m[i].alpha;
            c[0] += w * m[i].r;
            c[1] += w * m[i].g;
            c[2] += w * m[i].b;
            c[3] += w;
        }
}

static vdi_segmenter *make(double gamma, uint32_t k, vdi_cap_strategy cap, uint32_t budget)
{
    vdi_segmenter_options o;
    vdi_segmenter *s = NULL;
    memset(&o, 0, sizeof o);
    o.gamma = gamma;
    o.max_per_list = k;
    o.cap = cap;
    o.per_ray_budget = budget;
    if (vdi_segmenter_create(&o, &s) != VDI_ENC_OK) {
        fprintf(stderr, "cannot create a segmenter\n");
        exit(1);
    }
    return s;
}

static void test_constant_medium(void)
{
    /* sigma = 0.3 per unit, L = 40 samples of 0.25: alpha = 1 - exp(-sigma L). */
    const double sigma = 0.3, len = 0.25;
    medium m = { 40, 0.8f, 0.5f, 0.2f, 0.0f };
    const vdi_segment *seg;
    vdi_segmenter *s = make(0.01, 0, VDI_CAP_MERGE, 0);
    uint32_t n;
    m.alpha = (float)-expm1(-sigma * len);
    n = run(s, &m, 1, len, 0, &seg);
    CHECK(n == 1, "constant medium gave %u supersegments", n);
    if (n == 1) {
        double want = -expm1(-sigma * 40 * len);
        CHECK(fabs(seg[0].a - want) < 1e-6, "alpha %.8f, want %.8f", seg[0].a, want);
        CHECK(fabsf(seg[0].r - 0.8f) < 1e-6f && fabsf(seg[0].g - 0.5f) < 1e-6f &&
                  fabsf(seg[0].b - 0.2f) < 1e-6f,
              "colour %g %g %g (non-premultiplied expected)", seg[0].r, seg[0].g, seg[0].b);
        CHECK(seg[0].front == 0.0f && seg[0].back == (float)(40 * len),
              "range %g..%g", seg[0].front, seg[0].back);
    }
    vdi_segmenter_destroy(s);
}

static void test_two_media(void)
{
    medium m[2] = { { 10, 1.0f, 0.2f, 0.2f, 0.05f }, { 7, 0.2f, 0.2f, 1.0f, 0.1f } };
    const vdi_segment *seg;
    vdi_segmenter *s = make(0.05, 0, VDI_CAP_MERGE, 0);
    uint32_t n = run(s, m, 2, 1.0, 5, &seg);
    CHECK(n == 2, "two media gave %u supersegments", n);
    if (n == 2) {
        CHECK(seg[0].front == 0.0f && seg[0].back == 10.0f, "first %g..%g", seg[0].front,
              seg[0].back);
        CHECK(seg[1].front == 15.0f && seg[1].back == 22.0f, "second %g..%g", seg[1].front,
              seg[1].back);
        CHECK(fabs(seg[1].a - (1.0 - pow(0.9, 7))) < 1e-6, "second alpha %g", seg[1].a);
    }
    /* Same media touching: the colour change alone splits them. */
    n = run(s, m, 2, 1.0, 0, &seg);
    CHECK(n == 2 && seg[0].back == seg[1].front, "touching media gave %u", n);
    vdi_segmenter_destroy(s);
}

static void test_gamma_zero(void)
{
    medium m[3] = { { 6, 0.5f, 0.5f, 0.5f, 0.1f }, { 4, 0.5f, 0.5f, 0.5f, 0.1f },
                    { 5, 0.9f, 0.1f, 0.1f, 0.3f } };
    const vdi_segment *seg;
    vdi_segmenter *s = make(0.0, 0, VDI_CAP_MERGE, 0);
    uint32_t n = run(s, m, 3, 0.5, 2, &seg);
    CHECK(n == 15, "gamma 0: %u supersegments for 15 non-empty samples", n);
    vdi_segmenter_destroy(s);
    /* ... up to K. */
    s = make(0.0, 6, VDI_CAP_MERGE, 0);
    n = run(s, m, 3, 0.5, 2, &seg);
    CHECK(n == 6, "gamma 0, K 6: %u", n);
    vdi_segmenter_destroy(s);
}

/* Three media, each separated by empty space: A and A' nearly alike, B
 * different. With K = 2 a good cap merges A with A' and keeps B exact; the
 * paper's smearing instead lets the 2nd supersegment swallow A' and B. */
static void test_cap_never_smears(void)
{
    medium m[3] = { { 8, 0.9f, 0.3f, 0.1f, 0.08f }, { 8, 0.88f, 0.32f, 0.1f, 0.08f },
                    { 8, 0.1f, 0.3f, 0.9f, 0.2f } };
    vdi_cap_strategy caps[2] = { VDI_CAP_MERGE, VDI_CAP_RESEGMENT };
    double want[4], got[4];
    int i;
    composite_media(m, 3, want);
    for (i = 0; i < 2; i++) {
        const vdi_segment *seg;
        vdi_segmenter *s = make(0.01, 2, caps[i], 0);
        uint32_t n = run(s, m, 3, 1.0, 3, &seg);
        CHECK(n == 2, "cap %d: %u supersegments", i, n);
        if (n == 2) {
            CHECK(seg[1].front == 22.0f && seg[1].back == 30.0f,
                  "cap %d smeared: last is %g..%g, want 22..30", i, seg[1].front, seg[1].back);
            CHECK(fabsf(seg[1].b - 0.9f) < 1e-6f, "cap %d: last colour %g %g %g", i,
                  seg[1].r, seg[1].g, seg[1].b);
            CHECK(seg[0].front == 0.0f && seg[0].back == 19.0f, "cap %d: first %g..%g", i,
                  seg[0].front, seg[0].back);
            composite(seg, n, got);
            CHECK(fabs(got[0] - want[0]) < 1e-6 && fabs(got[3] - want[3]) < 1e-6,
                  "cap %d: composite changed", i);
        }
        vdi_segmenter_destroy(s);
    }
    {
        /* The reference behaviour, to show the test can tell them apart. */
        const vdi_segment *seg;
        vdi_segmenter *s = make(0.01, 2, VDI_CAP_SMEAR, 0);
        uint32_t n = run(s, m, 3, 1.0, 3, &seg);
        CHECK(n == 2 && seg[1].front == 11.0f && seg[1].back == 30.0f,
              "smear: last %g..%g", n ? seg[n - 1].front : 0.0f, n ? seg[n - 1].back : 0.0f);
        vdi_segmenter_destroy(s);
    }
}

/* A colour ramp of 200 touching samples: every cap strategy keeps <= K and
 * the composite (Eq. 4); resegment and merge stay contiguous. */
static void test_cap_ramp(void)
{
    vdi_cap_strategy caps[3] = { VDI_CAP_MERGE, VDI_CAP_RESEGMENT, VDI_CAP_SMEAR };
    medium m[200];
    double want[4], got[4];
    int i, j;
    for (i = 0; i < 200; i++) {
        m[i].n = 1;
        m[i].r = (float)i / 199.0f;
        m[i].g = 0.5f;
        m[i].b = 1.0f - m[i].r;
        m[i].alpha = 0.01f + 0.002f * (i % 7);
    }
    composite_media(m, 200, want);
    for (i = 0; i < 3; i++) {
        const vdi_segment *seg;
        vdi_segmenter *s = make(0.001, 5, caps[i], 0);
        uint32_t n = run(s, m, 200, 0.5, 0, &seg);
        CHECK(n == 5 || (caps[i] == VDI_CAP_RESEGMENT && n <= 5 && n > 0),
              "cap %d: %u supersegments, K 5", i, n);
        for (j = 1; j < (int)n; j++)
            CHECK(seg[j - 1].back == seg[j].front, "cap %d: gap at %d", i, j);
        composite(seg, n, got);
        for (j = 0; j < 4; j++)
            CHECK(fabs(got[j] - want[j]) < 2e-6, "cap %d channel %d: %.8f vs %.8f", i, j,
                  got[j], want[j]);
        vdi_segmenter_destroy(s);
    }
}

static void test_budget_per_ray(void)
{
    medium m[60];
    const vdi_segment *seg;
    vdi_segmenter *s;
    uint32_t n;
    int i;
    for (i = 0; i < 60; i++) {
        m[i].n = 1;
        m[i].r = (float)(i % 10) / 9.0f;
        m[i].g = m[i].b = 0.3f;
        m[i].alpha = 0.05f;
    }
    s = make(0.0, 0, VDI_CAP_MERGE, 4);
    n = run(s, m, 60, 1.0, 0, &seg);
    CHECK(n >= 1 && n <= 4, "budget 4: %u", n);
    vdi_segmenter_destroy(s);
    /* A budget above the sample count keeps every sample (gamma 0). */
    s = make(0.5, 0, VDI_CAP_MERGE, 100);
    n = run(s, m, 60, 1.0, 0, &seg);
    CHECK(n == 60, "budget 100 over 60 samples: %u", n);
    vdi_segmenter_destroy(s);
}

static void test_alpha_hat(void)
{
    /* Eq. 5 with alpha_hat: a thick faint medium followed by the same medium
     * sampled at the same opacity merges at a tiny gamma; a medium whose
     * opacity per length differs by more than gamma splits even if the
     * colour is identical. */
    medium m[2] = { { 20, 0.5f, 0.5f, 0.5f, 0.02f }, { 20, 0.5f, 0.5f, 0.5f, 0.08f } };
    const vdi_segment *seg;
    vdi_segmenter *s = make(0.01, 0, VDI_CAP_MERGE, 0);
    uint32_t n = run(s, m, 1, 1.0, 0, &seg);
    CHECK(n == 1, "uniform medium split into %u", n);
    n = run(s, m, 2, 1.0, 0, &seg);
    CHECK(n == 2 && seg[0].back == 20.0f, "opacity step not split: %u", n);
    vdi_segmenter_destroy(s);
    s = make(0.1, 0, VDI_CAP_MERGE, 0);
    n = run(s, m, 2, 1.0, 0, &seg);
    CHECK(n == 1, "opacity step of 0.06 with gamma 0.1: %u", n);
    vdi_segmenter_destroy(s);
}

/* The raycaster's path (steps with their colour and opacity, runs of
 * identical steps merged in closed form) gives the lists that pushing the
 * same samples one by one gives. */
static void test_table_path(void)
{
    static float lut[6][4] = { { 0.9f, 0.2f, 0.1f, 0.05f }, { 0.85f, 0.25f, 0.1f, 0.06f },
                               { 0.1f, 0.2f, 0.9f, 0.3f },  { 0.5f, 0.5f, 0.5f, 0.002f },
                               { 0.2f, 0.9f, 0.2f, 1.0f },  { 0.3f, 0.3f, 0.3f, 0.5f } };
    vdi__hit hits[400];
    const double dnear = 3.0, sc = 0.37, step = 0.4;
    double gammas[3] = { 0.0, 0.02, 0.3 };
    size_t n = 0, i;
    int g;
    unsigned r = 7;
    int64_t k = 5;
    /* Runs of 1..30 identical samples, with gaps, ending in an opaque one. */
    while (n < 390) {
        int li, len, j;
        r = r * 1103515245u + 12345u;
        li = (int)((r >> 16) % 4);
        len = 1 + (int)((r >> 8) % 30);
        for (j = 0; j < len && n < 390; j++, k++) {
            hits[n].k = k;
            memcpy(hits[n].c, lut[li], sizeof hits[n].c);
            n++;
        }
        if ((r >> 24) % 3 == 0)
            k += 2;   /* a gap */
    }
    hits[n].k = k;
    memcpy(hits[n].c, lut[4], sizeof hits[n].c);
    n++;
    for (g = 0; g < 3; g++) {
        vdi_segmenter *a = make(gammas[g], 0, VDI_CAP_MERGE, 0);
        vdi_segmenter *b = make(gammas[g], 0, VDI_CAP_MERGE, 0);
        const vdi_segment *sa, *sb;
        uint32_t na = 0, nb = 0, j;
        vdi_segmenter_begin(a);
        vdi__segmenter_feed_hits(a, hits, n, dnear, sc, step);
        CHECK(vdi_segmenter_end(a, &sa, &na) == VDI_ENC_OK, "end a");
        vdi_segmenter_begin(b);
        for (i = 0; i < n; i++) {
            const float *e = hits[i].c;
            if (i > 0 && hits[i].k != hits[i - 1].k + 1)
                vdi_segmenter_push(b, 0, 0, 0, 0, 0, 0, 0);
            vdi_segmenter_push(b, dnear + (double)hits[i].k * sc,
                               dnear + (double)(hits[i].k + 1) * sc, step, e[0], e[1], e[2], e[3]);
        }
        CHECK(vdi_segmenter_end(b, &sb, &nb) == VDI_ENC_OK, "end b");
        CHECK(na == nb, "gamma %g: table path %u lists, push %u", gammas[g], na, nb);
        for (j = 0; j < na && j < nb; j++)
            CHECK(sa[j].front == sb[j].front && sa[j].back == sb[j].back &&
                      fabsf(sa[j].r - sb[j].r) < 1e-6f && fabsf(sa[j].g - sb[j].g) < 1e-6f &&
                      fabsf(sa[j].b - sb[j].b) < 1e-6f && fabsf(sa[j].a - sb[j].a) < 1e-6f,
                  "gamma %g: supersegment %u differs", gammas[g], j);
        vdi_segmenter_destroy(a);
        vdi_segmenter_destroy(b);
    }
}

static void test_options_and_strings(void)
{
    vdi_segmenter_options o;
    vdi_segmenter *s = NULL;
    memset(&o, 0, sizeof o);
    o.gamma = -1.0;
    CHECK(vdi_segmenter_create(&o, &s) == VDI_ENC_ERR_ARG && !s, "negative gamma accepted");
    o.gamma = NAN;
    CHECK(vdi_segmenter_create(&o, &s) == VDI_ENC_ERR_ARG, "NaN gamma accepted");
    o.gamma = 0.1;
    o.max_per_list = 70000;
    CHECK(vdi_segmenter_create(&o, &s) == VDI_ENC_ERR_ARG, "K over 65535 accepted");
    CHECK(strcmp(vdi_enc_result_string(VDI_ENC_RESULT_COUNT), "unknown result code") == 0,
          "unknown code string");
    CHECK(strcmp(vdi_enc_result_string((vdi_enc_result)-1), "unknown result code") == 0,
          "negative code string");
    CHECK(strcmp(vdi_enc_result_string(VDI_ENC_OK), "ok") == 0, "ok string");
}

int main(void)
{
    test_constant_medium();
    test_two_media();
    test_gamma_zero();
    test_cap_never_smears();
    test_cap_ramp();
    test_budget_per_ray();
    test_alpha_hat();
    test_table_path();
    test_options_and_strings();
    if (failures) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("segmenter: all checks passed\n");
    return 0;
}
