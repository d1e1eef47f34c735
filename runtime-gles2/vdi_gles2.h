/* vdi_gles2.h — the OpenGL ES 2.0 runtime of Volumetric Depth Images.
 *
 * It draws a VDI (Frey, Sadlo, Ertl 2013) for any new camera on the
 * weakest ES 2.0 device: every supersegment is a frustum of its pixel's
 * pyramid (an axis-aligned box in the generating camera's clip space),
 * rasterised through its back faces; the fragment shader intersects the new
 * view ray with the box exactly (a slab test in box-local coordinates) and
 * composites kappa = 1 - (1 - alpha)^(l / mu) (paper Eq. 6, Alg. 2) back to
 * front. The back-to-front order of the lists is found per view in O(L)
 * with no comparison sort (a sweep over the generating pixel grid from the
 * projection of the new eye, see order.c). Where the fragment shader has
 * highp floats, the default (options.path) is the walk instead: one
 * triangle over the viewport, whose fragments each walk their view ray
 * through the generating pixel columns (the lists' frustums) front to back,
 * reading the supersegments from textures through a depth index per tile
 * of lists, with the same exact intersection and correction and no
 * geometry or order per view.
 *
 * How to use it (the caller owns the context and the framebuffer)
 *   1. Make a GLES2 context current (or desktop GL with
 *      GL_ARB_ES2_compatibility, e.g. OSMesa).
 *   2. vdi_gles2_create() from a decoded vdi_image, or
 *      vdi_gles2_create_from_memory() from .vdi file bytes (decoded tile by
 *      tile straight into GPU buffers; the float form is never built).
 *   3. Per frame: vdi_gles2_set_view(), bind and clear your framebuffer,
 *      vdi_gles2_draw(). The image is premultiplied RGBA composited over
 *      what the framebuffer holds (blend ONE, ONE_MINUS_SRC_ALPHA).
 *   4. vdi_gles2_get_stats() for timings, bytes and the paths chosen.
 *   5. Context lost: vdi_gles2_release(r, 1) (no GL call is made), recreate
 *      the context, vdi_gles2_restore(r): every GPU object is rebuilt from
 *      the CPU-side copy of the codes, and the context probed again. On
 *      WebGL, enable the extensions that GL_EXTENSIONS lists again first:
 *      a restored WebGL context has none enabled, and the runtime takes
 *      that list as what it may use (samples/web/web.c).
 *   6. vdi_gles2_destroy() with the context current (or after release).
 *
 * What it does not do: create contexts or windows, read PNGs, print, exit,
 * or abort. Errors come back as vdi_gles2_result; GL errors are checked
 * after each GL phase in debug builds (and always for GL_OUT_OF_MEMORY at
 * load).
 *
 * GL entry points come from options.get_proc_address when set (one function
 * table per renderer, so EGL's and OSMesa's copies of Mesa can live in one
 * process), otherwise from the linked <GLES2/gl2.h> symbols.
 *
 * Extensions are matched as exact tokens of GL_EXTENSIONS and are all
 * optional: OES_element_index_uint (one draw call instead of 16-bit
 * batches), OES_texture_half_float + EXT_color_buffer_half_float (an
 * RGBA16F accumulation target instead of drawing into the caller's RGBA8).
 * options.ignore_extensions removes names from what the context reports,
 * which is how the tests exercise every fallback.
 */
#ifndef VDI_GLES2_H
#define VDI_GLES2_H

#include <stddef.h>
#include <stdint.h>
#include "vdi.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum vdi_gles2_result {
    VDI_GLES2_OK = 0,
    VDI_GLES2_ERR_ARG,             /* a caller passed an invalid argument */
    VDI_GLES2_ERR_NOMEM,           /* a CPU-side allocation failed */
    VDI_GLES2_ERR_GL_OUT_OF_MEMORY,/* the GL reported GL_OUT_OF_MEMORY */
    VDI_GLES2_ERR_GL,              /* another GL error (debug builds) */
    VDI_GLES2_ERR_UNSUPPORTED,     /* the context lacks a required feature */
    VDI_GLES2_ERR_SHADER,          /* a shader failed to compile or link */
    VDI_GLES2_ERR_LIMIT,           /* the VDI exceeds a device or API limit */
    VDI_GLES2_ERR_FORMAT,          /* the .vdi bytes were rejected (see vdi_error) */
    VDI_GLES2_ERR_RELEASED,        /* GPU objects released: call vdi_gles2_restore */
    VDI_GLES2_RESULT_COUNT
} vdi_gles2_result;

/* A string for every code; "unknown result code" for anything else. */
const char *vdi_gles2_result_string(vdi_gles2_result r);

typedef void (*vdi_gles2_proc)(void);
typedef vdi_gles2_proc (*vdi_gles2_get_proc_fn)(void *user, const char *name);

