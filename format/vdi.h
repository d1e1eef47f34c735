/* vdi.h — the .vdi container: in-memory model, reader, writer, validator,
 * and the camera model shared by the encoder and the runtimes.
 *
 * A Volumetric Depth Image (Frey, Sadlo, Ertl 2013) is a W x H array of
 * lists of supersegments seen from one camera. A supersegment is a depth
 * range [front, back] along its pixel's ray with a colour and an opacity
 * composited over that range. On disk: spec/vdi-format.md (normative).
 *
 * How to use it
 *   - Build:   vdi_image_create() with a filled vdi_header, then
 *              vdi_image_alloc() for the segment arrays, fill offsets[] and
 *              seg[] (float form) or qseg[] (quantized form).
 *   - Convert: vdi_image_quantize() / vdi_image_dequantize() follow the
 *              spec's formulas exactly (spec §6, §7).
 *   - Write:   vdi_write_size() then vdi_write_memory(), or vdi_write_path()
 *              (temporary file + rename: an existing file is never left
 *              half-overwritten). A file is format 1.1 when a tile uses
 *              filter 2 (spec §10.4), else 1.0; format_1_0 keeps to 1.0.
 *   - Read:    vdi_read_memory() / vdi_read_path(), or a vdi_reader for
 *              tile-level access without decoding the whole image (file
 *              formats 1.0 and 1.1).
 *   - Check:   vdi_validate() reports the first broken rule (R-xxxx).
 *
 * Errors: every call returns a vdi_result; a caller-owned vdi_error (may be
 * NULL) receives the rule of spec §13 that the input broke ("R-0301"), the
 * chunk and pixel, and a message; the optional on_error callback receives
 * the same. Structural rules are checked while reading (memory safety and
 * bounded resources, before any allocation sized from the file, under
 * vdi_limits); semantic rules by vdi_validate(). The writers validate the
 * image first and never write a file that breaks a rule.
 *
 * What it does not do: render, raycast, or print. It never exits, aborts or
 * asserts on input data, and keeps no global state.
 *
 * Conventions: matrices are column-major (OpenGL), element (row r, col c) is
 * m[c * 4 + r]. Eye space looks down -z; the planar eye depth of a point is
 * d = -z_eye. Pixel (x, y) has row y = 0 at the top of the image.
 */
#ifndef VDI_H
#define VDI_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define VDI_VERSION_MAJOR 1
#define VDI_VERSION_MINOR 1  /* the newest file format minor version read and written */
#define VDI_VERSION_STRING "1.0.0"

/* ---- results ----------------------------------------------------------- */

typedef enum vdi_result {
    VDI_OK = 0,
    VDI_ERR_ARG,          /* a caller passed an invalid argument */
    VDI_ERR_NOMEM,        /* an allocation failed */
    VDI_ERR_IO,           /* the operating system failed a read or write */
    VDI_ERR_TRUNCATED,    /* the input ended early */
    VDI_ERR_SIGNATURE,    /* not a .vdi file, or damaged by a text-mode transfer */
    VDI_ERR_VERSION,      /* a major version this library does not read */
    VDI_ERR_CRC,          /* a chunk's CRC-32 does not match */
    VDI_ERR_CHUNK,        /* chunk structure: order, length, unknown critical chunk */
    VDI_ERR_HEADER,       /* a header field is out of range */
    VDI_ERR_COMPRESSION,  /* a zlib stream is corrupt, short or followed by bytes */
    VDI_ERR_SIZE,         /* packed/unpacked/count sizes disagree */
    VDI_ERR_OVERFLOW,     /* a size computation overflows 64 bits (or size_t) */
    VDI_ERR_LIMIT,        /* the input exceeds a reader limit */
    VDI_ERR_INVALID,      /* the data breaks a validity rule (see vdi_error.rule) */
    VDI_ERR_BUFFER,       /* the caller's output buffer is too small */
    VDI_RESULT_COUNT
} vdi_result;

/* A string for every code; "unknown result code" for anything else. */
const char *vdi_result_string(vdi_result r);

/* Caller-owned detail of the last failure of one call. `vdi_error err =
 * {0};` zero-initialises it in C and in C++: the first member is an integer
 * (C++ refuses a 0 for a first member of enum type). */
