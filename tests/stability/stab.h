/* stab.h — the harness of the stiff and extreme cases suite (issue 8):
 * one table row per (case, stage), the long-double models the stages are
 * compared with, and the floating-point mode switch (flush to zero).
 * See tests/stability/README.md for the cases and their bounds. */
#ifndef STAB_H
#define STAB_H

#include <stdint.h>

#include "vdi.h"

typedef long double ld;

/* u = 2^-53 (double), uf = 2^-24 (float): the unit roundoffs the bounds
 * are written in. */
#define STAB_U 1.1102230246251565e-16
#define STAB_UF 5.9604644775390625e-08

/* One row of the table: measured error `err` against `bound`, and the
 * number of non-finite values seen in the stage's output. Fails the row
 * (and the test) when err > bound, err is NaN, or nonfinite > 0. */
void stab_row(const char *name, const char *stage, double err, double bound,
              uint64_t nonfinite);
/* A check that is not a number (an error code, an identity). */
void stab_check(const char *name, const char *stage, int ok, const char *what);
int stab_failures(void);

/* Counts NaN/Inf in n floats. */
uint64_t stab_nonfinite(const float *v, uint64_t n);

/* ---- flush to zero ------------------------------------------------------ */
/* 1: FTZ+DAZ set in MXCSR (x86-64 only); returns 0 when unsupported. New
 * threads inherit the mode from their creator (POSIX fenv inheritance), and
 * the renderers are run single-threaded under it anyway. */
int stab_set_ftz(int on);
int stab_have_ftz(void);

/* ---- long-double models ------------------------------------------------- */

/* A ray X(t) = o + t u, u a unit vector, t in [0, tmax]. */
typedef struct stab_ray {
    ld o[3], u[3], tmax;
} stab_ray;

/* The pixel-centre ray of pixel (x, y) of a w x h camera (view, proj), as
 * the encoder and the CPU reference define it (NDC z = -1 to +1), computed
 * in long double from the double matrices. 0 if it does not exist. */
int stab_pixel_ray(const double view[16], const double proj[16], uint32_t w,
                   uint32_t h, uint32_t x, uint32_t y, stab_ray *ray);

/* The exact composite (paper Alg. 2, Eq. 6) of the float-form VDI `img`
 * along `ray`, by brute force over every supersegment (no DDA, no list
 * order), in long double: premultiplied rgba. Pieces are assigned to the
 * pixel that holds their midpoint (floor rule, the spec's pixel ownership),
 * thin supersegments (front == back) composite kappa = alpha where crossed.
 * *bound receives the first-order forward error bound of a double
 * evaluation of the same function (README, "the CPU bound"). */
void stab_model_ray(const vdi_image *img, int quantized, const stab_ray *ray,
                    ld rgba[4], double *bound);
/* The same, also giving the sum over the pieces (fragments) of the
 * transmittance in front of each, sum_k T_k: a rounding error of 1 in
 * blending piece k reaches the pixel scaled by T_k, in any blend order. */
void stab_model_ray_n(const vdi_image *img, int quantized, const stab_ray *ray,
                      ld rgba[4], double *bound, double *sum_t);

/* Renders img with the CPU reference at (view, proj, w, h), compares every
 * pixel with stab_model_ray and emits one row. threads as vdi_cpu_options. */
void stab_cpu_vs_model(const char *name, const vdi_image *img, int quantized,
                       const double view[16], const double proj[16], uint32_t w,
                       uint32_t h, int threads);
/* The same, where the pixels of the columns in the bit mask either_cols
 * (x < 32) may also be 0: rays lying in the outer face of the data, which
 * rounding of the ray puts inside or outside. */
void stab_cpu_vs_model_edge(const char *name, const vdi_image *img, int quantized,
                            const double view[16], const double proj[16], uint32_t w,
                            uint32_t h, int threads, uint32_t either_cols);

/* Generating-camera headers: look from eye at centre (up y), perspective of
 * vertical field of view fov_deg (ortho: half-height `half`), near..far. The
 * depth range of the header is near..far, the bounds a box about centre. */
void stab_header(vdi_header *h, uint32_t w, uint32_t hgt, int ortho, const double eye[3],
                 const double centre[3], double fov_deg, double half, double znear,
                 double zfar);
/* A new camera: view and projection (aspect w/h). */
void stab_camera(const double eye[3], const double centre[3], const double up[3],
                 int ortho, double fov_deg, double half, double aspect, double znear,
                 double zfar, double view[16], double proj[16]);

/* cos theta of the generating pixel-centre ray of pixel (x, y) with the
 * view axis, in long double (1 for ortho): mu = (back - front) / cos. */
ld stab_cos_theta(const vdi_header *h, uint32_t x, uint32_t y);

/* A block VDI: every pixel of [x0, x1) x [y0, y1) holds one supersegment
 * [front, back] of colour rgb and opacity alpha_p = 1 - exp(-sigma mu_p)
 * (a medium of constant extinction sigma; sigma < 0: alpha = -sigma for
 * every pixel). Exits the test on allocation failure. */
vdi_image *stab_block(const vdi_header *h, uint32_t x0, uint32_t x1, uint32_t y0,
                      uint32_t y1, double front, double back, double sigma,
                      const float rgb[3]);

/* A 1 x 1 orthographic VDI (the pixel is the unit square about the -z
 * axis, the eye at the origin) holding the list l of n supersegments. */
vdi_image *stab_one_pixel(const vdi_segment *l, uint32_t n, double znear, double zfar);
/* The 4096 x 4096 case: a dense 64 x 64 centre patch and a sparse grid. */
vdi_image *stab_big_image(vdi_header *g);
/* An orthographic w x h view of the point c from the direction
 * (sin th, 0, cos th), th in degrees from the generating axis +z. */
void stab_oblique(const double c[3], double th_deg, double half, uint32_t w, uint32_t h,
                  double view[16], double proj[16]);

/* ---- the _Float16 (mediump) model of the fragment math (half.c) --------- */
void stab_half_cases(void);

#endif
