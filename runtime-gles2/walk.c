/* walk.c — the walk path of the GLES2 runtime: its textures, its program
 * and its draw.
 *
 * The walk path draws one triangle over the viewport; each fragment walks
 * its ray through the lists' columns and reads the supersegments from
 * textures, with a depth index per tile (slabs.h): no geometry and no
 * order per view. */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

/* Texels per row of the walk's supersegment textures (a power of two, so
 * that the shader's texel addressing is exact). */
#define VDI__SEG_ROW 4096u
#define VDI__TEX_CHUNK_ROWS 64u

/* The walk's texture units (walk.frag's samplers, set once per program). */
enum { UNIT_TILES = 0, UNIT_SLABS = 1, UNIT_SEGDEP = 2, UNIT_SEGCOL = 3 };

/* The walk program; what does not change per view is set once: the
 * samplers' units, the textures' sizes, the image and its depth range. */
int vdi__make_walk_program(vdi_gles2 *r, walk_program *wp, unsigned variant)
{
    GLint loc;
    const vdi__slabs *sl = &r->slabs;
    wp->prog = vdi__link(r, VDI__SH_WALK_VERT, VDI__SH_WALK_FRAG, variant, 1);
    if (!wp->prog)
        return 0;
    wp->u_ndceye = r->gl.GetUniformLocation(wp->prog, "u_ndceye");
    wp->u_eyeq = r->gl.GetUniformLocation(wp->prog, "u_eyeq");
    wp->u_geye = r->gl.GetUniformLocation(wp->prog, "u_geye");
    wp->u_tfar = r->gl.GetUniformLocation(wp->prog, "u_tfar");
    r->gl.UseProgram(wp->prog);
    if ((loc = r->gl.GetUniformLocation(wp->prog, "u_tiles")) >= 0)
        r->gl.Uniform1i(loc, UNIT_TILES);
    if ((loc = r->gl.GetUniformLocation(wp->prog, "u_slabs")) >= 0)
        r->gl.Uniform1i(loc, UNIT_SLABS);
    if ((loc = r->gl.GetUniformLocation(wp->prog, "u_segdep")) >= 0)
        r->gl.Uniform1i(loc, UNIT_SEGDEP);
    if ((loc = r->gl.GetUniformLocation(wp->prog, "u_segcol")) >= 0)
        r->gl.Uniform1i(loc, UNIT_SEGCOL);
    if ((loc = r->gl.GetUniformLocation(wp->prog, "u_texdim")) >= 0)
        r->gl.Uniform3f(loc, (GLfloat)r->seg_w, 1.0f / (GLfloat)r->seg_w,
                        1.0f / (GLfloat)r->seg_h);
    if ((loc = r->gl.GetUniformLocation(wp->prog, "u_slabdim")) >= 0)
        r->gl.Uniform3f(loc, (GLfloat)r->seg_w, 1.0f / (GLfloat)r->seg_w,
                        1.0f / (GLfloat)r->slab_h);
    if ((loc = r->gl.GetUniformLocation(wp->prog, "u_tiledim")) >= 0)
        r->gl.Uniform2f(loc, 1.0f / (GLfloat)(2u * sl->tiles_x), 1.0f / (GLfloat)sl->tiles_y);
    if ((loc = r->gl.GetUniformLocation(wp->prog, "u_grid")) >= 0)
        r->gl.Uniform4f(loc, (GLfloat)r->width, (GLfloat)r->height, (GLfloat)r->h.depth_near,
                        (GLfloat)((r->h.depth_far - r->h.depth_near) / 65535.0));
    if ((loc = r->gl.GetUniformLocation(wp->prog, "u_bbox")) >= 0)
        r->gl.Uniform4f(loc, (GLfloat)r->bbox[0], (GLfloat)r->bbox[1], (GLfloat)r->bbox[2],
                        (GLfloat)r->bbox[3]);
    if ((loc = r->gl.GetUniformLocation(wp->prog, "u_zrange")) >= 0)
        r->gl.Uniform2f(loc, (GLfloat)r->zmin, (GLfloat)r->zmax);
    return 1;
}

