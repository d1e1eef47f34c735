/* runtime.c — the GLES2 runtime's lifecycle and public API: create (the
 * codes in list order, the path, then the GL objects), per-view uniforms,
 * draw, fragment counts, statistics, release/restore, destroy.
 *
 * The jobs it calls live in files of their own (internal.h): the box path
 * (boxes.c: geometry, order, program, draw), the walk path (walk.c:
 * textures, program, draw), the offscreen target and its resolve
 * (target.c), and program building and the context probe (program.c).
 * The path is chosen once per context (choose_path); a change to one path's
 * file cannot reach the other path. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define VDI__DEFAULT_TILE 8u
#define VDI__MAX_TILE 64u

static const char *const result_strings[] = {
    "ok",
    "invalid argument",
    "out of memory",
    "GL out of memory",
    "GL error",
    "the context lacks a required feature",
    "shader compile or link failed",
    "the VDI exceeds a device or API limit",
    "the .vdi data was rejected",
    "GPU objects released: restore first",
};
typedef char vdi__gles2_result_strings_match
    [(sizeof result_strings / sizeof result_strings[0]) == VDI_GLES2_RESULT_COUNT ? 1 : -1];

const char *vdi_gles2_result_string(vdi_gles2_result r)
{
    if ((int)r < 0 || (int)r >= VDI_GLES2_RESULT_COUNT)
        return "unknown result code";
    return result_strings[r];
}

/* ---- small helpers ------------------------------------------------------ */

/* The boxes drawn: one per supersegment on the box path, none on the walk. */
static uint64_t boxes(const vdi_gles2 *r)
{
    return r->walk ? 0u : r->total;
}

static void to_float16(const double *m, GLfloat *out)
{
    int i;
    for (i = 0; i < 16; i++)
        out[i] = (GLfloat)m[i];
}

/* The path of this context (options.path; auto: the walk where it fits)
 * and the per-view sizes that follow from it. */
static vdi_gles2_result choose_path(vdi_gles2 *r)
{
    int walk = 0, sized = r->index_cap != 0;
    vdi_gles2_result res;
    if (r->path_opt != VDI_GLES2_PATH_BOXES) {
        if ((res = vdi__walk_fits(r, &walk)) != VDI_GLES2_OK)
            return res;
        if (!walk && r->path_opt == VDI_GLES2_PATH_WALK)
            return VDI_GLES2_ERR_UNSUPPORTED;
    }
    if (sized && walk != r->walk)
        sized = 0;   /* a restored context that took the other path */
    r->walk = walk;
    r->defs.tile = r->tile_opt;
    /* a ray crosses at most W + H - 1 column boundaries */
    r->defs.maxcells = r->width + r->height + 2u;
    r->defs.maxlist = r->maxlist ? r->maxlist : 1u;
    if (!sized)
        r->index_cap = walk ? 0 : r->total * VDI__TYPICAL_INDICES_PER_BOX;
    return VDI_GLES2_OK;
}

/* ---- creation ---------------------------------------------------------------- */

static vdi_gles2_result build_gl(vdi_gles2 *r)
{
    unsigned variant;
    vdi_gles2_result res;
    int i;
    if ((res = vdi__probe(r)) != VDI_GLES2_OK || (res = choose_path(r)) != VDI_GLES2_OK)
        return res;
    variant = (r->gen_ortho ? VDI__SH_GEN_ORTHO : 0u) | (r->grey ? VDI__SH_GREY : 0u);
    r->stride = r->walk ? 0u : (r->grey ? 10u : 12u);
    for (i = 0; !r->walk && i < 2; i++) {
        unsigned v = variant | (i ? VDI__SH_NEW_ORTHO : 0u);
        if (!vdi__make_box_program(r, &r->box[i], VDI__SH_BOX_FRAG, v) ||
            !vdi__make_box_program(r, &r->count[i], VDI__SH_COUNT_FRAG, v))
            return VDI_GLES2_ERR_SHADER;
    }
    /* the walk's texture sizes go into its programs' uniforms */
    for (i = 0; r->walk && i < 2; i++) {
        unsigned v = (variant & VDI__SH_GEN_ORTHO) | (i ? VDI__SH_NEW_ORTHO : 0u);
        if (!vdi__make_walk_program(r, &r->walkp[i], v) ||
            !vdi__make_walk_program(r, &r->walkcount[i], v | VDI__SH_COUNT_CELLS))
            return VDI_GLES2_ERR_SHADER;
    }
    r->resolve = vdi__link(r, VDI__SH_RESOLVE_VERT, VDI__SH_RESOLVE_FRAG, 0, 1);
    r->countres = vdi__link(r, VDI__SH_RESOLVE_VERT, VDI__SH_COUNTRES_FRAG, 0, 1);
    if (!r->resolve || !r->countres)
        return VDI_GLES2_ERR_SHADER;
    r->resolve_tex = r->gl.GetUniformLocation(r->resolve, "u_tex");
    r->countres_tex = r->gl.GetUniformLocation(r->countres, "u_tex");
    {
        /* one triangle over the viewport: the resolve passes and the walk */
        static const GLfloat tri[6] = { -1.0f, -1.0f, 3.0f, -1.0f, -1.0f, 3.0f };
        r->gl.GenBuffers(1, &r->quad);
        r->gl.BindBuffer(GL_ARRAY_BUFFER, r->quad);
        r->gl.BufferData(GL_ARRAY_BUFFER, sizeof tri, tri, GL_STATIC_DRAW);
    }
    res = r->walk ? vdi__upload_textures(r) : vdi__upload_geometry(r);
    if (res != VDI_GLES2_OK)
        return res;
    return DEBUG_CHECK(r);
}