typedef struct vdi_error {
    int64_t chunk;         /* index of the chunk in the file, -1 if none */
    int64_t pixel;         /* pixel index y * width + x, -1 if none */
    vdi_result code;
    char rule[8];          /* "R-0301", or "" when no spec rule applies */
    char message[256];
} vdi_error;

/* Optional callback that receives the same detail as it is produced. */
typedef void (*vdi_message_fn)(void *user, const vdi_error *err);

/* Allocator hooks; zlib's allocations go through them too.
 * A zero-filled struct means malloc/realloc/free. */
typedef struct vdi_allocator {
    void *(*alloc)(void *user, size_t size);
    void *(*realloc)(void *user, void *ptr, size_t size);
    void (*free)(void *user, void *ptr);
    void *user;
} vdi_allocator;

/* ---- the model --------------------------------------------------------- */

typedef enum vdi_projection {
    VDI_PERSPECTIVE = 0,
    VDI_ORTHOGRAPHIC = 1
} vdi_projection;

/* Layout flags (spec §5.4). The writer picks the smallest layout that holds
 * the data without loss; readers report the layout the file used. */
#define VDI_LAYOUT_GREY       0x01u /* L+A: every supersegment has r == g == b */
#define VDI_LAYOUT_CONTIGUOUS 0x02u /* one depth per supersegment: back[i] == front[i+1] */

#define VDI_DEFAULT_TILE 32u

typedef struct vdi_header {
    uint32_t width, height;        /* pixels, >= 1 */
    uint32_t tile_width;           /* default: VDI_DEFAULT_TILE */
    uint32_t tile_height;          /* default: VDI_DEFAULT_TILE */
    vdi_projection projection;
    double view[16];               /* world -> eye of the generating camera */
    double proj[16];               /* eye -> clip of the generating camera */
    double bounds_min[3];          /* the scene's box in world space */
    double bounds_max[3];
    double up[3];                  /* the world up axis the camera orbits about */
    double depth_near, depth_far;  /* planar eye depths of codes 0 and 65535 */
    uint32_t layout;               /* VDI_LAYOUT_* (set by the writer/reader) */
} vdi_header;

/* Float form: depths are planar eye depths (world units), colour is
 * non-premultiplied in [0, 1], a is the opacity of the whole supersegment. */
typedef struct vdi_segment {
    float front, back;
    float r, g, b, a;
} vdi_segment;

/* Quantized form: the exact codes of the file (spec §6, §7). */
typedef struct vdi_qsegment {
    uint16_t front, back;
    uint8_t r, g, b, a;
} vdi_qsegment;

typedef struct vdi_meta {
    char *key;    /* UTF-8, NUL-terminated */
    char *value;
} vdi_meta;

typedef struct vdi_image {
    vdi_header h;
    uint64_t *offsets;     /* width*height + 1 entries; list p is [offsets[p], offsets[p+1]) */
    uint64_t count;        /* supersegments in total == offsets[width*height] */
    vdi_segment *seg;      /* float form, or NULL */
    vdi_qsegment *qseg;    /* quantized form, or NULL */
    vdi_meta *meta;
    size_t meta_count;
    vdi_allocator alloc;   /* the hooks the image was made with */
} vdi_image;

/* Fills defaults for zero fields (tile size). Returns VDI_ERR_ARG for a
 * header that cannot describe an image (zero size, bad projection). */
vdi_result vdi_header_resolve(vdi_header *h);

/* Creates an image with offsets[] zeroed and no segments. */
vdi_result vdi_image_create(const vdi_header *h, const vdi_allocator *alloc,
                            vdi_image **out);
void vdi_image_destroy(vdi_image *img);

/* (Re)allocates seg[] and/or qseg[] for `count` supersegments and sets
 * img->count. want_float / want_quant select the forms. */
vdi_result vdi_image_alloc(vdi_image *img, uint64_t count, int want_float,
                           int want_quant);

/* Adds (or replaces) a metadata pair. Searches and regrows the pair array:
 * O(meta_count) per call, for the few pairs a writer sets (a reader fills
 * img->meta in one pass). */
vdi_result vdi_image_set_meta(vdi_image *img, const char *key, const char *value);
const char *vdi_image_get_meta(const vdi_image *img, const char *key);

/* float -> codes (allocates qseg if needed) and codes -> float (allocates
 * seg if needed), by the formulas of spec §6 and §7. */
vdi_result vdi_image_quantize(vdi_image *img);
vdi_result vdi_image_dequantize(vdi_image *img);