typedef struct vdi_gles2_options {
    /* Resolves GL entry points by name (eglGetProcAddress,
     * OSMesaGetProcAddress, ...). Default NULL: the linked gl2.h symbols. */
    vdi_gles2_get_proc_fn get_proc_address;
    void *get_proc_user;            /* passed to get_proc_address */
    /* Space-separated extension names to treat as absent, e.g.
     * "GL_OES_element_index_uint GL_EXT_color_buffer_half_float".
     * Default NULL: none. The string is copied. */
    const char *ignore_extensions;
    /* 1: always draw straight into the caller's framebuffer, even when a
     * half-float accumulation target is available. Default 0: use it. */
    int direct;
    /* Upper bound on the boxes of one 16-bit batch (rounded down to what
     * 16-bit indices can address, 8192). Default 0: 8192. Tests use small
     * values to exercise batching on small VDIs. */
    uint32_t batch_boxes;
    /* How the VDI is drawn (docs/runtime-gles2.md):
     *   VDI_GLES2_PATH_AUTO (0, default): the walk where it can run, else
     *     the boxes;
     *   VDI_GLES2_PATH_BOXES: one frustum per supersegment (the paper's
     *     method; runs on every ES 2.0 device, mediump included);
     *   VDI_GLES2_PATH_WALK: one triangle over the viewport; each fragment
     *     walks its ray through the generating pixel columns, skipping
     *     tiles of lists that are empty or that the ray passes in front of
     *     or behind, and composites the supersegments from textures (a
     *     depth index per tile finds where to start reading a column),
     *     with the same exact intersection and correction; needs highp
     *     fragment floats, lists of at most 65535, W + H <= 65536 and
     *     textures within GL_MAX_TEXTURE_SIZE (VDI_GLES2_ERR_UNSUPPORTED
     *     otherwise). */
    int path;
    /* Lists per tile side of the walk's depth index (1..64). Default 0: 8. */
    uint32_t tile;
    /* Tests: 4..16 makes the box path snap its corners to 1 / 2^snap_bits
     * pixel in the vertex shader, as a rasterizer with that many sub-pixel
     * bits does (ES 2.0 allows 4, SwiftShader has 4, Mesa 8), and treat
     * GL_SUBPIXEL_BITS as that (needs highp fragment floats). Default 0:
     * the context's own rasterizer. */
    uint32_t snap_bits;
    /* 1: also build the coarse level at create (vdi_level_build of
     * vdi.h: half the resolution, each 2 x 2 block of lists merged by
     * depth) and upload it, for vdi_gles2_set_level (lidc2 at 512^2:
     * +43 % GPU bytes, +0.5 s load). Default 0: none. */
    int coarse_level;
} vdi_gles2_options;

enum {
    VDI_GLES2_PATH_AUTO = 0,
    VDI_GLES2_PATH_BOXES = 1,
    VDI_GLES2_PATH_WALK = 2
};

typedef struct vdi_gles2 vdi_gles2;

/* Creates the renderer for the current context from a decoded image. The
 * quantized codes (img->qseg) are used when present, else the float form is
 * quantized by the spec's formulas (spec §6, §7). The image is not kept.
 * An image that breaks a rule of the spec (vdi_validate) is refused with
 * VDI_GLES2_ERR_FORMAT: the runtime draws only what the CPU backend draws. */
vdi_gles2_result vdi_gles2_create(const vdi_image *img,
                                  const vdi_gles2_options *opt,
                                  vdi_gles2 **out);

/* Creates the renderer from .vdi file bytes, decoding tile by tile into
 * the CPU-side code store and the GPU buffers. `data` is not kept. Every
 * rule of the spec is checked in the pass that decodes each tile once
 * (vdi_validate_decode; nothing reaches GL before the verdict): lidc2 at
 * 512 x 512 loads in 62.0 ms, 71.1 ms when a validation pass of its own
 * inflated every tile first (least of 6, llvmpipe, 2 shared cores); on
 * VDI_GLES2_ERR_FORMAT, err (optional) holds the rule and the detail. */
vdi_gles2_result vdi_gles2_create_from_memory(const void *data, size_t size,
                                              const vdi_read_options *ropt,
                                              const vdi_gles2_options *opt,
                                              vdi_gles2 **out, vdi_error *err);

/* The new camera: world->eye view and eye->clip projection (column-major,
 * as in vdi.h; perspective when proj's last row is (0,0,-1,0), else
 * orthographic), and the viewport in framebuffer pixels. Cheap when only
 * the matrices change; the list order is rebuilt only when the view moved
 * across a cell or a depth code of the order (see stats.reordered). */
vdi_gles2_result vdi_gles2_set_view(vdi_gles2 *r, const double view[16],
                                    const double proj[16], int32_t x,
                                    int32_t y, uint32_t width,
                                    uint32_t height);

/* Draws into the framebuffer bound now, over its contents. Changes GL
 * state (blend, cull, program, buffers, viewport, active texture unit 0);
 * restores the framebuffer binding. No allocation. */
vdi_gles2_result vdi_gles2_draw(vdi_gles2 *r);

