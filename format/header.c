/* header.c — the HEAD chunk (spec §4): its fixed 376-byte layout, the
 * structural rules a reader needs before sizing anything from it, and the
 * semantic rules checked by vdi_validate(). */
#include "internal.h"

#include <float.h>
#include <math.h>
#include <string.h>

/* Byte offsets inside the HEAD payload (spec §4.1). */
enum {
    H_MAJOR = 0, H_MINOR = 2, H_WIDTH = 4, H_HEIGHT = 8, H_TW = 12, H_TH = 14,
    H_PROJ = 16, H_LAYOUT = 17, H_RESERVED = 18, H_VIEW = 20, H_PROJM = 148,
    H_BMIN = 276, H_BMAX = 300, H_UP = 324, H_NEAR = 348, H_FAR = 356,
    H_TOTAL = 364, H_MAXLIST = 372, H_END = 376
};
typedef char vdi__head_len_ok[H_END == VDI__HEAD_LEN ? 1 : -1];

#define VDI__LAYOUT_KNOWN (VDI_LAYOUT_GREY | VDI_LAYOUT_CONTIGUOUS)

void vdi__head_encode(const vdi__head *hd, unsigned char p[VDI__HEAD_LEN])
{
    const vdi_header *h = &hd->h;
    int i;
    memset(p, 0, VDI__HEAD_LEN);
    vdi__wr16(p + H_MAJOR, hd->major);
    vdi__wr16(p + H_MINOR, hd->minor);
    vdi__wr32(p + H_WIDTH, h->width);
    vdi__wr32(p + H_HEIGHT, h->height);
    vdi__wr16(p + H_TW, (uint16_t)h->tile_width);
    vdi__wr16(p + H_TH, (uint16_t)h->tile_height);
    p[H_PROJ] = (unsigned char)h->projection;
    p[H_LAYOUT] = (unsigned char)h->layout;
    for (i = 0; i < 16; i++) {
        vdi__wrf64(p + H_VIEW + 8 * i, h->view[i]);
        vdi__wrf64(p + H_PROJM + 8 * i, h->proj[i]);
    }
    for (i = 0; i < 3; i++) {
        vdi__wrf64(p + H_BMIN + 8 * i, h->bounds_min[i]);
        vdi__wrf64(p + H_BMAX + 8 * i, h->bounds_max[i]);
        vdi__wrf64(p + H_UP + 8 * i, h->up[i]);
    }
    vdi__wrf64(p + H_NEAR, h->depth_near);
    vdi__wrf64(p + H_FAR, h->depth_far);
    vdi__wr64(p + H_TOTAL, hd->total);
    vdi__wr32(p + H_MAXLIST, hd->max_per_list);
}

