/* vdi_mpi.c — `mpirun -np N build/bin/vdi-mpi encode INPUT -o OUT.vdi
 * [the flags of vdi encode]` (../shared/CLI.md): the encoder across N MPI
 * ranks, one brick per rank, sort-last exchange of the lists, one file.
 *
 *   1. Occupancy. Each rank reads a slab of 8^3-cell block rows (raw and
 *      uncompressed NRRD: only its bytes) and finds each block's min/max;
 *      an Allreduce gives the whole volume's range (unless --range), the
 *      transfer function marks the non-empty blocks, an Allgatherv gives
 *      every rank the block grid (1 byte per block).
 *   2. Bricks. Every rank computes the same k-d split balanced by
 *      non-empty blocks (vdi_brick_split) and raycasts its brick with the
 *      whole volume's camera and normalisation (vdi_volume_load_brick,
 *      vdi_raycast with opt.brick), the partial VDI of `vdi encode --brick`.
 *   3. Sort-last exchange. Tile t of the image (the file's tiles) belongs
 *      to rank t mod N; each rank sends every other rank the lists of its
 *      tiles (per pixel: a u32 count and the quantized supersegments) with
 *      one MPI_Alltoall of sizes and one MPI_Alltoallv.
 *   4. Merge. Each rank merges its tiles' lists with vdi_merge_pixel, the
 *      code of `vdi merge`, the bricks in their canonical order.
 *   5. One file. Rank 0 gathers the merged tiles (MPI_Gatherv) and writes
 *      through a temporary file and rename (vdi_write_path): the output
 *      has the bytes `vdi merge` writes for the same bricks.
 *
 * After every step the ranks agree on success (an Allreduce); if any rank
 * failed, the lowest failing rank's message is broadcast, rank 0 prints it
 * and every rank exits 2 with nothing written. MPI stays in this file:
 * the libraries and `vdi` do not link it. */
#include "cli.h"
#include "encode_brick.h"
#include "vdi_encoder.h"

#include <math.h>
#include <mpi.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <fcntl.h>
#include <unistd.h>

#define BLOCK 8           /* cells per block edge of the balance */
#define MSG 512

typedef struct job {
    const char *input, *out, *tfname;
    cli_camera cam;
    vdi_raycast_options ro;
    encode_brick eb;      /* --range and --shade only */
    int json;
} job;

static int rank, nranks;

static void usage(FILE *f)
{
    fprintf(f,
            "usage: mpirun -np N vdi-mpi encode INPUT -o OUT.vdi [camera] [--tf NAME|FILE]\n"
            "                [--step S] [--shade] [--gamma G] [--max-per-list K]\n"
            "                [--cap merge|resegment|smear] [--range MIN,MAX] [--threads N] [--json]\n\n"
            "The encoder of `vdi encode` across N MPI ranks: one brick per rank (a k-d\n"
            "split balanced by non-empty 8^3 blocks), the lists exchanged tile by tile\n"
            "(MPI_Alltoallv) and merged as `vdi merge` does, one file written by rank 0.\n"
            "Flags as `vdi encode --help`; --budget and --image are not offered (one gamma\n"
            "for every brick; no image is composited). --threads defaults to all cores\n"
            "per rank. --json: the fields of vdi encode, ranks, and per_rank: brick,\n"
            "exchange_bytes (sent to other ranks), peak_rss_kib (getrusage), the\n"
            "supersegments and nonempty_lists of its partial VDI, and the ms of each step:\n"
            "occupancy_ms, load_ms, raycast_ms, wait_ms (for the slowest rank, after the\n"
            "raycast and after the merge), exchange_ms, merge_ms, gather_ms.\n");
}

