/* test_damage.c — damaged real VDIs (issue 8, reliability): VDIs of the
 * phantoms (and of ../shared/data/headsq.nrrd and lidc2.nrrd when they are
 * there; a table line says when they are skipped) encoded here, then
 * damaged deterministically:
 *   - truncated at every length below the file's size;
 *   - a 4-byte window overwritten with 00 00 00 00, FF FF FF FF and the
 *     complement of the bytes, at every offset;
 *   - 1 to 8 random bit flips per file, 3000 files per VDI, xorshift32
 *     seeded 0x5eed;
 * the window and bit-flip modes once as they are (the chunk CRCs catch
 * them) and once with every damaged chunk's CRC recomputed, so that the
 * damage reaches the header, tile-index, inflate and validation code.
 * Every damaged file goes through vdi_read_memory + vdi_validate (float
 * form too) and through the tile reader (open + decode of every tile),
 * under tight vdi_limits and a counting allocator. Each must either load
 * and validate, or fail with a named rule (vdi_error.rule); never crash
 * (ASan/UBSan in the second pass of make test), never hang (alarm), never
 * leak (allocations == frees), never hold more memory than the limits
 * imply (the bound of peak_bound(), checked per file). The counts of how
 * each class of file ended are printed as a markdown table. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>

#include "damage.h"
#include "vdi.h"
#include "vdi_encoder.h"

/* ---- the counting allocator --------------------------------------------- */

typedef struct counter {
    size_t live, peak;
    uint64_t allocs, frees;
} counter;

#define HDR 16   /* keeps the payload 16-byte aligned */

static void *c_alloc(void *user, size_t size)
{
    counter *c = user;
    unsigned char *p;
    if (size > (size_t)-1 - HDR)
        return NULL;
    p = malloc(size + HDR);
    if (!p)
        return NULL;
    memcpy(p, &size, sizeof size);
    c->live += size;
    if (c->live > c->peak)
        c->peak = c->live;
    c->allocs++;
    return p + HDR;
}

static void c_free(void *user, void *ptr)
{
    counter *c = user;
    size_t size;
    if (!ptr)
        return;
    memcpy(&size, (unsigned char *)ptr - HDR, sizeof size);
    c->live -= size;
    c->frees++;
    free((unsigned char *)ptr - HDR);
}

static void *c_realloc(void *user, void *ptr, size_t size)
{
    counter *c = user;
    size_t old;
    unsigned char *p;
    if (!ptr)
        return c_alloc(user, size);
    if (size > (size_t)-1 - HDR)
        return NULL;
    memcpy(&old, (unsigned char *)ptr - HDR, sizeof old);
    p = realloc((unsigned char *)ptr - HDR, size + HDR);
    if (!p)
        return NULL;
    memcpy(p, &size, sizeof size);
    c->live = c->live - old + size;
    if (c->live > c->peak)
        c->peak = c->live;
    return p + HDR;
}

/* ---- outcomes ----------------------------------------------------------- */

#define MAX_RULES 64

typedef struct tally {
    const char *mode;
    uint64_t tried, valid, invalid, failed, unnamed, leaks, over_memory;
    size_t peak;
    char rule[MAX_RULES][8];
    uint64_t rule_count[MAX_RULES];
    int nrules;
} tally;

static void tally_rule(tally *t, const char *rule)
{
    int i;
    for (i = 0; i < t->nrules; i++)
        if (strcmp(t->rule[i], rule) == 0) {
            t->rule_count[i]++;
            return;
        }
    if (t->nrules < MAX_RULES) {
        memcpy(t->rule[t->nrules], rule, 8);
        t->rule_count[t->nrules++] = 1;
    }
}

static vdi_limits LIMITS;

/* What one read may hold at once under LIMITS: the offsets (8 bytes per
 * pixel + 1), the codes and the float form (8 + 24 bytes per
 * supersegment), the unpacked tiles and one packed/working copy of them,
 * the metadata, and zlib's inflate state with its 32 KiB window and the
 * chunk and tile tables (64 KiB each is generous for 4096 pixels). */
static size_t peak_bound(void)
{
    return (size_t)(8 * (LIMITS.max_pixels + 1) + 32 * LIMITS.max_supersegments +
                    2 * LIMITS.max_unpacked_bytes + LIMITS.max_meta_bytes) +
           3 * 65536;
}

static int failures;

