/* encode_brick.h — what `vdi encode` shares with vdi-mpi: the default
 * transfer function of an input, `--brick X0,Y0,Z0,X1,Y1,Z1` and `--range
 * MIN,MAX`, loading one brick of a volume with the whole volume's
 * normalisation, and the partial VDI's meta (spec §15). */
#ifndef VDI_ENCODE_BRICK_H
#define VDI_ENCODE_BRICK_H

#include <stddef.h>
#include "vdi_encoder.h"

typedef struct encode_brick {
    int given;              /* --brick */
    uint32_t lo[3], hi[3];
    int range_given;        /* --range: the normalisation, no streamed pass */
    double vmin, vmax;
    int shade;              /* --shade: the brick with the gradient's ghost
                               layer (vdi_volume_load_brick) */
} encode_brick;

/* The --tf default: phantom for shepp-logan, ml for marschner-lobb,
 * ct-bone otherwise. */
const char *encode_default_tf(const char *input);

/* Consumes --brick or --range at argv[*i]: 1 consumed, 0 not one of them,
 * -1 a bad value (usage error printed). */
int encode_brick_flag(encode_brick *b, const char *cmd, int argc, char **argv, int *i);
/* Parses "X0,Y0,Z0,X1,Y1,Z1" (six integers, X0 < X1 and so on). */
int encode_brick_parse(const char *s, uint32_t lo[3], uint32_t hi[3]);
/* Loads INPUT: with --brick only the brick and its ghost layer (br filled),
 * else the whole volume (br untouched); with --range or, for a brick, a
 * streamed pass over the input, vmin/vmax are the whole volume's. bmin/bmax
 * are the whole volume's box. Returns a CLI code; its message goes to msg
 * (cap bytes) when msg is non-NULL, else it is printed. */
int encode_brick_load(const encode_brick *b, const char *cmd, const char *input,
                      vdi_volume **vol, vdi_brick *br, double bmin[3], double bmax[3],
                      char *msg, size_t cap);
/* The meta of spec §15.1 on a partial VDI raycast with ro. */
int encode_brick_meta(vdi_image *img, const vdi_brick *br, const vdi_volume *vol,
                      const vdi_raycast_options *ro, double gamma, const char *cmd,
                      const char *out);

#endif
