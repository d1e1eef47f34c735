#!/usr/bin/env python3
"""bench/mpi.py - vdi-mpi against the number of ranks (`make bench-mpi`).

Writes OUT/mpi.csv (one row per rank count) and OUT/mpi.md (the table, the
machine, and the model of bench/mpi-model.md evaluated with the numbers
measured here). The input is ../shared/data/lidc2.nrrd (gzip) decompressed
and tiled 2 x 2 x 2 into a raw u8 file under BUILD/bench-mpi (512 x 512 x
266 voxels, 70 MB): raw, so that each rank reads only its brick and the
peak memory per rank shows the brick, not the whole volume.

    bench/mpi.py [--build build] [--out bench/results] [--size 512] [--max-np 8]

Only the standard library. Timings are wall-clock on whatever machine runs
it; the table says how many cores it had."""
import argparse
import json
import os
import re
import subprocess
import sys
import time
import zlib

PHASES = ("occupancy_ms", "load_ms", "raycast_ms", "wait_ms", "exchange_ms", "merge_ms",
          "gather_ms")
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DATA = os.path.join(ROOT, "..", "shared", "data", "lidc2.nrrd")


def make_input(build):
    """lidc2 tiled 2x2x2 as raw u8; returns the raw: INPUT string."""
    out_dir = os.path.join(build, "bench-mpi")
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, "lidc2x2.raw")
    nx, ny, nz = 256, 256, 133
    spec = "raw:%s:%dx%dx%d:u8:1.40625,1.40625,2.5" % (path, 2 * nx, 2 * ny, 2 * nz)
    if os.path.exists(path) and os.path.getsize(path) == 8 * nx * ny * nz:
        return spec
    data = open(DATA, "rb").read()
    head, _, body = data.partition(b"\n\n")
    if b"sizes: 256 256 133" not in head or b"type: uchar" not in head:
        sys.exit("bench/mpi.py: %s is not the expected lidc2 (256x256x133 uchar)" % DATA)
    vox = zlib.decompress(body, 47)
    with open(path + ".tmp", "wb") as f:
        for z in range(2 * nz):
            for y in range(2 * ny):
                o = ((z % nz) * ny + (y % ny)) * nx
                row = vox[o:o + nx]
                f.write(row + row)
    os.rename(path + ".tmp", path)
    return spec


def run(cmd):
    t0 = time.monotonic()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        sys.exit("bench/mpi.py: %s failed:\n%s" % (" ".join(cmd), p.stderr))
    return p, wall