vdi_result vdi__head_decode(const vdi__ctx *c, const unsigned char *p,
                            const vdi_limits *lim, vdi__head *out)
{
    vdi_header *h = &out->h;
    uint64_t pixels;
    int i;

    memset(out, 0, sizeof *out);
    out->major = vdi__rd16(p + H_MAJOR);
    out->minor = vdi__rd16(p + H_MINOR);
    if (out->major != VDI_VERSION_MAJOR)
        return vdi__fail(c, VDI_ERR_VERSION, "R-0201", 0, -1,
                         "HEAD: version %u.%u, this reader reads major version %d",
                         out->major, out->minor, VDI_VERSION_MAJOR);
    h->width = vdi__rd32(p + H_WIDTH);
    h->height = vdi__rd32(p + H_HEIGHT);
    h->tile_width = vdi__rd16(p + H_TW);
    h->tile_height = vdi__rd16(p + H_TH);
    if (h->width == 0 || h->height == 0)
        return vdi__fail(c, VDI_ERR_HEADER, "R-0202", 0, -1,
                         "HEAD: image size %ux%u is empty", h->width, h->height);
    if (h->tile_width < 1 || h->tile_width > VDI__MAX_TILE || h->tile_height < 1 ||
        h->tile_height > VDI__MAX_TILE)
        return vdi__fail(c, VDI_ERR_HEADER, "R-0203", 0, -1,
                         "HEAD: tile size %ux%u outside 1..4096", h->tile_width,
                         h->tile_height);
    if (p[H_PROJ] > 1)
        return vdi__fail(c, VDI_ERR_HEADER, "R-0204", 0, -1,
                         "HEAD: projection %u is neither 0 nor 1", p[H_PROJ]);
    h->projection = (vdi_projection)p[H_PROJ];
    if ((p[H_LAYOUT] & ~VDI__LAYOUT_KNOWN) || vdi__rd16(p + H_RESERVED) != 0)
        return vdi__fail(c, VDI_ERR_HEADER, "R-0205", 0, -1,
                         "HEAD: reserved layout bits or reserved field not zero");
    h->layout = p[H_LAYOUT];
    for (i = 0; i < 16; i++) {
        h->view[i] = vdi__rdf64(p + H_VIEW + 8 * i);
        h->proj[i] = vdi__rdf64(p + H_PROJM + 8 * i);
    }
    for (i = 0; i < 3; i++) {
        h->bounds_min[i] = vdi__rdf64(p + H_BMIN + 8 * i);
        h->bounds_max[i] = vdi__rdf64(p + H_BMAX + 8 * i);
        h->up[i] = vdi__rdf64(p + H_UP + 8 * i);
    }
    h->depth_near = vdi__rdf64(p + H_NEAR);
    h->depth_far = vdi__rdf64(p + H_FAR);
    out->total = vdi__rd64(p + H_TOTAL);
    out->max_per_list = vdi__rd32(p + H_MAXLIST);

    /* spec §12 limits, before anything is sized from the header. */
    if (h->width > lim->max_width || h->height > lim->max_height)
        return vdi__fail(c, VDI_ERR_LIMIT, "R-0701", 0, -1,
                         "HEAD: image %ux%u exceeds the reader limit %ux%u",
                         h->width, h->height, lim->max_width, lim->max_height);
    if (!vdi__mul_u64(h->width, h->height, &pixels) || pixels > lim->max_pixels)
        return vdi__fail(c, VDI_ERR_LIMIT, "R-0701", 0, -1,
                         "HEAD: %ux%u pixels exceed the reader limit of %llu pixels",
                         h->width, h->height, (unsigned long long)lim->max_pixels);
    if (out->max_per_list > 65535u)
        return vdi__fail(c, VDI_ERR_HEADER, "R-0213", 0, -1,
                         "HEAD: max_per_list %u exceeds 65535", out->max_per_list);
    if (out->max_per_list > lim->max_per_list)
        return vdi__fail(c, VDI_ERR_LIMIT, "R-0705", 0, -1,
                         "HEAD: lists of %u supersegments exceed the reader limit %u",
                         out->max_per_list, lim->max_per_list);
    if (out->total > lim->max_supersegments)
        return vdi__fail(c, VDI_ERR_LIMIT, "R-0704", 0, -1,
                         "HEAD: %llu supersegments exceed the reader limit %llu",
                         (unsigned long long)out->total,
                         (unsigned long long)lim->max_supersegments);
    if ((out->total == 0) != (out->max_per_list == 0))
        return vdi__fail(c, VDI_ERR_HEADER, "R-0213", 0, -1,
                         "HEAD: total %llu and max_per_list %u disagree",
                         (unsigned long long)out->total, out->max_per_list);
    return VDI_OK;
}

