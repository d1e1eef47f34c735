/* damage.h — what both damaged-file tests share: a fixed-seed xorshift
 * generator, and the CRC repair that lets damage reach past the chunk
 * checks into the deeper parsing code. Include once per test program. */
#ifndef VDI_TESTS_DAMAGE_H
#define VDI_TESTS_DAMAGE_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <zlib.h>

static uint32_t rng = 0x5eedu;
static uint32_t next(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 17;
    rng ^= rng << 5;
    return rng;
}

static uint32_t rd32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* Recomputes the CRC of every chunk of the original layout that overlaps
 * [lo, hi) (the damaged bytes), when its length field is still the
 * original one: the chunk then checks, and its payload is read. */
static void fix_crcs(const unsigned char *orig, unsigned char *buf, size_t size, size_t lo,
                     size_t hi)
{
    size_t at = 8;
    while (at + 12 <= size) {
        uint32_t len = rd32(orig + at);
        size_t end = at + 12 + (size_t)len;
        if (end > size || end < at)
            break;
        if (lo < end && hi > at && rd32(buf + at) == len) {
            uint32_t crc = (uint32_t)crc32(0L, buf + at + 4, (uInt)len + 4);
            buf[end - 4] = (unsigned char)crc;
            buf[end - 3] = (unsigned char)(crc >> 8);
            buf[end - 2] = (unsigned char)(crc >> 16);
            buf[end - 1] = (unsigned char)(crc >> 24);
        }
        at = end;
    }
}

/* The sliding-window damage: a copy of data with the 4 bytes at i set by
 * pattern m (0: 0x00, 1: 0xFF, 2: inverted). Returns 0 when the pattern
 * leaves those bytes as they were (nothing to try). */
static int overwrite_window(unsigned char *buf, const unsigned char *data, size_t size,
                            size_t i, int m)
{
    size_t k;
    memcpy(buf, data, size);
    for (k = 0; k < 4; k++)
        buf[i + k] = m == 0 ? 0x00 : m == 1 ? 0xFF : (unsigned char)~data[i + k];
    return memcmp(buf + i, data + i, 4) != 0;
}

#endif