/* Every rank parses the same argv; only rank 0 speaks. */
static int parse(int argc, char **argv, job *j)
{
    int i;
    long n;
    const char *v;
    memset(j, 0, sizeof *j);
    cli_camera_defaults(&j->cam);
    j->ro.seg.gamma = 0.05;   /* vdi encode's default (cmd_encode.c) */
    if (argc < 2 || strcmp(argv[1], "encode") != 0) {
        if (argc >= 2 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
            if (rank == 0)
                usage(stdout);
            return -1;
        }
        if (rank == 0)
            fprintf(stderr, "vdi-mpi: the one command is 'encode' (vdi-mpi --help)\n");
        return CLI_USAGE;
    }
    for (i = 2; i < argc; i++) {
        const char *a = argv[i];
        int c = cli_camera_flag(&j->cam, argc, argv, &i);
        if (c < 0)
            return CLI_USAGE;
        if (c > 0)
            continue;
        if ((c = encode_brick_flag(&j->eb, "mpi", argc, argv, &i)) != 0) {
            if (c < 0)
                return CLI_USAGE;
            if (j->eb.given) {
                cli_error(CLI_USAGE, "mpi", "--brick: vdi-mpi chooses the bricks");
                return CLI_USAGE;
            }
            continue;
        }
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            if (rank == 0)
                usage(stdout);
            return -1;
        } else if (strcmp(a, "--json") == 0) {
            j->json = 1;
        } else if (strcmp(a, "--shade") == 0) {
            j->ro.shade.model = VDI_SHADE_LAMBERT;
            j->eb.shade = 1;
        } else if (strcmp(a, "-o") == 0) {
            if (!(j->out = cli_value(argc, argv, &i)))
                return CLI_USAGE;
        } else if (strcmp(a, "--tf") == 0) {
            if (!(j->tfname = cli_value(argc, argv, &i)))
                return CLI_USAGE;
        } else if (strcmp(a, "--step") == 0 || strcmp(a, "--gamma") == 0) {
            double *dst = a[2] == 's' ? &j->ro.step : &j->ro.seg.gamma;
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (!cli_parse_double(v, dst) || *dst < 0.0 ||
                (a[2] == 's' && !(*dst >= 0.01 && *dst <= 100.0))) {
                cli_error(CLI_USAGE, "mpi", "%s: bad value '%s' (see vdi encode --help)", a, v);
                return CLI_USAGE;
            }
        } else if (strcmp(a, "--max-per-list") == 0 || strcmp(a, "--threads") == 0) {
            int k = a[2] == 'm';
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (!cli_parse_int(v, k ? 0 : 1, k ? 65535 : 256, &n)) {
                cli_error(CLI_USAGE, "mpi", "%s: bad value '%s' (see vdi encode --help)", a, v);
                return CLI_USAGE;
            }
            if (k)
                j->ro.seg.max_per_list = (uint32_t)n;
            else
                j->ro.threads = (int)n;
        } else if (strcmp(a, "--cap") == 0) {
            if (!(v = cli_value(argc, argv, &i)))
                return CLI_USAGE;
            if (strcmp(v, "merge") == 0)
                j->ro.seg.cap = VDI_CAP_MERGE;
            else if (strcmp(v, "resegment") == 0)
                j->ro.seg.cap = VDI_CAP_RESEGMENT;
            else if (strcmp(v, "smear") == 0)
                j->ro.seg.cap = VDI_CAP_SMEAR;
            else {
                cli_error(CLI_USAGE, "mpi", "--cap wants merge, resegment or smear, got '%s'", v);
                return CLI_USAGE;
            }
        } else if (strcmp(a, "--budget") == 0 || strcmp(a, "--budget-mode") == 0 ||
                   strcmp(a, "--image") == 0) {
            cli_error(CLI_USAGE, "mpi", "%s is not offered by vdi-mpi (see --help)", a);
            return CLI_USAGE;
        } else if (a[0] == '-' && a[1] != '\0') {
            cli_error(CLI_USAGE, "mpi", "unknown flag '%s'", a);
            return CLI_USAGE;
        } else if (!j->input) {
            j->input = a;
        } else {
            cli_error(CLI_USAGE, "mpi", "too many arguments ('%s')", a);
            return CLI_USAGE;
        }
    }
    if (!j->input || !j->out) {
        cli_error(CLI_USAGE, "mpi", "needs INPUT and -o OUT.vdi");
        return CLI_USAGE;
    }
    j->ro.want_vdi = 1;
    j->ro.no_image = 1;
    return CLI_OK;
}

/* 1 when every rank succeeded; otherwise rank 0 prints the lowest failing
 * rank's message and every rank returns 0. */