/* One damaged file through both read paths. */
static void try_file(tally *t, const unsigned char *data, size_t size)
{
    counter c;
    vdi_read_options ro;
    vdi_image *img = NULL;
    vdi_reader *rd = NULL;
    vdi_error err;
    vdi_result r;
    memset(&c, 0, sizeof c);
    memset(&ro, 0, sizeof ro);
    ro.limits = LIMITS;
    ro.alloc.alloc = c_alloc;
    ro.alloc.realloc = c_realloc;
    ro.alloc.free = c_free;
    ro.alloc.user = &c;
    ro.want_float = 1;
    t->tried++;
    memset(&err, 0, sizeof err);
    r = vdi_read_memory(data, size, &ro, &img, &err);
    if (r == VDI_OK) {
        memset(&err, 0, sizeof err);
        r = vdi_validate(img, &err);
        if (r == VDI_OK)
            t->valid++;
        else
            t->invalid++;
    } else {
        t->failed++;
    }
    if (r != VDI_OK) {
        if (err.rule[0] == '\0') {
            t->unnamed++;
            if (t->unnamed <= 3)
                fprintf(stderr, "%s: size %zu: %s without a rule: %s\n", t->mode, size,
                        vdi_result_string(r), err.message);
        }
        tally_rule(t, err.rule[0] ? err.rule : "(none)");
    }
    vdi_image_destroy(img);

    /* The tile reader, as the GLES2 runtime loads files. */
    memset(&err, 0, sizeof err);
    if (vdi_reader_open(data, size, &ro, &rd, &err) == VDI_OK) {
        uint32_t i, n = vdi_reader_tile_count(rd);
        for (i = 0; i < n; i++) {
            vdi_tile tile;
            memset(&err, 0, sizeof err);
            if (vdi_reader_decode_tile(rd, i, &tile, &err) != VDI_OK) {
                if (err.rule[0] == '\0') {
                    t->unnamed++;
                    if (t->unnamed <= 3)
                        fprintf(stderr, "%s: tile %u: no rule: %s\n", t->mode, i, err.message);
                }
                break;
            }
        }
        vdi_reader_close(rd);
    } else if (err.rule[0] == '\0') {
        t->unnamed++;
        if (t->unnamed <= 3)
            fprintf(stderr, "%s: reader_open: no rule: %s\n", t->mode, err.message);
    }
    if (c.allocs != c.frees || c.live != 0)
        t->leaks++;
    if (c.peak > t->peak)
        t->peak = c.peak;
    if (c.peak > peak_bound())
        t->over_memory++;
}

static void tally_print(const tally *t)
{
    int i;
    char rules[1024];
    size_t at = 0;
    rules[0] = '\0';
    for (i = 0; i < t->nrules && at + 32 < sizeof rules; i++)
        at += (size_t)snprintf(rules + at, sizeof rules - at, "%s%s %llu", i ? ", " : "",
                               t->rule[i], (unsigned long long)t->rule_count[i]);
    printf("| %-28s | %7llu | %6llu | %7llu | %7llu | %4llu | %4llu | %8zu | %s |\n", t->mode,
           (unsigned long long)t->tried, (unsigned long long)t->valid,
           (unsigned long long)t->invalid, (unsigned long long)t->failed,
           (unsigned long long)t->unnamed, (unsigned long long)(t->leaks + t->over_memory),
           t->peak, rules);
    if (t->unnamed || t->leaks || t->over_memory) {
        failures++;
        fprintf(stderr, "FAIL %s: %llu without a rule, %llu leaks, %llu over the memory "
                "bound %zu\n", t->mode, (unsigned long long)t->unnamed,
                (unsigned long long)t->leaks, (unsigned long long)t->over_memory,
                peak_bound());
    }
}

/* ---- damage -------------------------------------------------------------- */

static void damage_all(const char *name, const unsigned char *data, size_t size)
{
    unsigned char *buf = malloc(size);
    tally t[5];
    char modes[5][64];
    size_t n, i;
    int m, fix;
    if (!buf) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
    memset(t, 0, sizeof t);
    snprintf(modes[0], 64, "%s: truncated", name);
    snprintf(modes[1], 64, "%s: window", name);
    snprintf(modes[2], 64, "%s: window, CRC fixed", name);
    snprintf(modes[3], 64, "%s: bit flips", name);
    snprintf(modes[4], 64, "%s: bit flips, CRC fixed", name);
    for (m = 0; m < 5; m++)
        t[m].mode = modes[m];

    /* The undamaged file first: it must load and validate. */
    try_file(&t[0], data, size);
    if (t[0].valid != 1) {
        failures++;
        fprintf(stderr, "FAIL %s: the undamaged file does not load and validate\n", name);
    }
    memset(&t[0], 0, sizeof t[0]);
    t[0].mode = modes[0];

    for (n = 0; n < size; n++) {
        memcpy(buf, data, n);
        try_file(&t[0], buf, n);
    }
    for (fix = 0; fix <= 1; fix++)
        for (i = 0; i + 4 <= size; i++)
            for (m = 0; m < 3; m++) {
                if (!overwrite_window(buf, data, size, i, m))
                    continue;
                if (fix)
                    fix_crcs(data, buf, size, i, i + 4);
                try_file(&t[1 + fix], buf, size);
            }
    for (fix = 0; fix <= 1; fix++)
        for (i = 0; i < 3000; i++) {
            uint32_t flips = 1 + next() % 8, k;
            memcpy(buf, data, size);
            for (k = 0; k < flips; k++) {
                size_t at = next() % size;
                buf[at] ^= (unsigned char)(1u << (next() % 8));
                if (fix)
                    fix_crcs(data, buf, size, at, at + 1);
            }
            try_file(&t[3 + fix], buf, size);
        }
    for (m = 0; m < 5; m++)
        tally_print(&t[m]);
    free(buf);
}

