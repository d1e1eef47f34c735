/* test_gles2_bricks.c — the walk path's bricks (runtime-gles2/bricks.h) on
 * the CPU: every rule of bricks.h checked on random lists (gaps,
 * contiguous neighbours, thin and long supersegments, codes 0 and 65535,
 * a column of 300 thin supersegments at one code that no halving can
 * thin, one with a thin supersegment at each of 300 codes in a row) at
 * tile sides 1, 3, 8 and 16, and on an empty VDI; and each brick's
 * rectangle is the bounding box of its columns with entries. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bricks.h"
#include "check.h"
#include "order.h"

#define W 37
#define H 29

static uint32_t rng = 12345u;
static uint32_t rnd(uint32_t n)
{
    rng = rng * 1664525u + 1013904223u;
    return (uint32_t)(((uint64_t)(rng >> 8) * n) >> 24);
}

/* Random sorted lists (R-0302: fronts and backs ascend, no overlap). */
static uint64_t make_lists(uint64_t *off, vdi_qsegment *qs, uint64_t cap)
{
    uint64_t n = 0, p;
    for (p = 0; p < (uint64_t)W * H; p++) {
        uint32_t c = rnd(4) == 0 ? 0u : rnd(40000), k, len = rnd(10) < 3 ? 0 : 1 + rnd(40);
        off[p] = n;
        if (p == 5 * W + 7) {
            /* the stack: 300 thin supersegments at one code */
            for (k = 0; k < 300 && n < cap; k++, n++) {
                memset(&qs[n], 0, sizeof qs[n]);
                qs[n].front = qs[n].back = 30000;
            }
            continue;
        }
        if (p == 20 * W + 20) {
            /* thin at every code of 20000 .. 20299: the halvings must
             * step off them */
            for (k = 0; k < 300 && n < cap; k++, n++) {
                memset(&qs[n], 0, sizeof qs[n]);
                qs[n].front = qs[n].back = (uint16_t)(20000u + k);
            }
            continue;
        }
        if (p == 3 * W + 30)
            c = 0, len = 3;   /* thin at 0 ... thin at 65535 */
        for (k = 0; k < len && n < cap; k++) {
            uint32_t l = rnd(5) == 0 ? 0u : 1u + rnd(3000);
            if (p == 3 * W + 30)
                l = k == 1 ? 65535u : 0u;
            if (c + l > 65535u)
                break;
            memset(&qs[n], 0, sizeof qs[n]);
            qs[n].front = (uint16_t)c;
            qs[n].back = (uint16_t)(c + l);
            qs[n].a = 128;
            n++;
            c += l + (rnd(3) == 0 ? 0u : rnd(5000));
            if (c > 65535u)
                break;
        }
    }
    off[(uint64_t)W * H] = n;
    return n;
}

static int thin_in_tile(const uint64_t *off, const vdi_qsegment *qs, uint32_t x0, uint32_t y0,
                        uint32_t span, uint32_t c)
{
    uint32_t x, y;
    uint64_t j;
    for (y = y0; y < y0 + span && y < H; y++)
        for (x = x0; x < x0 + span && x < W; x++)
            for (j = off[y * W + x]; j < off[y * W + x + 1]; j++)
                if (qs[j].front == c && qs[j].back == c)
                    return 1;
    return 0;
}

