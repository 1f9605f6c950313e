#!/usr/bin/python3
r"""Ray casting benchmark, lossless vs. lossy: prints a Markdown table of rays/s.

For each model, in a temporary folder (or --inputs, which keeps the files
between runs):
  (a) builds the lossless .lsvdag (`lsvdag-convert MESH A.lsvdag --levels L`),
  (b) runs the lossy pass with the paper's defaults on it
      (`lsvdag-convert A.lsvdag B.lsvdag --lossy`),
  (c) renders both with the same camera: the default camera of the lossless
      file (taken from its summary line), passed explicitly to every run.
Each repetition renders A, then B (so both see the same machine state), with
`lsvdag-render FILE -o X.png -f --stats -q`; the table reports the best rays/s of
the repetitions (ray casting only: the --stats figure excludes reading the
file and writing the PNG) and the ratio lossy/lossless.

Run from anywhere (relative paths are taken from the repository root), with the
Debian python:
  /usr/bin/python3 tests/benchmarks/bench_render.py --data DIR \
      [--models bunny.obj dragon.ply] [--level 12] [--width 1280] [--height 960] \
      [--threads N] [--repeat 7] [--inputs DIR] \
      [--convert build/release/apps/lsvdag-convert/lsvdag-convert] \
      [--render build/release/apps/lsvdag-render/lsvdag-render]
--data DIR is the folder holding the models (tests/benchmarks/SOURCES.md).
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_lossy import add_data_argument, find_binary, find_data  # noqa: E402  (shared checks)

DEFAULT_CONVERT = "build/release/apps/lsvdag-convert/lsvdag-convert"
DEFAULT_RENDER = "build/release/apps/lsvdag-render/lsvdag-render"
MODELS = ["bunny.obj", "dragon.ply"]
STATS = re.compile(r"^rays (\d+)  seconds (\S+)  rays/s (\S+)(?:  device .*)?$", re.M)
CAMERA = re.compile(r"--eye (\S+ \S+ \S+) --target (\S+ \S+ \S+) --up ([xyz]) --fov (\S+)")


def run(cmd):
    p = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"error: command failed (exit {p.returncode}): {' '.join(map(str, cmd))}\n{p.stderr}")
    return p.stdout


def make_inputs(convert, mesh, level, threads, folder):
    """The lossless and lossy files of MESH at LEVEL in FOLDER (reused when present)."""
    stem = os.path.splitext(os.path.basename(mesh))[0]
    lossless = os.path.join(folder, f"{stem}{level}.lsvdag")
    lossy = os.path.join(folder, f"{stem}{level}-lossy.lsvdag")
    if not os.path.isfile(lossless):
        run([convert, mesh, lossless, "--levels", level, "-j", threads, "-q", "-f"])
    if not os.path.isfile(lossy):
        run([convert, lossless, lossy, "--lossy", "-j", threads, "-q", "-f"])
    return lossless, lossy


def add_tool_arguments(ap):
    """--inputs, --convert, --render and the data folder, as the render benchmarks take them."""
    ap.add_argument("--inputs", help="folder for the .lsvdag inputs, kept and reused (default: a temporary one)")
    ap.add_argument("--convert", default=DEFAULT_CONVERT,
                    help=f"lsvdag-convert binary, relative to the repository root (default {DEFAULT_CONVERT})")
    ap.add_argument("--render", default=DEFAULT_RENDER,
                    help=f"lsvdag-render binary, relative to the repository root (default {DEFAULT_RENDER})")
    add_data_argument(ap)


def parse_tool_arguments(ap):
    """Parses; returns (args, lsvdag-convert, lsvdag-render, data folder), each checked."""
    a = ap.parse_args()
    if a.repeat < 1:
        ap.error("--repeat must be at least 1")
    convert = find_binary(a.convert, "lsvdag-convert", "--convert")
    render_exe = find_binary(a.render, "lsvdag-render", "--render")
    return a, convert, render_exe, find_data(a.data, a.models)


def render(exe, scene, out, common):
    """One render; returns (rays, seconds, rays/s) from --stats."""
    m = STATS.search(run([exe, scene, "-o", out, "-f", "--stats", "-q"] + common))
    if not m:
        sys.exit(f"error: no stats line from {exe}")
    return int(m.group(1)), float(m.group(2)), float(m.group(3))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--models", nargs="+", default=MODELS, help="mesh files in the data folder")
    ap.add_argument("--level", type=int, default=12)
    ap.add_argument("--width", type=int, default=1280)
    ap.add_argument("--height", type=int, default=960)
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1,
                    help="-j for conversion and rendering (default: all cores)")
    ap.add_argument("--repeat", type=int, default=7, help="renders per file; the best is reported")
    add_tool_arguments(ap)
    a, convert, render_exe, data = parse_tool_arguments(ap)

    print(f"renderer: {render_exe}\nthreads: {a.threads}, {a.width}x{a.height} pixels, one ray each, "
          f"best of {a.repeat}; the default camera of the lossless file for both; lossy pass with "
          f"defaults (p=1, r=2, R=1)\n")
    print("| model | L | lossless file bytes | lossy file bytes | lossless rays/s | lossy rays/s "
          "| lossy/lossless |")
    print("|---|---|---|---|---|---|---|", flush=True)
    with tempfile.TemporaryDirectory(prefix="bench_render.") as work:
        folder = a.inputs or work
        os.makedirs(folder, exist_ok=True)
        out = os.path.join(work, "render.png")
        for model in a.models:
            lossless, lossy = make_inputs(convert, os.path.join(data, model), a.level, a.threads, folder)
            size = ["--width", a.width, "--height", a.height, "-j", a.threads]
            m = CAMERA.search(run([render_exe, lossless, "-o", out, "-f"] + size))
            if not m:
                sys.exit(f"error: no camera in the summary of {render_exe}")
            common = size + ["--eye"] + m.group(1).split() + ["--target"] + m.group(2).split() + \
                ["--up", m.group(3), "--fov", m.group(4)]
            best = {lossless: 0.0, lossy: 0.0}
            for _ in range(a.repeat):
                for scene in (lossless, lossy):
                    best[scene] = max(best[scene], render(render_exe, scene, out, common)[2])
            ratio = best[lossy] / best[lossless] if best[lossless] > 0 else 0.0
            print(f"| {model} | {a.level} | {os.path.getsize(lossless):,} | {os.path.getsize(lossy):,} "
                  f"| {best[lossless] / 1e6:.2f} M | {best[lossy] / 1e6:.2f} M | {ratio:.2f} |", flush=True)


if __name__ == "__main__":
    main()