static void delete_gl(vdi_gles2 *r)
{
    int i;
    if (r->vbo)
        r->gl.DeleteBuffers(1, &r->vbo);
    if (r->ibo)
        r->gl.DeleteBuffers(1, &r->ibo);
    if (r->quad)
        r->gl.DeleteBuffers(1, &r->quad);
    if (r->tex_tiles)
        r->gl.DeleteTextures(1, &r->tex_tiles);
    if (r->tex_slabs)
        r->gl.DeleteTextures(1, &r->tex_slabs);
    if (r->tex_segdep)
        r->gl.DeleteTextures(1, &r->tex_segdep);
    if (r->tex_segcol)
        r->gl.DeleteTextures(1, &r->tex_segcol);
    for (i = 0; i < 2; i++) {
        if (r->box[i].prog)
            r->gl.DeleteProgram(r->box[i].prog);
        if (r->count[i].prog)
            r->gl.DeleteProgram(r->count[i].prog);
    }
    for (i = 0; i < 2; i++) {
        if (r->walkp[i].prog)
            r->gl.DeleteProgram(r->walkp[i].prog);
        if (r->walkcount[i].prog)
            r->gl.DeleteProgram(r->walkcount[i].prog);
    }
    if (r->resolve)
        r->gl.DeleteProgram(r->resolve);
    if (r->countres)
        r->gl.DeleteProgram(r->countres);
    vdi__delete_target(r);
}

static void forget_gl(vdi_gles2 *r)
{
    r->vbo = r->ibo = r->quad = 0;
    r->tex_tiles = r->tex_slabs = r->tex_segdep = r->tex_segcol = 0;
    memset(r->box, 0, sizeof r->box);
    memset(r->walkp, 0, sizeof r->walkp);
    memset(r->walkcount, 0, sizeof r->walkcount);
    memset(r->count, 0, sizeof r->count);
    r->resolve = r->countres = 0;
    r->acc_tex = r->acc_fbo = 0;
    r->acc_w = r->acc_h = 0;
}

/* A (Q -> generating clip): x_c, y_c pass through; z_c = -P22 d + P23 h;
 * w_c = d (perspective) or h (orthographic). */
static void q_to_clip(const vdi_header *h, int ortho, double a[16])
{
    memset(a, 0, 16 * sizeof *a);
    a[0] = 1.0;
    a[5] = 1.0;
    a[10] = -h->proj[10];
    a[14] = h->proj[14];
    if (ortho)
        a[15] = 1.0;
    else
        a[11] = 1.0;
}

/* Q -> generating eye space and Q -> world. */
static int q_maps(const vdi_header *h, int ortho, double qeye[16], double qworld[16])
{
    double a[16], pinv[16], vinv[16];
    if (!vdi_mat4_invert(h->proj, pinv) || !vdi_mat4_invert(h->view, vinv))
        return 0;
    q_to_clip(h, ortho, a);
    vdi_mat4_mul(pinv, a, qeye);
    vdi_mat4_mul(vinv, qeye, qworld);
    return 1;
}

/* The per-view CPU arrays for the boxes of this context (after build_gl:
 * a restored context may have taken the other path or index width). */
static vdi_gles2_result size_view(vdi_gles2 *r)
{
    uint64_t ib = r->index_cap * (r->idx32 ? 4u : 2u);
    size_t isz = (size_t)ib;
    void *p;
    if ((uint64_t)isz != ib)
        return VDI_GLES2_ERR_LIMIT;
    r->max_runs = vdi__order_max_runs(boxes(r), r->lists, r->block_boxes);
    if (!(p = realloc(r->indices, isz ? isz : 1)))
        return VDI_GLES2_ERR_NOMEM;
    r->indices = p;
    if (!(p = realloc(r->runs, sizeof(vdi__run) * (size_t)r->max_runs)))
        return VDI_GLES2_ERR_NOMEM;
    r->runs = (vdi__run *)p;
    if (!(p = realloc(r->rows, sizeof(uint32_t) * r->height)))
        return VDI_GLES2_ERR_NOMEM;
    r->rows = (uint32_t *)p;
    if (!(p = realloc(r->cols, sizeof(uint32_t) * r->width)))
        return VDI_GLES2_ERR_NOMEM;
    r->cols = (uint32_t *)p;
    return VDI_GLES2_OK;
}

/* The coarse level from the CPU-side codes (format/level.c), as a renderer
 * of its own on the same context and options. */
