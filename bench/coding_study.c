/* coding_study.c — the measurement behind filter 2 (issue 19 item 3; spec
 * §10.2, the table in spec/rationale.md, "Compression and the filter").
 *
 * For each .vdi file given, every present tile is decoded to its codes and
 * re-coded by each candidate arrangement of the unpacked tile bytes (spec
 * §9.2): each candidate is a lossless, length-preserving rearrangement of
 * the same counts, depths and colours, deflated as one zlib stream per
 * tile at the writer's level. Only the arrangement changes, so the decoded
 * codes, and with them every image, are the same for every row.
 *
 * Candidates (each row changes one thing against the row it names):
 *   f0       spec filter 0 (interleaved u16 pairs and RGBA records)
 *   f1       spec filter 1 (in-list depth delta, byte planes, channel planes)
 *   f0|f1    the smaller of the two per tile (the 1.0 writer, to a few bytes)
 *   A        f1's depths and counts, f0's interleaved RGBA
 *   B        A, depths split into three planar streams: first fronts, gaps
 *            (front - previous back) and lengths (back - front)
 *   C        B, each first front as its difference from the left pixel's
 *            first front (the upper pixel's in column 0, the previous
 *            list's when neither has one)
 *            (spec filter 2, §10.4)
 *   D        C, counts as their difference from the left pixel's count
 *   E        D, the colour of each supersegment after the first of a list
 *            as its difference from the previous (per channel, mod 256)
 *   F        D, colours in channel planes instead of interleaved
 *   G        C, colours as RGB (or L) records and an opacity plane
 *   H        C, the first front predicted by the median of the left, upper
 *            and left + upper - upper-left first fronts (LOCO-I) where all
 *            three lists are non-empty
 *   C|f0|f1  the smallest of f0, f1 and C per tile (the 1.1 writer)
 * and C again at zlib level 9 (the format allows any level). Where a tile
 * of the file is in filter 2, the study's C must equal its unpacked bytes
 * (checked and counted: the row C is the spec's filter 2).
 *
 * Bytes per supersegment count the whole file: the tiles' packed bytes as
 * the candidate makes them plus everything else of the file unchanged
 * (header, meta, index, the chunk framing and each tile's 24-byte header).
 * Encode time: arrangement + deflate; decode time: inflate (the inverse
 * arrangements are one pass over the bytes and not timed). Times are CPU
 * time over all tiles, the median of --runs runs. A second table times
 * the library itself: vdi_write_memory with and without format_1_0 and
 * vdi_read_memory of each result, interleaved run by run.
 *
 * Usage: coding_study [--level N] [--runs N] FILE.vdi...
 * Prints one markdown table per file. Exit 0, or 1 on a usage or read
 * error. */
#include "vdi.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <zlib.h>

enum cand { C_F0, C_F1, C_A, C_B, C_C, C_D, C_E, C_F, C_G, C_H, NCAND };
static const char *cand_name[NCAND] = {
    "f0", "f1", "A: f1 depths, RGBA records", "B: A + three depth streams",
    "C: B + first front from the left pixel", "D: C + counts from the left pixel",
    "E: D + colour delta in the list", "F: D + channel planes",
    "G: C + RGB records, an opacity plane", "H: C + first front by the median predictor",
};

/* One tile's codes, as the reader decodes them. */
typedef struct tile_codes {
    uint32_t w, h;
    uint64_t n, m;          /* supersegments, non-empty lists */
    const uint32_t *cnt;
    const vdi_qsegment *q;
    int contiguous, grey;
} tile_codes;

static void put16(unsigned char *base, uint64_t count, uint64_t i, uint16_t v, int planes)
{
    if (planes) {
        base[i] = (unsigned char)v;
        base[count + i] = (unsigned char)(v >> 8);
    } else {
        base[2 * i] = (unsigned char)v;
        base[2 * i + 1] = (unsigned char)(v >> 8);
    }
}