/* ---- the walk path's index and textures ------------------------------------ */

/* Texels of the supersegment textures: a shared sentinel (texel 0, the
 * list of every empty pixel), then each non-empty list and its sentinel. */
static uint64_t walk_texels(const vdi_gles2 *r)
{
    return 1 + r->total + r->nonempty;
}

/* Rows of a texture of w texels per row holding n texels, or 0 when it
 * exceeds GL_MAX_TEXTURE_SIZE. */
static uint32_t texture_rows(const vdi_gles2 *r, uint64_t n, uint32_t w)
{
    uint64_t rows = (n + w - 1) / w;
    return rows > (uint64_t)r->max_tex ? 0u : (uint32_t)(rows ? rows : 1u);
}

/* Whether this context can run the walk: highp fragments (24-bit texel
 * indices and 16-bit depth codes must be exact), lists of at most 65535
 * (R-0213; a loop index within highp int) and textures within
 * GL_MAX_TEXTURE_SIZE; builds the depth index when first needed and sets
 * the textures' sizes. */
vdi_gles2_result vdi__walk_fits(vdi_gles2 *r, int *fits)
{
    uint64_t n = walk_texels(r);
    uint32_t w = VDI__SEG_ROW;
    *fits = 0;
    if (!r->highp || r->max_tex < 1 || r->maxlist > 65535u || n >= (UINT64_C(1) << 24) ||
        r->width + (uint64_t)r->height > 65536u)
        return VDI_GLES2_OK;
    if (!r->have_slabs) {
        if (vdi__slabs_build(r->width, r->height, r->tile_opt, r->offsets, r->qs,
                             &r->slabs) != 0)
            return VDI_GLES2_ERR_NOMEM;
        r->have_slabs = 1;
    }
    while (w > (uint32_t)r->max_tex)
        w /= 2u;
    if (r->slabs.entries >= (UINT64_C(1) << 24) ||
        2u * r->slabs.tiles_x > (uint32_t)r->max_tex ||
        r->slabs.tiles_y > (uint32_t)r->max_tex)
        return VDI_GLES2_OK;
    r->seg_w = w;
    r->seg_h = texture_rows(r, n, w);
    r->slab_h = texture_rows(r, r->slabs.entries, w);
    *fits = r->seg_h && r->slab_h;
    return VDI_GLES2_OK;
}

static GLuint new_texture(vdi_gles2 *r, GLenum format, uint32_t w, uint32_t h,
                          const void *data)
{
    GLuint t = 0;
    r->gl.GenTextures(1, &t);
    r->gl.BindTexture(GL_TEXTURE_2D, t);
    r->gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    r->gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    r->gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    r->gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    r->gl.TexImage2D(GL_TEXTURE_2D, 0, (GLint)format, (GLsizei)w, (GLsizei)h, 0, format,
                     GL_UNSIGNED_BYTE, data);
    return t;
}

typedef struct texel_writer {
    vdi_gles2 *r;
    uint8_t *dep, *col;    /* VDI__TEX_CHUNK_ROWS rows of each */
    uint64_t base, n;      /* first texel of the chunk; texels written */
    unsigned cb;           /* colour bytes per texel */
} texel_writer;

static void flush_texels(texel_writer *w)
{
    vdi_gles2 *r = w->r;
    uint32_t rows = (uint32_t)((w->n - w->base + r->seg_w - 1) / r->seg_w);
    GLint y = (GLint)(w->base / r->seg_w);
    if (!rows)
        return;
    r->gl.BindTexture(GL_TEXTURE_2D, r->tex_segdep);
    r->gl.TexSubImage2D(GL_TEXTURE_2D, 0, 0, y, (GLsizei)r->seg_w, (GLsizei)rows, GL_RGBA,
                        GL_UNSIGNED_BYTE, w->dep);
    r->gl.BindTexture(GL_TEXTURE_2D, r->tex_segcol);
    r->gl.TexSubImage2D(GL_TEXTURE_2D, 0, 0, y, (GLsizei)r->seg_w, (GLsizei)rows,
                        r->grey ? GL_LUMINANCE_ALPHA : GL_RGBA, GL_UNSIGNED_BYTE, w->col);
    w->base += (uint64_t)rows * r->seg_w;
    memset(w->dep, 0, (size_t)r->seg_w * VDI__TEX_CHUNK_ROWS * 4u);
    memset(w->col, 0, (size_t)r->seg_w * VDI__TEX_CHUNK_ROWS * w->cb);
}