static int agree(int ok, const char *msg)
{
    int me = ok ? nranks : rank, first;
    char buf[MSG];
    MPI_Allreduce(&me, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (first == nranks)
        return 1;
    memset(buf, 0, sizeof buf);
    if (rank == first)
        snprintf(buf, sizeof buf, "%s", msg);
    MPI_Bcast(buf, MSG, MPI_CHAR, first, MPI_COMM_WORLD);
    if (rank == 0)
        fprintf(stderr, "vdi-mpi: rank %d of %d: %s\n", first, nranks, buf);
    return 0;
}

/* Step 1: this rank's rows of blocks; their min/max, and the range. */
typedef struct occupancy {
    uint32_t nb[3], bz0, bz1;   /* block grid; this rank's block rows */
    float *mn, *mx;             /* per block of this rank's rows */
    float vmin, vmax;           /* of this rank's voxels */
} occupancy;

static int occupancy_local(const job *j, const uint32_t dim[3], occupancy *oc, char *msg)
{
    vdi_volume *slab = NULL;
    vdi_brick br;
    vdi_enc_error ee;
    uint32_t lo[3] = { 0, 0, 0 }, hi[3], bx, by, bz, i;
    size_t nblk;
    for (i = 0; i < 3; i++)
        oc->nb[i] = (dim[i] - 1 + BLOCK - 1) / BLOCK;
    oc->bz0 = (uint32_t)((uint64_t)oc->nb[2] * rank / nranks);
    oc->bz1 = (uint32_t)((uint64_t)oc->nb[2] * (rank + 1) / nranks);
    oc->vmin = 1.0f;
    oc->vmax = 0.0f;   /* empty: no rows */
    nblk = (size_t)oc->nb[0] * oc->nb[1] * (oc->bz1 - oc->bz0);
    oc->mn = (float *)malloc((nblk ? nblk : 1) * sizeof *oc->mn);
    oc->mx = (float *)malloc((nblk ? nblk : 1) * sizeof *oc->mx);
    if (!oc->mn || !oc->mx) {
        snprintf(msg, MSG, "out of memory (block table)");
        return 0;
    }
    if (!nblk)
        return 1;
    /* The voxels of cells [bz0 B, bz1 B): voxels bz0 B .. bz1 B inclusive. */
    hi[0] = dim[0];
    hi[1] = dim[1];
    lo[2] = oc->bz0 * BLOCK;
    hi[2] = oc->bz1 * BLOCK + 1 < dim[2] ? oc->bz1 * BLOCK + 1 : dim[2];
    if (vdi_volume_load_brick(j->input, NULL, lo, hi, 0, &slab, &br, &ee) != VDI_ENC_OK) {
        snprintf(msg, MSG, "%s", ee.message);
        return 0;
    }
    oc->vmin = slab->vmin;
    oc->vmax = slab->vmax;
    for (bz = oc->bz0; bz < oc->bz1; bz++)
        for (by = 0; by < oc->nb[1]; by++)
            for (bx = 0; bx < oc->nb[0]; bx++) {
                uint32_t a[3] = { bx * BLOCK, by * BLOCK, bz * BLOCK }, b[3], x, y, z;
                float mn = INFINITY, mx = -INFINITY;
                size_t k = ((size_t)(bz - oc->bz0) * oc->nb[1] + by) * oc->nb[0] + bx;
                for (i = 0; i < 3; i++)
                    b[i] = a[i] + BLOCK < dim[i] - 1 ? a[i] + BLOCK : dim[i] - 1;
                for (z = a[2]; z <= b[2]; z++)
                    for (y = a[1]; y <= b[1]; y++) {
                        const float *row = slab->data +
                                           ((size_t)(z - br.origin[2]) * slab->dim[1] +
                                            (y - br.origin[1])) * slab->dim[0] - br.origin[0];
                        for (x = a[0]; x <= b[0]; x++) {
                            if (row[x] < mn) mn = row[x];
                            if (row[x] > mx) mx = row[x];
                        }
                    }
                oc->mn[k] = mn;
                oc->mx[k] = mx;
            }
    vdi_volume_destroy(slab);
    return 1;
}

/* Milliseconds of each step on this rank (the report's per_rank). */
enum { PH_OCCUPANCY, PH_LOAD, PH_RAYCAST, PH_WAIT, PH_EXCHANGE, PH_MERGE, PH_GATHER,
       PH_COUNT };
static const char *const phase_names[PH_COUNT] = { "occupancy_ms", "load_ms", "raycast_ms",
                                                   "wait_ms", "exchange_ms", "merge_ms",
                                                   "gather_ms" };
static double phase_ms[PH_COUNT], phase_last;

static void lap(int phase)
{
    double now = cli_now_ms();
    phase_ms[phase] += now - phase_last;
    phase_last = now;
}

static double peak_rss_kib(void)
{
    struct rusage ru;
    return getrusage(RUSAGE_SELF, &ru) == 0 ? (double)ru.ru_maxrss : 0.0;
}

/* Appends n bytes to a growing buffer; 0 when it cannot grow. */
typedef struct buf {
    unsigned char *p;
    size_t n, cap;
} buf;

static int put(buf *b, const void *src, size_t n)
{
    if (n == 0)
        return 1;
    if (b->n + n > b->cap) {
        size_t ncap = b->cap ? b->cap : 65536;
        unsigned char *np;
        while (ncap < b->n + n)
            ncap *= 2;
        np = (unsigned char *)realloc(b->p, ncap);
        if (!np)
            return 0;
        b->p = np;
        b->cap = ncap;
    }
    memcpy(b->p + b->n, src, n);
    b->n += n;
    return 1;
}

/* The pixels of tile t, row by row: calls fn for each. */
typedef struct tiling {
    uint32_t W, H, tw, th, ntx, nty;
} tiling;

static void tile_rect(const tiling *tl, uint32_t t, uint32_t *x0, uint32_t *y0, uint32_t *x1,
                      uint32_t *y1)
{
    *x0 = (t % tl->ntx) * tl->tw;
    *y0 = (t / tl->ntx) * tl->th;
    *x1 = *x0 + tl->tw < tl->W ? *x0 + tl->tw : tl->W;
    *y1 = *y0 + tl->th < tl->H ? *y0 + tl->th : tl->H;
}

/* The exchange format of one tile's lists (steps 3 and 5): a u32 count of
 * its supersegments; when not 0, a u32 count per pixel (row by row) and
 * the codes, list by list. An empty tile costs 4 bytes. */
static int put_tile(buf *b, const uint32_t *counts, uint32_t npix, const vdi_qsegment *seg)
{
    uint32_t total = 0, k;
    for (k = 0; k < npix; k++)
        total += counts[k];
    return put(b, &total, sizeof total) &&
           (total == 0 || (put(b, counts, (size_t)npix * sizeof *counts) &&
                           put(b, seg, (size_t)total * sizeof *seg)));
}

/* Reads the tile at *at (advancing it): counts[npix] and *seg. */
static void get_tile(const unsigned char *base, size_t *at, uint32_t npix, uint32_t *counts,
                     const vdi_qsegment **seg)
{
    uint32_t total;
    memcpy(&total, base + *at, sizeof total);
    *at += sizeof total;
    if (total == 0) {
        memset(counts, 0, (size_t)npix * sizeof *counts);
        *seg = NULL;
        return;
    }
    memcpy(counts, base + *at, (size_t)npix * sizeof *counts);
    *at += (size_t)npix * sizeof *counts;
    *seg = (const vdi_qsegment *)(const void *)(base + *at);
    *at += (size_t)total * sizeof **seg;
}

/* Step 3: the lists of dest's tiles. */
static int pack(const vdi_image *img, const tiling *tl, int dest, uint32_t *counts, buf *b)
{
    uint32_t t, x, y, x0, y0, x1, y1;
    for (t = (uint32_t)dest; t < tl->ntx * tl->nty; t += (uint32_t)nranks) {
        buf segs = { NULL, 0, 0 };
        uint32_t k = 0;
        int ok = 1;
        tile_rect(tl, t, &x0, &y0, &x1, &y1);
        for (y = y0; y < y1 && ok; y++)
            for (x = x0; x < x1 && ok; x++) {
                uint64_t p = (uint64_t)y * tl->W + x;
                counts[k] = (uint32_t)(img->offsets[p + 1] - img->offsets[p]);
                ok = put(&segs, img->qseg + img->offsets[p], (size_t)counts[k] * sizeof *img->qseg);
                k++;
            }
        ok = ok && put_tile(b, counts, k, (const vdi_qsegment *)(void *)segs.p);
        free(segs.p);
        if (!ok)
            return 0;
    }
    return 1;
}

int main(int argc, char **argv)
{
    job j;
    char msg[MSG] = "";
    int ok = 1, rc, r, i, *scount = NULL, *rcount = NULL, *sdisp = NULL, *rdisp = NULL;
    uint32_t dim[3] = { 0, 0, 0 }, (*blo)[3] = NULL, (*bhi)[3] = NULL, t;
    double spacing[3], bmin[3], bmax[3], t0, t_all, write_ms = 0.0;
    vdi_tf tf;
    vdi_volume units;
    vdi_enc_error ee;
    occupancy oc;
    unsigned char *flags = NULL, *mine = NULL;
    uint64_t nblocks = 0, sent = 0, nseg_partial = 0, ne_partial = 0;
    vdi_volume *vol = NULL;
    vdi_brick br;
    vdi_header hdr;
    vdi_raycast_output res;
    vdi_partial *parts = NULL;
    size_t *order = NULL, *pos = NULL;
    buf sb = { NULL, 0, 0 }, merged = { NULL, 0, 0 };
    unsigned char *rb = NULL, *all = NULL;
    vdi_merger *mg = NULL;
    vdi_image *outimg = NULL;
    uint32_t *tcounts = NULL;   /* one tile's list lengths */
    tiling tl;

    MPI_Init(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &nranks);
    memset(&oc, 0, sizeof oc);
    memset(&res, 0, sizeof res);
    {
        /* Every rank parses the same argv; rank 0 alone prints what it says. */
        int saved = rank ? dup(2) : -1, null = rank ? open("/dev/null", O_WRONLY) : -1;
        if (null >= 0)
            dup2(null, 2);
        rc = parse(argc, argv, &j);
        if (saved >= 0)
            dup2(saved, 2);
        if (saved >= 0)
            close(saved);
        if (null >= 0)
            close(null);
    }
    if (rc != CLI_OK) {   /* every rank parsed the same argv: no agreement needed */
        MPI_Finalize();
        return rc < 0 ? CLI_OK : rc;
    }
    MPI_Barrier(MPI_COMM_WORLD);
    t_all = phase_last = cli_now_ms();

    /* Step 1: the size, the TF, the occupancy and the range. */
    memset(&units, 0, sizeof units);   /* only its hu flag: the preset's form */
    if (vdi_volume_probe(j.input, NULL, dim, spacing, &units.hu, &ee) != VDI_ENC_OK) {
        ok = 0;
        snprintf(msg, sizeof msg, "%s", ee.message);
    } else if (vdi_tf_resolve_for(j.tfname ? j.tfname : encode_default_tf(j.input), &units,
                                  &tf, &ee) != VDI_ENC_OK) {
        ok = 0;
        snprintf(msg, sizeof msg, "%s", ee.message);
    } else if (dim[0] < 2 || dim[1] < 2 || dim[2] < 2) {
        ok = 0;
        snprintf(msg, sizeof msg, "%s: needs at least 2 voxels per axis", j.input);
    }
    if (!agree(ok, msg))
        goto fail;
    ok = occupancy_local(&j, dim, &oc, msg);
    if (!agree(ok, msg))
        goto fail;
    {
        float lo = oc.vmin, hi = oc.vmax, vmin, vmax;
        if (oc.bz1 == oc.bz0) {   /* no rows: neutral elements */
            lo = INFINITY;
            hi = -INFINITY;
        }
        MPI_Allreduce(&lo, &vmin, 1, MPI_FLOAT, MPI_MIN, MPI_COMM_WORLD);
        MPI_Allreduce(&hi, &vmax, 1, MPI_FLOAT, MPI_MAX, MPI_COMM_WORLD);
        if (j.eb.range_given) {
            vmin = (float)j.eb.vmin;
            vmax = (float)j.eb.vmax;
        }
        j.eb.vmin = vmin;
        j.eb.vmax = vmax;
        j.eb.range_given = 1;
    }
    nblocks = (uint64_t)oc.nb[0] * oc.nb[1] * oc.nb[2];
    scount = (int *)calloc((size_t)nranks, sizeof *scount);
    rcount = (int *)calloc((size_t)nranks, sizeof *rcount);
    sdisp = (int *)calloc((size_t)nranks, sizeof *sdisp);
    rdisp = (int *)calloc((size_t)nranks, sizeof *rdisp);
    flags = (unsigned char *)malloc((size_t)nblocks);
    mine = (unsigned char *)malloc((size_t)oc.nb[0] * oc.nb[1] * (oc.bz1 - oc.bz0) + 1);
    blo = (uint32_t (*)[3])calloc((size_t)nranks, sizeof *blo);
    bhi = (uint32_t (*)[3])calloc((size_t)nranks, sizeof *bhi);
    parts = (vdi_partial *)calloc((size_t)nranks, sizeof *parts);
    order = (size_t *)calloc((size_t)nranks, sizeof *order);
    pos = (size_t *)calloc((size_t)nranks, sizeof *pos);
    ok = scount && rcount && sdisp && rdisp && flags && mine && blo && bhi && parts &&
         order && pos && nblocks < (uint64_t)1 << 31;
    if (!ok)
        snprintf(msg, sizeof msg, "out of memory (block grid of %llu)",
                 (unsigned long long)nblocks);
    if (!agree(ok, msg))
        goto fail;
    {
        size_t k, nm = (size_t)oc.nb[0] * oc.nb[1] * (oc.bz1 - oc.bz0);
        for (k = 0; k < nm; k++)
            mine[k] = (unsigned char)vdi_tf_visible(&tf, oc.mn[k], oc.mx[k], j.eb.vmin,
                                                    j.eb.vmax);
        for (i = 0; i < nranks; i++) {
            uint32_t z0 = (uint32_t)((uint64_t)oc.nb[2] * i / nranks);
            uint32_t z1 = (uint32_t)((uint64_t)oc.nb[2] * (i + 1) / nranks);
            rcount[i] = (int)((uint64_t)oc.nb[0] * oc.nb[1] * (z1 - z0));
            rdisp[i] = (int)((uint64_t)oc.nb[0] * oc.nb[1] * z0);
        }
        MPI_Allgatherv(mine, (int)nm, MPI_UNSIGNED_CHAR, flags, rcount, rdisp,
                       MPI_UNSIGNED_CHAR, MPI_COMM_WORLD);
    }
    free(oc.mn);
    free(oc.mx);
    oc.mn = oc.mx = NULL;

    lap(PH_OCCUPANCY);
    /* Step 2: the split, this rank's brick, its raycast. */
    ok = vdi_brick_split(dim, BLOCK, oc.nb, flags, (uint32_t)nranks, blo, bhi, &ee) == VDI_ENC_OK;
    if (!ok)
        snprintf(msg, sizeof msg, "%.150s: %.350s", j.input, ee.message);
    if (!agree(ok, msg))
        goto fail;
    j.eb.given = 1;
    memcpy(j.eb.lo, blo[rank], sizeof j.eb.lo);
    memcpy(j.eb.hi, bhi[rank], sizeof j.eb.hi);
    ok = encode_brick_load(&j.eb, "mpi", j.input, &vol, &br, bmin, bmax, msg, sizeof msg) ==
         CLI_OK;
    if (!agree(ok, msg))
        goto fail;
    if (rank == 0 && br.read_whole)
        fprintf(stderr, "vdi-mpi: note: %s is not raw or uncompressed NRRD: every rank "
                        "loads it whole (twice)\n", j.input);
    memset(&hdr, 0, sizeof hdr);
    if (vdi_camera_orbit(&j.cam.orbit, bmin, bmax, j.cam.width, j.cam.height, &hdr) != VDI_OK) {
        ok = 0;
        snprintf(msg, sizeof msg, "%s: no camera for this volume (is it flat?)", j.input);
    }
    hdr.width = j.cam.width;
    hdr.height = j.cam.height;
    j.ro.brick = &br;
    lap(PH_LOAD);
    if (ok && vdi_raycast(vol, &tf, &hdr, &j.ro, &res, &ee) != VDI_ENC_OK) {
        ok = 0;
        snprintf(msg, sizeof msg, "%.150s: %.350s", j.input, ee.message);
    }
    lap(PH_RAYCAST);
    /* The meta of `vdi encode --brick`, in its order, so that the merged
     * meta is the one `vdi merge` writes. */
    /* As vdi encode: opacity code 0 changes no pixel from any view (vdi.h),
     * so the partial lists leave them out before the exchange. */
    if (ok && (vdi_image_drop_transparent(res.vdi, NULL) != VDI_OK ||
               vdi_image_set_meta(res.vdi, "source", j.input) != VDI_OK ||
               encode_brick_meta(res.vdi, &br, vol, &j.ro, res.gamma, "mpi", j.out) != CLI_OK ||
               vdi_image_quantize(res.vdi) != VDI_OK)) {
        ok = 0;
        snprintf(msg, sizeof msg, "out of memory (partial VDI)");
    }
    vdi_volume_destroy(vol);
    vol = NULL;
    if (!agree(ok, msg))
        goto fail;
    lap(PH_WAIT);   /* for the slowest raycast */
    free(res.vdi->seg);   /* the float form is not sent */
    res.vdi->seg = NULL;
    nseg_partial = res.vdi->count;
    ne_partial = res.nonempty_lists;
    for (i = 0; i < nranks; i++) {
        memcpy(parts[i].lo, blo[i], sizeof parts[i].lo);
        memcpy(parts[i].hi, bhi[i], sizeof parts[i].hi);
    }
    vdi_brick_order(parts, (size_t)nranks, order);
    for (i = 0; i < nranks; i++)
        pos[order[i]] = (size_t)i;   /* rank -> place in the canonical order */

    /* Step 3: the exchange. */
    tl.W = res.vdi->h.width;
    tl.H = res.vdi->h.height;
    tl.tw = res.vdi->h.tile_width;
    tl.th = res.vdi->h.tile_height;
    tl.ntx = (tl.W + tl.tw - 1) / tl.tw;
    tl.nty = (tl.H + tl.th - 1) / tl.th;
    tcounts = (uint32_t *)malloc((size_t)tl.tw * tl.th * sizeof *tcounts);
    for (i = 0; i < nranks && ok; i++) {
        size_t before = sb.n;
        ok = tcounts && pack(res.vdi, &tl, i, tcounts, &sb) && sb.n - before <= 0x7fffffff &&
             sb.n <= 0x7fffffff;
        scount[i] = (int)(sb.n - before);
        sdisp[i] = (int)before;
        if (i != rank)
            sent += sb.n - before;
    }
    if (!ok)
        snprintf(msg, sizeof msg, "out of memory or over 2 GiB (send buffer of %zu bytes)", sb.n);
    if (!agree(ok, msg))
        goto fail;
    MPI_Alltoall(scount, 1, MPI_INT, rcount, 1, MPI_INT, MPI_COMM_WORLD);
    {
        uint64_t total = 0;
        for (i = 0; i < nranks; i++) {
            rdisp[i] = (int)total;
            total += (uint64_t)rcount[i];
        }
        ok = total <= 0x7fffffff && (rb = (unsigned char *)malloc((size_t)total + 1)) != NULL;
        if (!ok)
            snprintf(msg, sizeof msg, "out of memory (receive buffer of %llu bytes)",
                     (unsigned long long)total);
    }
    if (!agree(ok, msg))
        goto fail;
    MPI_Alltoallv(sb.p, scount, sdisp, MPI_BYTE, rb, rcount, rdisp, MPI_BYTE, MPI_COMM_WORLD);
    lap(PH_EXCHANGE);
    free(sb.p);
    sb.p = NULL;

    /* Step 4: merge this rank's tiles, the sources in canonical order. */
    {
        vdi_partial enc;
        size_t npx = (size_t)tl.tw * tl.th;
        const vdi_qsegment **lists = (const vdi_qsegment **)calloc((size_t)nranks, sizeof *lists);
        const vdi_qsegment **segs = (const vdi_qsegment **)calloc((size_t)nranks, sizeof *segs);
        uint32_t *counts = (uint32_t *)calloc((size_t)nranks, sizeof *counts);
        uint32_t *cnt = (uint32_t *)calloc((size_t)nranks * npx, sizeof *cnt);
        size_t *cur = (size_t *)calloc((size_t)nranks, sizeof *cur);
        buf tsegs = { NULL, 0, 0 };
        ok = lists && segs && counts && cnt && cur &&
             vdi_partial_get_meta(res.vdi->meta, res.vdi->meta_count, j.out, &enc, &ee) ==
                 VDI_ENC_OK &&
             vdi_merger_create(&res.vdi->h, &enc, &mg) == VDI_ENC_OK;
        for (i = 0; i < nranks && ok; i++)
            cur[i] = (size_t)rdisp[i];
        for (t = (uint32_t)rank; ok && t < tl.ntx * tl.nty; t += (uint32_t)nranks) {
            uint32_t x, y, x0, y0, x1, y1, k = 0, npix;
            tile_rect(&tl, t, &x0, &y0, &x1, &y1);
            npix = (x1 - x0) * (y1 - y0);
            for (i = 0; i < nranks; i++)
                get_tile(rb, &cur[i], npix, cnt + (size_t)i * npx, &segs[i]);
            tsegs.n = 0;
            for (y = y0; y < y1 && ok; y++)
                for (x = x0; x < x1 && ok; x++, k++) {
                    const vdi_qsegment *o;
                    uint32_t no;
                    for (i = 0; i < nranks; i++) {
                        counts[pos[i]] = cnt[(size_t)i * npx + k];
                        lists[pos[i]] = segs[i];
                        if (segs[i])
                            segs[i] += counts[pos[i]];
                    }
                    ok = vdi_merge_pixel(mg, x, y, lists, counts, (uint32_t)nranks, &o, &no) ==
                             VDI_ENC_OK && put(&tsegs, o, (size_t)no * sizeof *o);
                    tcounts[k] = no;
                }
            ok = ok && put_tile(&merged, tcounts, npix, (const vdi_qsegment *)(void *)tsegs.p);
        }
        if (!ok)
            snprintf(msg, sizeof msg, "merge failed (out of memory, or a list over 65535)");
        free(tsegs.p);
        free(lists);
        free(segs);
        free(counts);
        free(cnt);
        free(cur);
    }
    free(rb);
    rb = NULL;
    lap(PH_MERGE);
    if (!agree(ok, msg))
        goto fail;
    lap(PH_WAIT);   /* for the slowest merge */

    /* Step 5: gather the merged tiles to rank 0, which writes the file. */
    {
        int mine_n = (int)merged.n;
        uint64_t total = 0;
        ok = merged.n <= 0x7fffffff;
        MPI_Gather(&mine_n, 1, MPI_INT, rcount, 1, MPI_INT, 0, MPI_COMM_WORLD);
        if (rank == 0) {
            for (i = 0; i < nranks; i++) {
                rdisp[i] = (int)total;
                total += (uint64_t)rcount[i];
            }
            ok = ok && total <= 0x7fffffff &&
                 (all = (unsigned char *)malloc((size_t)total + 1)) != NULL;
            if (!ok)
                snprintf(msg, sizeof msg, "out of memory (%llu bytes of merged tiles)",
                         (unsigned long long)total);
        }
        if (!agree(ok, msg))
            goto fail;
        MPI_Gatherv(merged.p, mine_n, MPI_BYTE, all, rcount, rdisp, MPI_BYTE, 0,
                    MPI_COMM_WORLD);
        free(merged.p);
        merged.p = NULL;
    }
    if (rank == 0) {
        /* Two passes over the tiles: the counts give the offsets, then the
         * codes go to their place in raster order. */
        vdi_header h = res.vdi->h;
        size_t *cur = (size_t *)calloc((size_t)nranks, sizeof *cur);
        uint64_t *cnt = NULL, p, np = (uint64_t)tl.W * tl.H;
        int pass;
        vdi_error fe;
        h.layout = 0;
        ok = cur && vdi_image_create(&h, NULL, &outimg) == VDI_OK;
        cnt = ok ? outimg->offsets : NULL;
        for (pass = 0; pass < 2 && ok; pass++) {
            for (i = 0; i < nranks; i++)
                cur[i] = (size_t)rdisp[i];
            for (t = 0; t < tl.ntx * tl.nty; t++) {
                uint32_t x, y, x0, y0, x1, y1, k = 0, src = t % (uint32_t)nranks;
                const vdi_qsegment *sg;
                tile_rect(&tl, t, &x0, &y0, &x1, &y1);
                get_tile(all, &cur[src], (x1 - x0) * (y1 - y0), tcounts, &sg);
                for (y = y0; y < y1; y++)
                    for (x = x0; x < x1; x++, k++) {
                        p = (uint64_t)y * tl.W + x;
                        if (pass == 0) {
                            cnt[p + 1] = tcounts[k];
                        } else if (tcounts[k]) {
                            memcpy(outimg->qseg + outimg->offsets[p], sg,
                                   (size_t)tcounts[k] * sizeof *sg);
                            sg += tcounts[k];
                        }
                    }
            }
            if (pass == 0) {
                cnt[0] = 0;
                for (p = 0; p < np; p++)
                    cnt[p + 1] += cnt[p];
                ok = vdi_image_alloc(outimg, cnt[np], 0, 1) == VDI_OK;
            }
        }
        free(cur);
        free(all);
        all = NULL;
        ok = ok && vdi_merge_meta(outimg, res.vdi, (size_t)nranks) == VDI_ENC_OK;
        if (!ok)
            snprintf(msg, sizeof msg, "out of memory (the merged image)");
        lap(PH_GATHER);
        if (ok) {
            t0 = cli_now_ms();
            if (vdi_write_path(outimg, NULL, j.out, &fe) != VDI_OK) {
                ok = 0;
                snprintf(msg, sizeof msg, "%s: %s%s%s", j.out, fe.rule, fe.rule[0] ? " " : "",
                         fe.message);
            }
            write_ms = cli_now_ms() - t0;
        }
    }
    if (!agree(ok, msg))
        goto fail;

    /* The report: per rank figures gathered to rank 0. */
    {
        enum { NV = 4 + PH_COUNT };
        double mine_d[NV] = { (double)sent, peak_rss_kib(), (double)nseg_partial,
                              (double)ne_partial }, *every = NULL;
        uint32_t mybrick[6];
        uint32_t *bricks = NULL;
        memcpy(mybrick, blo[rank], sizeof blo[rank]);
        memcpy(mybrick + 3, bhi[rank], sizeof bhi[rank]);
        if (rank == 0) {
            every = (double *)calloc((size_t)nranks * NV, sizeof *every);
            bricks = (uint32_t *)calloc((size_t)nranks * 6, sizeof *bricks);
        }
        if (rank != 0)
            lap(PH_GATHER);
        memcpy(mine_d + 4, phase_ms, sizeof phase_ms);
        MPI_Gather(mine_d, NV, MPI_DOUBLE, every, NV, MPI_DOUBLE, 0, MPI_COMM_WORLD);
        MPI_Gather(mybrick, 6, MPI_UNSIGNED, bricks, 6, MPI_UNSIGNED, 0, MPI_COMM_WORLD);
        if (rank == 0 && every && bricks) {
            uint64_t p, ne = 0, bytes = 0;
            struct stat st;
            double ms = cli_now_ms() - t_all;
            FILE *f = j.json ? stderr : stdout;
            if (stat(j.out, &st) == 0)
                bytes = (uint64_t)st.st_size;
            for (p = 0; p < (uint64_t)tl.W * tl.H; p++)
                ne += outimg->offsets[p + 1] > outimg->offsets[p];
            fprintf(f, "%s: %ux%u, %llu supersegments in %llu lists, %llu bytes, %d ranks; "
                       "%.1f ms (+%.1f ms write)\n", j.out, tl.W, tl.H,
                    (unsigned long long)outimg->count, (unsigned long long)ne,
                    (unsigned long long)bytes, nranks, ms - write_ms, write_ms);
            if (j.json) {
                cli_json js;
                cli_json_begin(&js, stdout);
                cli_json_int(&js, "width", tl.W);
                cli_json_int(&js, "height", tl.H);
                cli_json_int(&js, "lists", (long long)tl.W * tl.H);
                cli_json_int(&js, "nonempty_lists", (long long)ne);
                cli_json_int(&js, "supersegments", (long long)outimg->count);
                cli_json_int(&js, "bytes", (long long)bytes);
                cli_json_num(&js, "ms", ms - write_ms);
                cli_json_num(&js, "write_ms", write_ms);
                cli_json_num(&js, "gamma", res.gamma);
                cli_json_int(&js, "ranks", nranks);
                cli_json_array_begin(&js, "per_rank");
                for (i = 0; i < nranks; i++) {
                    char b[96];
                    const uint32_t *q = bricks + 6 * i;
                    snprintf(b, sizeof b, "%u,%u,%u,%u,%u,%u", q[0], q[1], q[2], q[3], q[4],
                             q[5]);
                    cli_json_object_begin(&js);
                    cli_json_str(&js, "brick", b);
                    const double *e = every + (size_t)NV * i;
                    int ph;
                    cli_json_int(&js, "exchange_bytes", (long long)e[0]);
                    cli_json_int(&js, "peak_rss_kib", (long long)e[1]);
                    cli_json_int(&js, "supersegments", (long long)e[2]);
                    cli_json_int(&js, "nonempty_lists", (long long)e[3]);
                    for (ph = 0; ph < PH_COUNT; ph++)
                        cli_json_num(&js, phase_names[ph], e[4 + ph]);
                    cli_json_object_end(&js);
                }
                cli_json_array_end(&js);
                cli_json_end(&js);
            }
        }
        free(every);
        free(bricks);
    }
    rc = CLI_OK;
    goto done;
fail:
    rc = CLI_FAIL;
done:
    r = rc;
    vdi_merger_destroy(mg);
    vdi_image_destroy(outimg);
    vdi_raycast_output_free(&res);
    vdi_volume_destroy(vol);
    free(oc.mn);
    free(oc.mx);
    free(flags);
    free(mine);
    free(blo);
    free(bhi);
    free(parts);
    free(order);
    free(pos);
    free(scount);
    free(rcount);
    free(sdisp);
    free(rdisp);
    free(sb.p);
    free(merged.p);
    free(rb);
    free(all);
    free(tcounts);
    MPI_Finalize();
    return r;
}
