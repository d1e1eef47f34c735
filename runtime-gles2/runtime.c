/* runtime.c — the GLES2 runtime: load (codes -> device geometry and
 * textures), per-view uniforms and order, draw, statistics,
 * release/restore.
 *
 * The box path draws one box per supersegment on the pixel grid (order.h).
 * Per box: 8 vertices (its corners) of 12 bytes (RGBA layout) or 10
 * (grey): the cell and corner bits (2 x u16), the corner's depth code and
 * the other face's code (2 x u16; front and back are their min and max)
 * and the colour bytes (4 or 2 x u8). Without vertex texture fetch
 * (optional in ES 2.0) every corner must carry its box's data. The index
 * stream, rewritten per view in back-to-front order, has 12 indices for
 * the usual box (its silhouette hexagon).
 * The walk path draws one triangle over the viewport; each fragment walks
 * its ray through the lists' columns and reads the supersegments from
 * textures, with a depth index per tile (slabs.h): no geometry and no
 * order per view. */
#include "vdi_gles2.h"
#include "gl.h"
#include "order.h"
#include "shaders.h"
#include "slabs.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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

/* GL tokens of desktop GL used on a desktop context (OSMesa) only. */
#define VDI__GL_RGBA16F 0x881A
#define VDI__GL_HALF_FLOAT 0x140B

#define VDI__MAX_BLOCK_BOXES 8192u   /* 8192 boxes x 8 corners = 65536 */
#define VDI__STAGING_BOXES 16384u

#define VDI__DEFAULT_TILE 8u
#define VDI__MAX_TILE 64u
/* Texels per row of the walk's supersegment textures (a power of two, so
 * that the shader's texel addressing is exact). */
#define VDI__SEG_ROW 4096u
#define VDI__TEX_CHUNK_ROWS 64u

enum { ATTR_PIX = 0, ATTR_DEPTH = 1, ATTR_COL = 2 };

typedef struct box_program {
    GLuint prog;
    GLint u_clip, u_eye, u_geye, u_k, u_grid, u_near, u_far;
} box_program;

typedef struct walk_program {
    GLuint prog;
    GLint u_ndceye, u_eyeq, u_geye, u_tfar;
} walk_program;

/* The walk's texture units (walk.frag's samplers, set once per program). */
enum { UNIT_TILES = 0, UNIT_SLABS = 1, UNIT_SEGDEP = 2, UNIT_SEGCOL = 3 };

struct vdi_gles2 {
    vdi__gl gl;
    char *ignore;                 /* copy of options.ignore_extensions */
    int direct_opt;
    uint32_t block_opt;

    /* CPU side: the codes in row-major list order (vdi_image layout). */
    vdi_header h;
    uint32_t width, height;
    uint64_t lists;
    uint64_t *offsets;
    vdi_qsegment *qs;
    uint64_t total;
    int grey, gen_ortho;

    uint32_t maxlist;             /* the longest list */
    uint64_t nonempty;            /* lists with a supersegment */
    int path_opt;
    uint32_t tile_opt;

    /* The walk path's depth index (built once, when first needed). */
    vdi__slabs slabs;
    int have_slabs;

    /* Capabilities of the context. */
    int desktop, idx32, half, half_linear, highp;
    uint32_t scale;                /* draw at 1 / scale of the viewport (set_scale) */
    int target_half;               /* the offscreen target is RGBA16F */
    GLint max_tex, max_viewport[2];
    uint32_t stride, block_boxes;

    /* The path of this context: boxes (one per supersegment) or the walk. */
    int walk;
    uint32_t seg_w, seg_h;         /* walk: supersegment texture size */
    uint32_t slab_h;               /* walk: slab entry texture rows (of seg_w texels) */
    uint16_t zmin, zmax;           /* walk: the smallest front, largest back */
    uint32_t bbox[4];              /* walk: first column, row, last + 1 of the non-empty lists */
    vdi__shader_defs defs;         /* walk: tile side, loop bounds */

    /* GL objects. */
    int released;
    GLuint vbo, ibo, quad;
    GLuint tex_tiles, tex_slabs, tex_segdep, tex_segcol;   /* walk */
    box_program box[2], count[2];  /* [new camera orthographic] */
    walk_program walkp[2], walkcount[2];   /* [new camera orthographic] */
    GLuint resolve, countres;
    GLint resolve_tex, countres_tex;
    GLuint acc_tex, acc_fbo;       /* RGBA16F accumulation target */
    uint32_t acc_w, acc_h;