static vdi_gles2_result build_coarse(vdi_gles2 *r, const vdi_gles2_options *opt)
{
    vdi_image fine;
    vdi_image *c = NULL;
    vdi_gles2_options o = *opt;
    vdi_gles2_result res;
    vdi_result vr;
    double t0 = vdi__now_ms();
    memset(&fine, 0, sizeof fine);
    fine.h = r->h;
    fine.offsets = r->offsets;
    fine.count = r->total;
    fine.qseg = r->qs;
    vr = vdi_level_build(&fine, NULL, &c);
    if (vr != VDI_OK)
        return vr == VDI_ERR_NOMEM ? VDI_GLES2_ERR_NOMEM
                                   : vr == VDI_ERR_LIMIT ? VDI_GLES2_ERR_LIMIT : VDI_GLES2_ERR_ARG;
    o.coarse_level = 0;
    res = vdi_gles2_create(c, &o, &r->coarse);
    vdi_image_destroy(c);
    r->st.coarse_ms = vdi__now_ms() - t0;
    return res;
}

static vdi_gles2_result finish_create(vdi_gles2 *r, const vdi_gles2_options *opt)
{
    double qeye[16], qworld[16];
    vdi_gles2_result res;
    uint64_t p;
    r->path_opt = opt ? opt->path : VDI_GLES2_PATH_AUTO;
    r->tile_opt = opt && opt->tile ? opt->tile : VDI__DEFAULT_TILE;
    if (r->path_opt < VDI_GLES2_PATH_AUTO || r->path_opt > VDI_GLES2_PATH_WALK ||
        r->tile_opt > VDI__MAX_TILE)
        return VDI_GLES2_ERR_ARG;
    r->zmin = 65535u;
    r->zmax = 0;
    r->bbox[0] = r->width;
    r->bbox[1] = r->height;
    r->bbox[2] = r->bbox[3] = 0;
    for (p = 0; p < r->lists; p++) {
        uint64_t b = r->offsets[p], n = r->offsets[p + 1] - b;
        if (n > r->maxlist)
            r->maxlist = (uint32_t)n;
        r->nonempty += n > 0;
        if (n) {
            uint32_t x = (uint32_t)(p % r->width), y = (uint32_t)(p / r->width);
            r->bbox[0] = x < r->bbox[0] ? x : r->bbox[0];
            r->bbox[1] = y < r->bbox[1] ? y : r->bbox[1];
            r->bbox[2] = x + 1u > r->bbox[2] ? x + 1u : r->bbox[2];
            r->bbox[3] = y + 1u > r->bbox[3] ? y + 1u : r->bbox[3];
        }
        if (n && r->qs[b].front < r->zmin)
            r->zmin = r->qs[b].front;
        if (n && r->qs[b + n - 1].back > r->zmax)
            r->zmax = r->qs[b + n - 1].back;
    }
    if (opt && opt->ignore_extensions) {
        size_t n = strlen(opt->ignore_extensions);
        r->ignore = (char *)malloc(n + 1);
        if (!r->ignore)
            return VDI_GLES2_ERR_NOMEM;
        memcpy(r->ignore, opt->ignore_extensions, n + 1);
    }
    r->direct_opt = opt ? opt->direct : 0;
    r->block_opt = opt ? opt->batch_boxes : 0;
    if (opt && opt->snap_bits) {
        if (opt->snap_bits < 4 || opt->snap_bits > 16)
            return VDI_GLES2_ERR_ARG;
        r->defs.snap = 1u << opt->snap_bits;
    }
    if (!vdi__gl_load(&r->gl, opt ? opt->get_proc_address : NULL,
                      opt ? opt->get_proc_user : NULL))
        return VDI_GLES2_ERR_UNSUPPORTED;
    r->gen_ortho = r->h.projection == VDI_ORTHOGRAPHIC;
    r->grey = (r->h.layout & VDI_LAYOUT_GREY) != 0;
    if (!q_maps(&r->h, r->gen_ortho, qeye, qworld) ||
        !(r->h.depth_far > r->h.depth_near))
        return VDI_GLES2_ERR_ARG;
    /* The corner bit is bit 15 of the cell coordinate; 8 corners per box
     * must be addressable by 32-bit indices. */
    if (r->width > 32768u || r->height > 32768u ||
        r->total > (UINT64_C(1) << 29))
        return VDI_GLES2_ERR_LIMIT;
    if ((res = build_gl(r)) != VDI_GLES2_OK || (res = size_view(r)) != VDI_GLES2_OK)
        return res;
    return opt && opt->coarse_level ? build_coarse(r, opt) : VDI_GLES2_OK;
}

static vdi_gles2 *alloc_renderer(const vdi_header *h, uint64_t total)
{
    vdi_gles2 *r = (vdi_gles2 *)calloc(1, sizeof *r);
    uint64_t lists;
    if (!r)
        return NULL;
    r->h = *h;
    r->scale = 1;
    r->width = h->width;
    r->height = h->height;
    lists = (uint64_t)h->width * h->height;
    r->lists = lists;
    r->total = total;
    r->offsets = (uint64_t *)malloc(sizeof(uint64_t) * (size_t)(lists + 1));
    r->qs = (vdi_qsegment *)malloc(sizeof(vdi_qsegment) * (size_t)(total ? total : 1));
    if (!r->offsets || !r->qs) {
        free(r->offsets);
        free(r->qs);
        free(r);
        return NULL;
    }
    return r;
}

