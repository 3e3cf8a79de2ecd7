#!/usr/bin/env python3
"""How speculum's frame cost grows with the work: the README's scaling report.

Runs `speculum bench` (median of the timed frames, peak resident memory of each run as a
process of its own) over

  * image size, 640x360 to 3840x2160: the default scene and `scenes/bench/envsphere.toml`;
  * triangle count: the `dense` icosphere at 4 to 8 subdivisions (5,120 to 1,310,720
    triangles), 1920x1080;
  * threads: 1 and 2 (and every core the machine has, where that is more);
  * mirror recursion depth 0 to 16: `scenes/bench/mirrors2.toml` (two facing mirrors),
    1920x1080;

and prints each as a Markdown table. Only the standard library; run from anywhere:

    scripts/scaling-report.py                  # target/release/speculum, built first
    scripts/scaling-report.py --frames 5 --only size,depth
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SIZES = ["640x360", "1280x720", "1920x1080", "2560x1440", "3840x2160"]
SUBDIVISIONS = [4, 5, 6, 7, 8]
DEPTHS = [0, 1, 2, 4, 8, 16]
SECTIONS = ["size", "triangles", "threads", "depth"]


def bench(binary, scene, size, threads, frames, extra=()):
    """(median ms, peak MiB) of one `speculum bench` run."""
    cmd = [binary, "bench"] + ([str(scene)] if scene else [])
    cmd += ["--size", size, "--threads", str(threads), "--frame-count", str(frames),
            "--warmup", "2", *extra]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"error: {' '.join(cmd)} failed:\n{out.stderr}")
    median = float(re.search(r"^median_ms=([0-9.]+)$", out.stdout, re.M).group(1))
    peak = re.search(r"^peak memory ([0-9.]+) MiB", out.stdout, re.M)
    return median, float(peak.group(1)) if peak else float("nan")


def megapixels(size):
    w, h = (int(v) for v in size.split("x"))
    return w * h / 1e6


def table(header, rows):
    print("| " + " | ".join(header) + " |")
    print("| " + " | ".join(["---"] + ["---:"] * (len(header) - 1)) + " |")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    print()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--binary", default=os.environ.get("SPECULUM"),
                    help="the speculum binary (default: target/release/speculum, built first)")
    ap.add_argument("--frames", type=int, default=10, help="timed frames per run (default 10)")
    ap.add_argument("--threads", type=int, default=2,
                    help="threads of every table but the threads one (default 2)")
    ap.add_argument("--only", default=",".join(SECTIONS),
                    help=f"comma-separated sections to run, of {','.join(SECTIONS)}")
    args = ap.parse_args()
    only = args.only.split(",")
    unknown = [s for s in only if s not in SECTIONS]
    if unknown:
        ap.error(f"unknown section {unknown[0]!r}: choose from {', '.join(SECTIONS)}")
    binary = args.binary
    if not binary:
        subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
        binary = str(ROOT / "target/release/speculum")
    t = args.threads
    bench_dir = ROOT / "scenes/bench"
    print(f"speculum bench, median of {args.frames} frames after 2 warm-up, "
          f"{os.cpu_count()} cores\n")

    if "size" in only:
        print(f"### Image size ({t} threads)\n")
        rows = []
        for size in SIZES:
            mp = megapixels(size)
            cells = [size, f"{mp:.2f}"]
            for scene in (None, bench_dir / "envsphere.toml"):
                ms, peak = bench(binary, scene, size, t, args.frames)
                cells += [f"{ms:.1f}", f"{ms / mp:.1f}", f"{peak:.0f}"]
            rows.append(cells)
        table(["size", "MP", "default scene ms", "ms/MP", "peak MiB",
               "envsphere ms", "ms/MP", "peak MiB"], rows)

    if "triangles" in only:
        print(f"### Triangles (the dense icosphere, 1920x1080, {t} threads)\n")
        source = (bench_dir / "dense.toml").read_text()
        rows = []
        prev = None
        with tempfile.TemporaryDirectory() as tmp:
            for n in SUBDIVISIONS:
                scene = Path(tmp) / f"dense{n}.toml"
                scene.write_text(re.sub(r"subdivisions = \d+", f"subdivisions = {n}", source))
                tris = 20 * 4**n
                ms, peak = bench(binary, scene, "1920x1080", t, args.frames)
                # The cost of the triangles added since the row above: the fixed cost of the
                # frame (clearing, shading the sphere's pixels) cancels.
                marginal = "" if prev is None else f"{(ms - prev[1]) / ((tris - prev[0]) / 1e6):.0f}"
                rows.append([f"{tris:,}", f"{ms:.1f}", marginal, f"{peak:.0f}"])
                prev = (tris, ms)
        table(["triangles", "ms", "ms per M triangles added", "peak MiB"], rows)

    if "threads" in only:
        counts = sorted({1, 2, os.cpu_count() or 2})
        print("### Threads\n")
        cases = [("default scene, 1280x720", None, "1280x720"),
                 ("envsphere, 1920x1080", bench_dir / "envsphere.toml", "1920x1080"),
                 ("mirrors2, 1920x1080", bench_dir / "mirrors2.toml", "1920x1080"),
                 ("dense, 1920x1080", bench_dir / "dense.toml", "1920x1080")]
        rows = []
        for name, scene, size in cases:
            times = [bench(binary, scene, size, n, args.frames)[0] for n in counts]
            rows.append([name] + [f"{ms:.1f}" for ms in times]
                        + [f"{times[0] / times[-1]:.2f}×"])
        table(["scene"] + [f"{n} thread{'s' * (n > 1)} ms" for n in counts]
              + [f"1 → {counts[-1]}"], rows)

    if "depth" in only:
        print(f"### Mirror recursion depth (mirrors2, 1920x1080, {t} threads)\n")
        rows = []
        prev = None
        for d in DEPTHS:
            ms, peak = bench(binary, bench_dir / "mirrors2.toml", "1920x1080", t, args.frames,
                             ["--mirror-depth", str(d)])
            step = "" if prev is None else f"{ms - prev:+.1f}"
            rows.append([str(d), f"{ms:.1f}", step, f"{peak:.0f}"])
            prev = ms
        table(["depth", "ms", "more than the row above", "peak MiB"], rows)


if __name__ == "__main__":
    main()
