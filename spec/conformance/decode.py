#!/usr/bin/env python3
"""decode.py - an independent .vdi reader written from spec/vdi-format.md alone
(no code shared with format/), to show that the spec is enough to decode the
files the library writes.

    decode.py FILE.vdi            prints the canonical dump (README.md), or
                                  "invalid: R-xxxx message" and exits 2
    decode.py --check DIR         checks every MANIFEST line of DIR: valid files
                                  must give the dump CRC, invalid ones their rule

Only the standard library (struct, zlib)."""
import math
import struct
import sys
import zlib

SIG = b"\x89VDI\r\n\x1a\n"
LIMITS = dict(width=16384, height=16384, pixels=1 << 26, total=1 << 27,
              per_list=65535, unpacked=1 << 30, meta=1 << 20, inflate_ratio=128,
              chunks=1 << 20)


class Invalid(Exception):
    def __init__(self, rule, msg):
        super().__init__(msg)
        self.rule = rule


def need(cond, rule, msg):
    if not cond:
        raise Invalid(rule, msg)


def utf8_ok(b):
    if b"\0" in b:
        return False
    try:
        b.decode("utf-8", "strict")  # rejects overlongs, surrogates, > U+10FFFF
        return True
    except UnicodeDecodeError:
        return False


def det4(m):
    """Determinant of a column-major 4x4 and the same sum of its terms'
    absolute values (Laplace expansion along row 0, not the reference's
    column 0: spec 4.6's tolerance makes the verdicts agree)."""
    a = [[m[c * 4 + r] for c in range(4)] for r in range(4)]

    def d3(b):
        return (b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1])
                - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
                + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]))

    def p3(b):
        return (abs(b[0][0]) * (abs(b[1][1] * b[2][2]) + abs(b[1][2] * b[2][1]))
                + abs(b[0][1]) * (abs(b[1][0] * b[2][2]) + abs(b[1][2] * b[2][0]))
                + abs(b[0][2]) * (abs(b[1][0] * b[2][1]) + abs(b[1][1] * b[2][0])))
    d = p = 0.0
    for c in range(4):
        minor = [[a[r][k] for k in range(4) if k != c] for r in range(1, 4)]
        d += (-1) ** c * a[0][c] * d3(minor)
        p += abs(a[0][c]) * p3(minor)
    return d, p


def invertible(m):
    """spec 4.6: |det| > 2^-30 of the sum of its terms' absolute values."""
    d, p = det4(m)
    return math.isfinite(d) and math.isfinite(p) and abs(d) > math.ldexp(p, -30)


def chunks(data):
    """Yields (offset, type, payload) of every chunk up to VEND (spec 3)."""
    if len(data) < 8 or data[:8] != SIG:
        need(len(data) < 8 and SIG.startswith(data), "R-0101", "bad signature")
        raise Invalid("R-0102", "ends inside the signature")
    pos = 8
    count = 0
    while True:
        need(len(data) - pos >= 8, "R-0102", "ends before VEND")
        length, = struct.unpack_from("<I", data, pos)
        ctype = data[pos + 4:pos + 8]
        need(length + 12 <= len(data) - pos, "R-0102", "chunk runs past the end")
        need(count < LIMITS["chunks"], "R-0708", "chunk limit")
        count += 1
        need(all(0x41 <= c <= 0x5A or 0x61 <= c <= 0x7A for c in ctype), "R-0103",
             "type is not letters")
        payload = data[pos + 8:pos + 8 + length]
        crc, = struct.unpack_from("<I", data, pos + 8 + length)
        yield pos, ctype.decode("ascii"), payload, crc
        pos += length + 12
        if ctype == b"VEND":
            need(pos == len(data), "R-0108", "bytes after VEND")
            return