static void free_cpu(vdi_gles2 *r)
{
    free(r->ignore);
    free(r->offsets);
    free(r->qs);
    vdi__slabs_free(&r->slabs);
    free(r->rows);
    free(r->cols);
    free(r->indices);
    free(r->runs);
    free(r);
}

vdi_gles2_result vdi_gles2_create(const vdi_image *img, const vdi_gles2_options *opt,
                                  vdi_gles2 **out)
{
    vdi_gles2 *r;
    vdi_gles2_result res;
    uint64_t i, lists;
    double t0 = vdi__now_ms();
    if (!img || !out || !img->offsets || (!img->qseg && !img->seg && img->count))
        return VDI_GLES2_ERR_ARG;
    *out = NULL;
    /* spec §13: draw only what the CPU backend would (#16; vdi_validate
     * gives the rule) */
    if (vdi_validate(img, NULL) != VDI_OK)
        return VDI_GLES2_ERR_FORMAT;
    lists = (uint64_t)img->h.width * img->h.height;
    if (img->h.width == 0 || img->h.height == 0 || img->offsets[lists] != img->count)
        return VDI_GLES2_ERR_ARG;
    if (lists > (uint64_t)32768 * 32768 || img->count > (UINT64_C(1) << 29))
        return VDI_GLES2_ERR_LIMIT;
    r = alloc_renderer(&img->h, img->count);
    if (!r)
        return VDI_GLES2_ERR_NOMEM;
    memcpy(r->offsets, img->offsets, sizeof(uint64_t) * (size_t)(lists + 1));
    for (i = 0; i < lists; i++) {
        if (img->offsets[i] > img->offsets[i + 1]) {
            free_cpu(r);
            return VDI_GLES2_ERR_ARG;
        }
    }
    if (img->qseg) {
        memcpy(r->qs, img->qseg, sizeof(vdi_qsegment) * (size_t)img->count);
    } else {
        for (i = 0; i < img->count; i++) {   /* spec §6, §7 */
            const vdi_segment *s = &img->seg[i];
            vdi_qsegment *q = &r->qs[i];
            q->front = vdi_depth_encode(&img->h, s->front);
            q->back = vdi_depth_encode(&img->h, s->back);
            q->r = vdi_colour_encode(s->r);
            q->g = vdi_colour_encode(s->g);
            q->b = vdi_colour_encode(s->b);
            q->a = vdi_alpha_encode(s->a);
        }
    }
    if ((res = finish_create(r, opt)) != VDI_GLES2_OK) {
        vdi_gles2_destroy(r);
        return res;
    }
    r->st.load_ms = vdi__now_ms() - t0;
    *out = r;
    return VDI_GLES2_OK;
}

/* Pass 1 of vdi_gles2_create_from_memory, per tile as the validation hands
 * it over: its codes, tile-major, to tmp, its list lengths to counts. */
typedef struct load_state {
    const vdi_header *h;
    uint32_t *counts;
    vdi_qsegment *tmp;
    uint64_t total, cursor;
} load_state;

static vdi_result load_tile(void *user, const vdi_tile *t)
{
    load_state *ls = (load_state *)user;
    uint32_t x, y;
    if (t->info.x0 + t->info.w > ls->h->width || t->info.y0 + t->info.h > ls->h->height ||
        t->info.supersegments > ls->total - ls->cursor)
        return VDI_ERR_SIZE;   /* the checks rule this out; a loader keeps its own bound */
    for (y = 0; y < t->info.h; y++)
        for (x = 0; x < t->info.w; x++)
            ls->counts[(uint64_t)(t->info.y0 + y) * ls->h->width + t->info.x0 + x] =
                t->counts[(uint64_t)y * t->info.w + x];
    memcpy(ls->tmp + ls->cursor, t->qseg, sizeof *ls->tmp * (size_t)t->info.supersegments);
    ls->cursor += t->info.supersegments;
    return VDI_OK;
}

