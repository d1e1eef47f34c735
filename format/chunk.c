/* chunk.c — framing (spec §3): signature, chunk CRC, the growable output
 * buffer, float64 byte order and the error reporting shared by every call. */
#include "internal.h"

#include <stdarg.h>
#include <string.h>
#include <zlib.h>

/* spec §3.1: PNG-style, so that a text-mode transfer (CR LF / LF), 7-bit
 * stripping (0x89) and a DOS end-of-file (0x1A) are all caught. */
const unsigned char vdi__signature[8] = { 0x89, 'V', 'D', 'I', 0x0D, 0x0A, 0x1A, 0x0A };

void vdi__ctx_init(vdi__ctx *c, vdi_error *err, vdi_message_fn fn, void *user,
                   const vdi_allocator *a)
{
    c->err = err;
    c->fn = fn;
    c->user = user;
    vdi__alloc_resolve(&c->a, a);
    if (err) {
        memset(err, 0, sizeof *err);
        err->chunk = -1;
        err->pixel = -1;
    }
}

vdi_result vdi__fail(const vdi__ctx *c, vdi_result code, const char *rule,
                     int64_t chunk, int64_t pixel, const char *fmt, ...)
{
    vdi_error local, *e;
    va_list ap;
    if (!c->err && !c->fn)
        return code;
    e = c->err ? c->err : &local;
    e->code = code;
    memset(e->rule, 0, sizeof e->rule);
    if (rule)
        strncpy(e->rule, rule, sizeof e->rule - 1);
    e->chunk = chunk;
    e->pixel = pixel;
    va_start(ap, fmt);
    vsnprintf(e->message, sizeof e->message, fmt, ap);
    va_end(ap);
    if (c->fn)
        c->fn(c->user, e);
    return code;
}

/* spec §3.2: CRC-32 (zlib's crc32) over the 4 type bytes and the payload.
 * zlib takes uInt lengths; the payload length is a u32 so it fits. */
uint32_t vdi__crc(const unsigned char *type, const unsigned char *payload,
                  uint32_t len)
{
    uLong crc = crc32(0L, Z_NULL, 0);
    crc = crc32(crc, type, 4);
    if (len)
        crc = crc32(crc, payload, (uInt)len);
    return (uint32_t)crc;
}

int vdi__type_is(const unsigned char *type, const char *name)
{
    return memcmp(type, name, 4) == 0;
}

/* IEEE 754 binary64 stored as its bit pattern, little endian (spec §2). */
double vdi__rdf64(const unsigned char *p)
{
    uint64_t bits = vdi__rd64(p);
    double v;
    memcpy(&v, &bits, sizeof v);
    return v;
}

void vdi__wrf64(unsigned char *p, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    vdi__wr64(p, bits);
}

int vdi__buf_reserve(vdi__buf *b, size_t extra)
{
    size_t need, cap;
    unsigned char *p;
    if (extra > SIZE_MAX - b->len)
        return 0;
    need = b->len + extra;
    if (need <= b->cap)
        return 1;
    cap = b->cap ? b->cap : 4096;
    while (cap < need)
        cap = cap > SIZE_MAX / 2 ? need : cap * 2;
    p = (unsigned char *)(b->p ? b->a.realloc(b->a.user, b->p, cap)
                               : b->a.alloc(b->a.user, cap));
    if (!p)
        return 0;
    b->p = p;
    b->cap = cap;
    return 1;
}

int vdi__buf_chunk(vdi__buf *b, const char *type, const unsigned char *payload,
                   size_t len)
{
    unsigned char *o;
    if (len > UINT32_MAX || !vdi__buf_reserve(b, len + VDI__CHUNK_OVERHEAD))
        return 0;
    o = b->p + b->len;
    vdi__wr32(o, (uint32_t)len);
    memcpy(o + 4, type, 4);
    if (len)
        memmove(o + 8, payload, len);
    vdi__wr32(o + 8 + len, vdi__crc(o + 4, o + 8, (uint32_t)len));
    b->len += len + VDI__CHUNK_OVERHEAD;
    return 1;
}

void vdi__buf_free(vdi__buf *b)
{
    if (b->p)
        b->a.free(b->a.user, b->p);
    b->p = NULL;
    b->len = b->cap = 0;
}

/* spec §11.2: well-formed UTF-8 (no overlongs, surrogates or > U+10FFFF),
 * no NUL. */
int vdi__utf8_ok(const unsigned char *s, uint64_t n)
{
    uint64_t i = 0;
    while (i < n) {
        unsigned char c = s[i];
        uint32_t len, cp, k;
        if (c == 0)
            return 0;
        if (c < 0x80) {
            i++;
            continue;
        }
        if (c >= 0xC2 && c <= 0xDF) { len = 2; cp = c & 0x1F; }
        else if (c >= 0xE0 && c <= 0xEF) { len = 3; cp = c & 0x0F; }
        else if (c >= 0xF0 && c <= 0xF4) { len = 4; cp = c & 0x07; }
        else return 0;
        if (n - i < len)
            return 0;
        for (k = 1; k < len; k++) {
            if ((s[i + k] & 0xC0) != 0x80)
                return 0;
            cp = (cp << 6) | (s[i + k] & 0x3F);
        }
        if ((len == 3 && (cp < 0x800 || (cp >= 0xD800 && cp <= 0xDFFF))) ||
            (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)))
            return 0;
        i += len;
    }
    return 1;
}