def read(data):
    head = None
    meta = []
    tidx = None
    tiles = []
    stage = 0
    for pos, ctype, payload, crc in chunks(data):
        crc_ok = zlib.crc32(ctype.encode() + payload) == crc
        if ctype != "TILE":
            need(crc_ok, "R-0104", "CRC of " + ctype)
        if stage == 0:
            need(ctype == "HEAD", "R-0106", "first chunk is not HEAD")
        if ctype == "HEAD":
            need(stage == 0, "R-0106", "second HEAD")
            need(len(payload) == 376, "R-0109", "HEAD length")
            head = parse_head(payload)
            stage = 1
        elif ctype == "meta":
            need(stage == 1 and not meta, "R-0107", "meta out of place")
            meta = parse_meta(payload)
            meta = meta if meta else [None]
        elif ctype == "TIDX":
            need(stage == 1, "R-0107", "TIDX out of place")
            tidx = parse_tidx(payload, head)
            stage = 2
        elif ctype == "TILE":
            need(stage == 2, "R-0107", "TILE before TIDX")
            i = len(tiles)
            need(i < len(tidx) and tidx[i][2] == pos, "R-0403", "TILE not at its offset")
            need(len(payload) >= 24, "R-0109", "TILE length")
            tiles.append((payload, crc_ok))
            check_tile_header(payload, tidx[i], head, tiles)
        elif ctype == "VEND":
            need(stage == 2, "R-0107", "VEND before TIDX")
            need(len(payload) == 0, "R-0109", "VEND length")
            need(len(tiles) == len(tidx), "R-0403", "TILE count")
            unpacked = sum(struct.unpack_from("<Q", t[0], 8)[0] for t in tiles)
            packed = sum(len(t[0]) - 24 for t in tiles)
            need(unpacked <= LIMITS["inflate_ratio"] * max(packed, 1 << 19), "R-0707",
                 "inflate ratio limit")
        else:
            need(ctype[0].islower(), "R-0105", "unknown critical chunk " + ctype)
    meta = [m for m in meta if m is not None]
    lists = {}
    longest = 0
    for (payload, crc_ok), entry in zip(tiles, tidx):
        need(crc_ok, "R-0104", "CRC of TILE")
        for pix, segs in decode_tile(payload, entry, head):
            longest = max(longest, len(segs))
            if segs:
                lists[pix] = segs
    need(longest == head["max_per_list"], "R-0406", "max_per_list is not the longest")
    check_semantics(head, lists, meta)
    return head, meta, lists


