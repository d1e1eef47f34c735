#!/usr/bin/env python3
"""Writes the seed volumes of fuzz_volume (fuzz/fuzz_volume.c) into this
folder: small valid NRRD (raw, gzip, bzip2, ascii, hex, several types, both
spacing fields, a permuting orientation, a 4-D file, a detached header) and
NIfTI-1 and -2 (.nii both byte orders, .nii.gz, an sform) files.
Deterministic; run from the repository root: python3 fuzz/seeds/make_seeds.py"""
import bz2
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
put("i16_big.nrrd", (head % ("short", "raw") + "endian: big\nspace: RAS\n"
                     "space directions: (1,0,0) (0,2,0) (0,0,3)\n\n").encode()
    + struct.pack(">24h", *range(-12, 12)))
put("f32_little.nrrd", (head % ("float", "raw") + "endian: little\n\n").encode()
    + struct.pack("<24f", *[0.5 * i for i in range(24)]))
put("f64_bzip2.nrrd", (head % ("double", "bzip2") + "endian: little\n\n").encode()
    + bz2.compress(struct.pack("<24d", *[0.25 * i for i in range(24)])))
put("i32_ascii.nrrd", (head % ("int", "ascii") + "\n").encode()
    + " ".join(str(5 * i - 60) for i in range(24)).encode() + b"\n")
put("u8_hex_perm.nrrd", (head % ("unsigned char", "hex") + "space: LPS\n"
                         "space directions: (0,0,2) (-1,0,0) (0,3,0)\n\n").encode()
    + vox.hex().encode() + b"\n")
put("u8_4d.nrrd", "NRRD0005\ntype: uchar\ndimension: 4\nsizes: 1 4 3 2\n"
    "kinds: none domain domain domain\nencoding: raw\n\n".encode() + vox)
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


def nifti2(big, datatype, bitpix, data):
    e = ">" if big else "<"
    h = bytearray(544)
    struct.pack_into(e + "i", h, 0, 540)
    h[4:12] = b"n+2\0\r\n\x1a\n"
    struct.pack_into(e + "hh", h, 12, datatype, bitpix)
    struct.pack_into(e + "8q", h, 16, 3, 4, 3, 2, 1, 1, 1, 1)
    struct.pack_into(e + "8d", h, 104, 1, 1.5, 1, 2, 1, 1, 1, 1)
    struct.pack_into(e + "q", h, 168, 544)
    struct.pack_into(e + "dd", h, 176, 1.0, -1024.0)
    struct.pack_into(e + "i", h, 348, 1)                      # sform_code
    struct.pack_into(e + "4d", h, 400, 0, -1.5, 0, 0)         # srow_x
    struct.pack_into(e + "4d", h, 432, 1, 0, 0, 0)            # srow_y
    struct.pack_into(e + "4d", h, 464, 0, 0, 2, 0)            # srow_z
    return bytes(h) + data


put("i16_nifti2_big.nii", nifti2(True, 4, 16, struct.pack(">24h", *range(24))))
put("f64_nifti2.nii", nifti2(False, 64, 64, struct.pack("<24d", *range(24))))
