/* brick.c — the parts of a volume one process raycasts when it does not
 * hold the whole volume (spec §15): the size of an input from its header,
 * a brick read with its ghost layer, the value range in one streamed pass,
 * and the k-d split of vdi-mpi balanced by non-empty blocks. */
#include "internal.h"
#include "reader.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

/* Locates INPUT: *whole is NULL and st filled for raw and uncompressed
 * NRRD, else the whole volume. */
static vdi_enc_result locate(const char *input, const vdi_volume_limits *lim,
                             vdi__stored *st, vdi_volume **whole, vdi_enc_error *err)
{
    vdi_enc_result r = vdi__volume_locate(input, lim, st, whole, err);
    if (r == VDI_ENC_OK && !*whole && !st->path[0])
        r = vdi__enc_fail(err, VDI_ENC_ERR_ARG, "%s: nothing located", input);
    return r;
}

vdi_enc_result vdi_volume_probe(const char *input, const vdi_volume_limits *lim,
                                uint32_t dim[3], double spacing[3], int *hu,
                                vdi_enc_error *err)
{
    vdi__stored st;
    vdi_volume *whole = NULL;
    vdi_enc_result r = locate(input, lim, &st, &whole, err);
    if (r != VDI_ENC_OK)
        return r;
    if (whole) {
        memcpy(dim, whole->dim, sizeof whole->dim);
        memcpy(spacing, whole->spacing, sizeof whole->spacing);
        if (hu)
            *hu = whole->hu;
        vdi_volume_destroy(whole);
    } else {
        memcpy(dim, st.dim, sizeof st.dim);
        memcpy(spacing, st.spacing, sizeof st.spacing);
        if (hu)
            *hu = st.hu;
    }
    return VDI_ENC_OK;
}

/* Reads the voxels [a, b) of a stored volume into vol (dim b - a) from
 * their byte offsets: a row of x at a time, or, when the box spans whole
 * rows, runs of up to 64 Ki voxels of consecutive rows. */
static vdi_enc_result read_box(const vdi__stored *st, const uint32_t a[3],
                               const uint32_t b[3], vdi_volume *vol, vdi_enc_error *err)
{
    unsigned es = vdi__voxel_size(st->type);
    uint32_t nx = b[0] - a[0], y, z, rows = 1;
    unsigned char *run;
    FILE *f;
    vdi_enc_result r = VDI_ENC_OK;
    if (nx == st->dim[0] && nx < 65536u)
        rows = 65536u / nx;
    run = (unsigned char *)malloc((size_t)nx * rows * es);
    if (!run)
        return vdi__enc_fail(err, VDI_ENC_ERR_NOMEM, "%s: out of memory", st->path);
    f = fopen(st->path, "rb");
    if (!f) {
        free(run);
        return vdi__enc_fail(err, VDI_ENC_ERR_IO, "%s: cannot open", st->path);
    }
    for (z = a[2]; z < b[2] && r == VDI_ENC_OK; z++)
        for (y = a[1]; y < b[1]; y += rows) {
            /* Every factor is below 2^32 and the product is checked at load
             * against max_voxels, far below 2^63 / 4. */
            uint32_t ny = b[1] - y < rows ? b[1] - y : rows;
            size_t n = (size_t)nx * ny;
            uint64_t at = st->offset +
                          (((uint64_t)z * st->dim[1] + y) * st->dim[0] + a[0]) * es;
            float *dst = vol->data + ((size_t)(z - a[2]) * vol->dim[1] + (y - a[1])) * nx;
            if ((uint64_t)(off_t)at != at || fseeko(f, (off_t)at, SEEK_SET) != 0 ||
                fread(run, es, n, f) != n) {
                r = vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                                  "%s: data: the file ends before voxel (%u, %u, %u)",
                                  st->path, a[0], y, z);
                break;
            }
            vdi__convert_voxels(run, n, st->type, st->big_endian, dst);
        }
    fclose(f);
    free(run);
    return r;
}

