/* vdi_encoder.h — making VDIs: volumes, transfer functions, a streaming
 * segmenter that any raycaster can feed, and a CPU raycaster that produces
 * the ground-truth image and the VDI of one view in one pass.
 *
 * How to use it
 *   1. Load a volume:  vdi_volume_load("phantom:shepp-logan:128", NULL, &vol, &err)
 *      (NRRD .nrrd/.nhdr, NIfTI-1/-2 .nii/.nii.gz/.hdr,
 *      "raw:PATH:WxHxD:TYPE[:SX,SY,SZ]", "phantom:shepp-logan[:N]",
 *      "phantom:marschner-lobb[:N]"). A file's axis-aligned orientation is
 *      applied (the data reordered so that index axis k runs along +world
 *      axis k of the file's space); an oblique one is refused.
 *   2. A transfer function: vdi_tf_preset_for("ct-bone", vol, &tf) (the HU
 *      form where vol->hu) or vdi_tf_load(path, ...).
 *   3. A camera: vdi_volume_bounds(vol, bmin, bmax), then vdi_camera_orbit()
 *      of format/vdi.h fills a vdi_header (set width/height there).
 *   4. vdi_raycast(vol, &tf, &header, &opt, &out, &err): out.rgba is the
 *      plain image (premultiplied float RGBA, row 0 at the top), out.vdi the
 *      VDI (float form) when opt.want_vdi.
 *
 * Conventions (binding on the runtimes; see ../shared/CLI.md)
 *   - World space: voxel index x spacing, centred on the centre of the box
 *     of voxel centres, so the volume spans [-(n-1)s/2, +(n-1)s/2] per axis.
 *   - The ray of pixel (x, y), y = 0 at the top: NDC (-1 + (2x+1)/W,
 *     1 - (2y+1)/H) unprojected through inverse(proj view) at NDC z = -1 and
 *     +1 (vdi_pixel_ray() of vdi.h). Samples sit at t = k * step from the
 *     near-plane point, k integer, so skipping empty space never moves a
 *     sample.
 *   - Depths in the VDI are planar eye depths d = -z_eye of the generating
 *     camera, in world units (spec §6). A sample at t covers [t, t + step];
 *     a supersegment spans d(t_first) .. d(t_last + step). Its length mu
 *     (Eq. 6) is (back - front) / cos(theta) with cos(theta) the cosine
 *     between the pixel-centre ray and the view axis (1 for ortho); it is
 *     not stored, the runtimes recompute it.
 *   - Opacity unit: a transfer function's opacity is the opacity of a slab
 *     ONE VOXEL thick, the voxel being the smallest spacing of the volume
 *     (so presets behave alike on volumes of any physical size): extinction
 *     kappa(x) = -log(1 - a(x)) per voxel length. A slab of length s (world
 *     units) at one value has alpha = 1 - (1 - a)^(s / voxel) (Eq. 2).
 *   - Sampling (opt.sampling; measured in spec/rationale.md, "Sampling").
 *     The TF is evaluated exactly, piecewise linear between its points (no
 *     table limits a feature's width; the midpoint rule's table below errs
 *     by a stated bound). Samples lie at t_k = k step; step k stands for
 *     t_k - step/2 .. t_k + step/2 and is one (colour, alpha) over length
 *     step. By default (VDI_SAMPLING_PREINTEGRATED) the rule looks at the
 *     values at t_(k-1), t_k, t_(k+1): where both neighbours lie in the TF
 *     piece of t_k or the pieces next to it, the midpoint rule: colour
 *     c(x_k), alpha = 1 - (1 - a(x_k))^(step/voxel) (Eq. 2), from a table of
 *     4,096 cells (colour exact, alpha within 1e-4; a cell holding one
 *     control point in two linear sides, cells holding more or of larger
 *     error evaluated exactly); where a neighbour lies
 *     beyond (the data jump over a piece, which the midpoint can miss), the
 *     TF is pre-integrated (Engel, Kraus, Ertl 2001) along the scalar taken
 *     linear over each half of the step, between the trilinear values at
 *     t_k - step/2, t_k and t_k + step/2: alpha = 1 - exp(-(len/voxel)
 *     int kappa dx / dx), colour the kappa-weighted mean of c (the
 *     attenuation inside a half left out), the halves composited front to
 *     back. A half reaching a piece of constant opacity 1 is opaque.
 *     VDI_SAMPLING_POINT: the midpoint rule at every step (the comparison of
 *     the study). Either way the segmenter and the image see the same
 *     (colour, alpha) over the same length, so Eq. 5 and the runtimes'
 *     opacity correction 1 - (1 - alpha)^(l / mu) stay exact.
 *   - Compositing is front to back, premultiplied, in float:
 *     C += (1 - A) alpha_i c_i, A += (1 - A) alpha_i; early ray termination
 *     at A >= opt.ert (default 0.999) ends the image ray and the VDI list
 *     together, so they agree.
 *
 * The segmenter (paper Alg. 1, Eq. 5)
 *   Fed samples front to back. A sample with alpha == 0 is empty space: it
 *   closes the open supersegment. A non-empty sample joins the open
 *   supersegment when, for the running supersegment colour c_S (its
 *   premultiplied colour over its opacity, Alg. 1 line 9) and its
 *   length-corrected opacity alpha_hat_S = 1 - (1 - A_S)^(l_ref / L_S)
 *   (Eq. 5/6: the opacity the supersegment would have over one reference
 *   length l_ref; L_S its length along the ray),
 *       max(|r - r_S|, |g - g_S|, |b - b_S|, |alpha_hat - alpha_hat_S|) < gamma
 *   with alpha_hat the sample's opacity corrected to l_ref likewise
 *   (l_ref = the first sample's length; the raycaster's step). The compare
 *   is strict, so gamma = 0 never merges. Otherwise the supersegment closes
 *   and the sample opens a new one. Stored colour is non-premultiplied,
 *   opacity a = 1 - prod(1 - alpha_i). Compositing the supersegments of a
 *   list front to back reproduces the ray's colour to float rounding
 *   (divisibility, Eq. 4).
 *
 * The cap K (max_per_list) and its strategies
 *   VDI_CAP_RESEGMENT (default): re-segment the ray with the smallest
 *     larger gamma (bisection to 2^-12) that fits K; MERGE finishes when
 *     even gamma just above 1 does not (more than K runs between gaps).
 *   VDI_CAP_MERGE: while a list has more than K supersegments, merge the
 *     neighbouring pair with the smallest Eq. 5 distance (pairs separated by
 *     empty space cost 1 extra, so gaps close last).
 *   VDI_CAP_SMEAR: the paper's behaviour, the K-th supersegment swallows the
 *     rest of the ray. For comparison only.
 *   Merging composites, so all three are exact at the generating view; they
 *   differ at other views. Measured (tests/encoder/measure_encoder, 256^2,
 *   PSNR at 10 and 45 degrees of the CPU reference renderer against the
 *   raycast of that view; headsq, lidc2, Shepp-Logan): at equal K, MERGE and
 *   RESEGMENT are within 0.4 dB, RESEGMENT using 1-19% fewer supersegments;
 *   at equal count RESEGMENT is 0.4-0.6 dB better at 45 degrees (within
 *   0.2 dB at 10). SMEAR is up to 7 dB worse on CT (headsq, K = 2: 25.4 /
 *   21.4 dB against 32.3 / 27.2 dB for RESEGMENT).
 *
 * Budget mode (budget > 0: about `budget` supersegments per non-empty list)
 *   VDI_BUDGET_GLOBAL (default): one gamma for the whole image, found by
 *     bisection on a 1/16 subset of the rays (every 4th pixel of every
 *     4th row), then used for all rays. The cap, if any, still applies.
 *   VDI_BUDGET_PER_RAY: every ray bisects its own gamma so that its list has
 *     at most round(budget) supersegments (the scenery approach); the mean
 *     comes out below the budget.
 *   Measured as above at about equal size: GLOBAL is 0.8-1.4 dB better at
 *   45 degrees on headsq and Shepp-Logan, equal (within 0.1 dB) on lidc2.
 *   A target file size is not offered: bytes follow the count (about 4-7
 *   bytes per supersegment after compression), so scale the budget.
 *
 * Empty-space skipping: the volume is cut into blocks of opt.block^3 cells
 *   (default 8, rounded up to a power of two); a block whose voxel range
 *   (with a one-voxel apron and 2^-20 of slack) lies in one interval of
 *   zero opacity of the TF is jumped over on the same k * step grid, and
 *   the step leaving it too when that step ends in a block of the same
 *   interval (every value between its two ends then has zero opacity), so
 *   results equal those without skipping bit for bit.
 *
 * Threads: the image is cut into bands of 4 rows handed out to the threads
 *   in order; every ray is computed by the same code whatever thread runs
 *   it, so the result is the same bit for bit for any thread count.
 *
 * Shading (opt.shade, see vdi_shade_options): colour only, so Eq. 4 holds
 *   for a shaded VDI exactly as for an unshaded one; the file records it in
 *   the meta key `shade`. A brick (opt.brick, loaded with shade) is shaded
 *   with the whole volume's gradient, bit for bit.
 *
 * What it does not do: segmentation, GPU raycasting, printing; shading
 * that follows a moving light (a VDI's light is its generating camera's). It
 * never prints, exits or asserts on input data; errors come back as a
 * vdi_enc_result with a message naming the file and the field.
 */
