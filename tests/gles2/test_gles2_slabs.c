/* test_gles2_slabs.c — the walk path's depth index (runtime-gles2/slabs.h)
 * on the CPU: every rule of slabs.h checked on random lists (gaps,
 * contiguous neighbours, thin and long supersegments, codes 0 and 65535, a
 * column of 300 thin supersegments at one code that no slab count can
 * thin, one with a thin supersegment at each of 300 codes in a row) at tile
 * sides 1, 3, 8 and 16, and on an empty VDI; and what the shader relies on:
 * for any depth z in a tile's range, every supersegment of a column whose
 * back is >= z is at or after the entry of the slab walk.frag finds for
 * z, and at most VDI__SLAB_MAX_SKIP + 1 from the entry on end before z (unless
 * K is at its cap). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "slabs.h"

#define W 37
#define H 29

static uint32_t rng = 12345u;
static uint32_t rnd(uint32_t n)
{
    rng = rng * 1664525u + 1013904223u;
    return (uint32_t)(((uint64_t)(rng >> 8) * n) >> 24);
}

static void put(vdi_qsegment *q, uint32_t front, uint32_t back)
{
    memset(q, 0, sizeof *q);
    q->front = (uint16_t)front;
    q->back = (uint16_t)back;
    q->a = 128;
}

/* Random sorted lists (R-0302: fronts and backs ascend, no overlap). */
static uint64_t make_lists(uint64_t *off, vdi_qsegment *qs, uint64_t cap)
{
    uint64_t n = 0, p;
    for (p = 0; p < (uint64_t)W * H; p++) {
        uint32_t c = rnd(4) == 0 ? 0u : rnd(40000), k, len = rnd(10) < 3 ? 0 : 1 + rnd(40);
        off[p] = n;
        if (p == 5 * W + 7) {   /* 300 thin supersegments at one code */
            for (k = 0; k < 300 && n < cap; k++)
                put(&qs[n++], 30000, 30000);
            continue;
        }
        if (p == 20 * W + 20) {   /* thin at every code of 20000 .. 20299 */
            for (k = 0; k < 300 && n < cap; k++)
                put(&qs[n++], 20000u + k, 20000u + k);
            continue;
        }
        if (p == 3 * W + 30) {   /* thin at 0, [0, 65535], thin at 65535 */
            put(&qs[n++], 0, 0);
            put(&qs[n++], 0, 65535);
            put(&qs[n++], 65535, 65535);
            continue;
        }
        for (k = 0; k < len && n < cap; k++) {
            uint32_t l = rnd(5) == 0 ? 0u : 1u + rnd(3000);
            if (c + l > 65535u)
                break;
            put(&qs[n++], c, c + l);
            c += l + (rnd(3) == 0 ? 0u : rnd(5000));
            if (c > 65535u)
                break;
        }
    }
    off[(uint64_t)W * H] = n;
    return n;
}

/* The slab of code z in tile t, as walk.frag finds it (in double). */
static uint32_t slab_of(const vdi__slab_tile *t, double z)
{
    double kk = (double)(1u << (t->logk - 1)), k = floor((z - t->zlo) * kk / (t->zr + 1.0));
    return k < 0.0 ? 0u : (k >= kk ? (uint32_t)kk - 1u : (uint32_t)k);
}

/* The largest number of backs of one column in one of kk slabs of t. */
static uint32_t most_backs(const vdi_qsegment *q, uint64_t n, const vdi__slab_tile *t, uint32_t kk)
{
    uint32_t most = 0, k;
    for (k = 0; k < kk; k++) {
        uint32_t c = 0;
        uint64_t i;
        for (i = 0; i < n; i++) {
            uint64_t s = ((uint64_t)q[i].back - t->zlo + 1u) * kk / ((uint64_t)t->zr + 1u);
            c += (s < kk ? s : kk - 1u) == k;
        }
        most = c > most ? c : most;
    }
    return most;
}