static int all_finite(const double *v, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* spec §4.6: the cofactor of m[r] (column 0, row r) as the 6-term sum
 * vdi_mat4_invert uses, and the same sum of the terms' absolute values. */
static void cofactor0(const double *m, int r, double *d, double *a)
{
    /* rows other than r, and the columns 1..3 (elements 4.., 8.., 12..) */
    static const int rows[4][3] = { { 1, 2, 3 }, { 0, 2, 3 }, { 0, 1, 3 }, { 0, 1, 2 } };
    const int i = rows[r][0], j = rows[r][1], k = rows[r][2];
    const double t[6] = { m[4 + i] * m[8 + j] * m[12 + k], -m[4 + i] * m[8 + k] * m[12 + j],
                          -m[4 + j] * m[8 + i] * m[12 + k], m[4 + j] * m[8 + k] * m[12 + i],
                          m[4 + k] * m[8 + i] * m[12 + j], -m[4 + k] * m[8 + j] * m[12 + i] };
    const double sign = (r & 1) ? -1.0 : 1.0;
    int n;
    *d = 0.0;
    *a = 0.0;
    for (n = 0; n < 6; n++) {
        *d += t[n];
        *a += fabs(t[n]);
    }
    *d *= sign;
}

/* spec §4.6 (R-0207, R-0208): invertible means the determinant d, by
 * cofactors along column 0, is finite and |d| > 2^-30 p, where p is the
 * same expansion of the terms' absolute values: more than 30 of the 53
 * bits cancelling is refused. Any expansion's rounding error is below
 * 2^-48 p (24 terms of 3 products, summed), so every expansion gives the
 * verdict this one gives unless |d| / p is within 2^-18 of the threshold
 * (relative); a rigid view, a perspective or an orthographic projection
 * has |d| / p >= 1/6. */
#define VDI__INVERTIBLE_LOG2 (-30)
int vdi__mat4_invertible(const double m[16])
{
    double d = 0.0, p = 0.0;
    int r;
    for (r = 0; r < 4; r++) {
        double cd, ca;
        cofactor0(m, r, &cd, &ca);
        d += m[r] * cd;
        p += fabs(m[r]) * ca;
    }
    return isfinite(d) && isfinite(p) && fabs(d) > ldexp(p, VDI__INVERTIBLE_LOG2);
}

vdi_result vdi__header_check(const vdi__ctx *c, const vdi_header *h)
{
    int i;
    if (h->width == 0 || h->height == 0)
        return vdi__fail(c, VDI_ERR_HEADER, "R-0202", 0, -1,
                         "image size %ux%u is empty", h->width, h->height);
    if (h->tile_width < 1 || h->tile_width > VDI__MAX_TILE || h->tile_height < 1 ||
        h->tile_height > VDI__MAX_TILE)
        return vdi__fail(c, VDI_ERR_HEADER, "R-0203", 0, -1,
                         "tile size %ux%u outside 1..4096", h->tile_width,
                         h->tile_height);
    if (h->projection != VDI_PERSPECTIVE && h->projection != VDI_ORTHOGRAPHIC)
        return vdi__fail(c, VDI_ERR_HEADER, "R-0204", 0, -1,
                         "projection %d is neither 0 nor 1", (int)h->projection);
    if (h->layout & ~VDI__LAYOUT_KNOWN)
        return vdi__fail(c, VDI_ERR_HEADER, "R-0205", 0, -1,
                         "reserved layout bits set (0x%x)", h->layout);
    if (!all_finite(h->view, 16) || !all_finite(h->proj, 16))
        return vdi__fail(c, VDI_ERR_HEADER, "R-0206", 0, -1,
                         "view or projection matrix has a NaN or infinite element");
    if (!vdi__mat4_invertible(h->view))
        return vdi__fail(c, VDI_ERR_HEADER, "R-0207", 0, -1,
                         "view matrix is singular or nearly so (|det| <= 2^-30 of its "
                         "terms' sum, spec 4.6)");
    if (!vdi__mat4_invertible(h->proj))
        return vdi__fail(c, VDI_ERR_HEADER, "R-0208", 0, -1,
                         "projection matrix is singular or nearly so (|det| <= 2^-30 of "
                         "its terms' sum, spec 4.6)");
    /* spec §4.6: clip w is the planar depth (perspective) or 1 (ortho), so
     * that each supersegment is an axis-aligned box in clip/NDC space. */
    if (h->proj[3] != 0.0 || h->proj[7] != 0.0 ||
        h->proj[11] != (h->projection == VDI_PERSPECTIVE ? -1.0 : 0.0) ||
        h->proj[15] != (h->projection == VDI_PERSPECTIVE ? 0.0 : 1.0))
        return vdi__fail(c, VDI_ERR_HEADER, "R-0209", 0, -1,
                         "projection row 3 is (%g, %g, %g, %g), not %s", h->proj[3],
                         h->proj[7], h->proj[11], h->proj[15],
                         h->projection == VDI_PERSPECTIVE ? "(0, 0, -1, 0)"
                                                          : "(0, 0, 0, 1)");
    /* spec §4.8: far - near finite and positive, so that every code
     * decodes (spec §6) to a finite depth; both within float32's range
     * (3.4028234663852886e38), so that the float form and a float32
     * renderer hold every decoded depth finite (R-0303). */
    if (!isfinite(h->depth_near) || !isfinite(h->depth_far) ||
        !(h->depth_far - h->depth_near > 0.0) || !isfinite(h->depth_far - h->depth_near) ||
        !(fabs(h->depth_near) <= FLT_MAX) || !(fabs(h->depth_far) <= FLT_MAX) ||
        (h->projection == VDI_PERSPECTIVE && !(h->depth_near > 0.0)))
        return vdi__fail(c, VDI_ERR_HEADER, "R-0210", 0, -1,
                         "depth range [%g, %g] is not finite, increasing%s, with a finite "
                         "far - near and both within float32's range",
                         h->depth_near, h->depth_far,
                         h->projection == VDI_PERSPECTIVE ? ", positive" : "");
    for (i = 0; i < 3; i++)
        if (!isfinite(h->bounds_min[i]) || !isfinite(h->bounds_max[i]) ||
            !(h->bounds_min[i] <= h->bounds_max[i]))
            return vdi__fail(c, VDI_ERR_HEADER, "R-0211", 0, -1,
                             "bounds axis %d [%g, %g] not finite or min > max", i,
                             h->bounds_min[i], h->bounds_max[i]);
    if (!all_finite(h->up, 3) || (h->up[0] == 0.0 && h->up[1] == 0.0 && h->up[2] == 0.0))
        return vdi__fail(c, VDI_ERR_HEADER, "R-0212", 0, -1,
                         "up vector is zero or not finite");
    return VDI_OK;
}