#ifndef VDI_ENCODER_H
#define VDI_ENCODER_H

#include <stddef.h>
#include <stdint.h>
#include "vdi.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- results ----------------------------------------------------------- */

typedef enum vdi_enc_result {
    VDI_ENC_OK = 0,
    VDI_ENC_ERR_ARG,         /* a caller passed an invalid argument */
    VDI_ENC_ERR_NOMEM,       /* an allocation failed */
    VDI_ENC_ERR_IO,          /* a file could not be opened or read */
    VDI_ENC_ERR_HEADER,      /* a volume header field is missing or bad */
    VDI_ENC_ERR_UNSUPPORTED, /* a valid header this reader does not read */
    VDI_ENC_ERR_TRUNCATED,   /* the voxel data ended early */
    VDI_ENC_ERR_DATA,        /* the voxel data is corrupt (bad gzip stream) */
    VDI_ENC_ERR_LIMIT,       /* the volume exceeds a reader limit */
    VDI_ENC_ERR_TF,          /* a transfer-function file is bad */
    VDI_ENC_ERR_THREAD,      /* a thread could not be started */
    VDI_ENC_ERR_FORMAT,      /* the format library refused the VDI */
    VDI_ENC_RESULT_COUNT
} vdi_enc_result;

/* A string for every code; "unknown result code" for anything else. */
const char *vdi_enc_result_string(vdi_enc_result r);

