/* model.c — the in-memory VDI: creation, segment arrays, metadata, and the
 * float <-> code converters of spec §6 (depth) and §7 (colour, opacity). */
#include "vdi.h"
#include "internal.h"

#include <math.h>
#include <string.h>

static const char *const result_strings[] = {
    "ok",
    "invalid argument",
    "out of memory",
    "input/output error",
    "truncated input",
    "bad signature (not a .vdi file, or damaged in transfer)",
    "unsupported major version",
    "chunk CRC mismatch",
    "bad chunk structure",
    "bad header field",
    "corrupt compressed data",
    "sizes disagree",
    "size computation overflows",
    "input exceeds a reader limit",
    "validity rule broken",
    "output buffer too small",
};
typedef char vdi__result_strings_match
    [(sizeof result_strings / sizeof result_strings[0]) == VDI_RESULT_COUNT ? 1 : -1];

const char *vdi_result_string(vdi_result r)
{
    if ((int)r < 0 || (int)r >= VDI_RESULT_COUNT)
        return "unknown result code";
    return result_strings[r];
}

/* ---- allocation -------------------------------------------------------- */

static void *default_alloc(void *user, size_t size) { (void)user; return malloc(size); }
static void *default_realloc(void *user, void *p, size_t size) { (void)user; return realloc(p, size); }
static void default_free(void *user, void *p) { (void)user; free(p); }

void vdi__alloc_resolve(vdi_allocator *out, const vdi_allocator *in)
{
    if (in && in->alloc && in->free && in->realloc) {
        *out = *in;
    } else {
        out->alloc = default_alloc;
        out->realloc = default_realloc;
        out->free = default_free;
        out->user = NULL;
    }
}

void *vdi__malloc(const vdi_allocator *a, size_t size)
{
    return a->alloc(a->user, size ? size : 1);
}

void *vdi__calloc(const vdi_allocator *a, uint64_t n, uint64_t size)
{
    uint64_t bytes;
    void *p;
    if (!vdi__mul_u64(n, size, &bytes) || bytes > (uint64_t)SIZE_MAX)
        return NULL;
    p = vdi__malloc(a, (size_t)bytes);
    if (p)
        memset(p, 0, (size_t)bytes);
    return p;
}

void vdi__free(const vdi_allocator *a, void *p)
{
    if (p)
        a->free(a->user, p);
}

char *vdi__strdup(const vdi_allocator *a, const char *s)
{
    size_t n = strlen(s);
    char *d = (char *)vdi__malloc(a, n + 1);
    if (d)
        memcpy(d, s, n + 1);
    return d;
}

/* ---- header and image -------------------------------------------------- */

vdi_result vdi_header_resolve(vdi_header *h)
{
    if (!h || h->width == 0 || h->height == 0)
        return VDI_ERR_ARG;
    if (h->projection != VDI_PERSPECTIVE && h->projection != VDI_ORTHOGRAPHIC)
        return VDI_ERR_ARG;
    if (h->tile_width == 0)
        h->tile_width = VDI_DEFAULT_TILE;
    if (h->tile_height == 0)
        h->tile_height = VDI_DEFAULT_TILE;
    return VDI_OK;
}

vdi_result vdi_image_create(const vdi_header *h, const vdi_allocator *alloc,
                            vdi_image **out)
{
    vdi_allocator a;
    vdi_image *img;
    uint64_t pixels;
    vdi_result r;

    if (!h || !out)
        return VDI_ERR_ARG;
    *out = NULL;
    vdi__alloc_resolve(&a, alloc);
    img = (vdi_image *)vdi__calloc(&a, 1, sizeof *img);
    if (!img)
        return VDI_ERR_NOMEM;
    img->alloc = a;
    img->h = *h;
    r = vdi_header_resolve(&img->h);
    if (r != VDI_OK) {
        vdi__free(&a, img);
        return r;
    }
    /* (pixels + 1) offsets of 8 bytes must fit 64 bits and size_t. */
    if (!vdi__mul_u64(img->h.width, img->h.height, &pixels) || pixels == UINT64_MAX ||
        pixels + 1 > (uint64_t)SIZE_MAX / sizeof(uint64_t)) {
        vdi__free(&a, img);
        return VDI_ERR_OVERFLOW;
    }
    img->offsets = (uint64_t *)vdi__calloc(&a, pixels + 1, sizeof(uint64_t));
    if (!img->offsets) {
        vdi__free(&a, img);
        return VDI_ERR_NOMEM;
    }
    *out = img;
    return VDI_OK;
}