    /* Per view. */
    void *indices;
    uint64_t nindices, index_cap;   /* indices written / the arrays hold */
    vdi__run *runs;
    uint64_t nruns, max_runs;
    uint32_t *rows, *cols;
    vdi__order_key key;
    int have_key, have_view, new_ortho;
    double view[16], proj[16];
    int32_t vx, vy;
    uint32_t vw, vh;
    GLfloat u_clip[16], u_eye[16], u_geye[16], u_k[4], u_grid[4], u_near, u_far;
    GLfloat u_ndceye[16], u_eyeq[16], u_tfar;

    vdi_gles2_stats st;
};

/* ---- small helpers ------------------------------------------------------ */

/* The boxes drawn: one per supersegment on the box path, none on the walk. */
static uint64_t boxes(const vdi_gles2 *r)
{
    return r->walk ? 0u : r->total;
}

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static vdi_gles2_result gl_result(vdi_gles2 *r)
{
    GLenum e, first = GL_NO_ERROR;
    int guard = 0;
    /* Drain every flag (a context may hold several), keep the worst. */
    while ((e = r->gl.GetError()) != GL_NO_ERROR && guard++ < 16) {
        if (first == GL_NO_ERROR || e == GL_OUT_OF_MEMORY)
            first = e;
    }
    if (first == GL_NO_ERROR)
        return VDI_GLES2_OK;
    return first == GL_OUT_OF_MEMORY ? VDI_GLES2_ERR_GL_OUT_OF_MEMORY : VDI_GLES2_ERR_GL;
}

/* Debug builds check GL errors after every phase; release builds only
 * where GL_OUT_OF_MEMORY can come (buffer and texture allocation). */
#ifdef NDEBUG
#define DEBUG_CHECK(r) VDI_GLES2_OK
#else
#define DEBUG_CHECK(r) gl_result(r)
#endif

static void to_float16(const double *m, GLfloat *out)
{
    int i;
    for (i = 0; i < 16; i++)
        out[i] = (GLfloat)m[i];
}

static int ignored(const vdi_gles2 *r, const char *name)
{
    return vdi__has_token(r->ignore, name);
}

static int has_ext(const vdi_gles2 *r, const char *exts, const char *name)
{
    return vdi__has_token(exts, name) && !ignored(r, name);
}

/* ---- shaders ------------------------------------------------------------ */

static GLuint compile(vdi_gles2 *r, vdi__shader_id id, unsigned variant)
{
    const char *strs[VDI__SH_MAX_STRINGS];
    GLsizei n = (GLsizei)vdi__shader_strings(id, variant, &r->defs, strs);
    GLuint s = r->gl.CreateShader(vdi__shader_is_vertex(id) ? GL_VERTEX_SHADER
                                                             : GL_FRAGMENT_SHADER);
    GLint ok = 0;
    if (!s)
        return 0;
    r->gl.ShaderSource(s, n, strs, NULL);
    r->gl.CompileShader(s);
    r->gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        r->gl.DeleteShader(s);
        return 0;
    }
    return s;
}

static GLuint link(vdi_gles2 *r, vdi__shader_id vs_id, vdi__shader_id fs_id,
                   unsigned variant, int resolve)
{
    GLuint vs = compile(r, vs_id, variant), fs = compile(r, fs_id, variant), p = 0;
    GLint ok = 0;
    if (vs && fs && (p = r->gl.CreateProgram()) != 0) {
        r->gl.AttachShader(p, vs);
        r->gl.AttachShader(p, fs);
        if (resolve) {
            r->gl.BindAttribLocation(p, 0, "a_pos");
        } else {
            r->gl.BindAttribLocation(p, ATTR_PIX, "a_pix");
            r->gl.BindAttribLocation(p, ATTR_DEPTH, "a_depth");
            r->gl.BindAttribLocation(p, ATTR_COL, "a_col");
        }
        r->gl.LinkProgram(p);
        r->gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
        if (!ok) {
            r->gl.DeleteProgram(p);
            p = 0;
        }
    }
    if (vs)
        r->gl.DeleteShader(vs);
    if (fs)
        r->gl.DeleteShader(fs);
    return p;
}