/* Caller-owned detail of one failure: "FILE: field 'sizes': ..." */
/* `vdi_enc_error err = {0};` works in C and C++: code is an int that holds
 * a vdi_enc_result (C++ refuses a 0 for a first member of enum type; the
 * struct has no other scalar to lead with). Compare it with a result
 * variable as (int)r, or with the constants directly. */
typedef struct vdi_enc_error {
    int code;              /* a vdi_enc_result */
    char message[512];
} vdi_enc_error;

/* ---- volumes ----------------------------------------------------------- */

typedef struct vdi_volume {
    uint32_t dim[3];        /* voxels along x, y, z (x fastest in data) */
    double spacing[3];      /* world units per voxel step, > 0 */
    float *data;            /* dim[0]*dim[1]*dim[2] finite values in data units
                               (the readers replace non-finite ones by 0) */
    float vmin, vmax;       /* range of data[] (presets normalise over it) */
    int hu;                 /* 1: the file says the values are Hounsfield units
                               (NRRD `sample units: HU`; NIfTI scl_slope 1 with
                               scl_inter -1024 or -1000, DICOM CT's rescale);
                               the CT presets then use their HU form */
} vdi_volume;

typedef struct vdi_volume_limits {
    uint32_t max_dim;       /* per axis; default 8192 */
    uint64_t max_voxels;    /* default 1 << 28 (1 GiB of floats); for
                               vdi_volume_load_brick: of the brick */
    uint64_t max_header;    /* bytes of a text header; default 1 MiB */
    int data_file_anywhere; /* NRRD `data file:` (#16): by default a regular
                               file in or below the header's folder (after
                               resolving symbolic links); 1 also allows an
                               absolute path or one outside that folder. A
                               FIFO, device or directory is always refused,
                               as is a header with a NUL byte */
} vdi_volume_limits;