vdi_enc_result vdi_volume_load_brick(const char *input, const vdi_volume_limits *lim,
                                     const uint32_t lo[3], const uint32_t hi[3], int shade,
                                     vdi_volume **out, vdi_brick *brick,
                                     vdi_enc_error *err)
{
    vdi__stored st;
    vdi_volume *whole = NULL, *vol = NULL;
    const uint32_t *dim;
    const double *sp;
    uint32_t a[3], b[3], bd[3];
    vdi_enc_result r;
    int i;
    if (!input || !lo || !hi || !out || !brick)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "brick: missing argument");
    *out = NULL;
    r = locate(input, lim, &st, &whole, err);
    if (r != VDI_ENC_OK)
        return r;
    dim = whole ? whole->dim : st.dim;
    sp = whole ? whole->spacing : st.spacing;
    for (i = 0; i < 3; i++)
        if (!(lo[i] < hi[i] && hi[i] <= dim[i])) {
            vdi_volume_destroy(whole);
            return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                                 "%s: brick %u,%u,%u,%u,%u,%u is not a non-empty box inside "
                                 "the volume's %ux%ux%u voxels",
                                 input, lo[0], lo[1], lo[2], hi[0], hi[1], hi[2], dim[0],
                                 dim[1], dim[2]);
        }
    /* Ghost layer: voxel hi for the interpolation of the cells before it,
     * one more each side for the skipping blocks' one-voxel apron, and one
     * more above for the back end of a step (of up to one voxel) that starts
     * in the brick, since the raycaster pre-integrates between a step's two
     * ends; with shade, voxels up to hi + 2 for the gradient at a step's
     * front (VDI__SHADE_GHOST_HI). */
    for (i = 0; i < 3; i++) {
        uint64_t end = (uint64_t)hi[i] + (shade ? VDI__SHADE_GHOST_HI : 2u);
        a[i] = lo[i] > 0 ? lo[i] - 1 : 0;
        b[i] = end < dim[i] ? (uint32_t)end : dim[i];
        if (b[i] - a[i] < 2) {   /* the raycaster needs two voxels per axis */
            if (b[i] < dim[i])
                b[i]++;
            else if (a[i] > 0)
                a[i]--;
        }
        bd[i] = b[i] - a[i];
    }
    r = vdi_volume_create(bd, sp, lim, &vol, err);
    if (r == VDI_ENC_OK && whole) {
        uint32_t y, z;
        for (z = 0; z < bd[2]; z++)
            for (y = 0; y < bd[1]; y++)
                memcpy(vol->data + ((size_t)z * bd[1] + y) * bd[0],
                       whole->data + ((size_t)(z + a[2]) * dim[1] + (y + a[1])) * dim[0] + a[0],
                       (size_t)bd[0] * sizeof(float));
    } else if (r == VDI_ENC_OK) {
        r = read_box(&st, a, b, vol, err);
    }
    if (r == VDI_ENC_OK) {
        vdi_volume_update_range(vol);
        vol->hu = whole ? whole->hu : st.hu;
        for (i = 0; i < 3; i++) {
            brick->lo[i] = lo[i];
            brick->hi[i] = hi[i];
            brick->full[i] = dim[i];
            brick->origin[i] = a[i];
            brick->spacing[i] = sp[i];
        }
        brick->read_whole = whole != NULL;
        *out = vol;
        vol = NULL;
    }
    vdi_volume_destroy(vol);
    vdi_volume_destroy(whole);
    return r;
}