static int make_box_program(vdi_gles2 *r, box_program *bp, vdi__shader_id fs,
                            unsigned variant)
{
    bp->prog = link(r, VDI__SH_BOX_VERT, fs, variant, 0);
    if (!bp->prog)
        return 0;
    bp->u_clip = r->gl.GetUniformLocation(bp->prog, "u_clip");
    bp->u_eye = r->gl.GetUniformLocation(bp->prog, "u_eye");
    bp->u_geye = r->gl.GetUniformLocation(bp->prog, "u_geye");
    bp->u_k = r->gl.GetUniformLocation(bp->prog, "u_k");
    bp->u_grid = r->gl.GetUniformLocation(bp->prog, "u_grid");
    bp->u_near = r->gl.GetUniformLocation(bp->prog, "u_near");
    bp->u_far = r->gl.GetUniformLocation(bp->prog, "u_far");
    return 1;
}

/* The walk program; what does not change per view is set once: the
 * samplers' units, the textures' sizes, the image and its depth range. */
static int make_walk_program(vdi_gles2 *r, walk_program *wp, unsigned variant)
{
    GLint loc;
    const vdi__slabs *sl = &r->slabs;
    wp->prog = link(r, VDI__SH_WALK_VERT, VDI__SH_WALK_FRAG, variant, 1);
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

/* ---- capabilities --------------------------------------------------------- */

static vdi_gles2_result probe(vdi_gles2 *r)
{
    const char *ver = (const char *)r->gl.GetString(GL_VERSION);
    const char *exts = (const char *)r->gl.GetString(GL_EXTENSIONS);
    GLint range[2] = { 0, 0 }, prec = 0;
    if (!ver)
        return VDI_GLES2_ERR_UNSUPPORTED;
    r->desktop = strncmp(ver, "OpenGL ES", 9) != 0;
    if (r->desktop) {
        /* GLSL ES 1.00 shaders on desktop GL need ES2 compatibility. */
        if (!vdi__has_token(exts, "GL_ARB_ES2_compatibility"))
            return VDI_GLES2_ERR_UNSUPPORTED;
        /* 32-bit indices are core desktop GL; the ES names still switch
         * the paths off so the fallbacks are testable there too. */
        r->idx32 = !ignored(r, "GL_OES_element_index_uint");
        r->half = atoi(ver) >= 3 && !ignored(r, "GL_OES_texture_half_float") &&
                  !ignored(r, "GL_EXT_color_buffer_half_float");
        r->half_linear = !ignored(r, "GL_OES_texture_half_float_linear");
    } else {
        r->idx32 = has_ext(r, exts, "GL_OES_element_index_uint");
        r->half = has_ext(r, exts, "GL_OES_texture_half_float") &&
                  has_ext(r, exts, "GL_EXT_color_buffer_half_float");
        r->half_linear = has_ext(r, exts, "GL_OES_texture_half_float_linear");
    }
    if (r->direct_opt)
        r->half = 0;
    r->gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &r->max_tex);
    r->gl.GetIntegerv(GL_MAX_VIEWPORT_DIMS, r->max_viewport);
    r->gl.GetShaderPrecisionFormat(GL_FRAGMENT_SHADER, GL_HIGH_FLOAT, range, &prec);
    r->highp = prec > 0;
    r->block_boxes = r->block_opt && r->block_opt < VDI__MAX_BLOCK_BOXES
                         ? r->block_opt : VDI__MAX_BLOCK_BOXES;
    (void)gl_result(r);   /* a desktop context may flag the ES-only query */
    return VDI_GLES2_OK;
}

/* ---- geometry -------------------------------------------------------------- */

/* Writes the 8 corners of every box of cells [p0, p1) (spec §5: list p is
 * pixel (p mod W, p div W); tile p likewise on the tile grid). */
static void write_vertices(const vdi_gles2 *r, uint64_t p0, uint64_t p1,
                           uint8_t *out)
{
    uint64_t p, i;
    unsigned c;
    for (p = p0; p < p1; p++) {
        uint16_t px = (uint16_t)(p % r->width), py = (uint16_t)(p / r->width);
        for (i = r->offsets[p]; i < r->offsets[p + 1]; i++) {
            const vdi_qsegment *q = &r->qs[i];
            for (c = 0; c < VDI__VERTICES_PER_BOX; c++) {
                uint16_t v[4];
                v[0] = (uint16_t)(px | ((c & 1u) << 15));
                v[1] = (uint16_t)(py | (((c >> 1) & 1u) << 15));
                v[2] = (c & 4u) ? q->back : q->front;
                v[3] = (c & 4u) ? q->front : q->back;
                memcpy(out, v, sizeof v);
                out[8] = q->r;   /* grey: L == r == g == b */
                out[9] = r->grey ? q->a : q->g;
                if (!r->grey) {
                    out[10] = q->b;
                    out[11] = q->a;
                }
                out += r->stride;
            }
        }
    }
}

