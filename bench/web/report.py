#!/usr/bin/env python3
"""report.py — the two steps of bench_web.sh that are not shell.

  report.py config W TF STEP FINE
      writes W/vtk_STEP.json and W/vtk_FINE.json, the vtk.js page's inputs:
      the preset TF (read from encoder/tf.c, the one definition), the volume
      range and spacing (W/volume.json), the cameras (W/cameras.json) and the
      sample distance in world units.
  report.py report W VDI OUT STEP FINE ANGLE...
      decodes each page's images into W, compares each with W/raycast_D.png
      by `VDI diff --json`, and writes OUT/web_peer.csv, OUT/web_peer.md and
      OUT/web_peer_{frame,error}.png (gnuplot)."""
import base64
import csv
import json
import math
import os
import platform
import re
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def preset(name):
    """The points of a preset of encoder/tf.c: VALUE R G B OPACITY lines, of
    its form over the normalised values (the first string of its entry; the
    Hounsfield form that follows applies to volumes in HU, and lidc2 is not)."""
    src = open(os.path.join(HERE, "..", "..", "encoder", "tf.c")).read()
    m = re.search(r'\{\s*"%s",\s*((?:"[^"]*"\s*)+)[,}]' % re.escape(name), src)
    if not m:
        sys.exit(f"report.py: no preset '{name}' in encoder/tf.c")
    text = "".join(re.findall(r'"([^"]*)"', m.group(1))).replace("\\n", "\n")
    return [[float(x) for x in line.split()] for line in text.splitlines() if line.strip()]


def config(w, tf, step, fine):
    vol = json.load(open(os.path.join(w, "volume.json")))
    cams = json.load(open(os.path.join(w, "cameras.json")))
    voxel = min(vol["spacing"])
    diag = math.sqrt(sum(((d - 1) * s) ** 2 for d, s in zip(vol["dims"], vol["spacing"])))
    for sd in (step, fine):
        dist = float(sd) * voxel
        cfg = {
            "vti": "lidc2.vti", "size": cams["width"], "vmin": vol["vmin"], "vmax": vol["vmax"],
            "tf": preset(tf), "unit_distance": voxel, "sample_distance": dist,
            # vtk.js's default bound (1000) or the longest ray's samples, if more
            "max_samples": max(1000, math.ceil(diag / dist) + 2),
            "angles": cams["angles"],
        }
        with open(os.path.join(w, f"vtk_{sd}.json"), "w") as f:
            json.dump(cfg, f)