/* The candidate's unpacked bytes of one tile into d (the spec §9.2 length). */
static size_t arrange(const tile_codes *t, int c, unsigned char *d)
{
    uint64_t P = (uint64_t)t->w * t->h, n = t->n, m = t->m;
    uint64_t D = t->contiguous ? n + m : 2 * n;
    int ch = t->grey ? 2 : 4, planes16 = c != C_F0;
    int colplanes = c == C_F1 || c == C_F;
    unsigned char *cnt = d, *dep = d + 2 * P, *col = dep + 2 * D;
    /* B..F: first fronts [m], gaps [n - m] (default layout only), lengths [n] */
    uint64_t nf = m, ng = t->contiguous ? 0 : n - m;
    uint64_t kf = 0, kg = 0, kl = 0, k = 0, s = 0, p;
    unsigned char *sf = dep, *sg = sf + 2 * nf, *sl = sg + 2 * ng;
    uint16_t *first = (uint16_t *)calloc(P ? P : 1, sizeof *first);
    uint16_t lastfirst = 0;
    uint32_t x, y;
    for (p = 0, y = 0; y < t->h; y++)
        for (x = 0; x < t->w; x++, p++) {
            uint32_t np = t->cnt[p], e;
            uint16_t cv = (uint16_t)np;
            const vdi_qsegment *q = t->q + s;
            if (c >= C_D && c <= C_F)
                cv = (uint16_t)(np - (x ? t->cnt[p - 1] : y ? t->cnt[p - t->w] : 0));
            put16(cnt, P, p, cv, planes16);
            if (np)
                first[p] = q[0].front;
            for (e = 0; e < np; e++, s++) {
                const vdi_qsegment *a = &q[e];
                unsigned char v[4];
                int i;
                if (c <= C_A) {
                    uint16_t prev = e ? q[e - 1].back : 0;
                    if (!t->contiguous || e == 0) {
                        put16(dep, D, k++, c == C_F0 || e == 0 ? a->front
                                                               : (uint16_t)(a->front - prev),
                              planes16);
                    }
                    put16(dep, D, k++, c == C_F0 ? a->back : (uint16_t)(a->back - a->front),
                          planes16);
                } else {
                    if (e == 0) {
                        uint16_t pred = lastfirst;
                        if (c >= C_C) {
                            if (c == C_H && x && y && t->cnt[p - 1] && t->cnt[p - t->w] &&
                                t->cnt[p - t->w - 1]) {
                                int l = first[p - 1], u = first[p - t->w];
                                int ul = first[p - t->w - 1];
                                int lo = l < u ? l : u, hi = l < u ? u : l;
                                pred = (uint16_t)(ul >= hi ? lo : ul <= lo ? hi : l + u - ul);
                            } else if (x && t->cnt[p - 1])
                                pred = first[p - 1];
                            else if (y && t->cnt[p - t->w])
                                pred = first[p - t->w];
                        } else {
                            pred = 0;
                        }
                        put16(sf, nf, kf++, (uint16_t)(a->front - pred), 1);
                        lastfirst = a->front;
                    } else if (!t->contiguous) {
                        put16(sg, ng, kg++, (uint16_t)(a->front - q[e - 1].back), 1);
                    }
                    put16(sl, n, kl++, (uint16_t)(a->back - a->front), 1);
                }
                v[0] = a->r;
                v[1] = t->grey ? a->a : a->g;
                v[2] = a->b;
                v[3] = a->a;
                if (c == C_E && e) {
                    v[0] = (unsigned char)(v[0] - q[e - 1].r);
                    v[1] = (unsigned char)(v[1] - (t->grey ? q[e - 1].a : q[e - 1].g));
                    v[2] = (unsigned char)(v[2] - q[e - 1].b);
                    v[3] = (unsigned char)(v[3] - q[e - 1].a);
                }
                for (i = 0; i < ch; i++) {
                    if (c == C_G && i == ch - 1)
                        col[(uint64_t)(ch - 1) * n + s] = v[i];
                    else if (c == C_G)
                        col[(uint64_t)(ch - 1) * s + i] = v[i];
                    else if (colplanes)
                        col[(uint64_t)i * n + s] = v[i];
                    else
                        col[(uint64_t)ch * s + i] = v[i];
                }
            }
        }
    free(first);
    return (size_t)(2 * P + 2 * D + (uint64_t)ch * n);
}

/* 1 when tile i of the file is in filter 2 and its unpacked bytes are
 * raw, 0 when it is in filter 2 and they differ, -1 when it is not in
 * filter 2. */
static int file_tile_is(const unsigned char *data, vdi_reader *rd, uint32_t i,
                        const unsigned char *raw, size_t len)
{
    size_t k, seen = 0;
    for (k = 0; k < vdi_reader_chunk_count(rd); k++) {
        const vdi_chunk_info *ci = vdi_reader_chunk(rd, k);
        const unsigned char *p = data + ci->offset + 8;
        uLongf n = (uLongf)len;
        unsigned char *out;
        int same;
        if (strcmp(ci->type, "TILE") != 0 || seen++ != i)
            continue;
        if (p[5] != 2)
            return -1;
        if (p[4] == 0)
            return ci->packed - 24 == len && memcmp(p + 24, raw, len) == 0;
        out = (unsigned char *)malloc(len ? len : 1);
        same = out && uncompress(out, &n, p + 24, (uLong)(ci->packed - 24)) == Z_OK &&
               n == len && memcmp(out, raw, len) == 0;
        free(out);
        return same;
    }
    return -1;
}

