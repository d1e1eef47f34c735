/* encode_brick.c — see encode_brick.h. */
#include "encode_brick.h"
#include "cli.h"

#include <stdlib.h>
#include <string.h>

const char *encode_default_tf(const char *input)
{
    if (strncmp(input, "phantom:shepp-logan", 19) == 0)
        return "phantom";
    if (strncmp(input, "phantom:marschner-lobb", 22) == 0)
        return "ml";
    return "ct-bone";
}

int encode_brick_parse(const char *s, uint32_t lo[3], uint32_t hi[3])
{
    char buf[128], *p, *c;
    long v[6];
    int i;
    if (!s || strlen(s) >= sizeof buf)
        return 0;
    strcpy(buf, s);
    p = buf;
    for (i = 0; i < 6; i++) {
        c = strchr(p, ',');
        if ((i < 5) != (c != NULL))
            return 0;
        if (c)
            *c = '\0';
        if (!cli_parse_int(p, 0, 0x7fffffffL, &v[i]))
            return 0;
        p = c ? c + 1 : p;
    }
    for (i = 0; i < 3; i++) {
        if (v[i] >= v[i + 3])
            return 0;
        lo[i] = (uint32_t)v[i];
        hi[i] = (uint32_t)v[i + 3];
    }
    return 1;
}

int encode_brick_flag(encode_brick *b, const char *cmd, int argc, char **argv, int *i)
{
    const char *v;
    if (strcmp(argv[*i], "--brick") == 0) {
        if (!(v = cli_value(argc, argv, i)))
            return -1;
        if (!encode_brick_parse(v, b->lo, b->hi)) {
            cli_error(CLI_USAGE, cmd, "--brick wants X0,Y0,Z0,X1,Y1,Z1 with X0 < X1, "
                                      "Y0 < Y1, Z0 < Z1, got '%s'", v);
            return -1;
        }
        b->given = 1;
        return 1;
    }
    if (strcmp(argv[*i], "--range") == 0) {
        char buf[128], *c;
        if (!(v = cli_value(argc, argv, i)))
            return -1;
        if (strlen(v) >= sizeof buf || !(c = strchr(strcpy(buf, v), ','))) {
            c = NULL;
        } else {
            *c = '\0';
            c++;
        }
        if (!c || !cli_parse_double(buf, &b->vmin) || !cli_parse_double(c, &b->vmax) ||
            !(b->vmin <= b->vmax)) {
            cli_error(CLI_USAGE, cmd, "--range wants MIN,MAX with MIN <= MAX, got '%s'", v);
            return -1;
        }
        b->range_given = 1;
        return 1;
    }
    return 0;
}

/* The message to msg when given, else printed. */
static int load_error(int code, const char *cmd, char *msg, size_t cap, const char *text)
{
    if (msg) {
        snprintf(msg, cap, "%s", text);
        return code;
    }
    return cli_error(code, cmd, "%s", text);
}

int encode_brick_load(const encode_brick *b, const char *cmd, const char *input,
                      vdi_volume **vol, vdi_brick *br, double bmin[3], double bmax[3],
                      char *msg, size_t cap)
{
    vdi_enc_error ee;
    vdi_enc_result er;
    float mn, mx;
    if (b->given)
        er = vdi_volume_load_brick(input, NULL, b->lo, b->hi, b->shade, vol, br, &ee);
    else
        er = vdi_volume_load(input, NULL, vol, &ee);
    if (er != VDI_ENC_OK)
        return load_error(er == VDI_ENC_ERR_ARG ? CLI_USAGE : CLI_FAIL, cmd, msg, cap,
                          ee.message);
    if (b->given && br->read_whole && !msg)
        fprintf(stderr, "vdi %s: note: %s is not raw or uncompressed NRRD: loaded whole "
                        "for the brick\n", cmd, input);
    if (b->range_given) {
        (*vol)->vmin = (float)b->vmin;
        (*vol)->vmax = (float)b->vmax;
    } else if (b->given) {
        /* The whole volume's range, in one pass that holds 64 Ki voxels. */
        er = vdi_volume_range(input, NULL, &mn, &mx, &ee);
        if (er != VDI_ENC_OK) {
            vdi_volume_destroy(*vol);
            *vol = NULL;
            return load_error(CLI_FAIL, cmd, msg, cap, ee.message);
        }
        (*vol)->vmin = mn;
        (*vol)->vmax = mx;
    }
    if (b->given) {
        vdi_volume whole;
        memset(&whole, 0, sizeof whole);
        memcpy(whole.dim, br->full, sizeof whole.dim);
        memcpy(whole.spacing, br->spacing, sizeof whole.spacing);
        vdi_volume_bounds(&whole, bmin, bmax);
    } else {
        vdi_volume_bounds(*vol, bmin, bmax);
    }
    return CLI_OK;
}

int encode_brick_meta(vdi_image *img, const vdi_brick *br, const vdi_volume *vol,
                      const vdi_raycast_options *ro, double gamma, const char *cmd,
                      const char *out)
{
    vdi_partial p;
    double voxel = br->spacing[0];
    int i;
    memset(&p, 0, sizeof p);
    for (i = 0; i < 3; i++) {
        p.lo[i] = br->lo[i];
        p.hi[i] = br->hi[i];
        p.full[i] = br->full[i];
        if (br->spacing[i] < voxel)
            voxel = br->spacing[i];
    }
    p.vmin = vol->vmin;
    p.vmax = vol->vmax;
    /* The raycaster's defaults (vdi_encoder.h) when the option is 0. */
    p.sample_length = (ro->step > 0.0 ? ro->step : 0.5) * voxel;
    p.ert = ro->ert > 0.0 ? ro->ert : 0.999;
    p.gamma = gamma;
    p.max_per_list = ro->seg.max_per_list;
    if (vdi_partial_set_meta(img, &p) != VDI_ENC_OK)
        return cli_error(CLI_FAIL, cmd, "%s: cannot set the partial meta", out);
    return CLI_OK;
}
