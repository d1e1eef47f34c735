#!/usr/bin/env python3
"""nrrd2vti.py IN.nrrd OUT.vti — the volume as vtk.js loads it: VTK XML
ImageData, its scalars in their own type (no conversion), appended raw
binary, zlib-compressed in 32 KiB blocks (vtkZLibDataCompressor, VTK's own
writer's defaults), read in the page by vtk.js's vtkXMLImageDataReader.

The origin puts the box centre at 0, as our world space does
(encoder/volume.c vdi_volume_bounds: voxel index x spacing, centred), so
that one camera serves both viewers. Only what bench-web needs is read:
attached NRRD, raw or gzip encoding, axis-aligned space directions or
spacings, the scalar types below. Also prints the volume's min and max (the
range our presets are normalised over) as JSON on stdout."""
import gzip
import json
import re
import struct
import sys
import zlib

TYPES = {  # NRRD type -> (VTK type, struct code, bytes)
    "uchar": ("UInt8", "B", 1), "unsigned char": ("UInt8", "B", 1), "uint8": ("UInt8", "B", 1),
    "char": ("Int8", "b", 1), "signed char": ("Int8", "b", 1), "int8": ("Int8", "b", 1),
    "short": ("Int16", "h", 2), "int16": ("Int16", "h", 2), "signed short": ("Int16", "h", 2),
    "ushort": ("UInt16", "H", 2), "unsigned short": ("UInt16", "H", 2), "uint16": ("UInt16", "H", 2),
    "float": ("Float32", "f", 4),
}
BLOCK = 32768


def read_nrrd(path):
    with open(path, "rb") as f:
        blob = f.read()
    end = blob.find(b"\n\n")
    if not blob.startswith(b"NRRD") or end < 0:
        sys.exit(f"{path}: not an attached NRRD")
    fields = {}
    for line in blob[:end].decode("latin-1").splitlines()[1:]:
        if line.startswith("#") or ":" not in line:
            continue
        k, v = line.split(":", 1)
        fields[k.strip()] = v.strip().lstrip("=").strip()
    body = blob[end + 2:]
    t = fields.get("type", "")
    if t not in TYPES:
        sys.exit(f"{path}: type '{t}' not handled")
    dims = [int(x) for x in fields["sizes"].split()]
    if len(dims) != 3:
        sys.exit(f"{path}: not a 3D scalar volume")
    if "space directions" in fields:
        vecs = re.findall(r"\(([^)]*)\)", fields["space directions"])
        spacing = []
        for i, v in enumerate(vecs):
            c = [float(x) for x in v.split(",")]
            if any(abs(c[j]) > 0 for j in range(3) if j != i):
                sys.exit(f"{path}: space directions are not axis-aligned")
            spacing.append(abs(c[i]))
    else:
        spacing = [float(x) for x in fields.get("spacings", "1 1 1").split()]
    enc = fields.get("encoding", "raw")
    if enc in ("gzip", "gz"):
        body = gzip.decompress(body)
    elif enc != "raw":
        sys.exit(f"{path}: encoding '{enc}' not handled")
    vtype, code, size = TYPES[t]
    n = dims[0] * dims[1] * dims[2]
    if len(body) != n * size:
        sys.exit(f"{path}: {len(body)} data bytes, want {n * size}")
    if size > 1 and fields.get("endian", "little") != "little":
        body = b"".join(struct.pack("<" + code, *struct.unpack(">" + code * (len(body) // size), body)))
    vals = struct.unpack("<%d%s" % (n, code), body)
    return dims, spacing, vtype, body, min(vals), max(vals)


def compress(raw):
    """VTK's zlib block layout: UInt32 header [nblocks, block, last, sizes…]."""
    blocks = [raw[i:i + BLOCK] for i in range(0, len(raw), BLOCK)]
    comp = [zlib.compress(b, 6) for b in blocks]
    last = len(blocks[-1]) if len(blocks[-1]) != BLOCK else 0
    head = struct.pack("<%dI" % (3 + len(comp)), len(blocks), BLOCK, last, *[len(c) for c in comp])
    return head + b"".join(comp)


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: nrrd2vti.py IN.nrrd OUT.vti")
    dims, sp, vtype, raw, vmin, vmax = read_nrrd(sys.argv[1])
    origin = [-0.5 * (dims[i] - 1) * sp[i] for i in range(3)]
    ext = "0 %d 0 %d 0 %d" % (dims[0] - 1, dims[1] - 1, dims[2] - 1)
    xml = (
        '<?xml version="1.0"?>\n'
        '<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" '
        'header_type="UInt32" compressor="vtkZLibDataCompressor">\n'
        f'  <ImageData WholeExtent="{ext}" Origin="{" ".join(repr(o) for o in origin)}" '
        f'Spacing="{" ".join(repr(s) for s in sp)}" Direction="1 0 0 0 1 0 0 0 1">\n'
        f'    <Piece Extent="{ext}">\n'
        '      <PointData Scalars="scalars">\n'
        f'        <DataArray type="{vtype}" Name="scalars" format="appended" '
        f'RangeMin="{vmin}" RangeMax="{vmax}" offset="0"/>\n'
        '      </PointData>\n'
        '    </Piece>\n'
        '  </ImageData>\n'
        '  <AppendedData encoding="raw">\n   _')
    with open(sys.argv[2], "wb") as f:
        f.write(xml.encode() + compress(raw) + b"\n  </AppendedData>\n</VTKFile>\n")
    json.dump({"dims": dims, "spacing": sp, "origin": origin, "vmin": vmin, "vmax": vmax,
               "type": vtype}, sys.stdout)
    print()


if __name__ == "__main__":
    main()
