/* validate.c — the semantic rules of spec §13 on an in-memory image:
 * the header (R-02xx), the supersegment lists (R-03xx), the offsets table
 * (R-04xx) and the metadata (R-06xx). Reports the first rule broken. */
#include "internal.h"

#include <math.h>
#include <string.h>

/* One list of codes, supersegment by supersegment: R-0301 (front <= back)
 * before R-0302 (the previous one ends before this one starts). Returns
 * the index of the first supersegment that breaks one, or n. */
int vdi__seg_bad(const vdi_qsegment *prev, const vdi_qsegment *q)
{
    return q->front > q->back || (prev && prev->back > q->front);
}

uint64_t vdi__list_first_bad(const vdi_qsegment *q, uint64_t n)
{
    uint64_t e;
    for (e = 0; e < n; e++)
        if (vdi__seg_bad(e ? &q[e - 1] : NULL, &q[e]))
            return e;
    return n;
}

vdi_result vdi__list_fail(const vdi__ctx *c, const vdi_qsegment *prev,
                          const vdi_qsegment *q, uint64_t e, uint64_t pixel)
{
    if (q->front > q->back)
        return vdi__fail(c, VDI_ERR_INVALID, "R-0301", -1, (int64_t)pixel,
                         "pixel %llu: supersegment %llu has front %u > back %u",
                         (unsigned long long)pixel, (unsigned long long)e, q->front,
                         q->back);
    return vdi__fail(c, VDI_ERR_INVALID, "R-0302", -1, (int64_t)pixel,
                     "pixel %llu: supersegment %llu starts at %u, before "
                     "the previous one ends at %u", (unsigned long long)pixel,
                     (unsigned long long)e, q->front, prev->back);
}

static vdi_result check_lists_q(const vdi__ctx *c, const vdi_image *img,
                                uint64_t pixels)
{
    uint64_t p;
    for (p = 0; p < pixels; p++) {
        const vdi_qsegment *q = img->qseg + img->offsets[p];
        uint64_t n = img->offsets[p + 1] - img->offsets[p];
        uint64_t e = vdi__list_first_bad(q, n);
        if (e < n)
            return vdi__list_fail(c, e ? &q[e - 1] : NULL, &q[e], e, p);
    }
    return VDI_OK;
}

static int unit(float v)
{
    return v >= 0.0f && v <= 1.0f;
}

static vdi_result check_lists_f(const vdi__ctx *c, const vdi_image *img,
                                uint64_t pixels)
{
    uint64_t p, e;
    for (p = 0; p < pixels; p++)
        for (e = img->offsets[p]; e < img->offsets[p + 1]; e++) {
            const vdi_segment *s = &img->seg[e];
            if (!isfinite(s->front) || !isfinite(s->back) || !unit(s->r) ||
                !unit(s->g) || !unit(s->b) || !unit(s->a))
                return vdi__fail(c, VDI_ERR_INVALID, "R-0303", -1, (int64_t)p,
                                 "pixel %llu: supersegment %llu has a non-finite depth "
                                 "or a colour/opacity outside [0, 1]",
                                 (unsigned long long)p,
                                 (unsigned long long)(e - img->offsets[p]));
            if (s->front > s->back)
                return vdi__fail(c, VDI_ERR_INVALID, "R-0301", -1, (int64_t)p,
                                 "pixel %llu: front %g > back %g", (unsigned long long)p,
                                 s->front, s->back);
            if (e > img->offsets[p] && s[-1].back > s->front)
                return vdi__fail(c, VDI_ERR_INVALID, "R-0302", -1, (int64_t)p,
                                 "pixel %llu: supersegments overlap (%g > %g)",
                                 (unsigned long long)p, s[-1].back, s->front);
        }
    return VDI_OK;
}

/* R-0409, R-0410 on the offsets table, before anything is read through
 * it: the writer runs this even when the semantic check is off. */
