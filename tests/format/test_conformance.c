/* test_conformance.c — every file of spec/conformance/files through the
 * library: valid files must validate and decode to the digest of their
 * canonical dump; invalid files must fail with exactly the rule in their
 * MANIFEST line (and its second rule with every limit raised), the same by
 * vdi_validate_memory (streaming) and by vdi_read_memory + vdi_validate
 * (the model), and by vdi_validate_decode (the loaders' one pass), which
 * must also hand over every tile of a valid file once, in order, as
 * vdi_reader_decode_tile decodes it. Every file
 * is also opened and all its tiles decoded with every limit raised, which
 * must end in an error or success, never a crash.
 *   test_conformance [DIR [MIN]]   default spec/conformance/files, at least
 *                                  MIN (100) files */
#include "testutil.h"
#include "dump.h"

static void max_limits(vdi_read_options *o)
{
    memset(o, 0, sizeof *o);
    vdi_limits_max(&o->limits);
}

/* The result code that goes with each rule group (spec §13). */
static int code_fits(const char *rule, vdi_result r)
{
    if (strcmp(rule, "R-0101") == 0) return r == VDI_ERR_SIGNATURE;
    if (strcmp(rule, "R-0102") == 0) return r == VDI_ERR_TRUNCATED;
    if (strcmp(rule, "R-0104") == 0) return r == VDI_ERR_CRC;
    if (strcmp(rule, "R-0201") == 0) return r == VDI_ERR_VERSION;
    if (strcmp(rule, "R-0702") == 0) return r == VDI_ERR_OVERFLOW;
    if (strncmp(rule, "R-07", 4) == 0) return r == VDI_ERR_LIMIT;
    if (strncmp(rule, "R-02", 4) == 0) return r == VDI_ERR_HEADER;
    return r != VDI_OK && r != VDI_ERR_NOMEM && r != VDI_ERR_ARG;
}

/* vdi_validate_decode's tiles against vdi_reader_decode_tile on a second
 * reader of the same bytes. */
typedef struct handed {
    vdi_reader *ref;
    uint32_t next;
    int bad;
} handed;

static vdi_result check_tile(void *user, const vdi_tile *t)
{
    handed *h = (handed *)user;
    vdi_tile u;
    vdi_error e;
    if (vdi_reader_decode_tile(h->ref, h->next++, &u, &e) != VDI_OK ||
        u.info.index != t->info.index || u.info.x0 != t->info.x0 || u.info.y0 != t->info.y0 ||
        u.info.w != t->info.w || u.info.h != t->info.h ||
        u.info.supersegments != t->info.supersegments ||
        memcmp(u.counts, t->counts, sizeof *u.counts * (size_t)u.info.w * u.info.h) != 0 ||
        memcmp(u.qseg, t->qseg, sizeof *u.qseg * (size_t)u.info.supersegments) != 0)
        h->bad++;
    return VDI_OK;
}

