#!/usr/bin/python3
r"""GPU ray casting benchmark: prints a Markdown table of rays/s per node encoding.

For each model, in a temporary folder (or --inputs, which keeps the files):
  (a) builds the lossless .lsvdag (`lsvdag-convert MESH A.lsvdag --levels L`),
  (b) writes it in every node encoding (`lsvdag-convert A.lsvdag E.lsvdag --encoding E`),
  (c) renders each at WIDTH x HEIGHT with the default camera of the svdag file
      (taken from its summary line and passed to every run), one ray per pixel,
      on the CPU (`-j THREADS`) and with `--gpu` (the first Vulkan device: a GPU,
      else Mesa's software driver), and checks that both write the same PNG.
Each repetition renders every encoding on the CPU, then on the GPU; the table
reports the best rays/s of the repetitions from `--stats` (ray casting only: the
GPU figure includes copying the rays to the device and the hits back, not the
start-up of the device or the upload of the nodes).

Run from anywhere (relative paths are taken from the repository root), with the
Debian python:
  /usr/bin/python3 tests/benchmarks/bench_gpu.py --data DIR \
      [--models bunny.obj dragon.ply] [--level 12] [--width 1920] [--height 1080] \
      [--threads N] [--repeat 3] [--inputs DIR] [--shadows] \
      [--convert build/release/apps/lsvdag-convert/lsvdag-convert] \
      [--render build/release/apps/lsvdag-render/lsvdag-render]
--data DIR is the folder holding the models (tests/benchmarks/SOURCES.md).
"""
import argparse
import os
import re
import sys
import tempfile

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_render import CAMERA, add_tool_arguments, parse_tool_arguments, run  # noqa: E402

MODELS = ["bunny.obj", "dragon.ply"]
ENCODINGS = ["svdag", "compact", "symmetric", "compact-cross", "symmetric-cross"]
STATS = re.compile(r"^rays (\d+)  seconds (\S+)  rays/s (\S+)  device (.*)$", re.M)


def render(exe, scene, out, common):
    """One render; returns (rays/s, device) from --stats."""
    m = STATS.search(run([exe, scene, "-o", out, "-f", "--stats", "-q"] + common))
    if not m:
        sys.exit(f"error: no stats line from {exe}")
    return float(m.group(3)), m.group(4)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--models", nargs="+", default=MODELS, help="mesh files in the data folder")
    ap.add_argument("--level", type=int, default=12)
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1,
                    help="-j for conversion and CPU rendering (default: all cores)")
    ap.add_argument("--repeat", type=int, default=3, help="renders per file and device; the best is reported")
    ap.add_argument("--shadows", action="store_true", help="render with --shadows (a shadow ray per hit)")
    add_tool_arguments(ap)
    a, convert, render_exe, data = parse_tool_arguments(ap)

    print(f"renderer: {render_exe}\n{a.width}x{a.height} pixels, one ray each"
          f"{' and a shadow ray per hit' if a.shadows else ''}, best of {a.repeat}; "
          f"CPU -j {a.threads}; the default camera of the svdag file for every encoding\n")
    print("| model | L | encoding | file bytes | CPU rays/s | GPU rays/s | GPU / CPU | same PNG |")
    print("|---|---|---|---:|---:|---:|---:|---|", flush=True)
    device = None
    with tempfile.TemporaryDirectory(prefix="bench_gpu.") as work:
        folder = a.inputs or work
        os.makedirs(folder, exist_ok=True)
        cpu_png, gpu_png = os.path.join(work, "cpu.png"), os.path.join(work, "gpu.png")
        for model in a.models:
            stem = os.path.splitext(model)[0]
            base = os.path.join(folder, f"{stem}{a.level}.lsvdag")
            if not os.path.isfile(base):
                run([convert, os.path.join(data, model), base, "--levels", a.level, "-j", a.threads, "-q", "-f"])
            files = {}
            for e in ENCODINGS:
                files[e] = os.path.join(folder, f"{stem}{a.level}-{e}.lsvdag")
                if not os.path.isfile(files[e]):
                    run([convert, base, files[e], "--encoding", e, "-j", a.threads, "-q", "-f"])
            size = ["--width", a.width, "--height", a.height] + (["--shadows"] if a.shadows else [])
            m = CAMERA.search(run([render_exe, files["svdag"], "-o", cpu_png, "-f"] + size))
            if not m:
                sys.exit(f"error: no camera in the summary of {render_exe}")
            common = size + ["--eye"] + m.group(1).split() + ["--target"] + m.group(2).split() + \
                ["--up", m.group(3), "--fov", m.group(4)]
            best_cpu = {e: 0.0 for e in ENCODINGS}
            best_gpu = {e: 0.0 for e in ENCODINGS}
            same = {e: True for e in ENCODINGS}
            for _ in range(a.repeat):
                for e in ENCODINGS:
                    cpu_png = os.path.join(work, f"cpu-{e}.png")
                    best_cpu[e] = max(best_cpu[e], render(render_exe, files[e], cpu_png, common + ["-j", a.threads])[0])
                for e in ENCODINGS:
                    rate, device = render(render_exe, files[e], gpu_png, common + ["--gpu"])
                    best_gpu[e] = max(best_gpu[e], rate)
                    with open(os.path.join(work, f"cpu-{e}.png"), "rb") as f1, open(gpu_png, "rb") as f2:
                        same[e] = same[e] and f1.read() == f2.read()
            for e in ENCODINGS:
                ratio = best_gpu[e] / best_cpu[e] if best_cpu[e] > 0 else 0.0
                print(f"| {model} | {a.level} | {e} | {os.path.getsize(files[e]):,} | {best_cpu[e] / 1e6:.2f} M "
                      f"| {best_gpu[e] / 1e6:.2f} M | {ratio:.2f} | {'yes' if same[e] else 'NO'} |", flush=True)
    print(f"\nGPU device: {device}")


if __name__ == "__main__":
    main()