static vdi_gles2_result upload_geometry(vdi_gles2 *r)
{
    uint64_t vbytes = r->total * VDI__VERTICES_PER_BOX * r->stride;
    uint64_t ibytes = r->index_cap * (r->idx32 ? 4u : 2u);
    uint64_t cap = VDI__STAGING_BOXES, p = 0, done = 0;
    uint8_t *staging;
    vdi_gles2_result res;
    /* The staging buffer must hold the boxes of the fullest list. */
    for (p = 0; p < r->lists; p++)
        if (r->offsets[p + 1] - r->offsets[p] > cap)
            cap = r->offsets[p + 1] - r->offsets[p];
    p = 0;
    if (vbytes > 0x7fffffffu || ibytes > 0x7fffffffu)
        return VDI_GLES2_ERR_LIMIT;   /* GLsizeiptr of a 32-bit device */
    staging = (uint8_t *)malloc((size_t)(cap * VDI__VERTICES_PER_BOX * r->stride) + 1);
    if (!staging)
        return VDI_GLES2_ERR_NOMEM;
    r->gl.GenBuffers(1, &r->vbo);
    r->gl.BindBuffer(GL_ARRAY_BUFFER, r->vbo);
    r->gl.BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(vbytes ? vbytes : 1), NULL, GL_STATIC_DRAW);
    if ((res = gl_result(r)) != VDI_GLES2_OK) {
        free(staging);
        return res;
    }
    while (p < r->lists) {
        uint64_t p1 = p, n = 0;
        while (p1 < r->lists && n + (r->offsets[p1 + 1] - r->offsets[p1]) <= cap) {
            n += r->offsets[p1 + 1] - r->offsets[p1];
            p1++;
        }
        write_vertices(r, p, p1, staging);
        if (n)
            r->gl.BufferSubData(GL_ARRAY_BUFFER,
                                (GLintptr)(done * VDI__VERTICES_PER_BOX * r->stride),
                                (GLsizeiptr)(n * VDI__VERTICES_PER_BOX * r->stride), staging);
        done += n;
        p = p1;
    }
    free(staging);
    /* The index buffer is allocated once; each view rewrites it in place
     * (a fresh glBufferData per frame is what is slow). */
    r->gl.GenBuffers(1, &r->ibo);
    r->gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->ibo);
    r->gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(ibytes ? ibytes : 1), NULL,
                     GL_DYNAMIC_DRAW);
    return gl_result(r);
}

/* ---- the accumulation target ----------------------------------------------- */

static void delete_target(vdi_gles2 *r)
{
    if (r->acc_fbo)
        r->gl.DeleteFramebuffers(1, &r->acc_fbo);
    if (r->acc_tex)
        r->gl.DeleteTextures(1, &r->acc_tex);
    r->acc_fbo = r->acc_tex = 0;
    r->acc_w = r->acc_h = 0;
    r->target_half = 0;
}

/* (Re)allocates the offscreen target when the viewport size or the draw
 * scale changes (never per frame): RGBA16F where it is renderable (and,
 * drawn at a scale, filterable: OES_texture_half_float_linear), else at a
 * scale RGBA8; at scale 1 without RGBA16F there is none (direct drawing).
 * Viewport w x h at scale s: ceil(w / s) x ceil(h / s), upsampled by the
 * resolve pass with GL_LINEAR (bilinear). Falls back to RGBA8, then to
 * direct drawing at scale 1, when a format is not renderable. */