vdi_gles2_result vdi_gles2_create_from_memory(const void *data, size_t size,
                                              const vdi_read_options *ropt,
                                              const vdi_gles2_options *opt,
                                              vdi_gles2 **out, vdi_error *err)
{
    vdi_reader *rd = NULL;
    vdi_gles2 *r = NULL;
    vdi_gles2_result res = VDI_GLES2_ERR_FORMAT;
    const vdi_header *h;
    uint32_t *counts = NULL;
    vdi_qsegment *tmp = NULL;
    uint64_t total, lists, cursor = 0, p;
    uint32_t nt, i;
    load_state ls;
    vdi_result vr;
    double t0 = vdi__now_ms();
    if (!data || !out)
        return VDI_GLES2_ERR_ARG;
    *out = NULL;
    if (vdi_reader_open(data, size, ropt, &rd, err) != VDI_OK)
        return VDI_GLES2_ERR_FORMAT;
    h = vdi_reader_header(rd);
    total = vdi_reader_supersegments(rd);
    lists = (uint64_t)h->width * h->height;
    if (lists > (uint64_t)32768 * 32768 || total > (UINT64_C(1) << 29)) {
        vdi_reader_close(rd);
        return VDI_GLES2_ERR_LIMIT;
    }
    r = alloc_renderer(h, total);
    counts = (uint32_t *)calloc((size_t)lists, sizeof *counts);
    tmp = (vdi_qsegment *)malloc(sizeof *tmp * (size_t)(total ? total : 1));
    if (!r || !counts || !tmp) {
        res = VDI_GLES2_ERR_NOMEM;
        goto fail;
    }
    /* spec §13: every rule, structural and semantic, as the CPU backend
     * checks them (#16), in the same pass that decodes each present tile
     * once (vdi_validate_decode); absent tiles are empty lists. */
    ls.h = h;
    ls.counts = counts;
    ls.tmp = tmp;
    ls.total = total;
    ls.cursor = 0;
    if ((vr = vdi_validate_decode(rd, load_tile, &ls, err)) != VDI_OK) {
        res = vr == VDI_ERR_NOMEM ? VDI_GLES2_ERR_NOMEM : VDI_GLES2_ERR_FORMAT;
        goto fail;
    }
    cursor = ls.cursor;
    nt = vdi_reader_tile_count(rd);
    if (cursor != total)
        goto fail;
    r->offsets[0] = 0;
    for (p = 0; p < lists; p++) {
        r->offsets[p + 1] = r->offsets[p] + counts[p];
        if (r->offsets[p + 1] > total)
            goto fail;
    }
    if (r->offsets[lists] != total)
        goto fail;
    /* Pass 2: the codes into row-major list order (no second decode). */
    cursor = 0;
    for (i = 0; i < nt; i++) {
        vdi_tile_info ti;
        uint32_t x, y;
        if (vdi_reader_tile_info(rd, i, &ti) != VDI_OK)
            goto fail;
        for (y = 0; y < ti.h; y++)
            for (x = 0; x < ti.w; x++) {
                uint64_t q = (uint64_t)(ti.y0 + y) * h->width + ti.x0 + x;
                memcpy(r->qs + r->offsets[q], tmp + cursor, sizeof *tmp * counts[q]);
                cursor += counts[q];
            }
    }
    free(tmp);
    free(counts);
    tmp = NULL;
    counts = NULL;
    vdi_reader_close(rd);
    rd = NULL;
    if ((res = finish_create(r, opt)) != VDI_GLES2_OK) {
        vdi_gles2_destroy(r);
        return res;
    }
    r->st.load_ms = vdi__now_ms() - t0;
    *out = r;
    return VDI_GLES2_OK;
fail:
    free(tmp);
    free(counts);
    if (r)
        free_cpu(r);
    if (rd)
        vdi_reader_close(rd);
    return res;
}

/* ---- per view ------------------------------------------------------------------- */