/* Removes every supersegment whose opacity code is 0 (qseg's a when the
 * quantized form is present, else vdi_alpha_encode of the float a: a <
 * 8.5e-5). Such a supersegment is transparent from every view (kappa = 1 -
 * (1 - 0)^(l / mu) = 0, spec §5.3) and changes no pixel; `vdi encode`
 * leaves them out of its files (spec/rationale.md). The arrays are
 * compacted in place (not shrunk); *dropped (may be NULL) gets the count. */
vdi_result vdi_image_drop_transparent(vdi_image *img, uint64_t *dropped);

/* Deep copy (both forms, metadata). */
vdi_result vdi_image_clone(const vdi_image *src, vdi_image **out);

/* ---- the coarse level (format/level.c) --------------------------------- */

/* A VDI of half the resolution whose lists merge each 2 x 2 block of
 * lists by depth: over every depth interval between the four lists'
 * breakpoints, the opacity and colour for which compositing the coarse
 * list at the generating view gives the average of the four fine pixels
 * (each part of a supersegment by Eq. 6), then the merge of Eq. 5 again
 * (level.c's top comment has the derivation). The runtimes draw it as any
 * VDI: during interaction in place of the full one. */
typedef struct vdi_level_options {
    double gamma;   /* Eq. 5 threshold on colour and length-corrected
                       opacity; default (0 here) means 0.05, `vdi encode`'s.
                       VDI_LEVEL_NO_MERGE (any negative value): keep every
                       interval */
    double lref;    /* Eq. 5's reference depth length; default 0: the coarse
                       pixel's height at the depth of the box centre */
} vdi_level_options;
#define VDI_LEVEL_NO_MERGE (-1.0)

/* The coarse camera: ceil(W/2) x ceil(H/2) pixels whose NDC rectangles
 * are the unions of 2 x 2 fine ones (odd sizes: proj gains an offset and
 * scale so the last coarse column or row covers one fine one and the
 * outside); everything else is copied, layout cleared. */
vdi_result vdi_level_header(const vdi_header *fine, vdi_header *coarse);

/* Builds the coarse level from the codes of `fine` (qseg; VDI_ERR_ARG
 * without), with fine's allocator (zero: malloc); opt NULL or zero: the defaults.
 * The result holds only codes, its layout flags set from them. VDI_ERR_LIMIT when a
 * coarse list would exceed 65535. Time: one pass with a sort of each
 * block's breakpoints; memory: the output and scratch for the longest
 * block (228 bytes per supersegment of it). */
vdi_result vdi_level_build(const vdi_image *fine, const vdi_level_options *opt,
                           vdi_image **coarse);

/* The encodings, one value at a time (spec §6 depth, §7 colour/opacity). */
uint16_t vdi_depth_encode(const vdi_header *h, double depth);
double   vdi_depth_decode(const vdi_header *h, uint16_t code);
uint8_t  vdi_colour_encode(double v);
float    vdi_colour_decode(uint8_t code);
uint8_t  vdi_alpha_encode(double a);
float    vdi_alpha_decode(uint8_t code);

/* ---- reading ----------------------------------------------------------- */

typedef struct vdi_limits {
    uint32_t max_width;            /* default 16384 */
    uint32_t max_height;           /* default 16384 */
    uint32_t max_per_list;         /* default 65535 (the format's own bound) */
    uint64_t max_supersegments;    /* default 1 << 27 */
    uint64_t max_unpacked_bytes;   /* default 1 GiB, all chunks together */
    uint32_t max_meta_bytes;       /* default 1 MiB */
    uint64_t max_pixels;           /* width*height; default 1 << 26 (the
                                      whole-image reader allocates 8 bytes
                                      of offsets per pixel) */
    uint32_t max_inflate_ratio;    /* default 128: the tiles' unpacked bytes
                                      at most this many times their packed
                                      bytes or 512 KiB, whichever is more
                                      (spec §12: it bounds what a small file
                                      costs in time; 64 MiB for any file) */
    uint32_t max_chunks;           /* default 1 << 20: chunks in the file (the
                                      reader's tables take 32 bytes a chunk
                                      and 24 a tile, at most 56 MiB) */
} vdi_limits;

/* The defaults above, for a caller that wants to change one field. */
void vdi_limits_defaults(vdi_limits *lim);
/* Every limit at its maximum (the largest value of its type): only the
 * format's own bounds and the overflow checks remain (spec §12). */
