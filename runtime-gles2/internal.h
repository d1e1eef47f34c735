/* internal.h — what the files of the GLES2 runtime share (private): the
 * renderer's struct and the functions one file calls in another.
 *
 *   runtime.c  lifecycle and public API (vdi_gles2.h); calls the others
 *   program.c  program building, the context probe
 *   boxes.c    the box path: geometry, order, program, draw
 *   walk.c     the walk path: textures, program, draw
 *   target.c   the offscreen target and its resolve pass */
#ifndef VDI_GLES2_INTERNAL_H
#define VDI_GLES2_INTERNAL_H

#include "vdi_gles2.h"
#include "gl.h"
#include "order.h"
#include "shaders.h"
#include "slabs.h"

#include <time.h>

enum { ATTR_PIX = 0, ATTR_DEPTH = 1, ATTR_COL = 2 };

typedef struct box_program {
    GLuint prog;
    GLint u_clip, u_eye, u_geye, u_k, u_grid, u_near, u_far;
    GLint u_vp, u_cx, u_cy, u_ex, u_ey;   /* box.frag's move onto the pixel's ray */
    GLint u_push;                         /* box.vert's push of the corners, pixels */
} box_program;

typedef struct walk_program {
    GLuint prog;
    GLint u_ndceye, u_eyeq, u_geye, u_tfar;
} walk_program;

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

    /* The coarse level (format/level.c) as a renderer of its own, drawn
     * in place of this one while level is 1; stale: this one's view is
     * to be applied when level returns to 0. */
    vdi_gles2 *coarse;
    uint32_t level;
    int stale;

    /* The walk path's depth index (built once, when first needed). */
    vdi__slabs slabs;
    int have_slabs;

    /* Capabilities of the context. */
    int desktop, idx32, half, half_linear, highp;
    uint32_t scale;                /* draw at 1 / scale of the viewport (set_scale) */
    int target_half;               /* the offscreen target is RGBA16F */
    GLint max_tex, max_viewport[2];
    GLint subpixel_bits;           /* GL_SUBPIXEL_BITS, clamped to 4..16 */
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
    GLfloat u_cx[4], u_cy[4], u_ex[3], u_ey[3];
    GLfloat u_ndceye[16], u_eyeq[16], u_tfar;

    vdi_gles2_stats st;
};

/* ---- what every file uses (beneath them all) --------------------------- */

static inline double vdi__now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* Drains the context's GL error flags; the worst as a result. */
static inline vdi_gles2_result vdi__gl_result(vdi_gles2 *r)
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
#define DEBUG_CHECK(r) vdi__gl_result(r)
#endif

/* program.c */
GLuint vdi__link(vdi_gles2 *r, vdi__shader_id vs_id, vdi__shader_id fs_id,
                 unsigned variant, int resolve);
vdi_gles2_result vdi__probe(vdi_gles2 *r);

/* boxes.c */
int vdi__make_box_program(vdi_gles2 *r, box_program *bp, vdi__shader_id fs,
                          unsigned variant);
vdi_gles2_result vdi__upload_geometry(vdi_gles2 *r);
vdi_gles2_result vdi__boxes_order(vdi_gles2 *r, const double k[4]);
void vdi__bind_box_program(vdi_gles2 *r, const box_program *bp);
void vdi__draw_boxes(vdi_gles2 *r);

/* walk.c */
int vdi__make_walk_program(vdi_gles2 *r, walk_program *wp, unsigned variant);
vdi_gles2_result vdi__walk_fits(vdi_gles2 *r, int *fits);
vdi_gles2_result vdi__upload_textures(vdi_gles2 *r);
void vdi__draw_walk(vdi_gles2 *r, const walk_program *wp);

/* target.c */
void vdi__delete_target(vdi_gles2 *r);
vdi_gles2_result vdi__ensure_target(vdi_gles2 *r, uint32_t vw, uint32_t vh);
void vdi__fullscreen(vdi_gles2 *r, GLuint prog, GLint tex_loc, GLuint tex);

#endif