vdi_gles2_result vdi_gles2_set_view(vdi_gles2 *r, const double view[16],
                                    const double proj[16], int32_t x, int32_t y,
                                    uint32_t width, uint32_t height)
{
    double qeye[16], qworld[16], m[16], pv[16], pz[16], k[4], e[4], c[4], zn, zf, zc;
    vdi_gles2_result res;
    int i, ortho;
    if (!r || !view || !proj || width == 0 || height == 0)
        return VDI_GLES2_ERR_ARG;
    if (r->released)
        return VDI_GLES2_ERR_RELEASED;
    for (i = 0; i < 16; i++)
        if (!isfinite(view[i]) || !isfinite(proj[i]))
            return VDI_GLES2_ERR_ARG;
    if (width > (uint32_t)r->max_viewport[0] || height > (uint32_t)r->max_viewport[1])
        return VDI_GLES2_ERR_LIMIT;
    if (r->level &&
        (res = vdi_gles2_set_view(r->coarse, view, proj, x, y, width, height)) != VDI_GLES2_OK)
        return res;
    memcpy(r->view, view, sizeof r->view);
    memcpy(r->proj, proj, sizeof r->proj);
    r->vx = x;
    r->vy = y;
    r->vw = width;
    r->vh = height;
    /* While the coarse level draws, this one only keeps the view and
     * catches up in set_level(0). */
    r->stale = r->level != 0;
    if (r->stale)
        return VDI_GLES2_OK;
    ortho = proj[3] == 0.0 && proj[7] == 0.0 && proj[11] == 0.0 && proj[15] == 1.0;
    r->new_ortho = ortho;
    q_maps(&r->h, r->gen_ortho, qeye, qworld);
    vdi_mat4_mul(view, qworld, m);
    to_float16(m, r->u_eye);
    /* The rasterizer clips at planes beyond the near and far planes: the
     * fragment of a box is on its back face or, for a box drawn as its
     * silhouette hexagon (order.c), inside it, and may lie in front of the
     * near or beyond the far plane while part of the ray's piece in the box
     * is between them (fov 179.9, tests/stability: a hole; a walk tile
     * reaching beyond the far plane lost all its lists). box.frag cuts
     * every piece at the true near and far planes itself (umax, umin); the
     * depth buffer is not used. Clip planes: near / 1024 (perspective:
     * clipping stays away from w = 0) and far plus the scene's diagonal,
     * or, orthographic, near and far moved out by the scene's diagonal. */
    zn = ortho ? (proj[14] + 1.0) / proj[10] : proj[14] / (proj[10] - 1.0);
    zf = ortho ? (proj[14] - 1.0) / proj[10] : proj[14] / (proj[10] + 1.0);
    memcpy(pz, proj, sizeof pz);
    {
        double ext = 0.0, zg;
        for (i = 0; i < 3; i++)
            ext += (r->h.bounds_max[i] - r->h.bounds_min[i]) * (r->h.bounds_max[i] - r->h.bounds_min[i]);
        ext = sqrt(ext);
        if (ortho) {
            zc = zn - fmax(ext, zf - zn);
            zg = zf + fmax(ext, zf - zn);
            pz[10] = -2.0 / (zg - zc);
            pz[14] = -(zg + zc) / (zg - zc);
        } else {
            zc = zn / 1024.0;
            zg = zf + ext;
            pz[10] = -(zg + zc) / (zg - zc);
            pz[14] = -2.0 * zg * zc / (zg - zc);
        }
        if (!(zf > zn && zc < zn && zg > zf && isfinite(pz[10]) && isfinite(pz[14])))
            memcpy(pz, proj, sizeof pz);   /* not a standard projection: as given */
    }
    vdi_mat4_mul(pz, m, pv);
    to_float16(pv, r->u_clip);
    {
        /* box.frag: Q and the new eye-space position per unit of clip x
         * and y at fixed clip z and w (columns 0 and 1 of the inverses) */
        double inv[16], zinv[16];
        if (!vdi_mat4_invert(pv, inv) || !vdi_mat4_invert(pz, zinv))
            return VDI_GLES2_ERR_ARG;
        for (i = 0; i < 4; i++) {
            r->u_cx[i] = (GLfloat)inv[i];
            r->u_cy[i] = (GLfloat)inv[4 + i];
        }
        for (i = 0; i < 3; i++) {
            r->u_ex[i] = (GLfloat)zinv[i];
            r->u_ey[i] = (GLfloat)zinv[4 + i];
        }
    }
    to_float16(qeye, r->u_geye);
    /* The new eye in Q: a point (perspective) or, for an orthographic
     * camera, the direction towards the viewer (row 2 of the view). */
    if (ortho) {
        double d[4];
        d[0] = view[2];
        d[1] = view[6];
        d[2] = view[10];
        d[3] = 0.0;
        vdi_mat4_transform(r->h.view, d, e);
    } else {
        double eye[3], p4[4];
        vdi_view_eye(view, eye);
        p4[0] = eye[0];
        p4[1] = eye[1];
        p4[2] = eye[2];
        p4[3] = 1.0;
        vdi_mat4_transform(r->h.view, p4, e);
    }
    vdi_mat4_transform(r->h.proj, e, c);
    k[0] = c[0];
    k[1] = c[1];
    k[2] = -e[2];
    k[3] = ortho ? 0.0 : 1.0;
    for (i = 0; i < 4; i++)
        r->u_k[i] = (GLfloat)k[i];
    r->u_grid[0] = (GLfloat)(2.0 / r->width);    /* per pixel */
    r->u_grid[1] = (GLfloat)(2.0 / r->height);
    r->u_grid[2] = (GLfloat)r->h.depth_near;
    r->u_grid[3] = (GLfloat)((r->h.depth_far - r->h.depth_near) / 65535.0);
    /* Near plane: NDC z = -1 (the CPU reference starts its rays there);
     * the far plane NDC z = +1, as far / near (perspective) or far - near
     * (orthographic), the form box.frag scales by. */
    r->u_near = (GLfloat)zn;
    r->u_far = (GLfloat)(ortho ? zf - zn : zf / zn);
    {
        /* the walk's rays (walk.frag): NDC -> the new eye space, that ->
         * Q, and the ray parameter at the true far plane (NDC z = +1; 0 at
         * the near plane, z = -1, as in the CPU reference) */
        double inv[16];
        if (!vdi_mat4_invert(proj, inv))
            return VDI_GLES2_ERR_ARG;
        to_float16(inv, r->u_ndceye);
        if (!vdi_mat4_invert(m, inv))
            return VDI_GLES2_ERR_ARG;
        to_float16(inv, r->u_eyeq);
        r->u_tfar = (GLfloat)(ortho ? zf - zn : (zf - zn) / zn);
    }
    r->have_view = 1;
    if ((res = vdi__ensure_target(r, width, height)) != VDI_GLES2_OK)
        return res;
    if (r->walk) {
        r->st.reordered = 0;
        r->st.order_ms = 0.0;
        r->st.upload_ms = 0.0;
        return VDI_GLES2_OK;   /* no order: each ray composites its own */
    }
    return vdi__boxes_order(r, k);
}

static void common_state(vdi_gles2 *r)
{
    r->gl.Disable(GL_CULL_FACE);
    r->gl.Disable(GL_DEPTH_TEST);
    r->gl.Disable(GL_STENCIL_TEST);
    r->gl.Disable(GL_DITHER);
    r->gl.Enable(GL_BLEND);
    r->gl.BlendEquation(GL_FUNC_ADD);
    r->gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
}