void vdi_limits_max(vdi_limits *lim);

typedef struct vdi_read_options {
    vdi_limits limits;             /* zero fields: defaults */
    vdi_allocator alloc;           /* zero: malloc */
    vdi_message_fn on_error;       /* optional */
    void *user;
    int want_float;                /* also fill seg[] (default: only qseg[]) */
} vdi_read_options;

/* Parses and decodes a whole file. Structural checks only; call
 * vdi_validate() for the semantic rules (or vdi_validate_memory()).
 * img->h.layout is the layout the file used.
 * Memory (spec §12): nothing is sized from HEAD's totals or a tile's
 * declared length. Tiles decode one at a time (the vdi_reader bound below)
 * into arrays that grow with the decoded data: 8 bytes per supersegment and
 * 2 per pixel of present tiles. Only once every tile has decoded are the
 * image's 8 bytes per pixel of offsets and 8 (16 with want_float) per
 * supersegment allocated. */
vdi_result vdi_read_memory(const void *data, size_t size,
                           const vdi_read_options *opt, vdi_image **out,
                           vdi_error *err);
vdi_result vdi_read_path(const char *path, const vdi_read_options *opt,
                         vdi_image **out, vdi_error *err);

/* Tile-level access. Opening walks the chunk headers and checks every
 * structural rule that does not need a tile's payload (TILE CRCs are checked
 * when a tile is decoded); memory is proportional to the file's chunks, not
 * its pixels: 32 bytes per chunk (allocated once, at the count the file's
 * framing holds), 24 per TIDX entry, the meta pairs (their bytes + 18 per
 * pair, and 16 per pair while the keys are sorted). At the default limits
 * (2^20 chunks, 1 MiB of meta) that is at most 56 MiB + 5.3 MiB: test_hostile
 * measures 57.7 MiB for the largest (spec §12). Decoding a tile of P lists, n supersegments and
 * unpacked length U adds buffers, kept for the next tile: U bytes for a
 * zlib tile (grown by doubling as the stream produces bytes, so a stream
 * that ends early costs what it produced), 4 P of counts and 8 n of codes;
 * 4 P + 8 n <= 2 U (spec §9.2), so one tile costs at most 3 U and the
 * buffers at most 5 U for the largest U of the file.
 * vdi_reader_check_tile() keeps only the inflated bytes: at most 2 U for
 * the largest U of the file (the buffer and its successor while a realloc
 * grows it), beyond the tables and zlib's state (about 40 KiB). The reader
 * keeps a pointer to `data`, which must stay valid until
 * vdi_reader_close(). */
typedef struct vdi_reader vdi_reader;

typedef struct vdi_tile_info {
    uint32_t index;              /* tile index in row-major tile order */
    uint32_t x0, y0, w, h;       /* pixel rectangle (clipped to the image) */
    uint64_t supersegments;
} vdi_tile_info;

typedef struct vdi_tile {
    vdi_tile_info info;
    const uint32_t *counts;      /* w*h list lengths, row-major in the tile */
    const vdi_qsegment *qseg;    /* info.supersegments codes, list by list */
} vdi_tile;

vdi_result vdi_reader_open(const void *data, size_t size,
                           const vdi_read_options *opt, vdi_reader **out,
                           vdi_error *err);
const vdi_header *vdi_reader_header(const vdi_reader *rd);
uint64_t vdi_reader_supersegments(const vdi_reader *rd);
uint32_t vdi_reader_max_per_list(const vdi_reader *rd);
size_t vdi_reader_meta_count(const vdi_reader *rd);
const vdi_meta *vdi_reader_meta(const vdi_reader *rd, size_t i);
uint32_t vdi_reader_tile_count(const vdi_reader *rd);  /* present tiles */
vdi_result vdi_reader_tile_info(const vdi_reader *rd, uint32_t i,
                                vdi_tile_info *info);
/* Decodes present tile i into reader-owned memory, valid until the next
 * decode or close. */
vdi_result vdi_reader_decode_tile(vdi_reader *rd, uint32_t i, vdi_tile *tile,
                                  vdi_error *err);

/* Checks present tile i as vdi_reader_decode_tile() does (CRC, stream,
 * counts: the same verdict) without building its counts or codes: the
 * tile costs only its inflated bytes. *nonempty gets its lists with at
 * least one supersegment (what `vdi info` counts). */