/* Loads INPUT as ../shared/CLI.md spells it (see the top comment). */
vdi_enc_result vdi_volume_load(const char *input, const vdi_volume_limits *lim,
                               vdi_volume **out, vdi_enc_error *err);
/* The readers one by one. */
vdi_enc_result vdi_volume_read_nrrd(const char *path, const vdi_volume_limits *lim,
                                    vdi_volume **out, vdi_enc_error *err);
vdi_enc_result vdi_volume_read_nifti(const char *path, const vdi_volume_limits *lim,
                                     vdi_volume **out, vdi_enc_error *err);
/* type: "u8", "i16", "u16" or "f32", little endian; spacing NULL: 1,1,1. */
vdi_enc_result vdi_volume_read_raw(const char *path, const uint32_t dim[3],
                                   const char *type, const double spacing[3],
                                   const vdi_volume_limits *lim,
                                   vdi_volume **out, vdi_enc_error *err);

typedef enum vdi_phantom {
    VDI_PHANTOM_SHEPP_LOGAN = 0,  /* 3D Shepp-Logan (Kak & Slaney), values 0..1 */
    VDI_PHANTOM_MARSCHNER_LOBB    /* Marschner-Lobb (1994), f_M 6, alpha 0.25 */
} vdi_phantom;
/* n^3 voxels, spacing 1. */
vdi_enc_result vdi_volume_phantom(vdi_phantom kind, uint32_t n,
                                  vdi_volume **out, vdi_enc_error *err);

/* Empty volume of the given size (data zeroed); vmin = vmax = 0. */
vdi_enc_result vdi_volume_create(const uint32_t dim[3], const double spacing[3],
                                 const vdi_volume_limits *lim, vdi_volume **out,
                                 vdi_enc_error *err);
/* Recomputes vmin/vmax after the caller changed data[]. */
void vdi_volume_update_range(vdi_volume *vol);
/* The world box of the voxel centres (see Conventions). */
void vdi_volume_bounds(const vdi_volume *vol, double bmin[3], double bmax[3]);
void vdi_volume_destroy(vdi_volume *vol);

/* ---- transfer functions ------------------------------------------------ */

/* One control point: colour in [0, 1], opacity per voxel length in [0, 1]. */
typedef struct vdi_tf_point {
    double value;
    float r, g, b, opacity;
} vdi_tf_point;

#define VDI_TF_MAX_POINTS 256

/* Piecewise linear between points (sorted by value), constant beyond the
 * first and the last point; the raycaster evaluates it exactly (see
 * Conventions, "Sampling"). */
typedef struct vdi_tf {
    char name[64];
    int data_units;          /* 0: values normalised to [0, 1] over vmin..vmax
                                (presets); 1: data units */
    uint32_t count;
    vdi_tf_point points[VDI_TF_MAX_POINTS];
} vdi_tf;

/* Presets: "ct-bone", "ct-soft", "mri", "phantom", "ml", on normalised
 * values. */
vdi_enc_result vdi_tf_preset(const char *name, vdi_tf *tf);
/* The preset for vol: "ct-bone" and "ct-soft" in their Hounsfield-unit form
 * (data units, named "ct-bone (HU)") when vol->hu, else vdi_tf_preset. */