static vdi_gles2_result ensure_target(vdi_gles2 *r, uint32_t vw, uint32_t vh)
{
    GLint prev = 0;
    GLenum status;
    vdi_gles2_result res;
    uint32_t w = (vw + r->scale - 1) / r->scale, h = (vh + r->scale - 1) / r->scale;
    int fhalf = r->half && (r->scale == 1 || r->half_linear);
    if (!fhalf && r->scale == 1) {
        delete_target(r);
        return VDI_GLES2_OK;
    }
    if (r->acc_tex && r->acc_w == w && r->acc_h == h && r->target_half == fhalf)
        return VDI_GLES2_OK;
    delete_target(r);
    if (w > (uint32_t)r->max_tex || h > (uint32_t)r->max_tex) {
        r->half = 0;
        r->scale = 1;
        return VDI_GLES2_OK;
    }
    r->gl.GetIntegerv(GL_FRAMEBUFFER_BINDING, &prev);
    r->gl.GenTextures(1, &r->acc_tex);
    r->gl.ActiveTexture(GL_TEXTURE0);
    r->gl.BindTexture(GL_TEXTURE_2D, r->acc_tex);
    r->gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER,
                        r->scale > 1 ? GL_LINEAR : GL_NEAREST);
    r->gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER,
                        r->scale > 1 ? GL_LINEAR : GL_NEAREST);
    r->gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    r->gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    if (!fhalf)
        r->gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, (GLsizei)w, (GLsizei)h, 0, GL_RGBA,
                         GL_UNSIGNED_BYTE, NULL);
    else if (r->desktop)
        r->gl.TexImage2D(GL_TEXTURE_2D, 0, VDI__GL_RGBA16F, (GLsizei)w, (GLsizei)h, 0,
                         GL_RGBA, VDI__GL_HALF_FLOAT, NULL);
    else
        r->gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, (GLsizei)w, (GLsizei)h, 0, GL_RGBA,
                         GL_HALF_FLOAT_OES, NULL);
    if ((res = gl_result(r)) != VDI_GLES2_OK) {
        delete_target(r);
        r->gl.BindFramebuffer(GL_FRAMEBUFFER, (GLuint)prev);
        if (res == VDI_GLES2_ERR_GL_OUT_OF_MEMORY)
            return res;
        if (fhalf)
            r->half = 0;
        else
            r->scale = 1;
        return ensure_target(r, vw, vh);
    }
    r->gl.GenFramebuffers(1, &r->acc_fbo);
    r->gl.BindFramebuffer(GL_FRAMEBUFFER, r->acc_fbo);
    r->gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D,
                               r->acc_tex, 0);
    status = r->gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    r->gl.BindFramebuffer(GL_FRAMEBUFFER, (GLuint)prev);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        delete_target(r);
        /* the tested fallbacks: RGBA8 at a scale, else direct drawing */
        if (fhalf)
            r->half = 0;
        else
            r->scale = 1;
        (void)gl_result(r);
        return ensure_target(r, vw, vh);
    }
    r->acc_w = w;
    r->acc_h = h;
    r->target_half = fhalf;
    return gl_result(r);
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
static vdi_gles2_result walk_fits(vdi_gles2 *r, int *fits)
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