/* The verdict of vdi_validate_decode on data, tiles checked as handed. */
static vdi_result validate_decode(const unsigned char *data, size_t size, handed *h,
                                  vdi_error *err)
{
    vdi_reader *rd = NULL;
    vdi_result r = vdi_reader_open(data, size, NULL, &rd, err);
    memset(h, 0, sizeof *h);
    if (r == VDI_OK && (r = vdi_reader_open(data, size, NULL, &h->ref, err)) == VDI_OK)
        r = vdi_validate_decode(rd, check_tile, h, err);
    if (r == VDI_OK && h->next != vdi_reader_tile_count(rd))
        h->bad++;
    vdi_reader_close(h->ref);
    vdi_reader_close(rd);
    return r;
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "spec/conformance/files";
    char path[1024], line[512];
    FILE *m;
    int n = 0, bad = 0, valid = 0;

    snprintf(path, sizeof path, "%s/MANIFEST", dir);
    m = fopen(path, "r");
    if (!m) {
        fprintf(stderr, "cannot open %s\n", path);
        return 1;
    }
    while (fgets(line, sizeof line, m)) {
        char name[256], expect[64], extra[64];
        unsigned char *data;
        size_t size;
        vdi_error err;
        vdi_result r;
        vdi_read_options mo;
        vdi_reader *rd;
        int k = sscanf(line, "%255s %63s %63s", name, expect, extra);
        if (k < 2)
            continue;
        n++;
        snprintf(path, sizeof path, "%s/%s", dir, name);
        if (tu_slurp(path, &data, &size) != 0) {
            fprintf(stderr, "FAIL %s: cannot read\n", name);
            bad++;
            continue;
        }
        r = vdi_validate_memory(data, size, NULL, &err);
        {
            handed hd;
            vdi_error e3;
            vdi_result r3 = validate_decode(data, size, &hd, &e3);
            if (r3 != r || hd.bad ||
                (r != VDI_OK && (strcmp(e3.rule, err.rule) != 0 ||
                                 strcmp(e3.message, err.message) != 0))) {
                fprintf(stderr, "FAIL %s: validate_decode gives %s (%s), %d tiles wrong; "
                        "validate_memory %s\n", name, r3 == VDI_OK ? "valid" : e3.rule,
                        r3 == VDI_OK ? "" : e3.message, hd.bad, r == VDI_OK ? "valid" : err.rule);
                bad++;
            }
        }
        if (strcmp(expect, "valid") == 0) {
            vdi_image *img;
            char digest[32];
            valid++;
            if (r != VDI_OK) {
                fprintf(stderr, "FAIL %s: expected valid, got %s %s\n", name, err.rule,
                        err.message);
                bad++;
            } else if (vdi_read_memory(data, size, NULL, &img, &err) != VDI_OK) {
                fprintf(stderr, "FAIL %s: read failed after validating\n", name);
                bad++;
            } else {
                dump_digest(img, digest);
                if (strcmp(digest, extra) != 0) {
                    fprintf(stderr, "FAIL %s: dump %s, expected %s\n", name, digest, extra);
                    bad++;
                }
                vdi_image_destroy(img);
            }
        } else {
            vdi_image *img = NULL;
            vdi_error e2;
            vdi_result r2;
            if (r == VDI_OK || strcmp(err.rule, expect) != 0 || !code_fits(expect, r)) {
                fprintf(stderr, "FAIL %s: expected %s, got %s (%s) %s\n", name, expect,
                        r == VDI_OK ? "valid" : err.rule, vdi_result_string(r),
                        err.message);
                bad++;
            }
            /* The model path (read, then validate) reaches the streaming
             * verdict (spec §13.1). */
            r2 = vdi_read_memory(data, size, NULL, &img, &e2);
            if (r2 == VDI_OK)
                r2 = vdi_validate(img, &e2);
            vdi_image_destroy(img);
            if (r2 != r || (r2 != VDI_OK && strcmp(e2.rule, err.rule) != 0)) {
                fprintf(stderr, "FAIL %s: read + validate gives %s, validate_memory %s\n",
                        name, r2 == VDI_OK ? "valid" : e2.rule, err.rule);
                bad++;
            }
            if (k == 3) {
                max_limits(&mo);
                r = vdi_validate_memory(data, size, &mo, &err);
                if (r == VDI_OK || strcmp(err.rule, extra) != 0) {
                    fprintf(stderr, "FAIL %s: with raised limits expected %s, got %s %s\n",
                            name, extra, r == VDI_OK ? "valid" : err.rule, err.message);
                    bad++;
                }
            }
        }
        /* Raised limits, tile by tile: bounded by the file's own bytes. */
        max_limits(&mo);
        if (vdi_reader_open(data, size, &mo, &rd, &err) == VDI_OK) {
            uint32_t t;
            for (t = 0; t < vdi_reader_tile_count(rd); t++) {
                vdi_tile tile;
                if (vdi_reader_decode_tile(rd, t, &tile, &err) != VDI_OK)
                    break;
            }
            vdi_reader_close(rd);
        }
        free(data);
    }
    fclose(m);
    printf("conformance: %d files (%d valid), %d failed\n", n, valid, bad);
    if (n < (argc > 2 ? atoi(argv[2]) : 100)) {
        fprintf(stderr, "only %d files in %s\n", n, dir);
        return 1;
    }
    return bad ? 1 : 0;
}