/* Encodes a volume at w x w into .vdi bytes (level: zlib level or
 * VDI_LEVEL_STORE). */
static unsigned char *encode(vdi_volume *vol, const char *tfname, uint32_t w, int level,
                             size_t *size)
{
    vdi_tf tf;
    vdi_orbit o;
    vdi_header cam;
    vdi_raycast_options ro;
    vdi_raycast_output out;
    vdi_write_options wo;
    vdi_enc_error eerr;
    vdi_error err;
    unsigned char *buf;
    double bmin[3], bmax[3];
    if (vdi_tf_preset(tfname, &tf) != VDI_ENC_OK)
        return NULL;
    vdi_orbit_defaults(&o);
    vdi_volume_bounds(vol, bmin, bmax);
    memset(&cam, 0, sizeof cam);
    if (vdi_camera_orbit(&o, bmin, bmax, w, w, &cam) != VDI_OK)
        return NULL;
    cam.width = cam.height = w;
    memset(&ro, 0, sizeof ro);
    ro.want_vdi = 1;
    ro.no_image = 1;
    ro.seg.gamma = 0.05;
    if (vdi_raycast(vol, &tf, &cam, &ro, &out, &eerr) != VDI_ENC_OK) {
        fprintf(stderr, "raycast: %s\n", eerr.message);
        return NULL;
    }
    memset(&wo, 0, sizeof wo);
    wo.level = level;
    buf = NULL;
    if (vdi_write_size(out.vdi, &wo, size, &err) == VDI_OK && (buf = malloc(*size)) != NULL &&
        vdi_write_memory(out.vdi, &wo, buf, *size, size, &err) != VDI_OK) {
        free(buf);
        buf = NULL;
    }
    vdi_raycast_output_free(&out);
    return buf;
}

int main(void)
{
    vdi_volume *vol = NULL;
    vdi_enc_error eerr;
    unsigned char *f;
    size_t size;
    static const char *const shared[2] = { "../shared/data/headsq.nrrd",
                                           "../shared/data/lidc2.nrrd" };
    int i;

    /* A hang is a failure: the whole run takes well under this. */
    alarm(600);
    vdi_limits_defaults(&LIMITS);
    LIMITS.max_width = 64;
    LIMITS.max_height = 64;
    LIMITS.max_pixels = 4096;
    LIMITS.max_per_list = 1024;
    LIMITS.max_supersegments = 1u << 16;
    LIMITS.max_unpacked_bytes = 1u << 20;
    LIMITS.max_meta_bytes = 4096;

    printf("| file: damage | tried | valid | invalid | failed | no rule | leak/mem | peak B | rules |\n"
           "|---|---|---|---|---|---|---|---|---|\n");
    if (vdi_volume_phantom(VDI_PHANTOM_SHEPP_LOGAN, 32, &vol, &eerr) != VDI_ENC_OK) {
        fprintf(stderr, "phantom: %s\n", eerr.message);
        return 1;
    }
    f = encode(vol, "phantom", 24, 0, &size);
    if (!f)
        return 1;
    damage_all("shepp-logan zlib", f, size);
    free(f);
    f = encode(vol, "phantom", 12, VDI_LEVEL_STORE, &size);
    if (!f)
        return 1;
    damage_all("shepp-logan stored", f, size);
    free(f);
    vdi_volume_destroy(vol);
    if (vdi_volume_phantom(VDI_PHANTOM_MARSCHNER_LOBB, 24, &vol, &eerr) != VDI_ENC_OK)
        return 1;
    f = encode(vol, "ml", 16, 0, &size);
    if (!f)
        return 1;
    damage_all("marschner-lobb zlib", f, size);
    free(f);
    vdi_volume_destroy(vol);

    for (i = 0; i < 2; i++) {
        if (access(shared[i], R_OK) != 0) {
            printf("| %s absent: skipped | | | | | | | | |\n", shared[i]);
            continue;
        }
        vol = NULL;
        if (vdi_volume_load(shared[i], NULL, &vol, &eerr) != VDI_ENC_OK) {
            fprintf(stderr, "%s: %s\n", shared[i], eerr.message);
            return 1;
        }
        f = encode(vol, "ct-bone", 16, 0, &size);
        if (!f)
            return 1;
        damage_all(i ? "lidc2 zlib" : "headsq zlib", f, size);
        free(f);
        vdi_volume_destroy(vol);
    }
    printf("\nmemory bound per file under the limits: %zu bytes\n", peak_bound());
    if (failures) {
        fprintf(stderr, "%d damage class(es) failed\n", failures);
        return 1;
    }
    return 0;
}
