#!/usr/bin/env python3
"""Writes the seed volumes of fuzz_volume (fuzz/fuzz_volume.c) into this
folder: small valid NRRD (raw, gzip, every type, both spacing fields, a
detached header) and NIfTI-1 (.nii both byte orders, .nii.gz) files.
Deterministic; run from the repository root: python3 fuzz/seeds/make_seeds.py"""
import gzip
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def put(name, data):
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data)


vox = bytes(range(24))
head = "NRRD0004\ntype: %s\ndimension: 3\nsizes: 4 3 2\nencoding: %s\n"
put("u8_raw.nrrd", (head % ("uchar", "raw") + "spacings: 1 2 0.5\n\n").encode() + vox)
put("u8_gzip.nrrd", (head % ("uchar", "gzip") + "\n").encode()
    + gzip.compress(vox, mtime=0))
put("i16_big.nrrd", (head % ("short", "raw") + "endian: big\n"
                     "space directions: (1,0,0) (0,2,0) (0,0,3)\n\n").encode()
    + struct.pack(">24h", *range(-12, 12)))
put("f32_little.nrrd", (head % ("float", "raw") + "endian: little\n\n").encode()
    + struct.pack("<24f", *[0.5 * i for i in range(24)]))
put("u16_detached.nhdr", (head % ("ushort", "raw") + "endian: little\n"
                          "data file: in.nrrd\nbyte skip: 0\n").encode())


def nifti(big, datatype, bitpix, data):
    e = ">" if big else "<"
    h = bytearray(352)
    struct.pack_into(e + "i", h, 0, 348)
    struct.pack_into(e + "8h", h, 40, 3, 4, 3, 2, 1, 1, 1, 1)
    struct.pack_into(e + "hh", h, 70, datatype, bitpix)
    struct.pack_into(e + "8f", h, 76, 1, 1.5, 1, 2, 1, 1, 1, 1)
    struct.pack_into(e + "f", h, 108, 352.0)
    struct.pack_into(e + "ff", h, 112, 1.0, 0.0)
    h[344:348] = b"n+1\0"
    return bytes(h) + data


put("u8_little.nii", nifti(False, 2, 8, vox))
put("i16_big.nii", nifti(True, 4, 16, struct.pack(">24h", *range(24))))
put("f32_little.nii.gz", gzip.compress(nifti(False, 16, 32,
                                             struct.pack("<24f", *range(24))), mtime=0))