vdi_result vdi_reader_check_tile(vdi_reader *rd, uint32_t i, vdi_tile_info *info,
                                 uint64_t *nonempty, vdi_error *err);

/* Chunk listing for `vdi info`. */
typedef struct vdi_chunk_info {
    char type[5];
    uint64_t offset;       /* of the chunk's length field in the file */
    uint64_t packed;       /* payload bytes on disk */
    uint64_t unpacked;     /* payload bytes after decompression (for TILE:
                              its 24-byte header + the unpacked tile data) */
} vdi_chunk_info;
size_t vdi_reader_chunk_count(const vdi_reader *rd);
const vdi_chunk_info *vdi_reader_chunk(const vdi_reader *rd, size_t i);
void vdi_reader_close(vdi_reader *rd);

/* ---- validation -------------------------------------------------------- */

/* Checks every semantic rule of the spec (front <= back, sorted and
 * non-overlapping lists, counts, finite invertible matrices, ...) on the
 * quantized form when present, otherwise the float form. */
vdi_result vdi_validate(const vdi_image *img, vdi_error *err);

/* Parse + validate in one call, as `vdi validate` and `vdi info` do. It
 * streams: each tile is inflated and its lists checked in place, then
 * dropped, and no image is built, so memory is the vdi_reader's tables and
 * vdi_reader_check_tile()'s bound above: at most 2 U for the largest
 * unpacked tile length U of the file (spec §12). The verdict
 * is the one vdi_read_memory() + vdi_validate() give (spec §13's order).
 * Time: linear in the file's bytes and in the tiles' unpacked bytes, n log
 * n in the meta pairs. The unpacked bytes are at most max_inflate_ratio
 * (default 128) x the tiles' packed bytes or 512 KiB, whichever is more
 * (R-0707), checked before any tile inflates: a file of at most 1 MiB
 * inflates at most 128 MiB. Inflating is nearly all of the time (a tile's
 * lists are checked in one pass over its depth bytes); the worst valid
 * files of tests/format/worst.h (filters 1 and 2) take 0.27-0.37 s of CPU time
 * (spec/rationale.md, "Hostile input"). */
vdi_result vdi_validate_memory(const void *data, size_t size,
                               const vdi_read_options *opt, vdi_error *err);
/* The same on an open reader (vdi_validate_memory() is vdi_reader_open()
 * and this), for a caller that then describes the file: *nonempty (may be
 * NULL) gets the lists with at least one supersegment, so that `vdi info`
 * inflates each tile once. */
vdi_result vdi_validate_reader(vdi_reader *rd, uint64_t *nonempty, vdi_error *err);
/* The same, handing each present tile, inflated and decoded once, to fn
 * as it is checked (tile order; the tile's memory is the reader's, valid
 * until fn returns): a loader that validates every rule and reads every
 * tile in one pass. fn's result other than VDI_OK stops and is returned.
 * The verdict covers the whole file: keep what fn was given only when this
 * returns VDI_OK (a broken list stops the tiles handed, not the checks). */
typedef vdi_result (*vdi_tile_fn)(void *user, const vdi_tile *tile);
vdi_result vdi_validate_decode(vdi_reader *rd, vdi_tile_fn fn, void *user, vdi_error *err);

/* ---- writing ----------------------------------------------------------- */

typedef struct vdi_write_options {
    int level;              /* zlib level 0..9; default (0 here) means 6. Use
                               VDI_LEVEL_STORE for no compression */
    int no_meta;            /* leave the metadata chunk out */
    int format_1_0;         /* write a file format 1.0 file (filters 0 and 1
                               only), which every 1.x reader reads. Default
                               (0): filter 2 where it is smaller, and then
                               version 1.1 (spec §4.2, §10.1) */
    vdi_allocator alloc;    /* zero: the image's allocator */
    vdi_message_fn on_error;
    void *user;
    vdi_limits limits;      /* zero fields: the reader's defaults. The writer
                               refuses (R-07xx) an image that a reader with
                               these limits would refuse, so that it never
                               writes a file its own reader rejects */
} vdi_write_options;
#define VDI_LEVEL_STORE (-1)

/* Quantizes from the float form if qseg is NULL. */
vdi_result vdi_write_size(const vdi_image *img, const vdi_write_options *opt,
                          size_t *size, vdi_error *err);
vdi_result vdi_write_memory(const vdi_image *img, const vdi_write_options *opt,
                            void *buf, size_t cap, size_t *written,
                            vdi_error *err);
