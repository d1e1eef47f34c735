/* dump.h — the canonical text dump of a decoded VDI (spec/conformance/
 * README.md): what an independent reader must reproduce byte for byte. */
#ifndef VDI_DUMP_H
#define VDI_DUMP_H

#include "vdi.h"

#include <stdio.h>
#include <stdlib.h>
#include <zlib.h>

static inline void dump_vec(FILE *f, const char *name, const double *v, int n)
{
    int i;
    fprintf(f, "%s", name);
    for (i = 0; i < n; i++)
        fprintf(f, " %.17g", v[i]);
    fputc('\n', f);
}

/* A meta key or value on its line (spec/conformance/README.md): `\` as
 * `\\`, `=` as `\=`, LF as `\n`, CR as `\r`; every other byte as is. */
static inline void dump_text(FILE *f, const char *s)
{
    for (; *s; s++) {
        if (*s == '\\' || *s == '=')
            fputc('\\', f);
        if (*s == '\n')
            fputs("\\n", f);
        else if (*s == '\r')
            fputs("\\r", f);
        else
            fputc(*s, f);
    }
}

static inline void dump_image(const vdi_image *img, FILE *f)
{
    const vdi_header *h = &img->h;
    uint64_t p, e;
    size_t m;
    fprintf(f, "vdi-dump 1\n");
    fprintf(f, "size %u %u\ntile %u %u\nprojection %d\nlayout %u\n", h->width,
            h->height, h->tile_width, h->tile_height, (int)h->projection, h->layout);
    dump_vec(f, "view", h->view, 16);
    dump_vec(f, "proj", h->proj, 16);
    dump_vec(f, "bounds_min", h->bounds_min, 3);
    dump_vec(f, "bounds_max", h->bounds_max, 3);
    dump_vec(f, "up", h->up, 3);
    dump_vec(f, "depth_near", &h->depth_near, 1);
    dump_vec(f, "depth_far", &h->depth_far, 1);
    for (m = 0; m < img->meta_count; m++)
    {
        fputs("meta ", f);
        dump_text(f, img->meta[m].key);
        fputc('=', f);
        dump_text(f, img->meta[m].value);
        fputc('\n', f);
    }
    fprintf(f, "supersegments %llu\n", (unsigned long long)img->count);
    for (p = 0; p < (uint64_t)h->width * h->height; p++) {
        if (img->offsets[p] == img->offsets[p + 1])
            continue;
        fprintf(f, "pixel %llu %llu:", (unsigned long long)(p % h->width),
                (unsigned long long)(p / h->width));
        for (e = img->offsets[p]; e < img->offsets[p + 1]; e++) {
            const vdi_qsegment *q = &img->qseg[e];
            fprintf(f, " %u %u %u %u %u %u", q->front, q->back, q->r, q->g, q->b, q->a);
        }
        fputc('\n', f);
    }
}

/* CRC-32 and length of the dump, "crc32:XXXXXXXX:LEN". */
static inline void dump_digest(const vdi_image *img, char out[32])
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    uLong crc = crc32(0L, Z_NULL, 0);
    size_t off;
    if (!f) {
        snprintf(out, 32, "error");
        return;
    }
    dump_image(img, f);
    fclose(f);
    for (off = 0; off < len;) {
        size_t piece = len - off > (1u << 30) ? (1u << 30) : len - off;
        crc = crc32(crc, (const Bytef *)buf + off, (uInt)piece);
        off += piece;
    }
    snprintf(out, 32, "crc32:%08lx:%lu", (unsigned long)crc, (unsigned long)len);
    free(buf);
}

#endif