vdi_enc_result vdi_tf_preset_for(const char *name, const vdi_volume *vol, vdi_tf *tf);
/* Text format, one item per line, '#' starts a comment:
 *     units normalized|data        (optional; default normalized)
 *     VALUE R G B OPACITY          (a control point; values ascending)
 * R, G, B in [0, 1]; OPACITY in [0, 1] per voxel length (see Conventions). */
vdi_enc_result vdi_tf_load(const char *path, vdi_tf *tf, vdi_enc_error *err);
/* Parses the same format from a NUL-terminated string (`name` for errors). */
vdi_enc_result vdi_tf_parse(const char *text, const char *name, vdi_tf *tf,
                            vdi_enc_error *err);
/* A preset name or else a file. */
vdi_enc_result vdi_tf_resolve(const char *name_or_path, vdi_tf *tf,
                              vdi_enc_error *err);
/* The same with the preset chosen for vol (vdi_tf_preset_for). */
vdi_enc_result vdi_tf_resolve_for(const char *name_or_path, const vdi_volume *vol,
                                  vdi_tf *tf, vdi_enc_error *err);
/* Colour and opacity (per voxel length) at a data value; vmin/vmax give the
 * normalisation of a normalized TF. */
void vdi_tf_eval(const vdi_tf *tf, double value, double vmin, double vmax,
                 float rgba[4]);

/* ---- the streaming segmenter ------------------------------------------- */

typedef enum vdi_cap_strategy {
    VDI_CAP_RESEGMENT = 0,  /* default: re-segment the ray with a larger gamma */
    VDI_CAP_MERGE,          /* merge the most similar neighbours */
    VDI_CAP_SMEAR           /* the paper: the last one swallows the rest */
} vdi_cap_strategy;

typedef struct vdi_segmenter_options {
    double gamma;               /* Eq. 5 threshold; default 0: never merges
                                   (`vdi encode` uses 0.05, see cmd_encode.c) */
    uint32_t max_per_list;      /* K; default 0: unlimited (the format's 65535) */
    vdi_cap_strategy cap;       /* default VDI_CAP_RESEGMENT */
    uint32_t per_ray_budget;    /* > 0: per-ray bisection of gamma so that a
                                   list has at most this many (budget mode) */
} vdi_segmenter_options;

typedef struct vdi_segmenter vdi_segmenter;

vdi_enc_result vdi_segmenter_create(const vdi_segmenter_options *opt,
                                    vdi_segmenter **out);
void vdi_segmenter_destroy(vdi_segmenter *s);
/* Starts a ray. */
void vdi_segmenter_begin(vdi_segmenter *s);
/* One sample, front to back: the planar eye depths of its front and back
 * (pass the back of one sample bit-identical to the front of the next when
 * they touch: that is how the segmenter tells touching from a gap), its
 * length along the ray (world units), its non-premultiplied colour and its
 * opacity over that length. Returns VDI_ENC_ERR_NOMEM if the list cannot
 * grow (end() then reports it again). */
vdi_enc_result vdi_segmenter_push(vdi_segmenter *s, double front, double back,
                                  double length, float r, float g, float b,
                                  float alpha);
/* Ends the ray: applies the cap or the per-ray budget and returns the list
 * (valid until the next begin) in *segs and its length in *count. */
vdi_enc_result vdi_segmenter_end(vdi_segmenter *s, const vdi_segment **segs,
                                 uint32_t *count);

/* ---- the raycaster ----------------------------------------------------- */

typedef enum vdi_budget_strategy {
    VDI_BUDGET_GLOBAL = 0,  /* default: one gamma for the image */
    VDI_BUDGET_PER_RAY      /* each ray bisects its own gamma */
} vdi_budget_strategy;

