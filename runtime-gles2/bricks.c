/* bricks.c — the walk path's bricks: each tile's depth range cut where its
 * columns hold more than a few supersegments, and per brick and column the
 * range of the column's list that reaches into it (rules: bricks.h). */
#include "bricks.h"

#include <stdlib.h>
#include <string.h>
#include "order.h"

typedef struct slab {
    uint32_t s0, s1;
} slab;

typedef struct builder {
    uint32_t width, height, span;
    const uint64_t *offsets;
    const vdi_qsegment *qs;
    vdi__bricks *b;
    uint64_t cap;                /* bricks the arrays hold */
    uint16_t *thin;              /* the tile's thin codes, sorted, unique */
    uint64_t nthin, thin_cap;
    slab *stack;
    uint64_t nstack, stack_cap;
    uint32_t *first, *cnt;       /* per column of the slab being looked at */
} builder;

static int grow(void **p, uint64_t *cap, uint64_t need, size_t size)
{
    uint64_t n = *cap ? *cap : 64u;
    void *q;
    if (need <= *cap)
        return 0;
    while (n < need)
        n *= 2u;
    if (n > SIZE_MAX / size)
        return -1;
    q = realloc(*p, (size_t)n * size);
    if (!q)
        return -1;
    *p = q;
    *cap = n;
    return 0;
}

static int cmp_u16(const void *a, const void *b)
{
    uint16_t x = *(const uint16_t *)a, y = *(const uint16_t *)b;
    return (x > y) - (x < y);
}

static int is_thin(const builder *w, uint32_t c)
{
    uint64_t lo = 0, hi = w->nthin;
    while (lo < hi) {
        uint64_t mid = (lo + hi) / 2u;
        if (w->thin[mid] < c)
            lo = mid + 1u;
        else
            hi = mid;
    }
    return lo < w->nthin && w->thin[lo] == c;
}

/* Where to halve slab [s0, s1]: the code nearest its middle, above it
 * first, at which no supersegment is thin; s0 when every code inside is. */
static uint32_t split_code(const builder *w, uint32_t s0, uint32_t s1)
{
    uint32_t mid = s0 + (s1 - s0) / 2u, c;
    for (c = mid; c < s1; c++)
        if (!is_thin(w, c))
            return c;
    for (c = mid; c > s0 + 1u; c--)
        if (!is_thin(w, c - 1u))
            return c - 1u;
    return s0;
}

/* Column entries of slab s for the tile's lists; returns the largest
 * count (counting stops above VDI__BRICK_OPEN - 1). */
static uint32_t look(builder *w, uint32_t x0, uint32_t y0, slab s)
{
    uint32_t span = w->span, cx, cy, most = 0;
    for (cy = 0; cy < span; cy++)
        for (cx = 0; cx < span; cx++) {
            uint32_t k = cy * span + cx, n = 0;
            uint64_t b, e, lo, hi;
            w->first[k] = w->cnt[k] = 0;
            if (x0 + cx >= w->width || y0 + cy >= w->height)
                continue;
            b = w->offsets[(uint64_t)(y0 + cy) * w->width + x0 + cx];
            e = w->offsets[(uint64_t)(y0 + cy) * w->width + x0 + cx + 1];
            /* backs ascend within a list (R-0302): bisection for the first
             * back >= s0 */
            lo = b;
            hi = e;
            while (lo < hi) {
                uint64_t mid = lo + (hi - lo) / 2u;
                if (w->qs[mid].back < s.s0)
                    lo = mid + 1u;
                else
                    hi = mid;
            }
            while (lo + n < e && w->qs[lo + n].front <= s.s1 && n < VDI__BRICK_OPEN)
                n++;
            w->first[k] = (uint32_t)(lo - b);
            w->cnt[k] = n;
            if (n > most)
                most = n;
        }
    return most;
}

/* Appends the brick of slab s (its column entries in w->first, w->cnt),
 * trimmed to one code around what it holds. */
static int emit(builder *w, uint32_t tx0, uint32_t ty0, slab s)
{
    vdi__bricks *b = w->b;
    uint32_t span = w->span, k, lo = 65535u, hi = 0;
    uint64_t cap = w->cap;
    uint32_t *cols, x0 = span, y0 = span, x1 = 0, y1 = 0;
    uint8_t *rect;
    if (grow((void **)&b->box, &w->cap, b->count + 1u, sizeof *b->box) != 0)
        return -1;
    if (w->cap != cap) {
        /* span <= 64 (VDI__MAX_TILE): a column array is at most 16 KiB */
        if (w->cap > SIZE_MAX / (sizeof *cols * span * span) ||
            !(cols = (uint32_t *)realloc(b->cols, (size_t)w->cap * span * span * sizeof *cols)))
            return -1;
        b->cols = cols;
        if (!(rect = (uint8_t *)realloc(b->rect, (size_t)w->cap * 4u)))
            return -1;
        b->rect = rect;
    }
    cols = b->cols + b->count * span * span;
    for (k = 0; k < span * span; k++) {
        uint32_t n = w->cnt[k];
        cols[k] = w->first[k] << 8 | n;
        if (n) {
            uint64_t l = w->offsets[(uint64_t)(ty0 + k / span) * w->width + tx0 + k % span];
            const vdi_qsegment *q = &w->qs[l + w->first[k]];
            if (q->front < lo)
                lo = q->front;
            /* an open column: its last supersegment in the slab is unknown */
            if (n == VDI__BRICK_OPEN)
                hi = s.s1;
            else if (q[n - 1].back > hi)
                hi = q[n - 1].back;
            if (n > b->max_count)
                b->max_count = n;
            x0 = k % span < x0 ? k % span : x0;
            x1 = k % span > x1 ? k % span : x1;
            y0 = k / span < y0 ? k / span : y0;
            y1 = k / span > y1 ? k / span : y1;
        }
    }
    rect = b->rect + 4u * b->count;
    rect[0] = (uint8_t)x0;
    rect[1] = (uint8_t)y0;
    rect[2] = (uint8_t)x1;
    rect[3] = (uint8_t)y1;
    memset(&b->box[b->count], 0, sizeof b->box[b->count]);
    b->box[b->count].front = (uint16_t)(lo > s.s0 + 1u ? lo - 1u : s.s0);
    b->box[b->count].back = (uint16_t)(hi + 1u < s.s1 ? hi + 1u : s.s1);
    b->count++;
    return 0;
}