vdi_enc_result vdi_volume_range(const char *input, const vdi_volume_limits *lim,
                                float *vmin, float *vmax, vdi_enc_error *err)
{
    enum { CHUNK = 1 << 16 };
    vdi__stored st;
    vdi_volume *whole = NULL;
    unsigned char *buf;
    float *val, mn = INFINITY, mx = -INFINITY;
    uint64_t n, done = 0;
    unsigned es;
    FILE *f;
    vdi_enc_result r;
    if (!input || !vmin || !vmax)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "range: missing argument");
    r = locate(input, lim, &st, &whole, err);
    if (r != VDI_ENC_OK)
        return r;
    if (whole) {
        *vmin = whole->vmin;
        *vmax = whole->vmax;
        vdi_volume_destroy(whole);
        return VDI_ENC_OK;
    }
    es = vdi__voxel_size(st.type);
    n = (uint64_t)st.dim[0] * st.dim[1] * st.dim[2];
    buf = (unsigned char *)malloc((size_t)CHUNK * es);
    val = (float *)malloc((size_t)CHUNK * sizeof *val);
    f = fopen(st.path, "rb");
    if (!buf || !val || !f) {
        r = vdi__enc_fail(err, f ? VDI_ENC_ERR_NOMEM : VDI_ENC_ERR_IO, "%s: %s", st.path,
                          f ? "out of memory" : "cannot open");
        goto done;
    }
    if ((uint64_t)(off_t)st.offset != st.offset || fseeko(f, (off_t)st.offset, SEEK_SET) != 0) {
        r = vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED, "%s: data: cannot seek to the voxels",
                          st.path);
        goto done;
    }
    while (done < n) {
        size_t want = (size_t)(n - done < CHUNK ? n - done : CHUNK), i;
        if (fread(buf, es, want, f) != want) {
            r = vdi__enc_fail(err, VDI_ENC_ERR_TRUNCATED,
                              "%s: data: fewer than the %llu voxels of the header", st.path,
                              (unsigned long long)n);
            goto done;
        }
        /* The same conversion as a whole read, so the range is the same. */
        vdi__convert_voxels(buf, want, st.type, st.big_endian, val);
        for (i = 0; i < want; i++) {
            if (val[i] < mn) mn = val[i];
            if (val[i] > mx) mx = val[i];
        }
        done += want;
    }
    *vmin = mn;
    *vmax = mx;
done:
    if (f)
        fclose(f);
    free(buf);
    free(val);
    return r;
}

int vdi_tf_visible(const vdi_tf *tf, double lo, double hi, double vmin, double vmax)
{
    float e[4];
    uint32_t i;
    double a = lo, b = hi;
    /* Piecewise linear: positive somewhere in [lo, hi] iff at an end or at a
     * control point inside. */
    vdi_tf_eval(tf, lo, vmin, vmax, e);
    if (e[3] > 0.0f)
        return 1;
    vdi_tf_eval(tf, hi, vmin, vmax, e);
    if (e[3] > 0.0f)
        return 1;
    if (!tf->data_units && vmax > vmin) {
        a = (lo - vmin) / (vmax - vmin);
        b = (hi - vmin) / (vmax - vmin);
    }
    for (i = 0; i < tf->count; i++)
        if (tf->points[i].value > a && tf->points[i].value < b && tf->points[i].opacity > 0.0f)
            return 1;
    return 0;
}

/* ---- the k-d split ----------------------------------------------------- */

typedef struct split_ctx {
    const uint32_t *dim, *nb;
    uint32_t block;
    const unsigned char *nonempty;
    uint32_t (*lo)[3], (*hi)[3];
    uint32_t next;
    int fail;
} split_ctx;

/* A non-empty block weighs 1024 empty ones: the split balances the
 * non-empty blocks, and empty regions are still cut evenly. */
#define BUSY 1024u

/* Weight of the blocks [a, b) (block units). */
static uint64_t box_weight(const split_ctx *s, const uint32_t a[3], const uint32_t b[3])
{
    uint64_t t = 0;
    uint32_t x, y, z;
    for (z = a[2]; z < b[2]; z++)
        for (y = a[1]; y < b[1]; y++)
            for (x = a[0]; x < b[0]; x++)
                t += s->nonempty[((uint64_t)z * s->nb[1] + y) * s->nb[0] + x] ? BUSY : 1;
    return t;
}

/* Voxel index of block face b (the last face is the volume's size). */
static uint32_t block_to_voxel(const split_ctx *s, int axis, uint32_t b)
{
    uint64_t v = (uint64_t)b * s->block;
    return b >= s->nb[axis] || v >= s->dim[axis] ? s->dim[axis] : (uint32_t)v;
}

/* The cut along `axis` whose left weight is nearest to n1 / n of the
 * total, with enough blocks on each side for its ranks; 0 if none. *dev
 * gets its distance from n1 / n of the total. */