static void check_span(const uint64_t *off, const vdi_qsegment *qs, uint32_t span,
                       uint64_t *bricks_out, int *opened)
{
    uint32_t tw = vdi__grid_cells(W, span), th = vdi__grid_cells(H, span), t, maxc = 0;
    vdi__bricks b;
    uint64_t i, j;
    if (vdi__bricks_build(W, H, span, off, qs, &b) != 0) {
        CHECK(0, "span %u: out of memory", span);
        return;
    }
    *bricks_out = b.count;
    for (t = 0; t < tw * th; t++) {
        uint32_t x0 = (t % tw) * span, y0 = (t / tw) * span, x, y, any = 0;
        for (y = y0; y < y0 + span && y < H; y++)
            for (x = x0; x < x0 + span && x < W; x++)
                any |= off[y * W + x] != off[y * W + x + 1];
        CHECK(any || b.offsets[t] == b.offsets[t + 1], "span %u tile %u: empty, with bricks",
              span, t);
        for (i = b.offsets[t]; i < b.offsets[t + 1]; i++) {
            const vdi_qsegment *q = &b.box[i];
            uint32_t k;
            CHECK(q->front <= q->back, "span %u brick %llu: front %u > back %u", span,
                  (unsigned long long)i, q->front, q->back);
            if (i > b.offsets[t]) {
                CHECK(b.box[i - 1].back <= q->front, "span %u brick %llu: overlaps the one before",
                      span, (unsigned long long)i);
                CHECK(b.box[i - 1].back < q->front ||
                          !thin_in_tile(off, qs, x0, y0, span, q->front),
                      "span %u brick %llu: meets the one before at a thin code %u", span,
                      (unsigned long long)i, q->front);
            }
            {
                /* the rectangle: exactly the bounding box of the columns
                 * with entries */
                uint32_t rx0 = span, ry0 = span, rx1 = 0, ry1 = 0;
                const uint8_t *rc = b.rect + 4 * i;
                for (k = 0; k < span * span; k++)
                    if (b.cols[i * span * span + k] & 255u) {
                        rx0 = k % span < rx0 ? k % span : rx0;
                        rx1 = k % span > rx1 ? k % span : rx1;
                        ry0 = k / span < ry0 ? k / span : ry0;
                        ry1 = k / span > ry1 ? k / span : ry1;
                    }
                CHECK(rc[0] == rx0 && rc[1] == ry0 && rc[2] == rx1 && rc[3] == ry1,
                      "span %u brick %llu: rectangle %u %u %u %u, columns with entries %u %u "
                      "%u %u", span, (unsigned long long)i, rc[0], rc[1], rc[2], rc[3], rx0, ry0,
                      rx1, ry1);
            }
            for (k = 0; k < span * span; k++) {
                uint32_t e = b.cols[i * span * span + k], n = e & 255u, first = e >> 8, c;
                uint64_t l;
                if (x0 + k % span >= W || y0 + k / span >= H) {
                    CHECK(n == 0, "span %u: a column beyond the image has a count", span);
                    continue;
                }
                l = off[(y0 + k / span) * W + x0 + k % span];
                maxc = n > maxc ? n : maxc;
                *opened |= n == VDI__BRICK_OPEN;
                /* every entry reaches the brick (a touch counts) */
                for (j = 0; j < n && n != VDI__BRICK_OPEN; j++)
                    CHECK(qs[l + first + j].back >= q->front && qs[l + first + j].front <= q->back,
                          "span %u brick %llu: entry %llu misses it", span,
                          (unsigned long long)i, (unsigned long long)j);
                /* a count above the bound only where no code inside is free */
                if (n > VDI__BRICK_MAX_COUNT) {
                    for (c = q->front + 1u; c < q->back; c++)
                        if (!thin_in_tile(off, qs, x0, y0, span, c))
                            break;
                    CHECK(c >= q->back, "span %u brick %llu: count %u but code %u could split it",
                          span, (unsigned long long)i, n, c);
                }
            }
        }
        /* every supersegment: covered exactly once, and an entry where it is */
        for (y = y0; y < y0 + span && y < H; y++)
            for (x = x0; x < x0 + span && x < W; x++)
                for (j = off[y * W + x]; j < off[y * W + x + 1]; j++) {
                    const vdi_qsegment *s = &qs[j];
                    uint64_t cover = 0, holders = 0;
                    uint32_t k = (y - y0) * span + (x - x0);
                    for (i = b.offsets[t]; i < b.offsets[t + 1]; i++) {
                        const vdi_qsegment *q = &b.box[i];
                        uint32_t e = b.cols[i * span * span + k], n = e & 255u;
                        uint64_t r = j - off[y * W + x];
                        int in;
                        if (s->front == s->back) {
                            in = q->front <= s->front && s->front <= q->back;
                            /* on a face only at a clamped end */
                            if (in && (s->front == q->front || s->front == q->back))
                                CHECK(s->front == 0 || s->front == 65535,
                                      "span %u: thin %u on a face of brick %llu", span,
                                      s->front, (unsigned long long)i);
                        } else {
                            uint32_t a = s->front > q->front ? s->front : q->front;
                            uint32_t z = s->back < q->back ? s->back : q->back;
                            in = z > a;
                            cover += in ? z - a : 0;
                        }
                        holders += (uint64_t)in;
                        if (in)
                            CHECK(r >= (e >> 8) && (n == VDI__BRICK_OPEN || r < (e >> 8) + n),
                                  "span %u brick %llu: supersegment %llu in it but not in its "
                                  "column's entries", span, (unsigned long long)i,
                                  (unsigned long long)r);
                    }
                    if (s->front == s->back)
                        CHECK(holders == 1, "span %u: thin %u in %llu bricks", span, s->front,
                              (unsigned long long)holders);
                    else
                        CHECK(cover == (uint64_t)(s->back - s->front),
                              "span %u: [%u, %u] covered %llu codes", span, s->front, s->back,
                              (unsigned long long)cover);
                }
    }
    CHECK(b.max_count == maxc, "span %u: max_count %u, largest stored %u", span, b.max_count,
          maxc);
    vdi__bricks_free(&b);
}

int main(void)
{
    uint64_t cap = (uint64_t)W * H * 41 + 600, *off = malloc(sizeof *off * (W * H + 1));
    vdi_qsegment *qs = malloc(sizeof *qs * (size_t)cap);
    static const uint32_t spans[4] = { 1, 3, 8, 16 };
    uint64_t n, nb = 0;
    int s, round, opened = 0;
    vdi__bricks b;
    if (!off || !qs)
        return 1;
    for (round = 0; round < 4; round++) {
        n = make_lists(off, qs, cap);
        for (s = 0; s < 4; s++) {
            check_span(off, qs, spans[s], &nb, &opened);
            if (round == 0)
                printf("span %2u: %llu supersegments in %llu bricks\n", spans[s],
                       (unsigned long long)n, (unsigned long long)nb);
        }
    }
    CHECK(opened, "the stacked column never read on to its list's end");
    /* an empty VDI: no bricks */
    memset(off, 0, sizeof *off * (W * H + 1));
    CHECK(vdi__bricks_build(W, H, 8, off, qs, &b) == 0 && b.count == 0 && b.max_count == 0,
          "an empty VDI has bricks");
    vdi__bricks_free(&b);
    free(off);
    free(qs);
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("bricks: all checks passed\n");
    return 0;
}