def parse_head(p):
    h = {}
    (h["major"], h["minor"], h["w"], h["h"], h["tw"], h["th"], h["projection"],
     h["layout"], reserved) = struct.unpack_from("<HHIIHHBBH", p, 0)
    need(h["major"] == 1, "R-0201", "major version")
    need(h["w"] >= 1 and h["h"] >= 1, "R-0202", "empty image")
    need(1 <= h["tw"] <= 4096 and 1 <= h["th"] <= 4096, "R-0203", "tile size")
    need(h["projection"] in (0, 1), "R-0204", "projection")
    need(h["layout"] & ~3 == 0 and reserved == 0, "R-0205", "reserved bits")
    f = struct.unpack_from("<43d", p, 20)
    h["view"], h["proj"] = list(f[0:16]), list(f[16:32])
    h["bmin"], h["bmax"], h["up"] = list(f[32:35]), list(f[35:38]), list(f[38:41])
    h["near"], h["far"] = f[41], f[42]
    h["total"], h["max_per_list"] = struct.unpack_from("<QI", p, 364)
    need(h["w"] <= LIMITS["width"] and h["h"] <= LIMITS["height"], "R-0701", "size limit")
    need(h["w"] * h["h"] <= LIMITS["pixels"], "R-0701", "pixel limit")
    need(h["max_per_list"] <= 65535, "R-0213", "max_per_list over 65535")
    need(h["max_per_list"] <= LIMITS["per_list"], "R-0705", "max_per_list limit")
    need(h["total"] <= LIMITS["total"], "R-0704", "total limit")
    need((h["total"] == 0) == (h["max_per_list"] == 0), "R-0213", "total/max disagree")
    h["tx"] = -(-h["w"] // h["tw"])
    h["ty"] = -(-h["h"] // h["th"])
    return h


def parse_meta(p):
    need(len(p) <= LIMITS["meta"], "R-0706", "meta limit")
    need(len(p) >= 4, "R-0601", "meta too short")
    count, = struct.unpack_from("<I", p, 0)
    need(count <= (len(p) - 4) // 8, "R-0601", "meta count")
    pos, out = 4, []
    for _ in range(count):
        fields = []
        for _ in range(2):
            need(len(p) - pos >= 4, "R-0601", "meta overrun")
            n, = struct.unpack_from("<I", p, pos)
            need(n <= len(p) - pos - 4, "R-0601", "meta overrun")
            fields.append(p[pos + 4:pos + 4 + n])
            pos += 4 + n
        k, v = fields
        need(len(k) > 0 and utf8_ok(k) and utf8_ok(v), "R-0602", "meta text")
        need(all(k != o[0] for o in out), "R-0603", "duplicate key")
        out.append((k, v))
    need(pos == len(p), "R-0601", "meta trailing bytes")
    return out


def parse_tidx(p, h):
    need(len(p) >= 12, "R-0109", "TIDX length")
    tx, ty, n = struct.unpack_from("<III", p, 0)
    need(len(p) == 12 + 24 * n, "R-0109", "TIDX length")
    need((tx, ty) == (h["tx"], h["ty"]), "R-0401", "tile grid")
    need(n <= tx * ty, "R-0402", "too many entries")
    entries, total, prev = [], 0, -1
    for i in range(n):
        idx, res, segs, off = struct.unpack_from("<IIQQ", p, 12 + 24 * i)
        need(idx < tx * ty and idx > prev and res == 0, "R-0402", "tile index")
        need(segs >= 1, "R-0408", "empty present tile")
        total += segs
        need(total < 1 << 64, "R-0702", "overflow")
        entries.append((idx, segs, off))
        prev = idx
    need(total == h["total"], "R-0405", "total")
    return entries


def tile_rect(h, t):
    x0, y0 = (t % h["tx"]) * h["tw"], (t // h["tx"]) * h["th"]
    return x0, y0, min(h["tw"], h["w"] - x0), min(h["th"], h["h"] - y0)


def unpacked_len(layout, pixels, n, nonempty):
    depths = n + nonempty if layout & 2 else 2 * n
    return 2 * pixels + 2 * depths + (2 if layout & 1 else 4) * n


def check_tile_header(p, entry, h, tiles):
    idx, comp, filt, res, unpacked, packed = struct.unpack_from("<IBBHQQ", p, 0)
    need(idx == entry[0], "R-0404", "tile index")
    need(comp in (0, 1) and filt in (0, 1, 2) and res == 0, "R-0501", "tile method")
    need(filt != 2 or h["minor"] >= 1, "R-0507", "filter 2 in a 1.0 file")
    need(packed == len(p) - 24, "R-0502", "packed length")
    need(comp == 1 or unpacked == packed, "R-0503", "stored sizes")
    total = sum(struct.unpack_from("<Q", t[0], 8)[0] for t in tiles)
    need(total <= LIMITS["unpacked"], "R-0703", "unpacked limit")
    _, _, w, hh = tile_rect(h, idx)
    lo = unpacked_len(h["layout"], w * hh, entry[1], 1)
    hi = unpacked_len(h["layout"], w * hh, entry[1], min(entry[1], w * hh))
    need(lo <= unpacked <= hi, "R-0407", "unpacked length")


def inflate_exact(packed, unpacked):
    d = zlib.decompressobj()
    try:
        out = d.decompress(packed, unpacked + 1)
    except zlib.error as e:
        raise Invalid("R-0504", str(e))
    need(len(out) <= unpacked, "R-0506", "inflates past its length")
    if not d.eof:
        need(d.unconsumed_tail, "R-0505", "stream cut short")
        raise Invalid("R-0506", "inflates past its length")
    need(not d.unused_data, "R-0505", "bytes after the stream")
    need(len(out) == unpacked, "R-0506", "inflates short")
    return out


def decode_tile(p, entry, h):
    idx, comp, filt, _, unpacked, _ = struct.unpack_from("<IBBHQQ", p, 0)
    data = inflate_exact(p[24:], unpacked) if comp else p[24:]
    x0, y0, w, hh = tile_rect(h, idx)
    P, n, layout = w * hh, entry[1], h["layout"]
    need(len(data) >= 2 * P, "R-0407", "no room for counts")

    def u16s(base, count):
        if filt:
            return [data[base + i] | data[base + count + i] << 8 for i in range(count)]
        return list(struct.unpack_from("<%dH" % count, data, base))
    counts = u16s(0, P)
    need(all(c <= h["max_per_list"] for c in counts), "R-0406", "list too long")
    need(sum(counts) == n, "R-0405", "counts sum")
    nonempty = sum(1 for c in counts if c)
    need(len(data) == unpacked_len(layout, P, n, nonempty), "R-0407", "counts vs length")
    nd = n + nonempty if layout & 2 else 2 * n
    cbase, ch = 2 * P + 2 * nd, 2 if layout & 1 else 4
    if filt == 2:
        yield from decode_streams(data, counts, nonempty, cbase, ch, layout, x0, y0, w, hh,
                                  h["w"], n)
        return
    depths = u16s(2 * P, nd)

    def colour(s, k):
        return data[cbase + k * n + s] if filt else data[cbase + ch * s + k]
    k = s = 0
    for j in range(hh):
        for i in range(w):
            c = counts[j * w + i]
            vals = depths[k:k + (c + 1 if layout & 2 else 2 * c) if c else k]
            k += len(vals)
            if filt:
                for m in range(1, len(vals)):
                    vals[m] = (vals[m - 1] + vals[m]) & 0xFFFF
            segs = []
            for e in range(c):
                f, b = (vals[e], vals[e + 1]) if layout & 2 else (vals[2 * e], vals[2 * e + 1])
                if ch == 2:
                    rgba = (colour(s, 0),) * 3 + (colour(s, 1),)
                else:
                    rgba = tuple(colour(s, q) for q in range(4))
                segs.append((f, b) + rgba)
                s += 1
            yield (y0 + j) * h["w"] + x0 + i, segs


def decode_streams(data, counts, m, cbase, ch, layout, x0, y0, w, hh, width, n):
    """Filter 2 (spec 10.4): first fronts, gaps and lengths, each an array of
    u16 in byte planes after the counts; colours as records."""
    P = w * hh
    ng = 0 if layout & 2 else n - m

    def plane(base, count):
        return [data[base + i] | data[base + count + i] << 8 for i in range(count)]
    firsts = plane(2 * P, m)
    gaps = plane(2 * P + 2 * m, ng)
    lengths = plane(2 * P + 2 * m + 2 * ng, n)
    first_of = {}                     # tile-local list index -> its first front
    last = 0                          # the previous non-empty list's first front
    kf = kg = s = 0
    for j in range(hh):
        for i in range(w):
            p, c = j * w + i, counts[j * w + i]
            segs = []
            for e in range(c):
                if e == 0:
                    if i > 0 and counts[p - 1]:
                        pred = first_of[p - 1]
                    elif j > 0 and counts[p - w]:
                        pred = first_of[p - w]
                    else:
                        pred = last
                    f = (pred + firsts[kf]) & 0xFFFF
                    kf += 1
                    first_of[p] = last = f
                elif layout & 2:
                    f = segs[-1][1]
                else:
                    f = (segs[-1][1] + gaps[kg]) & 0xFFFF
                    kg += 1
                b = (f + lengths[s]) & 0xFFFF
                rec = data[cbase + ch * s:cbase + ch * (s + 1)]
                rgba = (rec[0],) * 3 + (rec[1],) if ch == 2 else tuple(rec)
                segs.append((f, b) + rgba)
                s += 1
            yield (y0 + j) * width + x0 + i, segs


def check_semantics(h, lists, meta):
    m = h["view"] + h["proj"]
    need(all(math.isfinite(v) for v in m), "R-0206", "non-finite matrix")
    need(invertible(h["view"]), "R-0207", "singular view")
    need(invertible(h["proj"]), "R-0208", "singular projection")
    row3 = [h["proj"][i] for i in (3, 7, 11, 15)]
    need(row3 == ([0, 0, -1, 0] if h["projection"] == 0 else [0, 0, 0, 1]), "R-0209",
         "projection row 3")
    flt_max = 3.4028234663852886e38
    ok = (math.isfinite(h["near"]) and math.isfinite(h["far"])
          and math.isfinite(h["far"] - h["near"]) and h["far"] - h["near"] > 0
          and abs(h["near"]) <= flt_max and abs(h["far"]) <= flt_max
          and (h["projection"] == 1 or h["near"] > 0))
    need(ok, "R-0210", "depth range")
    need(all(math.isfinite(a) and math.isfinite(b) and a <= b
             for a, b in zip(h["bmin"], h["bmax"])), "R-0211", "bounds")
    need(all(math.isfinite(v) for v in h["up"]) and any(h["up"]), "R-0212", "up")
    for pix in sorted(lists):
        segs = lists[pix]
        for e, s in enumerate(segs):
            need(s[0] <= s[1], "R-0301", "front after back at pixel %d" % pix)
            need(e == 0 or segs[e - 1][1] <= s[0], "R-0302", "overlap at pixel %d" % pix)


def g17(v):
    return "%.17g" % v


def escape(b):
    """A meta key or value on its dump line: backslash, '=', LF, CR escaped."""
    t = b.decode()
    for a, z in (("\\", "\\\\"), ("=", "\\="), ("\n", "\\n"), ("\r", "\\r")):
        t = t.replace(a, z)
    return t


def dump(head, meta, lists):
    h = head
    out = ["vdi-dump 1", "size %d %d" % (h["w"], h["h"]), "tile %d %d" % (h["tw"], h["th"]),
           "projection %d" % h["projection"], "layout %d" % h["layout"]]
    for name, key in (("view", "view"), ("proj", "proj"), ("bounds_min", "bmin"),
                      ("bounds_max", "bmax"), ("up", "up")):
        out.append(name + "".join(" " + g17(v) for v in h[key]))
    out.append("depth_near " + g17(h["near"]))
    out.append("depth_far " + g17(h["far"]))
    for k, v in meta:
        out.append("meta %s=%s" % (escape(k), escape(v)))
    out.append("supersegments %d" % h["total"])
    for pix in sorted(lists):
        out.append("pixel %d %d:" % (pix % h["w"], pix // h["w"])
                   + "".join(" %d %d %d %d %d %d" % s for s in lists[pix]))
    return ("\n".join(out) + "\n").encode()


def check(directory):
    bad = n = 0
    for line in open(directory + "/MANIFEST"):
        parts = line.split()
        if len(parts) < 2:
            continue
        n += 1
        data = open(directory + "/" + parts[0], "rb").read()
        try:
            text = dump(*read(data))
            got = "valid crc32:%08x:%d" % (zlib.crc32(text), len(text))
        except Invalid as e:
            got = e.rule
        want = " ".join(parts[1:3]) if parts[1] == "valid" else parts[1]
        if got != want:
            print("FAIL %s: expected %s, got %s" % (parts[0], want, got))
            bad += 1
    print("decode.py: %d files, %d disagree with the MANIFEST" % (n, bad))
    return 1 if bad or n == 0 else 0


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--check":
        return check(sys.argv[2])
    if len(sys.argv) != 2:
        print(__doc__)
        return 1
    try:
        sys.stdout.buffer.write(dump(*read(open(sys.argv[1], "rb").read())))
        return 0
    except Invalid as e:
        print("invalid: %s %s" % (e.rule, e))
        return 2


if __name__ == "__main__":
    sys.exit(main())