vdi_gles2_result vdi_gles2_draw(vdi_gles2 *r)
{
    GLint prev = 0;
    double t0 = vdi__now_ms();
    vdi_gles2_result res;
    if (!r)
        return VDI_GLES2_ERR_ARG;
    if (r->released)
        return VDI_GLES2_ERR_RELEASED;
    if (r->level)
        return vdi_gles2_draw(r->coarse);
    if (!r->have_view)
        return VDI_GLES2_ERR_ARG;
    r->gl.GetIntegerv(GL_FRAMEBUFFER_BINDING, &prev);
    common_state(r);
    if (r->acc_fbo) {
        r->gl.BindFramebuffer(GL_FRAMEBUFFER, r->acc_fbo);
        r->gl.Viewport(0, 0, (GLsizei)r->acc_w, (GLsizei)r->acc_h);
        r->gl.ClearColor(0.0f, 0.0f, 0.0f, 0.0f);
        r->gl.Clear(GL_COLOR_BUFFER_BIT);
    } else {
        r->gl.Viewport(r->vx, r->vy, (GLsizei)r->vw, (GLsizei)r->vh);
    }
    /* Premultiplied "over", back to front. */
    /* Only back faces are in the index stream: no face culling. */
    r->gl.BlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    if (r->walk) {
        vdi__draw_walk(r, &r->walkp[r->new_ortho]);
    } else {
        vdi__bind_box_program(r, &r->box[r->new_ortho]);
        vdi__draw_boxes(r);
    }
    if (r->acc_fbo) {
        uint32_t calls = r->st.draw_calls;
        r->gl.BindFramebuffer(GL_FRAMEBUFFER, (GLuint)prev);
        r->gl.Viewport(r->vx, r->vy, (GLsizei)r->vw, (GLsizei)r->vh);
        vdi__fullscreen(r, r->resolve, r->resolve_tex, r->acc_tex);
        r->st.draw_calls = calls + 1;
    }
    r->st.draw_ms = vdi__now_ms() - t0;
    res = DEBUG_CHECK(r);
    return res;
}

vdi_gles2_result vdi_gles2_count_fragments(vdi_gles2 *r, uint64_t *fragments,
                                           uint64_t *covered_pixels)
{
    GLint prev = 0;
    GLuint tex8 = 0, fbo8 = 0;
    uint8_t *px;
    uint64_t f = 0, cov = 0, i, n;
    vdi_gles2_result res;
    if (!r || !fragments || !covered_pixels)
        return VDI_GLES2_ERR_ARG;
    if (r->released)
        return VDI_GLES2_ERR_RELEASED;
    if (r->level)
        return vdi_gles2_count_fragments(r->coarse, fragments, covered_pixels);
    if (!r->have_view)
        return VDI_GLES2_ERR_ARG;
    if (!r->acc_fbo || !r->target_half)
        return VDI_GLES2_ERR_UNSUPPORTED;
    n = (uint64_t)r->acc_w * r->acc_h;
    px = (uint8_t *)malloc((size_t)(n * 4));
    if (!px)
        return VDI_GLES2_ERR_NOMEM;
    r->gl.GetIntegerv(GL_FRAMEBUFFER_BINDING, &prev);
    common_state(r);
    r->gl.BindFramebuffer(GL_FRAMEBUFFER, r->acc_fbo);
    r->gl.Viewport(0, 0, (GLsizei)r->acc_w, (GLsizei)r->acc_h);
    r->gl.ClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    r->gl.Clear(GL_COLOR_BUFFER_BIT);
    r->gl.BlendFunc(GL_ONE, GL_ONE);
    if (r->walk) {
        vdi__draw_walk(r, &r->walkcount[r->new_ortho]);
    } else {
        vdi__bind_box_program(r, &r->count[r->new_ortho]);
        vdi__draw_boxes(r);
    }
    /* Counts (exact up to 2048) into two bytes of an RGBA8 texture. */
    r->gl.GenTextures(1, &tex8);
    r->gl.BindTexture(GL_TEXTURE_2D, tex8);
    r->gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    r->gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    r->gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, (GLsizei)r->acc_w, (GLsizei)r->acc_h, 0, GL_RGBA,
                     GL_UNSIGNED_BYTE, NULL);
    r->gl.GenFramebuffers(1, &fbo8);
    r->gl.BindFramebuffer(GL_FRAMEBUFFER, fbo8);
    r->gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex8, 0);
    r->gl.Disable(GL_BLEND);
    vdi__fullscreen(r, r->countres, r->countres_tex, r->acc_tex);
    r->gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    r->gl.ReadPixels(0, 0, (GLsizei)r->acc_w, (GLsizei)r->acc_h, GL_RGBA, GL_UNSIGNED_BYTE, px);
    r->gl.BindFramebuffer(GL_FRAMEBUFFER, (GLuint)prev);
    r->gl.DeleteFramebuffers(1, &fbo8);
    r->gl.DeleteTextures(1, &tex8);
    r->gl.Enable(GL_BLEND);
    for (i = 0; i < n; i++) {
        uint64_t c = px[4 * i] + 256u * px[4 * i + 1];
        f += c;
        cov += c > 0;
    }
    free(px);
    *fragments = f;
    *covered_pixels = cov;
    res = vdi__gl_result(r);
    return res;
}

