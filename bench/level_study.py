#!/usr/bin/env python3
"""level_study.py: the coarse level (format/level.c, vdi_gles2_set_level)
against vdi_gles2_set_scale(2) and the full VDI, on error against frame time
(issue 19 items 5 and 8).

For each volume (lidc2 with ct-soft; an MRI NIfTI with mri), the VDI of
`vdi encode --gamma 0.05` at 512x512, and for each orbit (5, 10, 45 deg):
`vdi raycast --orbit D` (the ground truth and its time), then, interleaved in
each round, `vdi render --orbit D --repeat 5 --json` in four modes (the
environment of samples/vdi/render_gl.c):
    full           the VDI at full size
    scale2         VDI_GLES2_SCALE=2 (half size, bilinear upsampling)
    scale3         VDI_GLES2_SCALE=3 (the next point of that curve)
    level1         VDI_GLES2_LEVEL=1 (the coarse level at full size)
    level1+scale2  both
and `vdi diff` of each image against the raycast. Times are medians over
the rounds of the per-round values; ratios are taken within a round (the
machine is shared: see the load averages written beside them).

Writes OUT/level.csv (one row per round, mode and view) and OUT/level.md.
Usage: bench/level_study.py [--build build] [--out bench/results]
       [--rounds 3] [--lidc2 PATH] [--mri PATH]
A volume that is absent is skipped with a line."""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

MODES = [
    ("full", {}),
    ("scale2", {"VDI_GLES2_SCALE": "2"}),
    ("scale3", {"VDI_GLES2_SCALE": "3"}),
    ("level1", {"VDI_GLES2_LEVEL": "1"}),
    ("level1+scale2", {"VDI_GLES2_LEVEL": "1", "VDI_GLES2_SCALE": "2"}),
]
ORBITS = [5, 10, 45]


def run_json(cmd, env=None):
    e = dict(os.environ)
    for k in ("VDI_GLES2_SCALE", "VDI_GLES2_LEVEL"):
        e.pop(k, None)
    if env:
        e.update(env)
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=e).stdout
    return json.loads(out.strip().splitlines()[0])


def loadavg():
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", default="bench/results")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--lidc2", default="../shared/data/lidc2.nrrd")
    ap.add_argument("--mri", default="/usr/share/mricron/templates/ch2bet.nii.gz")
    a = ap.parse_args()
    vdi = os.path.join(a.build, "bin", "vdi")
    vols = [("lidc2", a.lidc2, "ct-soft"), ("ch2bet", a.mri, "mri")]
    rows = []
    tmp = tempfile.mkdtemp(prefix="level_study.")
    for name, path, tf in vols:
        if not os.path.exists(path):
            print(f"{name}: {path} absent, skipped")
            continue
        f = os.path.join(tmp, name + ".vdi")
        enc = run_json([vdi, "encode", path, "--tf", tf, "--gamma", "0.05", "-o", f, "--json"])
        for rnd in range(a.rounds):
            for orbit in ORBITS:
                gt = os.path.join(tmp, f"{name}_gt{orbit}.png")
                la = loadavg()
                ray = run_json([vdi, "raycast", path, "--tf", tf, "--orbit", str(orbit), "-o", gt,
                                "--json"])
                for mode, env in MODES:
                    png = os.path.join(tmp, f"{name}_{mode}_{orbit}.png")
                    r = run_json([vdi, "render", f, "--orbit", str(orbit), "--repeat", "5",
                                  "--json", "-o", png], env)
                    d = run_json([vdi, "diff", gt, png, "--json"])
                    rows.append(dict(volume=name, supersegments=enc["supersegments"], round=rnd,
                                     orbit=orbit, mode=mode, load_ms=r["load_ms"],
                                     frame_ms=r["frame_ms"], gpu_bytes=r["gpu_bytes"],
                                     raycast_ms=ray["ms"], psnr=d["psnr"], ssim=d["ssim"],
                                     loadavg=la))
                    print(f"{name} round {rnd} {orbit:>2} deg {mode:<14} frame "
                          f"{r['frame_ms']:7.1f} ms  raycast {ray['ms']:7.1f} ms  "
                          f"{d['psnr']:.2f} dB  load {la:.2f}", flush=True)
    if not rows:
        return 0
    os.makedirs(a.out, exist_ok=True)
    keys = list(rows[0].keys())
    with open(os.path.join(a.out, "level.csv"), "w") as f:
        f.write(",".join(keys) + "\n")
        for r in rows:
            f.write(",".join(str(r[k]) for k in keys) + "\n")
    md = ["# The coarse level against set_scale(2) (bench/level_study.py)", "",
          "`vdi encode VOLUME --tf TF --gamma 0.05` at 512x512; `vdi render --orbit D --repeat 5 "
          "--json` (median of 5 frames, moving 1 deg each) with the mode's environment; "
          "`vdi raycast --orbit D` (both cores) for the ground truth and its time in the same "
          "round; `vdi diff` against it. Frame: median over the rounds; x raycast and x full: "
          "medians of the per-round ratios. gles2 backend (EGL surfaceless, llvmpipe), 2 shared "
          "cores.", "",
          "| volume | orbit | mode | frame ms | x raycast | speed-up vs full | PSNR dB | SSIM | "
          "load ms | GPU MB | load avg |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, _, _ in vols:
        for orbit in ORBITS:
            sel = [r for r in rows if r["volume"] == name and r["orbit"] == orbit]
            if not sel:
                continue
            for mode, _ in MODES:
                m = [r for r in sel if r["mode"] == mode]
                full = {r["round"]: r for r in sel if r["mode"] == "full"}
                fr = statistics.median(r["frame_ms"] for r in m)
                xr = statistics.median(r["raycast_ms"] / r["frame_ms"] for r in m)
                xf = statistics.median(full[r["round"]]["frame_ms"] / r["frame_ms"] for r in m)
                la = [r["loadavg"] for r in m]
                md.append(f"| {name} | {orbit} | {mode} | {fr:.1f} | {xr:.2f} | {xf:.2f} | "
                          f"{m[0]['psnr']:.2f} | {m[0]['ssim']:.3f} | "
                          f"{statistics.median(r['load_ms'] for r in m):.0f} | "
                          f"{m[0]['gpu_bytes'] / 1e6:.1f} | {min(la):.1f}-{max(la):.1f} |")
    with open(os.path.join(a.out, "level.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