void vdi_image_destroy(vdi_image *img)
{
    vdi_allocator a;
    size_t i;
    if (!img)
        return;
    a = img->alloc;
    for (i = 0; i < img->meta_count; i++) {
        vdi__free(&a, img->meta[i].key);
        vdi__free(&a, img->meta[i].value);
    }
    vdi__free(&a, img->meta);
    vdi__free(&a, img->seg);
    vdi__free(&a, img->qseg);
    vdi__free(&a, img->offsets);
    vdi__free(&a, img);
}

vdi_result vdi_image_alloc(vdi_image *img, uint64_t count, int want_float,
                           int want_quant)
{
    vdi_segment *s = NULL;
    vdi_qsegment *q = NULL;
    if (!img)
        return VDI_ERR_ARG;
    if (want_float) {
        s = (vdi_segment *)vdi__calloc(&img->alloc, count, sizeof *s);
        if (!s)
            return VDI_ERR_NOMEM;
    }
    if (want_quant) {
        q = (vdi_qsegment *)vdi__calloc(&img->alloc, count, sizeof *q);
        if (!q) {
            vdi__free(&img->alloc, s);
            return VDI_ERR_NOMEM;
        }
    }
    vdi__free(&img->alloc, img->seg);
    vdi__free(&img->alloc, img->qseg);
    img->seg = s;
    img->qseg = q;
    img->count = count;
    return VDI_OK;
}

vdi_result vdi_image_set_meta(vdi_image *img, const char *key, const char *value)
{
    size_t i;
    char *k, *v;
    vdi_meta *m;
    if (!img || !key || !value || !*key)
        return VDI_ERR_ARG;
    v = vdi__strdup(&img->alloc, value);
    if (!v)
        return VDI_ERR_NOMEM;
    for (i = 0; i < img->meta_count; i++) {
        if (strcmp(img->meta[i].key, key) == 0) {
            vdi__free(&img->alloc, img->meta[i].value);
            img->meta[i].value = v;
            return VDI_OK;
        }
    }
    k = vdi__strdup(&img->alloc, key);
    m = (vdi_meta *)vdi__calloc(&img->alloc, img->meta_count + 1, sizeof *m);
    if (!k || !m) {
        vdi__free(&img->alloc, k);
        vdi__free(&img->alloc, m);
        vdi__free(&img->alloc, v);
        return VDI_ERR_NOMEM;
    }
    if (img->meta_count)
        memcpy(m, img->meta, img->meta_count * sizeof *m);
    m[img->meta_count].key = k;
    m[img->meta_count].value = v;
    vdi__free(&img->alloc, img->meta);
    img->meta = m;
    img->meta_count++;
    return VDI_OK;
}

const char *vdi_image_get_meta(const vdi_image *img, const char *key)
{
    size_t i;
    if (!img || !key)
        return NULL;
    for (i = 0; i < img->meta_count; i++)
        if (strcmp(img->meta[i].key, key) == 0)
            return img->meta[i].value;
    return NULL;
}