vdi_result vdi_write_file(const vdi_image *img, const vdi_write_options *opt,
                          FILE *f, vdi_error *err);
/* Writes PATH.xxxxxx next to path and renames it over path on success, so
 * that an existing file is replaced whole or not at all. The file keeps the
 * mode of the regular file it replaces; a new file gets 0666 less the
 * umask. */
vdi_result vdi_write_path(const vdi_image *img, const vdi_write_options *opt,
                          const char *path, vdi_error *err);

/* ---- camera model (shared by encoder and runtimes; ../shared/CLI.md) --- */

typedef enum vdi_axis {
    VDI_AXIS_Z = 0,   /* default */
    VDI_AXIS_X, VDI_AXIS_Y, VDI_AXIS_NEG_X, VDI_AXIS_NEG_Y, VDI_AXIS_NEG_Z
} vdi_axis;

typedef struct vdi_orbit {
    double azimuth_deg;     /* default 30 (use vdi_orbit_defaults) */
    double elevation_deg;   /* default 20 */
    double distance;        /* eye distance from the centre in units of r; default 2.5 */
    double fov_deg;         /* vertical field of view; default 40 */
    int ortho;              /* orthographic, view height 2r */
    vdi_axis up;            /* default z */
    double orbit_deg;       /* extra rotation about the up axis; default 0 */
} vdi_orbit;

/* The CLI defaults: 30, 20, 2.5, 40, perspective, z, 0. */
void vdi_orbit_defaults(vdi_orbit *o);
/* Unit vector of an axis. */
void vdi_axis_vector(vdi_axis a, double v[3]);

/* Camera for a scene box: fills view, proj, projection, up and the depth
 * range of the header (everything but width/height/tiles/layout). The full
 * definition (azimuth basis and turning direction, the poles and past them,
 * near and far planes, the sample grid) is docs/camera.md. VDI_ERR_ARG for
 * a flat box, a distance <= 0, a bad fov or a non-finite angle. */
vdi_result vdi_camera_orbit(const vdi_orbit *o, const double bmin[3],
                            const double bmax[3], uint32_t width,
                            uint32_t height, vdi_header *cam);

/* Rotates a camera about the axis `up` through the centre of the box by
 * `deg` (the `--orbit` of CLI.md), keeping its projection. view_out may
 * alias view. */
void vdi_camera_rotate(const double view[16], const double up[3],
                       const double bmin[3], const double bmax[3], double deg,
                       double view_out[16]);

/* Projection for the same camera kind at another image aspect: keeps the
 * vertical extent, near and far of `proj`. */
void vdi_camera_reaspect(const double proj[16], vdi_projection p,
                         uint32_t width, uint32_t height, double proj_out[16]);

/* The pixel-centre ray of pixel (x, y), y = 0 at the top, of a width x
 * height camera whose inverse(proj view) is inv: NDC
 * (-1 + (2x+1)/width, 1 - (2y+1)/height) unprojected at NDC z = -1 and +1.
 * origin is the point on the near plane, dir the unit direction towards
 * the far plane, *length the distance between the two. The encoder casts
 * these rays and the runtimes draw with them, which is why the reference
 * renderer at the generating view equals the raycast: keep one copy.
 * Returns 0 (outputs unspecified) when a point is at infinity or the ray
 * is not finite; inv is usually from vdi_mat4_invert(proj * view). */
int vdi_pixel_ray(const double inv[16], uint32_t width, uint32_t height,
                  uint32_t x, uint32_t y, double origin[3], double dir[3],
                  double *length);

/* 4x4 helpers (column-major). */
void vdi_mat4_identity(double m[16]);
void vdi_mat4_mul(const double a[16], const double b[16], double out[16]);
int  vdi_mat4_invert(const double m[16], double out[16]); /* 0: singular */
void vdi_mat4_transform(const double m[16], const double v[4], double out[4]);
void vdi_mat4_lookat(const double eye[3], const double centre[3],
                     const double up[3], double m[16]);
void vdi_mat4_perspective(double fovy_deg, double aspect, double znear,
                          double zfar, double m[16]);
void vdi_mat4_ortho(double left, double right, double bottom, double top,
                    double znear, double zfar, double m[16]);
/* Eye position in world space of a view matrix. */
void vdi_view_eye(const double view[16], double eye[3]);

#ifdef __cplusplus
}
#endif
#endif /* VDI_H */