def psnr(vdi, a, b, tmp):
    out = []
    for i, f in enumerate((a, b)):
        png = os.path.join(tmp, "r%d.png" % i)
        run([vdi, "render", f, "--backend", "cpu", "-o", png])
        out.append(png)
    p, _ = run([vdi, "diff", out[0], out[1], "--json"])
    return json.loads(p.stdout)["psnr"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--max-np", type=int, default=8)
    a = ap.parse_args()
    vdi = os.path.join(a.build, "bin", "vdi")
    mpi = os.path.join(a.build, "bin", "vdi-mpi")
    if not os.access(mpi, os.X_OK):
        sys.exit("bench/mpi.py: no %s (mpicc absent?)" % mpi)
    if not os.path.exists(DATA):
        sys.exit("bench/mpi.py: %s absent" % DATA)
    inp = make_input(a.build)
    tmp = os.path.join(a.build, "bench-mpi")
    size = "%dx%d" % (a.size, a.size)
    flags = ["--size", size, "--tf", "ct-bone", "--threads", "1"]
    cores = os.cpu_count()

    # The single-process encode: wall time and peak RSS from GNU time.
    single = os.path.join(tmp, "single.vdi")
    p, wall1 = run(["/usr/bin/time", "-f", "peak_kib %M", vdi, "encode", inp, "-o", single,
                    "--json"] + flags)
    js1 = json.loads(p.stdout)
    peak1 = int(re.search(r"peak_kib (\d+)", p.stderr).group(1))
    rows = []
    for n in range(1, a.max_np + 1):
        out = os.path.join(tmp, "mpi%d.vdi" % n)
        p, wall = run(["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(n), mpi,
                       "encode", inp, "-o", out, "--json"] + flags)
        js = json.loads(p.stdout)
        pr = js["per_rank"]
        ex = [r["exchange_bytes"] for r in pr]
        rss = [r["peak_rss_kib"] for r in pr]
        rows.append(dict(
            np=n, oversubscribed=int(n > cores), wall_s=round(wall, 3), ms=round(js["ms"], 1),
            write_ms=round(js["write_ms"], 1),
            exchange_bytes_mean=sum(ex) // n, exchange_bytes_max=max(ex),
            peak_rss_kib_mean=sum(rss) // n, peak_rss_kib_max=max(rss),
            pieces=sum(r["supersegments"] for r in pr), supersegments=js["supersegments"],
            footprint_lists_mean=sum(r["nonempty_lists"] for r in pr) // n,
            psnr_db=round(psnr(vdi, single, out, tmp), 2)))
        for ph in PHASES:   # the slowest rank's ms of each step; gather: rank 0's
            rows[-1][ph + "_max"] = round(pr[0][ph] if ph == "gather_ms" else
                                          max(r[ph] for r in pr), 1)
        print("np %d: %s" % (n, rows[-1]), file=sys.stderr)
    os.makedirs(a.out, exist_ok=True)
    keys = list(rows[0].keys())
    with open(os.path.join(a.out, "mpi.csv"), "w") as f:
        f.write(",".join(keys) + "\n")
        for r in rows:
            f.write(",".join(str(r[k]) for k in keys) + "\n")
    write_md(a, rows, js1, wall1, peak1, cores, inp)


def write_md(a, rows, js1, wall1, peak1, cores, inp):
    lines = [
        "# vdi-mpi against the number of ranks",
        "",
        "Written by `make bench-mpi` (bench/mpi.py). Input: ../shared/data/lidc2.nrrd tiled",
        "2 x 2 x 2 into a raw u8 volume of 512 x 512 x 266 voxels (70 MB raw, 279 MB as",
        "floats), `--tf ct-bone --size %dx%d --threads 1`, default gamma 0.05." % (a.size, a.size),
        "",
        "Machine: %d cores, shared with other jobs while measured: times are not" % cores,
        "repeatable to better than tens of percent. Rank counts above %d are" % cores,
        "**oversubscribed** (`mpirun --oversubscribe`): ranks share cores, so the time",
        "shows the overhead of the decomposition, not a speed-up. Peak memory is each",
        "rank's getrusage maximum resident set; bytes are those a rank sends to the",
        "others in the one MPI_Alltoallv (its own tiles stay home).",
        "",
        "Single process (`vdi encode`, 1 thread): %.2f s wall, %.0f ms raycast and"
        % (wall1, js1["ms"]),
        "segmentation, peak %d MiB, %d supersegments." % (peak1 // 1024, js1["supersegments"]),
        "",
        "| ranks | over-subscribed | wall s | sent MiB per rank (mean / max) | peak MiB per rank (mean / max) | pieces (all bricks) | supersegments | PSNR dB vs single |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        lines.append("| %d | %s | %.2f | %.2f / %.2f | %.0f / %.0f | %d | %d | %.1f |" % (
            r["np"], "yes" if r["oversubscribed"] else "no", r["wall_s"],
            r["exchange_bytes_mean"] / 2**20, r["exchange_bytes_max"] / 2**20,
            r["peak_rss_kib_mean"] / 1024, r["peak_rss_kib_max"] / 1024, r["pieces"],
            r["supersegments"], r["psnr_db"]))
    lines += ["", "The slowest rank's milliseconds in each step (`per_rank` of `vdi-mpi --json`;",
              "occupancy: reading the block rows and the Allgatherv; load: the brick; wait:",
              "for the slowest rank after the raycast and after the merge; exchange: packing",
              "and MPI_Alltoallv; gather: rank 0's MPI_Gatherv and image assembly, before the",
              "write):", "",
              "| ranks | " + " | ".join(p[:-3] for p in PHASES) + " | write |",
              "| --- " * (len(PHASES) + 2) + "|"]
    for r in rows:
        lines.append("| %d | " % r["np"] + " | ".join("%.0f" % r[p + "_max"] for p in PHASES) +
                     " | %.0f |" % r["write_ms"])
    lines += ["", "The model for 4096^3 voxels at 2048^2 is bench/mpi-model.md."]
    with open(os.path.join(a.out, "mpi.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
