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

/* (pixels + 1) offsets of 8 bytes must fit 64 bits and size_t. */
int vdi__offsets_fit(uint64_t pixels)
{
    return pixels != UINT64_MAX && pixels + 1 <= (uint64_t)SIZE_MAX / sizeof(uint64_t);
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
    if (!vdi__mul_u64(img->h.width, img->h.height, &pixels) || !vdi__offsets_fit(pixels)) {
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
    /* The keys are copied as they are, in one array: set_meta per pair
     * would search and grow the array n times. */
    if (src->meta_count) {
        img->meta = (vdi_meta *)vdi__calloc(&img->alloc, src->meta_count, sizeof *img->meta);
        if (!img->meta) {
            r = VDI_ERR_NOMEM;
            goto fail;
        }
        for (i = 0; i < src->meta_count; i++) {
            img->meta[i].key = vdi__strdup(&img->alloc, src->meta[i].key);
            img->meta[i].value = vdi__strdup(&img->alloc, src->meta[i].value);
            img->meta_count++;
            if (!img->meta[i].key || !img->meta[i].value) {
                r = VDI_ERR_NOMEM;
                goto fail;
            }
        }
    }
    *out = img;
    return VDI_OK;
fail:
    vdi_image_destroy(img);
    return r;
}

vdi_result vdi_image_drop_transparent(vdi_image *img, uint64_t *dropped)
{
    uint64_t p, e, k = 0, pixels, start;
    if (dropped)
        *dropped = 0;
    if (!img || !img->offsets || (img->count && !img->qseg && !img->seg))
        return VDI_ERR_ARG;
    pixels = (uint64_t)img->h.width * img->h.height;
    for (p = 0, start = img->offsets[0]; p < pixels; p++) {
        uint64_t end = img->offsets[p + 1];
        for (e = start; e < end; e++) {
            /* the file's code decides: qseg when present, else the float
             * opacity as the writer will code it (spec §7.2) */
            int zero = img->qseg ? img->qseg[e].a == 0 : vdi_alpha_encode(img->seg[e].a) == 0;
            if (zero)
                continue;
            if (img->qseg)
                img->qseg[k] = img->qseg[e];
            if (img->seg)
                img->seg[k] = img->seg[e];
            k++;
        }
        start = end;
        img->offsets[p + 1] = k;
    }
    if (dropped)
        *dropped = img->count - k;
    img->count = k;
    return VDI_OK;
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

/* spec §7.2: opacity is coded on its optical depth, in base-2 units
 * lambda = -log2(1 - a) (so 1 - a = 2^-lambda): code 0 is a = 0, code 255
 * is a = 1, and codes 1..254 are spaced geometrically in lambda from 2^-12
 * (a = 1.7e-4) to 12 (a = 1 - 2^-12):
 *     lambda_c = 2^(-12 + (c - 1) s),  s = (12 + log2 12) / 253,
 *     a_c = 1 - 2^-lambda_c.
 * A code's relative error in optical depth is then at most 2.2 %, at every
 * opacity: the error in transmittance stays bounded however many
 * supersegments a ray composites, and the opacity correction
 * 1 - (1 - a)^(l / mu) = 1 - 2^(-lambda l / mu) scales it, not amplifies
 * it, at any l / mu (spec/rationale.md measures this against linear
 * code/255, which loses up to 26 dB at oblique views). */
#define VDI__ALPHA_LAMBDA_LO_LOG2 (-12.0)  /* log2 of lambda_1 */
#define VDI__ALPHA_LAMBDA_HI 12.0          /* lambda_254 */

/* spec Appendix A: float32(a_c), generated from the formula above in double
 * precision and fixed here so that every platform decodes the same bits. */
static const float vdi__alpha_table[256] = {
    0x0p+0f, 0x1.62dc8p-13f, 0x1.72571p-13f, 0x1.827e72p-13f,
    0x1.935a32p-13f, 0x1.a4f22ep-13f, 0x1.b74e98p-13f, 0x1.ca7804p-13f,
    0x1.de776p-13f, 0x1.f35602p-13f, 0x1.048ed2p-12f, 0x1.0fec38p-12f,
    0x1.1bc88p-12f, 0x1.282934p-12f, 0x1.351416p-12f, 0x1.428f3p-12f,
    0x1.50a0c8p-12f, 0x1.5f4f72p-12f, 0x1.6ea204p-12f, 0x1.7e9fa2p-12f,
    0x1.8f4fc4p-12f, 0x1.a0ba3p-12f, 0x1.b2e704p-12f, 0x1.c5debcp-12f,
    0x1.d9aa2cp-12f, 0x1.ee5292p-12f, 0x1.01f0c8p-11f, 0x1.0d3096p-11f,
    0x1.18edf4p-11f, 0x1.252e5ap-11f, 0x1.31f77ep-11f, 0x1.3f4f56p-11f,
    0x1.4d3c16p-11f, 0x1.5bc44p-11f, 0x1.6aee96p-11f, 0x1.7ac228p-11f,
    0x1.8b4658p-11f, 0x1.9c82d6p-11f, 0x1.ae7fa8p-11f, 0x1.c1452ep-11f,
    0x1.d4dc28p-11f, 0x1.e94db4p-11f, 0x1.fea354p-11f, 0x1.0a737cp-10f,
    0x1.16118p-10f, 0x1.22311ap-10f, 0x1.2ed7f2p-10f, 0x1.3c0be8p-10f,
    0x1.49d322p-10f, 0x1.583406p-10f, 0x1.673546p-10f, 0x1.76dddcp-10f,
    0x1.87350cp-10f, 0x1.984272p-10f, 0x1.aa0dfap-10f, 0x1.bc9fe6p-10f,
    0x1.d000d8p-10f, 0x1.e439cep-10f, 0x1.f9542cp-10f, 0x1.07acep-9f,
    0x1.132a5ep-9f, 0x1.1f27e8p-9f, 0x1.2bab0cp-9f, 0x1.38b998p-9f,
    0x1.465998p-9f, 0x1.54915ep-9f, 0x1.63677ep-9f, 0x1.72e2d8p-9f,
    0x1.830a98p-9f, 0x1.93e634p-9f, 0x1.a57d7cp-9f, 0x1.b7d89p-9f,
    0x1.caffeep-9f, 0x1.defc6cp-9f, 0x1.f3d748p-9f, 0x1.04cd1p-8f,
    0x1.10278p-8f, 0x1.1c003p-8f, 0x1.285c94p-8f, 0x1.35426p-8f,
    0x1.42b782p-8f, 0x1.50c22ap-8f, 0x1.5f68dp-8f, 0x1.6eb22cp-8f,
    0x1.7ea544p-8f, 0x1.8f496ap-8f, 0x1.a0a63ep-8f, 0x1.b2c3b4p-8f,
    0x1.c5aa16p-8f, 0x1.d96208p-8f, 0x1.edf49p-8f, 0x1.01b586p-7f,
    0x1.0ce7a6p-7f, 0x1.1895cp-7f, 0x1.24c524p-7f, 0x1.317b5cp-7f,
    0x1.3ebe2ep-7f, 0x1.4c939cp-7f, 0x1.5b01ecp-7f, 0x1.6a0fa4p-7f,
    0x1.79c38ep-7f, 0x1.8a24c2p-7f, 0x1.9b3a9ep-7f, 0x1.ad0cd2p-7f,
    0x1.bfa35ap-7f, 0x1.d3068ep-7f, 0x1.e73f18p-7f, 0x1.fc55fep-7f,
    0x1.092a52p-6f, 0x1.14a26ap-6f, 0x1.20985cp-6f, 0x1.2d1174p-6f,
    0x1.3a1332p-6f, 0x1.47a352p-6f, 0x1.55c7cap-6f, 0x1.6486ccp-6f,
    0x1.73e6c6p-6f, 0x1.83ee6cp-6f, 0x1.94a4b6p-6f, 0x1.a610dcp-6f,
    0x1.b83a62p-6f, 0x1.cb291ap-6f, 0x1.dee51ap-6f, 0x1.f376d2p-6f,
    0x1.04737cp-5f, 0x1.0f9f52p-5f, 0x1.1b439ep-5f, 0x1.27653ep-5f,
    0x1.340946p-5f, 0x1.4134f2p-5f, 0x1.4eedbp-5f, 0x1.5d3924p-5f,
    0x1.6c1d22p-5f, 0x1.7b9fbp-5f, 0x1.8bc712p-5f, 0x1.9c99bap-5f,
    0x1.ae1e5ap-5f, 0x1.c05bd4p-5f, 0x1.d3594ep-5f, 0x1.e71e26p-5f,
    0x1.fbb1fp-5f, 0x1.088e44p-4f, 0x1.13b3p-4f, 0x1.1f4b54p-4f,
    0x1.2b5b8ap-4f, 0x1.37e808p-4f, 0x1.44f558p-4f, 0x1.52882p-4f,
    0x1.60a526p-4f, 0x1.6f5152p-4f, 0x1.7e91a4p-4f, 0x1.8e6b4p-4f,
    0x1.9ee366p-4f, 0x1.afff72p-4f, 0x1.c1c4dap-4f, 0x1.d4393p-4f,
    0x1.e7621ep-4f, 0x1.fb4564p-4f, 0x1.07f46cp-3f, 0x1.12a93p-3f,
    0x1.1dc3fap-3f, 0x1.2947ccp-3f, 0x1.3537acp-3f, 0x1.4196a2p-3f,
    0x1.4e67bap-3f, 0x1.5badf8p-3f, 0x1.696c64p-3f, 0x1.77a5fap-3f,
    0x1.865daap-3f, 0x1.95965ap-3f, 0x1.a552ep-3f, 0x1.b595fcp-3f,
    0x1.c66252p-3f, 0x1.d7ba6ep-3f, 0x1.e9a0b2p-3f, 0x1.fc1762p-3f,
    0x1.079046p-2f, 0x1.115f08p-2f, 0x1.1b78ccp-2f, 0x1.25de42p-2f,
    0x1.308ffcp-2f, 0x1.3b8e64p-2f, 0x1.46d9b6p-2f, 0x1.527206p-2f,
    0x1.5e573p-2f, 0x1.6a88dcp-2f, 0x1.770676p-2f, 0x1.83cf3p-2f,
    0x1.90e1f2p-2f, 0x1.9e3d62p-2f, 0x1.abdfdap-2f, 0x1.b9c76p-2f,
    0x1.c7f1acp-2f, 0x1.d65c1cp-2f, 0x1.e503b4p-2f, 0x1.f3e518p-2f,
    0x1.017e46p-1f, 0x1.0922fcp-1f, 0x1.10de6ap-1f, 0x1.18ae1ap-1f,
    0x1.208f66p-1f, 0x1.287f74p-1f, 0x1.307b36p-1f, 0x1.387f6ep-1f,
    0x1.4088aep-1f, 0x1.48935cp-1f, 0x1.509bbp-1f, 0x1.589dc2p-1f,
    0x1.609582p-1f, 0x1.687ec4p-1f, 0x1.705546p-1f, 0x1.7814b4p-1f,
    0x1.7fb8aep-1f, 0x1.873cd2p-1f, 0x1.8e9ccap-1f, 0x1.95d444p-1f,
    0x1.9cdf12p-1f, 0x1.a3b91ep-1f, 0x1.aa5e88p-1f, 0x1.b0cba2p-1f,
    0x1.b6fcfcp-1f, 0x1.bcef78p-1f, 0x1.c2a046p-1f, 0x1.c80cfap-1f,
    0x1.cd338cp-1f, 0x1.d2125cp-1f, 0x1.d6a846p-1f, 0x1.daf498p-1f,
    0x1.def71ep-1f, 0x1.e2b02p-1f, 0x1.e6205ep-1f, 0x1.e94918p-1f,
    0x1.ec2bfep-1f, 0x1.eecb3p-1f, 0x1.f12936p-1f, 0x1.f348f2p-1f,
    0x1.f52d94p-1f, 0x1.f6da94p-1f, 0x1.f853ap-1f, 0x1.f99c86p-1f,
    0x1.fab932p-1f, 0x1.fbad98p-1f, 0x1.fc7d9ep-1f, 0x1.fd2d22p-1f,
    0x1.fdbfdap-1f, 0x1.fe394ep-1f, 0x1.fe9cd8p-1f, 0x1.feed92p-1f,
    0x1.ff2e52p-1f, 0x1.ff61a8p-1f, 0x1.ff89e2p-1f, 0x1.ffa902p-1f,
    0x1.ffc0c8p-1f, 0x1.ffd2b2p-1f, 0x1.ffep-1f, 0x1p+0f
};

/* spec §7.2: the code nearest in log2(lambda) (round half up); the ends,
 * which have no finite logarithm, split at the midpoints in a:
 * a < a_1 / 2 gives 0 and a > (a_254 + 1) / 2 gives 255. NaN gives 0. */
uint8_t vdi_alpha_encode(double a)
{
    double lambda, t;
    if (!(a >= 0.5 * (double)vdi__alpha_table[1]))
        return 0;
    if (a > 0.5 * ((double)vdi__alpha_table[254] + 1.0))
        return 255;
    lambda = -log1p(-a) / log(2.0);
    t = 1.0 + 253.0 * (log2(lambda) - VDI__ALPHA_LAMBDA_LO_LOG2) /
                  (log2(VDI__ALPHA_LAMBDA_HI) - VDI__ALPHA_LAMBDA_LO_LOG2);
    if (t <= 1.0)
        return 1;
    if (t >= 254.0)
        return 254;
    return (uint8_t)floor(t + 0.5);
}

float vdi_alpha_decode(uint8_t code)
{
    return vdi__alpha_table[code];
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