vdi_gles2_result vdi_gles2_set_scale(vdi_gles2 *r, uint32_t divisor)
{
    if (!r || divisor < 1 || divisor > VDI_GLES2_MAX_SCALE)
        return VDI_GLES2_ERR_ARG;
    if (r->released)
        return VDI_GLES2_ERR_RELEASED;
    if (r->coarse) {
        vdi_gles2_result res = vdi_gles2_set_scale(r->coarse, divisor);
        if (res != VDI_GLES2_OK)
            return res;
    }
    r->scale = divisor;
    return r->have_view ? vdi__ensure_target(r, r->vw, r->vh) : VDI_GLES2_OK;
}

vdi_gles2_result vdi_gles2_set_level(vdi_gles2 *r, uint32_t level)
{
    if (!r || level > 1 || (level && !r->coarse))
        return VDI_GLES2_ERR_ARG;
    if (r->released)
        return VDI_GLES2_ERR_RELEASED;
    if (level == r->level)
        return VDI_GLES2_OK;
    r->level = level;
    if (!r->have_view && !r->stale)
        return VDI_GLES2_OK;
    if (level)
        return vdi_gles2_set_view(r->coarse, r->view, r->proj, r->vx, r->vy, r->vw, r->vh);
    return r->stale ? vdi_gles2_set_view(r, r->view, r->proj, r->vx, r->vy, r->vw, r->vh)
                    : VDI_GLES2_OK;
}

vdi_gles2_result vdi_gles2_get_stats(const vdi_gles2 *r, vdi_gles2_stats *st)
{
    uint64_t vb, ib, tb = 0;
    if (!r || !st)
        return VDI_GLES2_ERR_ARG;
    *st = r->st;
    vb = boxes(r) * VDI__VERTICES_PER_BOX * r->stride;
    ib = r->index_cap * (r->idx32 ? 4u : 2u);
    if (r->walk)
        tb = (uint64_t)r->seg_w * r->slab_h * 4u + (uint64_t)r->slabs.tiles_x * r->slabs.tiles_y * 8u +
             (uint64_t)r->seg_w * r->seg_h * (4u + (r->grey ? 2u : 4u));
    st->supersegments = r->total;
    st->path = r->walk ? VDI_GLES2_PATH_WALK : VDI_GLES2_PATH_BOXES;
    st->tile = r->walk ? r->tile_opt : 1u;
    st->boxes = boxes(r);
    st->texture_bytes = tb;
    st->gpu_bytes = vb + ib + tb + (uint64_t)r->acc_w * r->acc_h * 8u;
    st->gpu_bytes_per_supersegment = r->total ? (double)(vb + ib + tb) / (double)r->total : 0.0;
    st->vertex_bytes = r->stride;
    st->index_bits = r->idx32 ? 32 : 16;
    st->half_float_target = r->acc_fbo && r->target_half;
    st->scale = r->scale;
    st->highp_fragment = r->highp;
    st->desktop_gl = r->desktop;
    st->level = r->level;
    if (r->coarse) {
        vdi_gles2_stats c;
        vdi_gles2_get_stats(r->coarse, &c);
        st->coarse_supersegments = c.supersegments;
        st->coarse_bytes = c.gpu_bytes;
        st->gpu_bytes += c.gpu_bytes;
        if (r->level) {   /* the frame drawn is the coarse level's */
            st->half_float_target = c.half_float_target;
            st->draw_calls = c.draw_calls;
            st->reordered = c.reordered;
            st->order_ms = c.order_ms;
            st->upload_ms = c.upload_ms;
            st->draw_ms = c.draw_ms;
        }
    }
    return VDI_GLES2_OK;
}

void vdi_gles2_release(vdi_gles2 *r, int context_lost)
{
    if (!r || r->released)
        return;
    vdi_gles2_release(r->coarse, context_lost);
    if (!context_lost)
        delete_gl(r);
    forget_gl(r);
    r->released = 1;
}

vdi_gles2_result vdi_gles2_restore(vdi_gles2 *r)
{
    vdi_gles2_result res;
    if (!r)
        return VDI_GLES2_ERR_ARG;
    if (!r->released)
        return VDI_GLES2_OK;
    if (r->coarse && (res = vdi_gles2_restore(r->coarse)) != VDI_GLES2_OK)
        return res;
    r->released = 0;
    if ((res = build_gl(r)) != VDI_GLES2_OK || (res = size_view(r)) != VDI_GLES2_OK) {
        delete_gl(r);
        forget_gl(r);
        r->released = 1;
        return res;
    }
    r->have_key = 0;
    if (r->have_view)
        return vdi_gles2_set_view(r, r->view, r->proj, r->vx, r->vy, r->vw, r->vh);
    return VDI_GLES2_OK;
}

void vdi_gles2_destroy(vdi_gles2 *r)
{
    if (!r)
        return;
    vdi_gles2_destroy(r->coarse);
    if (!r->released)
        delete_gl(r);
    free_cpu(r);
}