/* Appends one texel: a supersegment's codes, or (q NULL) a sentinel,
 * front 65535 > back 0, which no supersegment is (R-0301). */
static void put_texel(texel_writer *w, const vdi_qsegment *q)
{
    uint64_t i = w->n - w->base;
    uint8_t *d = w->dep + 4u * i, *c = w->col + w->cb * i;
    if (q) {
        d[0] = (uint8_t)(q->front >> 8);
        d[1] = (uint8_t)(q->front & 255u);
        d[2] = (uint8_t)(q->back >> 8);
        d[3] = (uint8_t)(q->back & 255u);
        c[0] = q->r;
        c[1] = w->cb == 2u ? q->a : q->g;
        if (w->cb == 4u) {
            c[2] = q->b;
            c[3] = q->a;
        }
    } else {
        d[0] = d[1] = 255u;
    }
    w->n++;
    if (w->n - w->base == (uint64_t)w->r->seg_w * VDI__TEX_CHUNK_ROWS)
        flush_texels(w);
}

static void put24(uint8_t *o, uint64_t v)
{
    o[0] = (uint8_t)(v >> 16);
    o[1] = (uint8_t)((v >> 8) & 255u);
    o[2] = (uint8_t)(v & 255u);
}

/* The walk's textures (shaders/walk.frag): per texel a supersegment's
 * depth codes and colour (grey layout: L, A), each list followed by its
 * sentinel; per slab entry (slabs.h) the texel of its first supersegment
 * (RGB) and a lower bound of its front (A); per tile its first entry, K,
 * zlo and zr (two RGBA texels). 4 + 4 (grey: 2) bytes per supersegment, 8
 * (6) per non-empty list, 4 per slab entry and 8 per tile. */