/* Gradient shading (encoder/shade.c), baked into the samples' colour; the
 * opacity is never changed. The gradient is the central difference of the
 * trilinear field one voxel each side along each axis (one-sided within a
 * voxel of a face), in world units; the normal is -g/|g| taken two-sided
 * (the side facing the light). Where |g| <= 1e-6 (vmax - vmin) / voxel
 * (flat data; also NaN) there is no normal and the sample keeps its
 * transfer-function colour. Colour c becomes
 *     min(1, c (0.3 + 0.7 n.l))                       LAMBERT
 *     min(1, c (0.3 + 0.7 n.l) + 0.25 max(0, n.h)^32) BLINN_PHONG
 * with l the unit direction towards the light and h = normalize(l - dir),
 * dir the ray's direction. A VDI keeps the light and the view of its
 * generating camera: seen from elsewhere, its shading is that camera's. */
typedef enum vdi_shade_model {
    VDI_SHADE_NONE = 0,     /* default: the transfer function's colour */
    VDI_SHADE_LAMBERT,      /* ambient + diffuse (`vdi --shade`) */
    VDI_SHADE_BLINN_PHONG   /* ambient + diffuse + white specular */
} vdi_shade_model;

typedef struct vdi_shade_options {
    vdi_shade_model model;  /* default VDI_SHADE_NONE: no shading */
    int fixed_light;        /* 0 (default): a headlight, the light along the
                               camera's view axis (vdi_shade_headlight);
                               1: the direction light[] */
    double light[3];        /* world space, towards the light (need not be
                               unit); with fixed_light only */
} vdi_shade_options;

/* The headlight of a camera: the unit world direction from the scene
 * towards the camera along its view axis (the third row of cam->view). A
 * raycast at another view with fixed_light = 1 and this light[] has the
 * light of the camera `cam` (the decomposition of bench/shade_study.c). */
void vdi_shade_headlight(const vdi_header *cam, double light[3]);

typedef void (*vdi_progress_fn)(void *user, double fraction);

typedef enum vdi_sampling {
    VDI_SAMPLING_PREINTEGRATED = 0, /* default: the midpoint rule, the TF pre-integrated
                                       over steps that straddle its pieces */
    VDI_SAMPLING_POINT              /* the midpoint rule at every step (reference) */
} vdi_sampling;

typedef struct vdi_raycast_options {
    double step;            /* sample distance in voxels of the smallest
                               spacing; default 0.5 */
    vdi_sampling sampling;  /* default VDI_SAMPLING_PREINTEGRATED */
    double ert;             /* early ray termination at A >= ert; default 0.999 */
    int threads;            /* default 0: all online cores */
    int want_vdi;           /* 0: plain raycast (the overhead baseline) */
    int no_image;           /* 1: leave out.rgba NULL */
    int no_skip;            /* 1: no empty-space skipping (tests) */
    uint32_t block;         /* empty-space skipping block edge in voxels; default 8 */
    vdi_segmenter_options seg;
    double budget;          /* > 0: target mean supersegments per non-empty
                               list (gamma is then chosen, seg.gamma ignored) */
    vdi_budget_strategy budget_mode;
    vdi_progress_fn progress;  /* optional; called serialised, from workers */
    void *progress_user;
    const struct vdi_brick *brick;  /* NULL: vol is the whole volume; else vol
                               holds one brick (vdi_volume_load_brick) and
                               only the samples it owns are taken */
    /* Work limits, checked before any ray is cast (VDI_ENC_ERR_LIMIT past
     * them). A ray's samples are bounded by the grid box's diagonal / step
     * + 2; the image's by that times width * height. 0: the default. */
    uint64_t max_samples_per_ray;  /* default 1 << 21: an 8192^3 grid's
                                      diagonal at step 0.01 is 1.42 M */
    uint64_t max_samples;          /* default 1 << 40, all rays together */
    vdi_shade_options shade;       /* default: none; with brick, load the brick
                                      with vdi_volume_load_brick's shade */
} vdi_raycast_options;

typedef struct vdi_raycast_output {
    float *rgba;            /* W*H*4 premultiplied; free with vdi_raycast_output_free */
    vdi_image *vdi;         /* float form, with metadata; NULL if !want_vdi */
    uint64_t samples;       /* samples taken (skipped ones not counted) */
    uint64_t nonempty_lists;
    double gamma;           /* the gamma used (global budget: the one chosen;
                               per-ray budget: NaN, each ray chose its own) */
} vdi_raycast_output;