static vdi_gles2_result choose_path(vdi_gles2 *r)
{
    int walk = 0, sized = r->index_cap != 0;
    vdi_gles2_result res;
    if (r->path_opt != VDI_GLES2_PATH_BOXES) {
        if ((res = walk_fits(r, &walk)) != VDI_GLES2_OK)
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
static vdi_gles2_result upload_textures(vdi_gles2 *r)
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
    if ((res = gl_result(r)) != VDI_GLES2_OK)
        goto done;
    put_texel(&w, NULL);
    for (p = 0; p < r->lists; p++) {
        uint64_t b = r->offsets[p], e = r->offsets[p + 1];
        lf[p] = 0;   /* an empty list: the shared sentinel */
        if (b == e)
            continue;
        lf[p] = (uint32_t)w.n;   /* < 2^24: walk_fits */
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
    res = gl_result(r);
done:
    free(lf);
    free(st);
    free(tt);
    free(w.dep);
    free(w.col);
    return res;
}

/* ---- creation ---------------------------------------------------------------- */

static vdi_gles2_result build_gl(vdi_gles2 *r)
{
    unsigned variant;
    vdi_gles2_result res;
    int i;
    if ((res = probe(r)) != VDI_GLES2_OK || (res = choose_path(r)) != VDI_GLES2_OK)
        return res;
    variant = (r->gen_ortho ? VDI__SH_GEN_ORTHO : 0u) | (r->grey ? VDI__SH_GREY : 0u);
    r->stride = r->walk ? 0u : (r->grey ? 10u : 12u);
    for (i = 0; !r->walk && i < 2; i++) {
        unsigned v = variant | (i ? VDI__SH_NEW_ORTHO : 0u);
        if (!make_box_program(r, &r->box[i], VDI__SH_BOX_FRAG, v) ||
            !make_box_program(r, &r->count[i], VDI__SH_COUNT_FRAG, v))
            return VDI_GLES2_ERR_SHADER;
    }
    /* the walk's texture sizes go into its programs' uniforms */
    for (i = 0; r->walk && i < 2; i++) {
        unsigned v = (variant & VDI__SH_GEN_ORTHO) | (i ? VDI__SH_NEW_ORTHO : 0u);
        if (!make_walk_program(r, &r->walkp[i], v) ||
            !make_walk_program(r, &r->walkcount[i], v | VDI__SH_COUNT_CELLS))
            return VDI_GLES2_ERR_SHADER;
    }
    r->resolve = link(r, VDI__SH_RESOLVE_VERT, VDI__SH_RESOLVE_FRAG, 0, 1);
    r->countres = link(r, VDI__SH_RESOLVE_VERT, VDI__SH_COUNTRES_FRAG, 0, 1);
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
    res = r->walk ? upload_textures(r) : upload_geometry(r);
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
    delete_target(r);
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
    if ((res = build_gl(r)) != VDI_GLES2_OK)
        return res;
    return size_view(r);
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
    double t0 = now_ms();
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
    r->st.load_ms = now_ms() - t0;
    *out = r;
    return VDI_GLES2_OK;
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
    double t0 = now_ms();
    if (!data || !out)
        return VDI_GLES2_ERR_ARG;
    *out = NULL;
    /* spec §13: every rule, structural and semantic, as the CPU backend
     * checks them (#16); one streaming pass (vdi.h) before the load's own */
    if (vdi_validate_memory(data, size, ropt, err) != VDI_OK ||
        vdi_reader_open(data, size, ropt, &rd, err) != VDI_OK)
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
    /* Pass 1: decode each present tile once; its codes go, tile-major, to
     * tmp and its list lengths to counts. Absent tiles are empty lists. */
    nt = vdi_reader_tile_count(rd);
    for (i = 0; i < nt; i++) {
        vdi_tile t;
        uint32_t x, y;
        if (vdi_reader_decode_tile(rd, i, &t, err) != VDI_OK)
            goto fail;
        if (t.info.x0 + t.info.w > h->width || t.info.y0 + t.info.h > h->height ||
            t.info.supersegments > total - cursor)
            goto fail;
        for (y = 0; y < t.info.h; y++)
            for (x = 0; x < t.info.w; x++)
                counts[(uint64_t)(t.info.y0 + y) * h->width + t.info.x0 + x] =
                    t.counts[(uint64_t)y * t.info.w + x];
        memcpy(tmp + cursor, t.qseg, sizeof *tmp * (size_t)t.info.supersegments);
        cursor += t.info.supersegments;
    }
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
    r->st.load_ms = now_ms() - t0;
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

/* Grows the index arrays (CPU and GPU) to hold `need` indices: only when
 * a view sees more than 3 faces of many boxes (the eye inside their slabs),
 * never per frame once grown. */
static vdi_gles2_result grow_indices(vdi_gles2 *r, uint64_t need)
{
    uint64_t cap = need + need / 4;
    size_t bytes;
    void *p;
    vdi_gles2_result res;
    if (cap > r->total * VDI__MAX_INDICES_PER_BOX)
        cap = r->total * VDI__MAX_INDICES_PER_BOX;
    bytes = (size_t)(cap * (r->idx32 ? 4u : 2u));
    if ((uint64_t)bytes != cap * (r->idx32 ? 4u : 2u) || bytes > 0x7fffffffu)
        return VDI_GLES2_ERR_LIMIT;
    p = realloc(r->indices, bytes ? bytes : 1);
    if (!p)
        return VDI_GLES2_ERR_NOMEM;
    r->indices = p;
    r->gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->ibo);
    r->gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)bytes, NULL, GL_DYNAMIC_DRAW);
    if ((res = gl_result(r)) != VDI_GLES2_OK)
        return res;
    r->index_cap = cap;
    return VDI_GLES2_OK;
}