vdi_gles2_result vdi__upload_textures(vdi_gles2 *r)
{
    texel_writer w;
    const vdi__slabs *sl = &r->slabs;
    uint32_t span = sl->span, tw = sl->tiles_x;
    uint64_t ntiles = (uint64_t)tw * sl->tiles_y;
    uint32_t *lf = (uint32_t *)malloc((size_t)r->lists * sizeof *lf);
    uint8_t *st = (uint8_t *)calloc((size_t)r->seg_w * r->slab_h, 4u);
    uint8_t *tt = (uint8_t *)calloc((size_t)ntiles, 8u);
    uint64_t p, i, t;
    vdi_gles2_result res;
    w.r = r;
    w.cb = r->grey ? 2u : 4u;
    w.base = w.n = 0;
    w.dep = (uint8_t *)calloc((size_t)r->seg_w * VDI__TEX_CHUNK_ROWS, 4u);
    w.col = (uint8_t *)calloc((size_t)r->seg_w * VDI__TEX_CHUNK_ROWS, w.cb);
    if (!lf || !st || !tt || !w.dep || !w.col) {
        res = VDI_GLES2_ERR_NOMEM;
        goto done;
    }
    r->gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    r->gl.ActiveTexture(GL_TEXTURE0);
    r->tex_segdep = new_texture(r, GL_RGBA, r->seg_w, r->seg_h, NULL);
    r->tex_segcol = new_texture(r, r->grey ? GL_LUMINANCE_ALPHA : GL_RGBA, r->seg_w,
                                r->seg_h, NULL);
    if ((res = vdi__gl_result(r)) != VDI_GLES2_OK)
        goto done;
    put_texel(&w, NULL);
    for (p = 0; p < r->lists; p++) {
        uint64_t b = r->offsets[p], e = r->offsets[p + 1];
        lf[p] = 0;   /* an empty list: the shared sentinel */
        if (b == e)
            continue;
        lf[p] = (uint32_t)w.n;   /* < 2^24: vdi__walk_fits */
        for (i = b; i < e; i++)
            put_texel(&w, &r->qs[i]);
        put_texel(&w, NULL);
    }
    flush_texels(&w);
    for (t = 0; t < ntiles; t++) {
        const vdi__slab_tile *tl = &sl->tile[t];
        uint32_t x0 = (uint32_t)(t % tw) * span, y0 = (uint32_t)(t / tw) * span;
        uint64_t kk = tl->logk ? (uint64_t)1 << (tl->logk - 1) : 0, e;
        uint8_t *o = tt + 8u * t;
        put24(o, tl->base);
        o[3] = tl->logk;
        o[4] = (uint8_t)(tl->zlo >> 8);
        o[5] = (uint8_t)(tl->zlo & 255u);
        o[6] = (uint8_t)(tl->zr >> 8);
        o[7] = (uint8_t)(tl->zr & 255u);
        for (e = 0; e < kk * span * span; e++) {
            uint32_t c = (uint32_t)(e % ((uint64_t)span * span));
            uint32_t x = x0 + c % span, y = y0 + c / span;
            if (x < r->width && y < r->height) {
                uint64_t q = (uint64_t)y * r->width + x, j = sl->entry[tl->base + e];
                uint8_t *o4 = st + 4u * (tl->base + e);
                put24(o4, lf[q] + j);
                /* a lower bound of the entry's front: 255 for none */
                o4[3] = 255u;
                if (r->offsets[q] + j < r->offsets[q + 1])
                    o4[3] = (uint8_t)(((uint64_t)r->qs[r->offsets[q] + j].front - tl->zlo) * 255u /
                                      ((uint64_t)tl->zr + 1u));
            }
        }
    }
    r->tex_slabs = new_texture(r, GL_RGBA, r->seg_w, r->slab_h, st);
    r->tex_tiles = new_texture(r, GL_RGBA, 2u * tw, sl->tiles_y, tt);
    res = vdi__gl_result(r);
done:
    free(lf);
    free(st);
    free(tt);
    free(w.dep);
    free(w.col);
    return res;
}

/* The walk: one triangle over the viewport with the walk program wp. */
void vdi__draw_walk(vdi_gles2 *r, const walk_program *wp)
{
    r->gl.UseProgram(wp->prog);
    r->gl.UniformMatrix4fv(wp->u_ndceye, 1, GL_FALSE, r->u_ndceye);
    r->gl.UniformMatrix4fv(wp->u_eyeq, 1, GL_FALSE, r->u_eyeq);
    r->gl.UniformMatrix4fv(wp->u_geye, 1, GL_FALSE, r->u_geye);
    r->gl.Uniform1f(wp->u_tfar, r->u_tfar);
    /* bound per draw: the caller may have changed the units between */
    r->gl.ActiveTexture(GL_TEXTURE0 + UNIT_SEGCOL);
    r->gl.BindTexture(GL_TEXTURE_2D, r->tex_segcol);
    r->gl.ActiveTexture(GL_TEXTURE0 + UNIT_SEGDEP);
    r->gl.BindTexture(GL_TEXTURE_2D, r->tex_segdep);
    r->gl.ActiveTexture(GL_TEXTURE0 + UNIT_SLABS);
    r->gl.BindTexture(GL_TEXTURE_2D, r->tex_slabs);
    r->gl.ActiveTexture(GL_TEXTURE0 + UNIT_TILES);
    r->gl.BindTexture(GL_TEXTURE_2D, r->tex_tiles);
    r->gl.BindBuffer(GL_ARRAY_BUFFER, r->quad);
    r->gl.EnableVertexAttribArray(0);
    r->gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, 0);
    r->gl.DrawArrays(GL_TRIANGLES, 0, 3);
    r->gl.DisableVertexAttribArray(0);
    r->st.draw_calls = 1;
}