/* cam: a header from vdi_camera_orbit() with width/height set (the bounds
 * in it should be vdi_volume_bounds()). */
vdi_enc_result vdi_raycast(const vdi_volume *vol, const vdi_tf *tf,
                           const vdi_header *cam, const vdi_raycast_options *opt,
                           vdi_raycast_output *out, vdi_enc_error *err);
void vdi_raycast_output_free(vdi_raycast_output *out);

/* Composites lists of float supersegments front to back at the generating
 * view into premultiplied RGBA (W*H*4), the check of Eq. 4. */
void vdi_enc_composite(const vdi_image *img, float *rgba);

/* ---- bricks, partial VDIs and their merge (spec §15) -------------------- *
 * A brick is a half-open voxel index box [lo, hi) of a volume. Raycast with
 * opt.brick, it gives a partial VDI: the whole volume's camera, transfer
 * function and normalisation, with the samples whose position lies in the
 * brick. A sample at voxel coordinates p belongs to the brick with
 * lo <= p < hi on every axis (lo = 0 and hi = the volume's size reach out to
 * the volume's faces), so disjoint bricks that cover the volume take every
 * sample of the single-process raycast exactly once, at the same depths;
 * with opt.shade, with the same colours bit for bit (the gradient is the
 * whole volume's: the brick is loaded with its shading ghost layer).
 * vdi_merge_pixel() interleaves the bricks' lists of one pixel by depth,
 * merges pieces that touch at a brick face again by Eq. 5, applies early
 * ray termination and the cap; vdi_merge_images() does it for whole
 * partial VDIs (`vdi merge`), vdi-mpi per tile. */

typedef struct vdi_brick {
    uint32_t lo[3], hi[3];  /* the box it owns, half-open, in voxels */
    uint32_t full[3];       /* the whole volume's size in voxels */
    uint32_t origin[3];     /* whole-volume index of the brick volume's
                               voxel (0, 0, 0): lo less its ghost layer */
    double spacing[3];      /* the whole volume's spacing */
    int read_whole;         /* 1: the input had to be read whole (compressed
                               or text NRRD, several data files, a flipped or
                               permuted orientation, NIfTI, phantoms), 0:
                               only the brick's bytes */
} vdi_brick;

/* The size and spacing of INPUT, and (hu non-NULL) whether its values are
 * Hounsfield units (vdi_volume.hu). Raw and uncompressed NRRD inputs: the
 * header only; phantoms, NIfTI and gzip NRRD are loaded whole. */
vdi_enc_result vdi_volume_probe(const char *input, const vdi_volume_limits *lim,
                                uint32_t dim[3], double spacing[3], int *hu,
                                vdi_enc_error *err);
/* Loads the voxels [lo - 1, hi + 2) of INPUT (clipped to the volume): the
 * brick and the ghost layer that trilinear interpolation, the skipping
 * blocks' apron and the back end of a step starting in the brick need (so
 * bricks reproduce the single-process raycast for steps up to one voxel);
 * with shade non-zero (for a raycast with opt.shade) [lo - 1, hi + 3), the
 * voxels the gradient at the front of a step near the brick's far faces
 * reads. Raw and uncompressed NRRD read only those bytes, row by row; the
 * other inputs are read whole and cropped. vmin/vmax are the brick's own;
 * set them to the whole volume's (vdi_volume_range) before raycasting. */
vdi_enc_result vdi_volume_load_brick(const char *input, const vdi_volume_limits *lim,
                                     const uint32_t lo[3], const uint32_t hi[3], int shade,
                                     vdi_volume **out, vdi_brick *brick,
                                     vdi_enc_error *err);
/* The whole volume's value range in one streamed pass that holds 64 Ki
 * voxels at a time (raw and uncompressed NRRD; others are loaded whole). */