/* Draws at 1 / divisor of the viewport's width and height (rounded up)
 * into an offscreen target and upsamples it bilinearly (GL_LINEAR) over the
 * framebuffer: divisor^2 fewer fragments, for a coarser level during
 * interaction (the error it costs: docs/runtime-gles2.md). divisor 1 (the
 * default) draws at full size; at most VDI_GLES2_MAX_SCALE. The target is
 * RGBA16F where it is renderable and filterable
 * (OES_texture_half_float_linear), else RGBA8. Changing the divisor
 * reallocates the target: call it when interaction starts and stops, not
 * per frame. stats.scale is the divisor in effect (1 where no target could
 * be made). */
#define VDI_GLES2_MAX_SCALE 8u
vdi_gles2_result vdi_gles2_set_scale(vdi_gles2 *r, uint32_t divisor);

/* Which level vdi_gles2_draw draws: 0 (the default) the VDI, 1 its
 * coarse level (needs options.coarse_level, else VDI_GLES2_ERR_ARG): a
 * VDI of half the resolution whose lists merge each 2 x 2 block of lists
 * (format/level.c), drawn at the viewport's size with the same exact
 * intersection and correction; fewer columns per ray and fewer lists.
 * Measured (docs/runtime-gles2.md): in place of set_scale(2) it is slower
 * and 0.7-2.8 dB worse at 5-10 degrees; with set_scale(2) it lies on
 * set_scale's own curve (within -0.8..+0.5 dB of set_scale(3) at about
 * its speed). While level 1 is drawn, set_view
 * updates only the coarse level; returning to 0 applies the last view to
 * the VDI. set_scale applies to both levels. */
vdi_gles2_result vdi_gles2_set_level(vdi_gles2 *r, uint32_t level);

/* Draws the current view with a counting shader into an internal target
 * and reads it back: fragments produced and pixels (of the drawn size, see
 * vdi_gles2_set_scale) with at least one fragment. On the walk path a
 * "fragment" is a column that a ray reads supersegments from (a pixel's
 * count is the number of such columns; at most 2048). For statistics only
 * (slow: a readback). Needs the half-float target
 * (VDI_GLES2_ERR_UNSUPPORTED otherwise). */
vdi_gles2_result vdi_gles2_count_fragments(vdi_gles2 *r, uint64_t *fragments,
                                           uint64_t *covered_pixels);

typedef struct vdi_gles2_stats {
    uint64_t supersegments;     /* of the VDI */
    int path;                   /* VDI_GLES2_PATH_BOXES or _WALK, as chosen */
    uint32_t tile;              /* lists per tile side (walk), else 1 */
    uint64_t boxes;             /* drawn: supersegments (box path), 0 (walk) */
    uint64_t gpu_bytes;         /* vertex + index + texture + target bytes */
    double gpu_bytes_per_supersegment; /* the same less the target, / supersegments */
    uint64_t texture_bytes;     /* the walk's index and supersegment textures */
    uint32_t vertex_bytes;      /* per vertex (8 vertices per box) */
    int index_bits;             /* 16 or 32 */
    int half_float_target;      /* 1: RGBA16F accumulation, 0: direct or RGBA8 */
    uint32_t scale;             /* vdi_gles2_set_scale's divisor in effect */
    int highp_fragment;         /* GL_FRAGMENT_PRECISION_HIGH in the FS */
    int desktop_gl;             /* 1: desktop GL with ES2 compatibility */
    uint32_t draw_calls;        /* of the last draw (16-bit batches) */
    int reordered;              /* 1 if the last set_view rebuilt the order */
    double load_ms;             /* create: decode, geometry, upload */
    double order_ms;            /* last set_view: order + index writing */
    double upload_ms;           /* last set_view: index buffer upload */
    double draw_ms;             /* last draw: CPU time to submit (no glFinish) */
    uint32_t level;             /* vdi_gles2_set_level's level in effect; the
                                   per-view and per-draw fields above are
                                   that level's */
    uint64_t coarse_supersegments; /* of the coarse level, 0 without */
    uint64_t coarse_bytes;      /* its GPU bytes (in gpu_bytes too) */
    double coarse_ms;           /* create: building and uploading it (in load_ms) */
} vdi_gles2_stats;

vdi_gles2_result vdi_gles2_get_stats(const vdi_gles2 *r, vdi_gles2_stats *st);

/* Forgets or deletes every GL object. context_lost = 1: the context is
 * gone, make no GL call; 0: delete them on the current context. Afterwards
 * draw returns VDI_GLES2_ERR_RELEASED until restore. */
void vdi_gles2_release(vdi_gles2 *r, int context_lost);

/* Rebuilds every GL object on the current context from CPU-side data and
 * re-applies the last view. */
vdi_gles2_result vdi_gles2_restore(vdi_gles2 *r);

/* Deletes the GL objects (unless released) and frees the renderer. */
void vdi_gles2_destroy(vdi_gles2 *r);

#ifdef __cplusplus
}
#endif
#endif /* VDI_GLES2_H */