static vdi_gles2_result write_order(vdi_gles2 *r)
{
    double t0 = now_ms(), t1;
    uint64_t need;
    vdi_gles2_result res;
    vdi__order_axis((int32_t)r->height, r->key.r0, r->key.reverse, r->rows);
    vdi__order_axis((int32_t)r->width, r->key.c0, r->key.reverse, r->cols);
    for (;;) {
        need = vdi__order_write(r->width, r->height, r->offsets, r->qs, r->rows, r->cols,
                                &r->key, r->idx32 ? NULL : (uint16_t *)r->indices,
                                r->idx32 ? (uint32_t *)r->indices : NULL, r->index_cap,
                                r->block_boxes, r->runs, &r->nruns);
        if (need <= r->index_cap)
            break;
        if ((res = grow_indices(r, need)) != VDI_GLES2_OK) {
            r->nindices = 0;
            r->nruns = 0;
            return res;
        }
    }
    r->nindices = need;
    t1 = now_ms();
    if (r->nindices) {
        r->gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->ibo);
        r->gl.BufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0,
                            (GLsizeiptr)(r->nindices * (r->idx32 ? 4u : 2u)), r->indices);
    }
    r->st.order_ms = t1 - t0;
    r->st.upload_ms = now_ms() - t1;
    return DEBUG_CHECK(r);
}

vdi_gles2_result vdi_gles2_set_view(vdi_gles2 *r, const double view[16],
                                    const double proj[16], int32_t x, int32_t y,
                                    uint32_t width, uint32_t height)
{
    double qeye[16], qworld[16], m[16], pv[16], pz[16], k[4], e[4], c[4], zn, zf, zc;
    vdi__order_key key;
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
    ortho = proj[3] == 0.0 && proj[7] == 0.0 && proj[11] == 0.0 && proj[15] == 1.0;
    memcpy(r->view, view, sizeof r->view);
    memcpy(r->proj, proj, sizeof r->proj);
    r->vx = x;
    r->vy = y;
    r->vw = width;
    r->vh = height;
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
    if ((res = ensure_target(r, width, height)) != VDI_GLES2_OK)
        return res;
    if (r->walk) {
        r->st.reordered = 0;
        r->st.order_ms = 0.0;
        r->st.upload_ms = 0.0;
        return VDI_GLES2_OK;   /* no order: each ray composites its own */
    }
    vdi__order_plan(k, r->gen_ortho, r->width, r->height, r->h.depth_near,
                    (r->h.depth_far - r->h.depth_near) / 65535.0, &key);
    /* Only the work the view change needs: the order depends on the eye's
     * cell, its side of the generating eye plane and its depth code. */
    if (r->have_key && key.r0 == r->key.r0 && key.c0 == r->key.c0 &&
        key.reverse == r->key.reverse && key.t == r->key.t) {
        r->st.reordered = 0;
        r->st.order_ms = 0.0;
        r->st.upload_ms = 0.0;
        return VDI_GLES2_OK;
    }
    r->key = key;
    r->have_key = 1;
    r->st.reordered = 1;
    return write_order(r);
}

static void bind_box_program(vdi_gles2 *r, const box_program *bp)
{
    r->gl.UseProgram(bp->prog);
    r->gl.UniformMatrix4fv(bp->u_clip, 1, GL_FALSE, r->u_clip);
    r->gl.UniformMatrix4fv(bp->u_eye, 1, GL_FALSE, r->u_eye);
    r->gl.UniformMatrix4fv(bp->u_geye, 1, GL_FALSE, r->u_geye);
    r->gl.Uniform4f(bp->u_k, r->u_k[0], r->u_k[1], r->u_k[2], r->u_k[3]);
    r->gl.Uniform4f(bp->u_grid, r->u_grid[0], r->u_grid[1], r->u_grid[2], r->u_grid[3]);
    if (bp->u_near >= 0)
        r->gl.Uniform1f(bp->u_near, r->u_near);
    if (bp->u_far >= 0)
        r->gl.Uniform1f(bp->u_far, r->u_far);
}

/* The walk: one triangle over the viewport with the walk program wp. */
static void draw_walk(vdi_gles2 *r, const walk_program *wp)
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

static void attrib_pointers(vdi_gles2 *r, uint64_t first_box)
{
    uintptr_t base = (uintptr_t)(first_box * VDI__VERTICES_PER_BOX * r->stride);
    GLsizei s = (GLsizei)r->stride;
    r->gl.VertexAttribPointer(ATTR_PIX, 2, GL_UNSIGNED_SHORT, GL_FALSE, s, (const void *)base);
    r->gl.VertexAttribPointer(ATTR_DEPTH, 2, GL_UNSIGNED_SHORT, GL_FALSE, s,
                              (const void *)(base + 4));
    r->gl.VertexAttribPointer(ATTR_COL, r->grey ? 2 : 4, GL_UNSIGNED_BYTE, GL_TRUE, s,
                              (const void *)(base + 8));
}