static void check_span(const uint64_t *off, const vdi_qsegment *qs, uint32_t span, int *capped)
{
    vdi__slabs s;
    uint32_t tw = (W + span - 1) / span, th = (H + span - 1) / span, tx, ty;
    uint64_t next = 0;
    if (vdi__slabs_build(W, H, span, off, qs, &s) != 0) {
        CHECK(0, "span %u: build failed", span);
        return;
    }
    CHECK(s.tiles_x == tw && s.tiles_y == th && s.span == span, "span %u: tile grid", span);
    for (ty = 0; ty < th; ty++)
        for (tx = 0; tx < tw; tx++) {
            const vdi__slab_tile *t = &s.tile[ty * tw + tx];
            uint32_t x, y, lo = 65535u, hi = 0, kk, worst = 0, worst_half = 0;
            int any = 0;
            for (y = ty * span; y < ty * span + span && y < H; y++)
                for (x = tx * span; x < tx * span + span && x < W; x++) {
                    uint64_t b = off[y * W + x], e = off[y * W + x + 1];
                    if (b == e)
                        continue;
                    any = 1;
                    lo = qs[b].front < lo ? qs[b].front : lo;
                    hi = qs[e - 1].back > hi ? qs[e - 1].back : hi;
                }
            if (!any) {
                CHECK(t->logk == 0, "span %u tile (%u, %u): empty but logk %u", span, tx, ty,
                      t->logk);
                continue;
            }
            if (!(t->logk >= 1 && t->zlo == lo && t->zlo + (uint32_t)t->zr == hi)) {
                CHECK(0, "span %u tile (%u, %u): logk %u range %u + %u, expected %u .. %u", span,
                      tx, ty, t->logk, t->zlo, t->zr, lo, hi);
                continue;
            }
            kk = 1u << (t->logk - 1);
            CHECK(kk <= VDI__SLAB_MAX_K && t->base == next,
                  "span %u tile (%u, %u): K %u, base %llu after %llu", span, tx, ty, kk,
                  (unsigned long long)t->base, (unsigned long long)next);
            next = t->base + (uint64_t)kk * span * span;
            for (y = ty * span; y < ty * span + span && y < H; y++)
                for (x = tx * span; x < tx * span + span && x < W; x++) {
                    uint64_t b = off[y * W + x], e = off[y * W + x + 1], n = e - b, i;
                    uint32_t c = (y - ty * span) * span + (x - tx * span), k, m;
                    uint32_t mb = most_backs(qs + b, n, t, kk);
                    worst = mb > worst ? mb : worst;
                    if (kk > 1) {
                        vdi__slab_tile half = *t;
                        m = most_backs(qs + b, n, &half, kk / 2u);
                        worst_half = m > worst_half ? m : worst_half;
                    }
                    for (k = 0; k < kk; k++) {
                        /* entry = the first back >= s_k - 1 (integers) */
                        uint32_t ent = s.entry[t->base + ((uint64_t)k * span * span) + c];
                        uint64_t want = n;
                        for (i = 0; i < n; i++)
                            if (((int64_t)qs[b + i].back - t->zlo + 1) * kk >=
                                (int64_t)k * ((int64_t)t->zr + 1)) {
                                want = i;
                                break;
                            }
                        CHECK(ent == want, "span %u (%u, %u) slab %u/%u: entry %u, expected %llu",
                              span, x, y, k, kk, ent, (unsigned long long)want);
                    }
                    /* the shader's use: any depth of the range, with the
                     * slab walk.frag finds for it */
                    for (m = 0; m < 20 && n; m++) {
                        double z = lo - 1.0 + (hi - lo + 2.0) * rnd(1u << 20) / (double)(1u << 20);
                        uint32_t k2 = slab_of(t, z), skipped = 0;
                        uint32_t ent = s.entry[t->base + ((uint64_t)k2 * span * span) + c];
                        for (i = 0; i < n; i++) {
                            if (qs[b + i].back >= z)
                                CHECK(i >= ent, "span %u (%u, %u) z %.3f: supersegment %llu "
                                      "[%u, %u] before the entry %u", span, x, y, z,
                                      (unsigned long long)i, qs[b + i].front, qs[b + i].back, ent);
                            else if (i >= ent)
                                skipped++;
                        }
                        CHECK(skipped <= VDI__SLAB_MAX_SKIP + 1u || kk == VDI__SLAB_MAX_K,
                              "span %u (%u, %u) z %.3f: %u read before z", span, x, y, z, skipped);
                    }
                }
            /* K is the smallest power of two that keeps the rule */
            if (worst > VDI__SLAB_MAX_SKIP)
                CHECK(kk == VDI__SLAB_MAX_K, "span %u tile (%u, %u): %u backs in a slab at K %u",
                      span, tx, ty, worst, kk);
            if (kk == VDI__SLAB_MAX_K && worst > VDI__SLAB_MAX_SKIP)
                *capped = 1;
            if (kk > 1)
                CHECK(worst_half > VDI__SLAB_MAX_SKIP, "span %u tile (%u, %u): K %u where %u "
                      "would do", span, tx, ty, kk, kk / 2u);
        }
    CHECK(s.entries == next, "span %u: %llu entries, tiles end at %llu", span,
          (unsigned long long)s.entries, (unsigned long long)next);
    vdi__slabs_free(&s);
}

int main(void)
{
    uint64_t cap = (uint64_t)W * H * 41 + 600, *off = malloc(sizeof *off * (W * H + 1));
    vdi_qsegment *qs = malloc(sizeof *qs * (size_t)cap);
    static const uint32_t spans[4] = { 1, 3, 8, 16 };
    uint64_t n;
    int s, round, capped = 0;
    vdi__slabs sl;
    if (!off || !qs)
        return 1;
    for (round = 0; round < 4; round++) {
        n = make_lists(off, qs, cap);
        for (s = 0; s < 4; s++) {
            check_span(off, qs, spans[s], &capped);
            if (round == 0 && vdi__slabs_build(W, H, spans[s], off, qs, &sl) == 0) {
                printf("span %2u: %llu supersegments, %llu slab entries\n", spans[s],
                       (unsigned long long)n, (unsigned long long)sl.entries);
                vdi__slabs_free(&sl);
            }
        }
    }
    CHECK(capped, "no tile reached VDI__SLAB_MAX_K: the stacked column is not exercised");
    /* an empty VDI: every tile empty, no entries */
    memset(off, 0, sizeof *off * (W * H + 1));
    CHECK(vdi__slabs_build(W, H, 8, off, qs, &sl) == 0 && sl.entries == 0,
          "an empty VDI has slab entries");
    {
        uint64_t t;
        for (t = 0; t < (uint64_t)sl.tiles_x * sl.tiles_y; t++)
            CHECK(sl.tile[t].logk == 0, "an empty VDI has a non-empty tile");
        vdi__slabs_free(&sl);
    }
    free(off);
    free(qs);
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("slabs: all checks passed\n");
    return 0;
}