vdi_result vdi_image_clone(const vdi_image *src, vdi_image **out)
{
    vdi_image *img;
    vdi_result r;
    size_t i;
    uint64_t pixels;

    if (!src || !out)
        return VDI_ERR_ARG;
    pixels = (uint64_t)src->h.width * src->h.height;
    r = vdi_image_create(&src->h, &src->alloc, &img);
    if (r != VDI_OK)
        return r;
    memcpy(img->offsets, src->offsets, (size_t)(pixels + 1) * sizeof(uint64_t));
    r = vdi_image_alloc(img, src->count, src->seg != NULL, src->qseg != NULL);
    if (r != VDI_OK)
        goto fail;
    if (src->seg && src->count)
        memcpy(img->seg, src->seg, (size_t)src->count * sizeof *img->seg);
    if (src->qseg && src->count)
        memcpy(img->qseg, src->qseg, (size_t)src->count * sizeof *img->qseg);
    for (i = 0; i < src->meta_count; i++) {
        r = vdi_image_set_meta(img, src->meta[i].key, src->meta[i].value);
        if (r != VDI_OK)
            goto fail;
    }
    *out = img;
    return VDI_OK;
fail:
    vdi_image_destroy(img);
    return r;
}

/* ---- encodings (spec §6, §7) ------------------------------------------- */

/* spec §6: code = round_half_up(65535 (d - near) / (far - near)), clamped to
 * [0, 65535]; NaN maps to 0. */
uint16_t vdi_depth_encode(const vdi_header *h, double depth)
{
    double range = h->depth_far - h->depth_near;
    double t;
    if (!(range > 0.0) || !(depth == depth))
        return 0;
    t = (depth - h->depth_near) / range * 65535.0;
    if (!(t > 0.0))
        return 0;
    if (t >= 65535.0)
        return 65535;
    return (uint16_t)floor(t + 0.5);
}

/* spec §6: d = near + code (far - near) / 65535. */
double vdi_depth_decode(const vdi_header *h, uint16_t code)
{
    return h->depth_near + (double)code * ((h->depth_far - h->depth_near) / 65535.0);
}

/* spec §7.1: colour code = round(255 v), v clamped to [0, 1]. */
uint8_t vdi_colour_encode(double v)
{
    if (!(v > 0.0))
        return 0;
    if (v >= 1.0)
        return 255;
    return (uint8_t)floor(v * 255.0 + 0.5);
}

float vdi_colour_decode(uint8_t code)
{
    return (float)code / 255.0f;
}

/* spec §7.2: opacity code = round(255 a), a clamped to [0, 1]. */
uint8_t vdi_alpha_encode(double a)
{
    return vdi_colour_encode(a);
}

float vdi_alpha_decode(uint8_t code)
{
    return (float)code / 255.0f;
}

vdi_result vdi_image_quantize(vdi_image *img)
{
    uint64_t i;
    if (!img || (!img->seg && img->count))
        return VDI_ERR_ARG;
    if (!img->qseg) {
        img->qseg = (vdi_qsegment *)vdi__calloc(&img->alloc, img->count, sizeof *img->qseg);
        if (!img->qseg)
            return VDI_ERR_NOMEM;
    }
    for (i = 0; i < img->count; i++) {
        const vdi_segment *s = &img->seg[i];
        vdi_qsegment *q = &img->qseg[i];
        q->front = vdi_depth_encode(&img->h, s->front);
        q->back = vdi_depth_encode(&img->h, s->back);
        q->r = vdi_colour_encode(s->r);
        q->g = vdi_colour_encode(s->g);
        q->b = vdi_colour_encode(s->b);
        q->a = vdi_alpha_encode(s->a);
    }
    return VDI_OK;
}

vdi_result vdi_image_dequantize(vdi_image *img)
{
    uint64_t i;
    if (!img || (!img->qseg && img->count))
        return VDI_ERR_ARG;
    if (!img->seg) {
        img->seg = (vdi_segment *)vdi__calloc(&img->alloc, img->count, sizeof *img->seg);
        if (!img->seg)
            return VDI_ERR_NOMEM;
    }
    for (i = 0; i < img->count; i++) {
        const vdi_qsegment *q = &img->qseg[i];
        vdi_segment *s = &img->seg[i];
        s->front = (float)vdi_depth_decode(&img->h, q->front);
        s->back = (float)vdi_depth_decode(&img->h, q->back);
        s->r = vdi_colour_decode(q->r);
        s->g = vdi_colour_decode(q->g);
        s->b = vdi_colour_decode(q->b);
        s->a = vdi_alpha_decode(q->a);
    }
    return VDI_OK;
}