static uint32_t best_cut(const split_ctx *s, const uint32_t a[3], const uint32_t b[3],
                         int axis, uint32_t n, uint64_t total, uint64_t *dev)
{
    uint32_t c, len = b[axis] - a[axis], other = 1, cut = 0, n1 = n / 2;
    uint64_t left = 0, want = total / n * n1 + (total % n) * n1 / n;
    int i;
    *dev = UINT64_MAX;
    for (i = 0; i < 3; i++)
        if (i != axis)
            other *= b[i] - a[i];
    for (c = 1; c < len; c++) {
        uint32_t sa[3], sb[3];
        uint64_t d;
        memcpy(sa, a, sizeof sa);
        memcpy(sb, b, sizeof sb);
        sa[axis] = a[axis] + c - 1;
        sb[axis] = a[axis] + c;
        left += box_weight(s, sa, sb);
        if ((uint64_t)c * other < n1 || (uint64_t)(len - c) * other < n - n1)
            continue;
        d = left > want ? left - want : want - left;
        if (d < *dev) {
            *dev = d;
            cut = a[axis] + c;
        }
    }
    return cut;
}

static void split_box(split_ctx *s, const uint32_t a[3], const uint32_t b[3], uint32_t n)
{
    uint32_t cut = 0, m[3];
    uint64_t total;
    int axis = 0, order[3] = { 0, 1, 2 }, i, j;
    if (n == 1) {
        for (i = 0; i < 3; i++) {
            s->lo[s->next][i] = block_to_voxel(s, i, a[i]);
            s->hi[s->next][i] = block_to_voxel(s, i, b[i]);
        }
        s->next++;
        return;
    }
    /* The axis whose best cut is nearest the wanted weight; of equal
     * ones, the longest (fewer brick faces), then x, y, z. */
    for (i = 1; i < 3; i++)
        for (j = i; j > 0 && b[order[j]] - a[order[j]] > b[order[j - 1]] - a[order[j - 1]]; j--) {
            int t = order[j];
            order[j] = order[j - 1];
            order[j - 1] = t;
        }
    total = box_weight(s, a, b);
    {
        uint64_t best = UINT64_MAX, dev;
        for (i = 0; i < 3; i++) {
            uint32_t c = best_cut(s, a, b, order[i], n, total, &dev);
            if (c && dev < best) {
                best = dev;
                cut = c;
                axis = order[i];
            }
        }
    }
    if (!cut) {   /* no axis has room for both halves: vdi_brick_split fails */
        s->fail = 1;
        return;
    }
    memcpy(m, b, sizeof m);
    m[axis] = cut;
    split_box(s, a, m, n / 2);
    memcpy(m, a, sizeof m);
    m[axis] = cut;
    split_box(s, m, b, n - n / 2);
}

vdi_enc_result vdi_brick_split(const uint32_t dim[3], uint32_t block, const uint32_t nb[3],
                               const unsigned char *nonempty, uint32_t n, uint32_t (*lo)[3],
                               uint32_t (*hi)[3], vdi_enc_error *err)
{
    split_ctx s;
    uint32_t a[3] = { 0, 0, 0 }, i;
    uint64_t blocks = 1;
    if (!dim || !nb || !nonempty || !lo || !hi || n == 0 || block == 0)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "split: missing argument");
    for (i = 0; i < 3; i++) {
        if (nb[i] == 0 || (uint64_t)(nb[i] - 1) * block >= dim[i])
            return vdi__enc_fail(err, VDI_ENC_ERR_ARG, "split: block grid does not fit");
        blocks *= nb[i];
    }
    if (blocks < n)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                             "split: %llu blocks of %u voxels cannot make %u bricks",
                             (unsigned long long)blocks, block, n);
    s.dim = dim;
    s.nb = nb;
    s.block = block;
    s.nonempty = nonempty;
    s.lo = lo;
    s.hi = hi;
    s.next = 0;
    s.fail = 0;
    split_box(&s, a, nb, n);
    if (s.fail)
        return vdi__enc_fail(err, VDI_ENC_ERR_ARG,
                             "split: the %ux%ux%u blocks cannot be cut into %u bricks",
                             nb[0], nb[1], nb[2], n);
    return VDI_ENC_OK;
}