vdi_result vdi__offsets_check(const vdi__ctx *c, const vdi_image *img, uint64_t pixels)
{
    uint64_t p;
    if (img->offsets[0] != 0 || img->offsets[pixels] != img->count)
        return vdi__fail(c, VDI_ERR_INVALID, "R-0409", -1, -1,
                         "offsets table: first %llu, last %llu, count %llu",
                         (unsigned long long)img->offsets[0],
                         (unsigned long long)img->offsets[pixels],
                         (unsigned long long)img->count);
    for (p = 0; p < pixels; p++) {
        if (img->offsets[p + 1] < img->offsets[p])
            return vdi__fail(c, VDI_ERR_INVALID, "R-0409", -1, (int64_t)p,
                             "offsets decrease at pixel %llu", (unsigned long long)p);
        if (img->offsets[p + 1] - img->offsets[p] > 65535u)
            return vdi__fail(c, VDI_ERR_INVALID, "R-0410", -1, (int64_t)p,
                             "pixel %llu: %llu supersegments, at most 65535",
                             (unsigned long long)p,
                             (unsigned long long)(img->offsets[p + 1] - img->offsets[p]));
    }
    return VDI_OK;
}

typedef struct key_ref {
    const char *key;
    size_t i;
} key_ref;

static int key_ref_cmp(const void *a, const void *b)
{
    const key_ref *x = (const key_ref *)a, *y = (const key_ref *)b;
    int c = strcmp(x->key, y->key);
    return c ? c : (x->i > y->i) - (x->i < y->i);
}

/* R-0603 in O(n log n): sorting (key, index) puts each key's pairs side by
 * side in file order, so the first repeat in file order is the smallest
 * index that follows an equal key. */
int vdi__meta_first_dup(const vdi_allocator *a, const vdi_meta *m, size_t n,
                        size_t *first)
{
    key_ref *k;
    size_t i;
    *first = n;
    if (n < 2)
        return 1;
    k = (key_ref *)vdi__calloc(a, n, sizeof *k);
    if (!k)
        return 0;
    for (i = 0; i < n; i++) {
        k[i].key = m[i].key;
        k[i].i = i;
    }
    qsort(k, n, sizeof *k, key_ref_cmp);
    for (i = 1; i < n; i++)
        if (k[i].i < *first && strcmp(k[i - 1].key, k[i].key) == 0)
            *first = k[i].i;
    vdi__free(a, k);
    return 1;
}

vdi_result vdi_validate(const vdi_image *img, vdi_error *err)
{
    vdi__ctx c;
    vdi_header h;
    uint64_t pixels;
    size_t i, dup;
    vdi_result r;

    vdi__ctx_init(&c, err, NULL, NULL, img ? &img->alloc : NULL);
    if (!img || !img->offsets)
        return vdi__fail(&c, VDI_ERR_ARG, "", -1, -1, "no image");
    h = img->h;
    if (h.tile_width == 0)
        h.tile_width = VDI_DEFAULT_TILE;
    if (h.tile_height == 0)
        h.tile_height = VDI_DEFAULT_TILE;
    r = vdi__header_check(&c, &h);
    if (r != VDI_OK)
        return r;
    pixels = (uint64_t)h.width * h.height;
    r = vdi__offsets_check(&c, img, pixels);
    if (r != VDI_OK)
        return r;
    if (img->count && !img->qseg && !img->seg)
        return vdi__fail(&c, VDI_ERR_ARG, "", -1, -1, "no segment arrays");
    r = img->qseg ? check_lists_q(&c, img, pixels) : check_lists_f(&c, img, pixels);
    if (r != VDI_OK)
        return r;
    /* Pair by pair (spec §13): the first pair that breaks R-0602 or
     * repeats an earlier key. */
    for (i = 0; i < img->meta_count; i++) {
        const char *k = img->meta[i].key, *v = img->meta[i].value;
        if (!k || !*k || !v || !vdi__utf8_ok((const unsigned char *)k, strlen(k)) ||
            !vdi__utf8_ok((const unsigned char *)v, strlen(v)))
            break;
    }
    if (!vdi__meta_first_dup(&c.a, img->meta, i, &dup))
        return vdi__fail(&c, VDI_ERR_NOMEM, "", -1, -1, "metadata: out of memory");
    if (dup < i)
        return vdi__fail(&c, VDI_ERR_INVALID, "R-0603", -1, -1,
                         "metadata key '%s' appears twice", img->meta[dup].key);
    if (i < img->meta_count)
        return vdi__fail(&c, VDI_ERR_INVALID, "R-0602", -1, -1,
                         "metadata pair %zu is not non-empty UTF-8", i);
    return VDI_OK;
}