/* The boxes with the bound program, in the current order. */
static void draw_boxes(vdi_gles2 *r)
{
    r->gl.BindBuffer(GL_ARRAY_BUFFER, r->vbo);
    r->gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->ibo);
    r->gl.EnableVertexAttribArray(ATTR_PIX);
    r->gl.EnableVertexAttribArray(ATTR_DEPTH);
    r->gl.EnableVertexAttribArray(ATTR_COL);
    r->st.draw_calls = 0;
    if (r->nindices == 0) {
        /* nothing */
    } else if (r->idx32) {
        attrib_pointers(r, 0);
        r->gl.DrawElements(GL_TRIANGLES, (GLsizei)r->nindices, GL_UNSIGNED_INT, 0);
        r->st.draw_calls = 1;
    } else {
        uint64_t i;
        for (i = 0; i < r->nruns; i++) {
            const vdi__run *run = &r->runs[i];
            attrib_pointers(r, (uint64_t)run->block * r->block_boxes);
            r->gl.DrawElements(GL_TRIANGLES, (GLsizei)run->count, GL_UNSIGNED_SHORT,
                               (const void *)(uintptr_t)(run->first * 2u));
        }
        r->st.draw_calls = (uint32_t)r->nruns;
    }
    r->gl.DisableVertexAttribArray(ATTR_PIX);
    r->gl.DisableVertexAttribArray(ATTR_DEPTH);
    r->gl.DisableVertexAttribArray(ATTR_COL);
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

static void fullscreen(vdi_gles2 *r, GLuint prog, GLint tex_loc, GLuint tex)
{
    r->gl.UseProgram(prog);
    r->gl.ActiveTexture(GL_TEXTURE0);
    r->gl.BindTexture(GL_TEXTURE_2D, tex);
    r->gl.Uniform1i(tex_loc, 0);
    r->gl.BindBuffer(GL_ARRAY_BUFFER, r->quad);
    r->gl.EnableVertexAttribArray(0);
    r->gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, 0);
    r->gl.DrawArrays(GL_TRIANGLES, 0, 3);
    r->gl.DisableVertexAttribArray(0);
}

vdi_gles2_result vdi_gles2_draw(vdi_gles2 *r)
{
    GLint prev = 0;
    double t0 = now_ms();
    vdi_gles2_result res;
    if (!r)
        return VDI_GLES2_ERR_ARG;
    if (r->released)
        return VDI_GLES2_ERR_RELEASED;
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
        draw_walk(r, &r->walkp[r->new_ortho]);
    } else {
        bind_box_program(r, &r->box[r->new_ortho]);
        draw_boxes(r);
    }
    if (r->acc_fbo) {
        uint32_t calls = r->st.draw_calls;
        r->gl.BindFramebuffer(GL_FRAMEBUFFER, (GLuint)prev);
        r->gl.Viewport(r->vx, r->vy, (GLsizei)r->vw, (GLsizei)r->vh);
        fullscreen(r, r->resolve, r->resolve_tex, r->acc_tex);
        r->st.draw_calls = calls + 1;
    }
    r->st.draw_ms = now_ms() - t0;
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
        draw_walk(r, &r->walkcount[r->new_ortho]);
    } else {
        bind_box_program(r, &r->count[r->new_ortho]);
        draw_boxes(r);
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
    fullscreen(r, r->countres, r->countres_tex, r->acc_tex);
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
    res = gl_result(r);
    return res;
}

vdi_gles2_result vdi_gles2_set_scale(vdi_gles2 *r, uint32_t divisor)
{
    if (!r || divisor < 1 || divisor > VDI_GLES2_MAX_SCALE)
        return VDI_GLES2_ERR_ARG;
    if (r->released)
        return VDI_GLES2_ERR_RELEASED;
    r->scale = divisor;
    return r->have_view ? ensure_target(r, r->vw, r->vh) : VDI_GLES2_OK;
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
    return VDI_GLES2_OK;
}

void vdi_gles2_release(vdi_gles2 *r, int context_lost)
{
    if (!r || r->released)
        return;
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
    if (!r->released)
        delete_gl(r);
    free_cpu(r);
}