def read_png(path):
    """The RGB bytes of an 8-bit RGB or RGBA, non-interlaced PNG (what `vdi`
    and a canvas's toDataURL write): (width, height, bytes)."""
    import struct
    import zlib
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(path + ": not a PNG")
    pos, idat, w, h, bpp = 8, [], 0, 0, 3
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, lace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or ctype not in (2, 6) or lace:
                raise ValueError(path + ": not 8-bit RGB/RGBA")
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat.append(body)
        pos += 12 + n
    raw = zlib.decompress(b"".join(idat))
    stride = w * bpp
    prev = bytearray(stride)
    out = bytearray()
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride) if f else ():   # PNG §9 filters 1-4
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                c = prev[i - bpp] if i >= bpp else 0
                q = a + b - c
                pa, pb, pc = abs(q - a), abs(q - b), abs(q - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out += line if bpp == 3 else bytes(v for i, v in enumerate(line) if i % 4 != 3)
        prev = line
    return w, h, bytes(out)


OUTLIER = 30   # of 255, in any channel


def outliers(a_path, b_path):
    """(pixels whose largest channel difference exceeds OUTLIER, PSNR over
    the other pixels): whether an error is a few wrong pixels or all of
    them a little."""
    _, _, a = read_png(a_path)
    _, _, b = read_png(b_path)
    big, se, n = 0, 0, 0
    for i in range(0, len(a), 3):
        d0, d1, d2 = a[i] - b[i], a[i + 1] - b[i + 1], a[i + 2] - b[i + 2]
        if max(abs(d0), abs(d1), abs(d2)) > OUTLIER:
            big += 1
        else:
            se += d0 * d0 + d1 * d1 + d2 * d2
            n += 3
    mse = se / n if n else 0
    return big, min(100.0, 10 * math.log10(255 ** 2 / mse)) if mse > 0 else 100.0


def sampling(w, vdi, step, fine, angles):
    """The table of what vtk.js's sampling does to its error."""
    L = ["## What vtk.js's sampling does to its error\n",
         f"PSNR dB (`vdi diff`) of the images at {step} and {fine} voxel against our raycast at the "
         "same step, of the two steps' images against each other (vtk.js's and our raycaster's), and "
         f"how many pixels differ by more than {OUTLIER}/255 in a channel from the raycast at "
         f"{step} voxel, with the PSNR of the other pixels (the VDI's, for comparison).\n",
         f"| orbit ° | vtk.js {step} | vtk.js {fine} vs raycast {fine} | vtk.js {step} vs {fine} | "
         f"raycast {step} vs {fine} | vtk.js {step}: pixels > {OUTLIER}, PSNR of the rest | "
         f"vtk.js {fine}: pixels > {OUTLIER}, PSNR of the rest | VDI: pixels > {OUTLIER}, PSNR of the rest |",
         "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for d in angles:
        j = lambda a, b: diff(vdi, os.path.join(w, a), os.path.join(w, b))["psnr"]
        o = lambda a: outliers(os.path.join(w, a), os.path.join(w, f"raycast_{d}.png"))
        c, f, v = o(f"vtk_{step}_{d}.png"), o(f"vtk_{fine}_{d}.png"), o(f"vdi_{d}.png")
        L.append(f"| {d} | {j(f'vtk_{step}_{d}.png', f'raycast_{d}.png'):.2f} | "
                 f"{j(f'vtk_{fine}_{d}.png', f'raycast_fine_{d}.png'):.2f} | "
                 f"{j(f'vtk_{step}_{d}.png', f'vtk_{fine}_{d}.png'):.2f} | "
                 f"{j(f'raycast_{d}.png', f'raycast_fine_{d}.png'):.2f} | "
                 f"{c[0]}, {c[1]:.2f} | {f[0]}, {f[1]:.2f} | {v[0]}, {v[1]:.2f} |")
    L.append("")
    return "\n".join(L)


def save_png(url, path):
    with open(path, "wb") as f:
        f.write(base64.b64decode(url.split(",", 1)[1]))


def diff(vdi, a, b):
    r = subprocess.run([vdi, "diff", a, b, "--json"], check=True, capture_output=True, text=True)
    return json.loads(r.stdout)


def split_bytes(page, data_suffix):
    """(data bytes, viewer bytes): the volume or .vdi, and the page's own
    files; the bench's config JSON and the 404 favicon are neither."""
    data = viewer = 0
    for r in page["requests"]:
        u = r["url"].split("?")[0]
        if u.endswith(data_suffix):
            data += r["bytes"]
        elif not (u.endswith(".json") or u.endswith("favicon.ico")):
            viewer += r["bytes"]
    return data, viewer


def gzip_bytes(page, root, data_suffix):
    """gzip -9 sizes of the files a page fetched (data, viewer), as a server
    that compresses would send them; the files are read from root, the
    folder the bench served."""
    import gzip
    data = viewer = 0
    for r in page["requests"]:
        u = r["url"].split("?")[0].split("/", 3)[-1]
        f = os.path.join(root, u)
        if u.endswith(".json") or u.endswith("favicon.ico") or not os.path.isfile(f):
            continue
        n = len(gzip.compress(open(f, "rb").read(), 9))
        if u.endswith(data_suffix):
            data += n
        else:
            viewer += n
    return data, viewer


def load1(w, name):
    """The 1-minute load average when that page load began."""
    try:
        return float(open(os.path.join(w, f"load_{name}.txt")).read().split()[0])
    except (OSError, ValueError, IndexError):
        return None


def report(w, vdi, out, step, fine, angles):
    rows = []
    pages = {}
    for d in angles:
        p = json.load(open(os.path.join(w, f"page_vdi_{d}.json")))
        r = p["report"]
        if not r.get("ok"):
            sys.exit(f"report.py: VDI viewer at {d}°: {r.get('error')}")
        img = os.path.join(w, f"vdi_{d}.png")
        save_png(r["png"], img)
        e = diff(vdi, img, os.path.join(w, f"raycast_{d}.png"))
        data, viewer = split_bytes(p, ".vdi")
        pages.setdefault("vdi", []).append(p)
        rows.append({
            "viewer": "vdi", "config": r["path"], "orbit": d, "load1": load1(w, f"vdi_{d}"),
            "frame_ms": r["frame_ms"], "frames": len(r.get("frames_ms", [])),
            "first_image_ms": p["first_image_ms"], "load_ms": r["load_ms"],
            "data_bytes": data, "viewer_bytes": viewer, "js_heap": p["js_heap_used"],
            "array_buffers": p["array_buffer_bytes"], "wasm_memory": p.get("wasm_memory_bytes"), "gl_bytes": sum(p["gl"].values()),
            "psnr": e["psnr"], "ssim": e["ssim"], "rmse": e["rmse"], "max_abs": e["max_abs"],
        })
    for sd in (step, fine):
        p = json.load(open(os.path.join(w, f"page_vtk_{sd}.json")))
        r = p["report"]
        if not r.get("ok"):
            sys.exit(f"report.py: vtk.js at {sd}: {r.get('error')}")
        pages[f"vtk_{sd}"] = p
        data, viewer = split_bytes(p, ".vti")
        for a in r["angles"]:
            d = f"{a['orbit']:g}"
            img = os.path.join(w, f"vtk_{sd}_{d}.png")
            save_png(a["png"], img)
            e = diff(vdi, img, os.path.join(w, f"raycast_{d}.png"))
            rows.append({
                "viewer": "vtk.js", "config": f"sample {sd} voxel", "orbit": d,
                "load1": load1(w, f"vtk_{sd}"),
                "frame_ms": a["frame_ms"], "frames": len(a["frames_ms"]),
                "first_image_ms": p["first_image_ms"], "load_ms": r["load_ms"],
                "data_bytes": data, "viewer_bytes": viewer, "js_heap": p["js_heap_used"],
                "array_buffers": p["array_buffer_bytes"], "wasm_memory": p.get("wasm_memory_bytes"), "gl_bytes": sum(p["gl"].values()),
                "psnr": e["psnr"], "ssim": e["ssim"], "rmse": e["rmse"], "max_abs": e["max_abs"],
            })
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "web_peer.csv"), "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        wr.writeheader()
        for r in rows:
            wr.writerow(r)
    plots(w, out, rows, step, fine)
    markdown(w, out, rows, pages, step, fine, angles, sampling(w, vdi, step, fine, angles))


def plots(w, out, rows, step, fine):
    series = [("vdi", None, "VDI viewer (walk)"), ("vtk.js", f"sample {step} voxel", f"vtk.js, {step} voxel"),
              ("vtk.js", f"sample {fine} voxel", f"vtk.js, {fine} voxel")]
    dat = os.path.join(w, "web_peer.dat")
    with open(dat, "w") as f:
        for viewer, cfg, title in series:
            f.write(f"# {title}\n")
            for r in rows:
                if r["viewer"] == viewer and (cfg is None or r["config"] == cfg):
                    f.write(f"{r['orbit']} {r['frame_ms']} {r['psnr']} {r['ssim']}\n")
            f.write("\n\n")
    titles = [t for _, _, t in series]
    gp = f"""set encoding utf8
set terminal pngcairo size 900,420 font ',9'
set grid
set key top left font ',8'
set xlabel 'orbit from the generating view (°)'
set xtics (0, 5, 10, 45, 90)
set output '{os.path.join(out, "web_peer_frame.png")}'
set title 'Frame time, headless Chromium on ANGLE/SwiftShader, 512², lidc2 (median of {rows[0]["frames"]} frames, 1°/frame)'
set logscale y
set ylabel 'frame ms (log)'
plot for [i=0:2] '{dat}' index i using 1:2 with linespoints title word("{'|'.join(titles)}", i+1)
unset logscale y
set output '{os.path.join(out, "web_peer_error.png")}'
set multiplot layout 1,2 title 'Error against vdi raycast --orbit D of the same view (vdi diff)'
set key bottom left font ',8'
set title 'PSNR'
set ylabel 'dB'
plot for [i=0:2] '{dat}' index i using 1:3 with linespoints title word("{'|'.join(titles)}", i+1)
set title 'SSIM'
set ylabel 'SSIM'
plot for [i=0:2] '{dat}' index i using 1:4 with linespoints title word("{'|'.join(titles)}", i+1)
unset multiplot
"""
    # gnuplot's word() splits on spaces: give it one token per title
    gp = gp.replace("word(\"" + "|".join(titles) + "\", i+1)",
                    "(i==0?'" + titles[0] + "':(i==1?'" + titles[1] + "':'" + titles[2] + "'))")
    with open(os.path.join(w, "web_peer.gp"), "w") as f:
        f.write(gp)
    subprocess.run(["gnuplot", os.path.join(w, "web_peer.gp")], check=True)


def machine():
    cpu = "?"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{platform.system()} {platform.release()}, {os.cpu_count()} × {cpu}"


def markdown(w, out, rows, pages, step, fine, angles, sampling_table):
    def get(viewer, cfg, d, k):
        for r in rows:
            if r["viewer"] == viewer and str(r["orbit"]) == str(d) and (cfg is None or r["config"] == cfg):
                return r[k]
        return None
    vc = f"sample {step} voxel"
    fc = f"sample {fine} voxel"
    v0 = pages["vdi"][0]
    t0 = pages[f"vtk_{step}"]
    load = open(os.path.join(w, "load_before.txt")).read().strip()
    load2 = open(os.path.join(w, "load_after.txt")).read().strip()
    enc = json.load(open(os.path.join(w, "encode.json")))
    vol = json.load(open(os.path.join(w, "volume.json")))
    L = []
    L.append("# Our web viewer beside vtk.js (`make bench-web`)\n")
    L.append("Written by `make bench-web` (bench/web/bench_web.sh, bench/web/report.py); "
             "the method is in [bench/web/README.md](../web/README.md). "
             "Raw numbers: [web_peer.csv](web_peer.csv).\n")
    L.append(f"- **Machine:** {machine()}, no GPU; shared with other jobs: load average "
             f"`{load.split('load average:')[-1].strip()}` before the page loads and "
             f"`{load2.split('load average:')[-1].strip()}` after. Every time below is under that "
             "contention; the ratios are of page loads taken one after the other in one run.")
    L.append(f"- **Browser:** {v0['chromium']} (Debian's `chromium`), `--headless --no-sandbox "
             "--use-angle=swiftshader --enable-unsafe-swiftshader`, a fresh `--user-data-dir` per "
             f"page load; WebGL renderer `{t0['report'].get('renderer')}`.")
    L.append(f"- **Data:** lidc2.nrrd, {'×'.join(map(str, vol['dims']))} {vol['type']} voxels, "
             f"spacing {', '.join(map(str, vol['spacing']))} mm; transfer function `ct-bone`, no shading, "
             f"sample distance {step} voxel ({float(step) * min(vol['spacing']):g} mm) for both; "
             f"VDI {enc['width']}×{enc['height']} at the default γ ({enc['gamma']}): "
             f"{enc['supersegments']} supersegments, {enc['bytes']} bytes. Canvas 512×512 for both.\n")
    L.append("| viewer | orbit ° | frame ms | PSNR dB | SSIM | first image ms | data bytes | viewer bytes | "
             "JS heap | ArrayBuffers | wasm memory | WebGL bytes | load |")
    L.append("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for r in rows:
        name = f"VDI viewer ({r['config']})" if r["viewer"] == "vdi" else f"vtk.js, {r['config']}"
        L.append(f"| {name} | {r['orbit']} | {r['frame_ms']:.1f} | {r['psnr']:.2f} | {r['ssim']:.4f} | "
                 f"{r['first_image_ms']:.0f} | {r['data_bytes']} | {r['viewer_bytes']} | "
                 f"{r['js_heap']} | {r['array_buffers']} | {r['wasm_memory']} | {r['gl_bytes']} | "
                 f"{r['load1']} |")
    L.append("")
    L.append("*frame ms*: the median of "
             f"{rows[0]['frames']} frames moving 1° per frame from the orbit of the row, each closed by a "
             "1-pixel `readPixels`; the image is the frame at the orbit itself. *first image ms*: from "
             "navigation start to the return of the first `readPixels` after a draw (download, decode, "
             "upload, shader compile, first frame); for our viewer the page load of that row, for vtk.js "
             "its one page load (the generating view). *data bytes*: the `.vdi` or the `.vti` as sent "
             "(Network domain, headers included); *viewer bytes*: the page's HTML, JS, CSS and wasm. "
             "*JS heap*: `performance.memory.usedJSHeapSize`; *ArrayBuffers*: V8's backing stores "
             "(typed arrays; not wasm memory); *wasm memory*: the emscripten heap's size; *WebGL bytes*: textures, buffers and renderbuffers alive, "
             "counted by bench/web/gl_bytes.js in both pages; all four after the last frame. *load*: the "
             "machine's 1-minute load average as the page load began (2 cores).\n")
    # ratios
    L.append("## Ratios (vtk.js at our sample distance ÷ VDI viewer)\n")
    L.append("| orbit ° | frame time | PSNR dB (VDI − vtk.js) | SSIM (VDI, vtk.js) |")
    L.append("| ---: | ---: | ---: | --- |")
    for d in angles:
        fv, ft = get("vdi", None, d, "frame_ms"), get("vtk.js", vc, d, "frame_ms")
        L.append(f"| {d} | {ft / fv:.2f}× | {get('vdi', None, d, 'psnr') - get('vtk.js', vc, d, 'psnr'):+.2f} | "
                 f"{get('vdi', None, d, 'ssim'):.4f}, {get('vtk.js', vc, d, 'ssim'):.4f} |")
    dv, dt = get("vdi", None, angles[0], "data_bytes"), get("vtk.js", vc, angles[0], "data_bytes")
    vv, vt = get("vdi", None, angles[0], "viewer_bytes"), get("vtk.js", vc, angles[0], "viewer_bytes")
    fi_v = get("vdi", None, angles[0], "first_image_ms")
    fi_t = get("vtk.js", vc, angles[0], "first_image_ms")
    L.append("")
    L.append(f"- **Bytes:** data {dt} (.vti) against {dv} (.vdi): {dt / dv:.2f}×; with the viewer's own "
             f"files {dt + vt} against {dv + vv}: {(dt + vt) / (dv + vv):.2f}×.")
    root = os.path.dirname(os.path.abspath(w))
    gdv, gvv = gzip_bytes(pages["vdi"][0], root, ".vdi")
    gdt, gvt = gzip_bytes(t0, root, ".vti")
    L.append(f"- **Bytes with gzip -9** (a server that compresses; the files themselves are "
             f"deflated inside already): data {gdt} against {gdv} ({gdt / gdv:.2f}×), viewer "
             f"{gvt} against {gvv} ({gvt / gvv:.2f}×), both {gdt + gvt} against {gdv + gvv} "
             f"({(gdt + gvt) / (gdv + gvv):.2f}×).")
    L.append(f"- **First image:** {fi_t:.0f} ms against {fi_v:.0f} ms: {fi_t / fi_v:.2f}×.")
    gv = get("vdi", None, angles[0], "gl_bytes")
    gt = get("vtk.js", vc, angles[0], "gl_bytes")
    L.append(f"- **WebGL memory:** {gt} bytes against {gv}: {gt / gv:.2f}×.\n")
    L.append(sampling_table)
    L.append("Why: [bench/web/README.md](../web/README.md), \"What differs\".\n")
    L.append(wins(rows, pages, vc, fc, angles))
    L.append("![frame time against angle](web_peer_frame.png)\n")
    L.append("![error against angle](web_peer_error.png)\n")
    open(os.path.join(out, "web_peer.md"), "w").write("\n".join(L))


def wins(rows, pages, vc, fc, angles):
    """Each measure, and which viewer it favours, from the numbers."""
    def row(viewer, cfg, d):
        return next(r for r in rows if r["viewer"] == viewer and str(r["orbit"]) == str(d)
                    and (cfg is None or r["config"] == cfg))
    vtk_wins, vdi_wins = [], []
    for d in angles:
        a, b = row("vdi", None, d), row("vtk.js", vc, d)
        (vdi_wins if a["frame_ms"] < b["frame_ms"] else vtk_wins).append(
            f"frame time at {d}°: {b['frame_ms']:.0f} ms (vtk.js) against {a['frame_ms']:.0f} ms (VDI), "
            f"{max(a['frame_ms'], b['frame_ms']) / min(a['frame_ms'], b['frame_ms']):.2f}×")
        for k, unit in (("psnr", " dB"), ("ssim", "")):
            for cfg in (vc, fc):
                c = row("vtk.js", cfg, d)
                fmt = "{:.2f}" if k == "psnr" else "{:.4f}"
                text = (f"{k.upper()} at {d}°: vtk.js ({cfg}) {fmt.format(c[k])}{unit} against "
                        f"VDI {fmt.format(a[k])}{unit}")
                (vtk_wins if c[k] > a[k] else vdi_wins).append(text)
    a, b = row("vdi", None, angles[0]), row("vtk.js", vc, angles[0])
    for r in (a, b):
        r["page_memory"] = r["js_heap"] + (r["array_buffers"] or 0) + (r["wasm_memory"] or 0)
    for k, name in (("data_bytes", "data bytes"), ("page_memory", "page memory (JS heap + ArrayBuffers + wasm)"), ("viewer_bytes", "viewer code bytes"),
                    ("first_image_ms", "time to first image (ms)"), ("gl_bytes", "WebGL bytes")):
        if a[k] is None or b[k] is None:
            continue
        text = f"{name}: vtk.js {b[k]:.0f} against VDI {a[k]:.0f} ({b[k] / a[k]:.2f}×)"
        (vtk_wins if b[k] < a[k] else vdi_wins).append(text)
    out = ["## Where vtk.js wins\n"]
    out += [f"- {t}" for t in vtk_wins] or ["- nothing measured here"]
    out.append("\n## Where the VDI viewer wins\n")
    out += [f"- {t}" for t in vdi_wins] or ["- nothing measured here"]
    out.append("")
    out.append("What the VDI cannot do at all, and vtk.js can, is not in these numbers: vtk.js has the "
               "volume, so it can change the transfer function, shade, clip, and look from any side; "
               "a VDI holds one view's supersegments, its error grows with the angle from the "
               "generating view, and a new transfer function needs a new encode.\n")
    return "\n".join(out)


def main():
    if len(sys.argv) >= 6 and sys.argv[1] == "config":
        config(sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5])
    elif len(sys.argv) >= 8 and sys.argv[1] == "report":
        report(sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6], sys.argv[7:])
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