static double cpu_ms(void)
{
    return 1000.0 * (double)clock() / CLOCKS_PER_SEC;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

#define MAXRUNS 9
#define NROWS (NCAND + 3)

typedef struct row {
    const char *name;
    uint64_t bytes;            /* packed tile bytes */
    double enc[MAXRUNS], dec[MAXRUNS];
    uint32_t wins[3];          /* C|f0|f1: tiles won by f0, f1, C */
} row;

/* The library itself, 1.0 writer against 1.1 writer, interleaved run by
 * run: vdi_write_memory (CPU ms) and vdi_read_memory of what it wrote. */
static int library_times(const unsigned char *data, size_t size, int level, int runs)
{
    vdi_image *img = NULL, *back = NULL;
    vdi_error err;
    double w[2][MAXRUNS], rd[2][MAXRUNS];
    size_t n[2] = { 0, 0 };
    int r, v;
    if (vdi_read_memory(data, size, NULL, &img, &err) != VDI_OK)
        return 1;
    for (r = 0; r < runs; r++)
        for (v = 0; v < 2; v++) {
            vdi_write_options wo;
            unsigned char *buf;
            double t0;
            memset(&wo, 0, sizeof wo);
            wo.level = level;
            wo.format_1_0 = v == 0;
            if (vdi_write_size(img, &wo, &n[v], &err) != VDI_OK ||
                !(buf = (unsigned char *)malloc(n[v]))) {
                vdi_image_destroy(img);
                return 1;
            }
            t0 = cpu_ms();
            if (vdi_write_memory(img, &wo, buf, n[v], &n[v], &err) != VDI_OK) {
                free(buf);
                vdi_image_destroy(img);
                return 1;
            }
            w[v][r] = cpu_ms() - t0;
            t0 = cpu_ms();
            if (vdi_read_memory(buf, n[v], NULL, &back, &err) != VDI_OK) {
                free(buf);
                vdi_image_destroy(img);
                return 1;
            }
            rd[v][r] = cpu_ms() - t0;
            vdi_image_destroy(back);
            free(buf);
        }
    printf("\n| library | file bytes | bytes/supersegment | vdi_write_memory ms | "
           "vdi_read_memory ms |\n| --- | ---: | ---: | ---: | ---: |\n");
    for (v = 0; v < 2; v++) {
        qsort(w[v], (size_t)runs, sizeof(double), cmp_d);
        qsort(rd[v], (size_t)runs, sizeof(double), cmp_d);
        printf("| %s | %zu | %.3f | %.1f | %.1f |\n",
               v ? "format 1.1 (filter 2 where smaller)" : "format_1_0 (filters 0, 1)", n[v],
               (double)n[v] / (double)(img->count ? img->count : 1), w[v][runs / 2],
               rd[v][runs / 2]);
    }
    vdi_image_destroy(img);
    return 0;
}

static int study(const char *path, int level, int runs)
{
    vdi_reader *rd = NULL;
    vdi_error err;
    FILE *f = fopen(path, "rb");
    unsigned char *data = NULL, *raw = NULL, *z = NULL, *back = NULL;
    long size;
    uint32_t ti, nt;
    uint64_t other, total, tiles_packed = 0;
    uint32_t file2 = 0, same2 = 0;
    uint64_t apart[3][3];        /* f0, f1, C: counts, depths, colours */
    row rows[NROWS];
    int r, c, ok = 1;
    if (!f) {
        fprintf(stderr, "coding_study: cannot open %s\n", path);
        return 1;
    }
    fseek(f, 0, SEEK_END);
    size = ftell(f);
    fseek(f, 0, SEEK_SET);
    data = (unsigned char *)malloc((size_t)size);
    if (!data || fread(data, 1, (size_t)size, f) != (size_t)size) {
        fclose(f);
        free(data);
        fprintf(stderr, "coding_study: cannot read %s\n", path);
        return 1;
    }
    fclose(f);
    if (vdi_reader_open(data, (size_t)size, NULL, &rd, &err) != VDI_OK) {
        fprintf(stderr, "coding_study: %s: %s\n", path, err.message);
        free(data);
        return 1;
    }
    memset(rows, 0, sizeof rows);
    memset(apart, 0, sizeof apart);
    for (c = 0; c < NCAND; c++)
        rows[c].name = cand_name[c];
    rows[NCAND].name = "f0|f1 (the 1.0 writer)";
    rows[NCAND + 1].name = "C|f0|f1 (the 1.1 writer)";
    rows[NCAND + 2].name = "C at zlib level 9";
    nt = vdi_reader_tile_count(rd);
    {
        size_t i;
        for (i = 0; i < vdi_reader_chunk_count(rd); i++) {
            const vdi_chunk_info *ci = vdi_reader_chunk(rd, i);
            if (strcmp(ci->type, "TILE") == 0)
                tiles_packed += ci->packed - 24;
        }
    }
    other = (uint64_t)size - tiles_packed;
    total = vdi_reader_supersegments(rd);
    for (r = 0; r < runs && ok; r++) {
        double enc[NCAND + 1], dec[NCAND + 1];
        memset(enc, 0, sizeof enc);
        memset(dec, 0, sizeof dec);
        for (ti = 0; ti < nt && ok; ti++) {
            vdi_tile tile;
            tile_codes t;
            uLongf zl[NCAND + 1];
            uint64_t p, len = 0;
            int lv;
            if (vdi_reader_decode_tile(rd, ti, &tile, &err) != VDI_OK) {
                fprintf(stderr, "coding_study: %s: %s\n", path, err.message);
                ok = 0;
                break;
            }
            t.w = tile.info.w;
            t.h = tile.info.h;
            t.n = tile.info.supersegments;
            t.cnt = tile.counts;
            t.q = tile.qseg;
            t.contiguous = (vdi_reader_header(rd)->layout & VDI_LAYOUT_CONTIGUOUS) != 0;
            t.grey = (vdi_reader_header(rd)->layout & VDI_LAYOUT_GREY) != 0;
            for (t.m = 0, p = 0; p < (uint64_t)t.w * t.h; p++)
                t.m += t.cnt[p] != 0;
            free(raw);
            free(z);
            free(back);
            len = 2 * (uint64_t)t.w * t.h + 2 * (t.contiguous ? t.n + t.m : 2 * t.n) +
                  (t.grey ? 2 : 4) * t.n;
            raw = (unsigned char *)malloc((size_t)len);
            back = (unsigned char *)malloc((size_t)len);
            z = (unsigned char *)malloc((size_t)compressBound((uLong)len));
            if (!raw || !z || !back) {
                ok = 0;
                break;
            }
            for (c = 0; c <= NCAND; c++) {
                int cc = c == NCAND ? C_C : c;
                double t0 = cpu_ms(), t1;
                uLongf bl = (uLongf)len;
                lv = c == NCAND ? 9 : level;
                arrange(&t, cc, raw);
                if (r == 0 && (c == C_F0 || c == C_F1 || c == C_C)) {
                    /* Where the bytes go: each array deflated apart. */
                    size_t cut[4], a;
                    int ai = c == C_F0 ? 0 : c == C_F1 ? 1 : 2;
                    cut[0] = 0;
                    cut[1] = 2 * (size_t)t.w * t.h;
                    cut[2] = cut[1] + 2 * (size_t)(t.contiguous ? t.n + t.m : 2 * t.n);
                    cut[3] = (size_t)len;
                    for (a = 0; a < 3; a++) {
                        uLongf al = compressBound((uLong)(cut[a + 1] - cut[a]));
                        if (compress2(z, &al, raw + cut[a], (uLong)(cut[a + 1] - cut[a]),
                                      level) == Z_OK)
                            apart[ai][a] += al;
                    }
                }
                if (c == C_C && r == 0) {
                    int same = file_tile_is(data, rd, ti, raw, (size_t)len);
                    file2 += same >= 0;
                    same2 += same == 1;
                }
                zl[c] = compressBound((uLong)len);
                if (compress2(z, &zl[c], raw, (uLong)len, lv) != Z_OK) {
                    ok = 0;
                    break;
                }
                t1 = cpu_ms();
                enc[c] += t1 - t0;
                if (uncompress(back, &bl, z, zl[c]) != Z_OK || bl != len ||
                    memcmp(back, raw, (size_t)len) != 0) {
                    fprintf(stderr, "coding_study: inflate mismatch\n");
                    ok = 0;
                    break;
                }
                dec[c] += cpu_ms() - t1;
                if (zl[c] > len)
                    zl[c] = (uLongf)len; /* stored */
            }
            if (!ok || r)
                continue;
            for (c = 0; c < NCAND; c++)
                rows[c].bytes += zl[c];
            {
                uLongf b01 = zl[C_F0] < zl[C_F1] ? zl[C_F0] : zl[C_F1];
                uLongf b = b01 < zl[C_C] ? b01 : zl[C_C];
                rows[NCAND].bytes += b01;
                rows[NCAND + 1].bytes += b;
                rows[NCAND + 1].wins[b == zl[C_F0] ? 0 : b == zl[C_F1] ? 1 : 2]++;
                rows[NCAND + 2].bytes += zl[NCAND];
            }
        }
        for (c = 0; c < NCAND; c++) {
            rows[c].enc[r] = enc[c];
            rows[c].dec[r] = dec[c];
        }
        rows[NCAND].enc[r] = enc[C_F0] + enc[C_F1];
        rows[NCAND].dec[r] = dec[C_F1];
        rows[NCAND + 1].enc[r] = enc[C_F0] + enc[C_F1] + enc[C_C];
        rows[NCAND + 1].dec[r] = dec[C_C];
        rows[NCAND + 2].enc[r] = enc[NCAND];
        rows[NCAND + 2].dec[r] = dec[NCAND];
    }
    if (ok) {
        printf("\n%s: %llu supersegments in %u tiles, %ld bytes (%llu outside the tiles' "
               "packed data)\n\n", path, (unsigned long long)total, nt, size,
               (unsigned long long)other);
        printf("| candidate | file bytes | bytes/supersegment | encode ms | decode ms |\n");
        printf("| --- | ---: | ---: | ---: | ---: |\n");
        for (c = 0; c < NROWS; c++) {
            qsort(rows[c].enc, (size_t)runs, sizeof(double), cmp_d);
            qsort(rows[c].dec, (size_t)runs, sizeof(double), cmp_d);
            printf("| %s | %llu | %.3f | %.1f | %.1f |\n", rows[c].name,
                   (unsigned long long)(rows[c].bytes + other),
                   (double)(rows[c].bytes + other) / (double)(total ? total : 1),
                   rows[c].enc[runs / 2], rows[c].dec[runs / 2]);
        }
        printf("\nC|f0|f1: tiles won by f0 / f1 / C: %u / %u / %u; the file's filter-2 "
               "tiles equal to C: %u of %u\n", rows[NCAND + 1].wins[0],
               rows[NCAND + 1].wins[1], rows[NCAND + 1].wins[2], same2, file2);
        printf("\nWhere the bytes go (each array of each tile deflated apart; bytes per "
               "supersegment):\n\n| filter | counts | depths | colours | sum |\n"
               "| --- | ---: | ---: | ---: | ---: |\n");
        for (c = 0; c < 3; c++)
            printf("| %s | %.3f | %.3f | %.3f | %.3f |\n", c == 0 ? "f0" : c == 1 ? "f1" : "C",
                   (double)apart[c][0] / (double)total, (double)apart[c][1] / (double)total,
                   (double)apart[c][2] / (double)total,
                   (double)(apart[c][0] + apart[c][1] + apart[c][2]) / (double)total);
        if (library_times(data, (size_t)size, level, runs) != 0) {
            fprintf(stderr, "coding_study: %s: the library's round trip failed\n", path);
            ok = 0;
        }
    }
    free(raw);
    free(z);
    free(back);
    vdi_reader_close(rd);
    free(data);
    return ok ? 0 : 1;
}

int main(int argc, char **argv)
{
    int i, level = 6, runs = 3, rc = 0, files = 0;
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--level") == 0 && i + 1 < argc) {
            level = atoi(argv[++i]);
            if (level < 1 || level > 9)
                goto usage;
        } else if (strcmp(argv[i], "--runs") == 0 && i + 1 < argc) {
            runs = atoi(argv[++i]);
            if (runs < 1 || runs > MAXRUNS)
                goto usage;
        } else if (argv[i][0] == '-') {
            goto usage;
        } else {
            rc |= study(argv[i], level, runs);
            files++;
        }
    }
    if (!files)
        goto usage;
    return rc;
usage:
    fprintf(stderr, "usage: coding_study [--level 1..9] [--runs 1..%d] FILE.vdi...\n",
            MAXRUNS);
    return 1;
}
