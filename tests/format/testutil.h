/* testutil.h — deterministic synthetic VDIs for the format tests, the
 * conformance generator, the fuzzers and the format bench. */
#ifndef VDI_TESTUTIL_H
#define VDI_TESTUTIL_H

#include "vdi.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* 64-bit LCG (Knuth MMIX): the same sequence on every platform. */
static inline uint32_t tu_rand(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (uint32_t)(*s >> 33);
}

/* A valid perspective camera looking at the unit box. */
static inline void tu_camera(vdi_header *h, uint32_t w, uint32_t hh, int ortho)
{
    vdi_orbit o;
    double bmin[3] = { -1, -1, -1 }, bmax[3] = { 1, 1, 1 };
    memset(h, 0, sizeof *h);
    vdi_orbit_defaults(&o);
    o.ortho = ortho;
    vdi_camera_orbit(&o, bmin, bmax, w, hh, h);
    h->width = w;
    h->height = hh;
}

enum { TU_RGBA = 0, TU_GREY = 1, TU_CONTIG = 2 };

/* Random lists of up to max_len supersegments (about a third empty), with
 * the codes of the given kind (TU_GREY: r == g == b; TU_CONTIG: touching).
 * Lists stay sorted and non-overlapping without wrapping for max_len <= 128:
 * the walk starts below 1000 and grows by < 500 per supersegment. */
static inline vdi_image *tu_random(uint32_t w, uint32_t hh, uint32_t tw, uint32_t th,
                                   int kind, uint32_t max_len, uint64_t seed)
{
    vdi_header h;
    vdi_image *img;
    uint64_t p, n = 0, s = seed, pixels = (uint64_t)w * hh;
    tu_camera(&h, w, hh, (int)(seed & 1));
    h.tile_width = tw;
    h.tile_height = th;
    if (vdi_image_create(&h, NULL, &img) != VDI_OK)
        return NULL;
    for (p = 0; p < pixels; p++) {
        uint32_t c = tu_rand(&s) % 3 == 0 ? 0 : tu_rand(&s) % (max_len + 1);
        img->offsets[p + 1] = img->offsets[p] + c;
    }
    n = img->offsets[pixels];
    if (vdi_image_alloc(img, n, 0, 1) != VDI_OK) {
        vdi_image_destroy(img);
        return NULL;
    }
    for (p = 0; p < pixels; p++) {
        uint64_t e, a = img->offsets[p], b = img->offsets[p + 1];
        uint32_t d = tu_rand(&s) % 1000;
        for (e = a; e < b; e++) {
            vdi_qsegment *q = &img->qseg[e];
            if ((kind & TU_CONTIG) && e > a)
                q->front = img->qseg[e - 1].back;
            else
                q->front = (uint16_t)(d += tu_rand(&s) % 200);
            q->back = (uint16_t)(d = q->front + tu_rand(&s) % 300);
            q->r = (uint8_t)tu_rand(&s);
            q->g = (kind & TU_GREY) ? q->r : (uint8_t)tu_rand(&s);
            q->b = (kind & TU_GREY) ? q->r : (uint8_t)tu_rand(&s);
            q->a = (uint8_t)tu_rand(&s);
        }
    }
    return img;
}

/* The layout the writer must pick for img's codes (spec §5.4), computed
 * here independently of format/write.c. */
static inline uint32_t tu_layout(const vdi_image *img)
{
    uint32_t l = VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS;
    uint64_t p, e, pixels = (uint64_t)img->h.width * img->h.height;
    for (p = 0; p < pixels; p++)
        for (e = img->offsets[p]; e < img->offsets[p + 1]; e++) {
            const vdi_qsegment *q = &img->qseg[e];
            if (q->r != q->g || q->g != q->b)
                l &= ~VDI_LAYOUT_GREY;
            if (e > img->offsets[p] && q[-1].back != q->front)
                l &= ~VDI_LAYOUT_CONTIGUOUS;
        }
    return l;
}

/* Reads a whole file (malloc). 0 on success. */
static inline int tu_slurp(const char *path, unsigned char **data, size_t *size)
{
    FILE *f = fopen(path, "rb");
    size_t cap = 65536, n = 0;
    unsigned char *p;
    if (!f)
        return -1;
    p = (unsigned char *)malloc(cap);
    for (;;) {
        size_t got;
        if (!p) {
            fclose(f);
            return -1;
        }
        got = fread(p + n, 1, cap - n, f);
        n += got;
        if (n < cap)
            break;
        cap *= 2;
        p = (unsigned char *)realloc(p, cap);
    }
    fclose(f);
    *data = p;
    *size = n;
    return 0;
}

#define TU_CHECK(cond)                                                          \
    do {                                                                        \
        if (!(cond)) {                                                          \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__,    \
                    #cond);                                                     \
            exit(1);                                                            \
        }                                                                       \
    } while (0)

#endif
