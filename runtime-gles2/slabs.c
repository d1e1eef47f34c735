/* slabs.c — see slabs.h. */
#include "slabs.h"

#include <stdlib.h>
#include <string.h>

/* Whether back b lies at or after s_k - 1 (slabs.h), in integers:
 * b >= zlo + k R / K - 1  <=>  (b - zlo + 1) K >= k R. */
static int reaches(uint32_t b, uint32_t zlo, uint32_t r, uint32_t k, uint32_t kk)
{
    return ((int64_t)b - (int64_t)zlo + 1) * (int64_t)kk >= (int64_t)k * (int64_t)r;
}

/* The slab of a back b: floor((b - zlo + 1) K / R), at most K - 1. */
static uint32_t back_slab(uint32_t b, uint32_t zlo, uint32_t r, uint32_t kk)
{
    uint64_t k = ((uint64_t)b - zlo + 1u) * kk / r;
    return k < kk ? (uint32_t)k : kk - 1u;
}

/* Whether no column of the tile has more than VDI__SLAB_MAX_SKIP backs in
 * one of kk slabs (the lists' backs ascend: count runs). */
static int fits(const uint64_t *off, const vdi_qsegment *qs, const uint64_t *lists,
                uint32_t n, uint32_t zlo, uint32_t r, uint32_t kk)
{
    uint32_t c;
    for (c = 0; c < n; c++) {
        uint64_t b = off[lists[c]], e = off[lists[c] + 1], i;
        uint32_t run = 0, prev = UINT32_MAX;
        for (i = b; i < e; i++) {
            uint32_t k = back_slab(qs[i].back, zlo, r, kk);
            run = k == prev ? run + 1u : 1u;
            prev = k;
            if (run > VDI__SLAB_MAX_SKIP)
                return 0;
        }
    }
    return 1;
}

int vdi__slabs_build(uint32_t width, uint32_t height, uint32_t span,
                     const uint64_t *offsets, const vdi_qsegment *qs, vdi__slabs *s)
{
    uint32_t tw = (width + span - 1) / span, th = (height + span - 1) / span;
    uint64_t t, cap = 0, *lists = NULL;
    uint32_t *cell = NULL;
    memset(s, 0, sizeof *s);
    s->tiles_x = tw;
    s->tiles_y = th;
    s->span = span;
    s->tile = (vdi__slab_tile *)calloc((size_t)tw * th, sizeof *s->tile);
    lists = (uint64_t *)malloc(sizeof *lists * (size_t)span * span);
    cell = (uint32_t *)malloc(sizeof *cell * (size_t)span * span);
    if (!s->tile || !lists || !cell)
        goto fail;
    for (t = 0; t < (uint64_t)tw * th; t++) {
        vdi__slab_tile *tl = &s->tile[t];
        uint32_t x0 = (uint32_t)(t % tw) * span, y0 = (uint32_t)(t / tw) * span;
        uint32_t x, y, n = 0, lo = 65535u, hi = 0, r, kk, k, c;
        for (y = y0; y < y0 + span && y < height; y++)
            for (x = x0; x < x0 + span && x < width; x++) {
                uint64_t p = (uint64_t)y * width + x, b = offsets[p], e = offsets[p + 1];
                if (b == e)
                    continue;
                lo = qs[b].front < lo ? qs[b].front : lo;
                hi = qs[e - 1].back > hi ? qs[e - 1].back : hi;
                lists[n] = p;
                cell[n++] = (y - y0) * span + (x - x0);
            }
        if (n == 0)
            continue;
        r = hi - lo + 1u;
        for (kk = 1; kk < VDI__SLAB_MAX_K && !fits(offsets, qs, lists, n, lo, r, kk); kk *= 2u)
            ;
        tl->zlo = (uint16_t)lo;
        tl->zr = (uint16_t)(hi - lo);
        for (tl->logk = 1; (1u << (tl->logk - 1)) < kk; tl->logk++)
            ;
        tl->base = s->entries;
        if (s->entries + (uint64_t)kk * span * span > cap) {
            uint64_t nc = cap ? 2u * cap : (uint64_t)kk * span * span * 64u;
            uint32_t *e;
            while (nc < s->entries + (uint64_t)kk * span * span)
                nc *= 2u;
            if (nc > SIZE_MAX / sizeof *e || !(e = (uint32_t *)realloc(s->entry, (size_t)nc * sizeof *e)))
                goto fail;
            s->entry = e;
            cap = nc;
        }
        for (k = 0; k < kk; k++) {
            uint32_t *blk = s->entry + s->entries + (uint64_t)k * span * span;
            for (c = 0; c < span * span; c++)
                blk[c] = 0;   /* columns without a list: the empty list */
            for (c = 0; c < n; c++) {
                uint64_t b = offsets[lists[c]], e = offsets[lists[c] + 1], l = b, h = e;
                while (l < h) {   /* the first back >= s_k - 1 */
                    uint64_t m = l + (h - l) / 2u;
                    if (reaches(qs[m].back, lo, r, k, kk))
                        h = m;
                    else
                        l = m + 1u;
                }
                blk[cell[c]] = (uint32_t)(l - b);
            }
        }
        s->entries += (uint64_t)kk * span * span;
    }
    free(lists);
    free(cell);
    return 0;
fail:
    free(lists);
    free(cell);
    vdi__slabs_free(s);
    return -1;
}

void vdi__slabs_free(vdi__slabs *s)
{
    free(s->tile);
    free(s->entry);
    memset(s, 0, sizeof *s);
}
