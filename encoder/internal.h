/* internal.h — private helpers of the encoder library (vdi__ prefix). */
#ifndef VDI_ENCODER_INTERNAL_H
#define VDI_ENCODER_INTERNAL_H

#include "vdi_encoder.h"

#include <stdarg.h>
#include <stdio.h>

/* Fills err (if any) with code and a printf-style message; returns code. */
vdi_enc_result vdi__enc_fail(vdi_enc_error *err, vdi_enc_result code,
                             const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Checked 64-bit multiply: 1 on success, 0 on overflow. */
static inline int vdi__enc_mul(uint64_t a, uint64_t b, uint64_t *out)
{
    if (a != 0 && b > UINT64_MAX / a)
        return 0;
    *out = a * b;
    return 1;
}

/* The raycaster's path into the segmenter: a ray's non-empty samples as
 * (step index, table entry), the table of colour and opacity per step, and
 * per entry {optical depth, Eq. 5 lower and upper bound} from
 * vdi__segmenter_bounds() at the segmenter's gamma. Equivalent to pushing
 * each sample (with an empty one wherever k jumps), without the per-sample
 * cache lookups. Sample k spans depths dnear + k sc .. dnear + (k + 1) sc. */
typedef struct vdi__hit {
    int64_t k;
    int li;
} vdi__hit;
void vdi__segmenter_bounds(double gamma, float alpha, double out[3]);
void vdi__segmenter_feed_hits(vdi_segmenter *s, const vdi__hit *hits, size_t n,
                              const float (*lut)[4], const double (*bounds)[3],
                              double dnear, double sc, double step);

#endif