vdi_enc_result vdi_volume_range(const char *input, const vdi_volume_limits *lim,
                                float *vmin, float *vmax, vdi_enc_error *err);
/* 1 when the transfer function has non-zero opacity somewhere in the data
 * values [lo, hi] (normalised over vmin..vmax unless in data units). */
int vdi_tf_visible(const vdi_tf *tf, double lo, double hi, double vmin, double vmax);
/* k-d split of a volume into n bricks balanced by non-empty blocks:
 * nonempty[] holds a flag per block of `block` cells (nb[0] x nb[1] x nb[2],
 * x fastest); a non-empty block weighs 1024 empty ones. Cuts lie on block
 * faces; each box splits n into n/2 and n - n/2 at the cut, on the axis
 * whose cut comes nearest to that ratio of the weight. Fails (ARG) when the
 * volume has fewer blocks than n. Deterministic: every rank computes the
 * same split. */
vdi_enc_result vdi_brick_split(const uint32_t dim[3], uint32_t block, const uint32_t nb[3],
                               const unsigned char *nonempty, uint32_t n, uint32_t (*lo)[3],
                               uint32_t (*hi)[3], vdi_enc_error *err);

/* What a partial VDI's meta says (spec §15.1). */
typedef struct vdi_partial {
    uint32_t lo[3], hi[3], full[3];
    double vmin, vmax;       /* the normalisation (the whole volume's range) */
    double sample_length;    /* the step in world units (Eq. 5's l_ref) */
    double ert;              /* early ray termination threshold */
    double gamma;            /* Eq. 5 threshold */
    uint32_t max_per_list;   /* 0: no cap */
} vdi_partial;

/* Writes the keys of spec §15.1 (brick, volume, range, sample-length, ert,
 * max-per-list; gamma is the encoder's own key). */
vdi_enc_result vdi_partial_set_meta(vdi_image *img, const vdi_partial *p);
/* Reads them back; ERR_ARG with a message naming the key when one is
 * missing or malformed (`name` is the file, for the message). */
vdi_enc_result vdi_partial_get_meta(const vdi_meta *meta, size_t n, const char *name,
                                    vdi_partial *p, vdi_enc_error *err);

typedef struct vdi_merger vdi_merger;
/* A merger for images of header h with the encoding p (gamma, sample
 * length, ert, cap); scratch for one pixel at a time. */
vdi_enc_result vdi_merger_create(const vdi_header *h, const vdi_partial *p,
                                 vdi_merger **out);
void vdi_merger_destroy(vdi_merger *m);
/* Merges the lists of pixel (x, y) of n bricks (lists[i] has counts[i]
 * quantized supersegments, in the bricks' canonical order: see
 * vdi_brick_order) into *out (valid until the next call). Pieces that are
 * not merged keep their codes bit for bit. */
vdi_enc_result vdi_merge_pixel(vdi_merger *m, uint32_t x, uint32_t y,
                               const vdi_qsegment *const *lists, const uint32_t *counts,
                               uint32_t n, const vdi_qsegment **out, uint32_t *nout);
/* Orders bricks canonically (by lo z, then y, then x): idx[] gets a
 * permutation of 0..n-1. The merge's result does not depend on the
 * inputs' order because it sees them in this one. */
void vdi_brick_order(const vdi_partial *p, size_t n, size_t *idx);
/* The merged image's meta: first's pairs but the brick's own (`brick`),
 * then `bricks` = n. */
vdi_enc_result vdi_merge_meta(vdi_image *out, const vdi_image *first, size_t n);
/* Checks that n partial VDIs (names[] for messages) can be merged (spec
 * §15.2: one camera, one volume, one encoding, disjoint bricks that cover
 * it) and merges them into a new quantized image. Every error names the
 * two files that disagree (a missing brick: the first file and the
 * voxel no brick covers). */
vdi_enc_result vdi_merge_images(const vdi_image *const *in, const char *const *names,
                                size_t n, vdi_image **out, vdi_enc_error *err);

#ifdef __cplusplus
}
#endif
#endif /* VDI_ENCODER_H */