static int tile(builder *w, uint32_t tx, uint32_t ty)
{
    uint32_t span = w->span, x0 = tx * span, y0 = ty * span, x, y, lo = 65535u, hi = 0;
    uint64_t i, j;
    w->nthin = 0;
    for (y = y0; y < y0 + span && y < w->height; y++)
        for (x = x0; x < x0 + span && x < w->width; x++) {
            uint64_t b = w->offsets[(uint64_t)y * w->width + x];
            uint64_t e = w->offsets[(uint64_t)y * w->width + x + 1];
            if (b == e)
                continue;
            if (w->qs[b].front < lo)
                lo = w->qs[b].front;
            if (w->qs[e - 1].back > hi)
                hi = w->qs[e - 1].back;
            for (i = b; i < e; i++) {
                if (w->qs[i].front != w->qs[i].back)
                    continue;
                if (grow((void **)&w->thin, &w->thin_cap, w->nthin + 1u, sizeof *w->thin) != 0)
                    return -1;
                w->thin[w->nthin++] = w->qs[i].front;
            }
        }
    if (lo > hi)
        return 0;
    if (w->nthin)   /* thin may be NULL */
        qsort(w->thin, (size_t)w->nthin, sizeof *w->thin, cmp_u16);
    for (i = j = 0; i < w->nthin; i++)
        if (j == 0 || w->thin[j - 1] != w->thin[i])
            w->thin[j++] = w->thin[i];
    w->nthin = j;
    w->nstack = 1;
    w->stack[0].s0 = lo - (lo > 0u);
    w->stack[0].s1 = hi + (hi < 65535u);
    while (w->nstack) {
        slab s = w->stack[--w->nstack];
        uint32_t most = look(w, x0, y0, s), mid;
        if (most == 0)
            continue;
        mid = split_code(w, s.s0, s.s1);
        if (most > VDI__BRICK_MAX_COUNT && mid > s.s0 && mid < s.s1) {
            /* the upper half below the lower on the stack: ascending order */
            if (grow((void **)&w->stack, &w->stack_cap, w->nstack + 2u, sizeof *w->stack) != 0)
                return -1;
            w->stack[w->nstack].s0 = mid;
            w->stack[w->nstack++].s1 = s.s1;
            w->stack[w->nstack].s0 = s.s0;
            w->stack[w->nstack++].s1 = mid;
            continue;
        }
        if (emit(w, x0, y0, s) != 0)
            return -1;
    }
    return 0;
}

int vdi__bricks_build(uint32_t width, uint32_t height, uint32_t span,
                      const uint64_t *offsets, const vdi_qsegment *qs, vdi__bricks *b)
{
    uint32_t tw = vdi__grid_cells(width, span), th = vdi__grid_cells(height, span), tx, ty;
    builder w;
    int ok = 0;
    memset(b, 0, sizeof *b);
    memset(&w, 0, sizeof w);
    w.width = width;
    w.height = height;
    w.span = span;
    w.offsets = offsets;
    w.qs = qs;
    w.b = b;
    b->offsets = (uint64_t *)malloc(sizeof(uint64_t) * ((size_t)tw * th + 1u));
    w.first = (uint32_t *)malloc(sizeof(uint32_t) * (size_t)span * span);
    w.cnt = (uint32_t *)malloc(sizeof(uint32_t) * (size_t)span * span);
    if (!b->offsets || !w.first || !w.cnt ||
        grow((void **)&w.stack, &w.stack_cap, 1u, sizeof *w.stack) != 0)
        ok = -1;
    for (ty = 0; ok == 0 && ty < th; ty++)
        for (tx = 0; ok == 0 && tx < tw; tx++) {
            b->offsets[(uint64_t)ty * tw + tx] = b->count;
            ok = tile(&w, tx, ty);
        }
    if (ok == 0)
        b->offsets[(uint64_t)tw * th] = b->count;
    free(w.thin);
    free(w.stack);
    free(w.first);
    free(w.cnt);
    if (ok != 0)
        vdi__bricks_free(b);
    return ok;
}

void vdi__bricks_free(vdi__bricks *b)
{
    free(b->offsets);
    free(b->box);
    free(b->cols);
    free(b->rect);
    memset(b, 0, sizeof *b);
}
