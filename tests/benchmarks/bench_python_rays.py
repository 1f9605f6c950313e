#!/usr/bin/python3
r"""Ray casting from Python against lsvdag-render: prints a Markdown table of rays/s.

For each model, in a temporary folder:
  (a) builds the lossless .lsvdag (`lsvdag-convert MESH A.lsvdag --levels L`);
  (b) takes the default camera of `lsvdag-render A.lsvdag` at WIDTH x HEIGHT
      from its summary line;
  (c) repeats, interleaved: `lsvdag-render A.lsvdag --stats` with that camera
      (rays/s of its ray casting alone), then from Python the same rays
      (lsvdag.camera_rays, made once, outside the timing) cast with
      View.cast_rays, timed around the call (the binding's whole cost: reading
      the numpy arrays, the casts, writing the hit arrays).
The table gives the best rays/s of each over the repetitions and their ratio,
and checks that both saw the same hits (the PNG's background pixels are the
rays without a hit).

  /usr/bin/python3 tests/benchmarks/bench_python_rays.py --data DIR \
      [--models bunny.obj] [--level 12] [--width 1280] [--height 960] [--repeat 7] \
      [--build build/release]
--data DIR is the folder holding the models (tests/benchmarks/SOURCES.md); the
lsvdag module is taken from BUILD/python.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_lossy import REPO, add_data_argument, find_binary, find_data  # noqa: E402

STATS = re.compile(r"^rays (\d+)  seconds (\S+)  rays/s (\S+)$", re.M)
CAMERA = re.compile(r"--eye (\S+) (\S+) (\S+) --target (\S+) (\S+) (\S+) --up ([xyz]) --fov (\S+)")
SOURCE = {"bunny.obj": "Stanford bunny (Stanford 3D Scanning Repository)",
          "dragon.ply": "Stanford dragon (Stanford 3D Scanning Repository)"}


def run(cmd):
    p = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"error: command failed (exit {p.returncode}): {' '.join(map(str, cmd))}\n{p.stderr}")
    return p.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_data_argument(ap)
    ap.add_argument("--models", nargs="+", default=["bunny.obj"])
    ap.add_argument("--level", type=int, default=12)
    ap.add_argument("--width", type=int, default=1280)
    ap.add_argument("--height", type=int, default=960)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--build", default="build/release", help="the build folder (default build/release)")
    a = ap.parse_args()
    data = find_data(a.data, a.models)
    build = os.path.join(REPO, a.build)
    convert = find_binary(os.path.join(a.build, "apps/lsvdag-convert/lsvdag-convert"), "lsvdag-convert", "--build")
    render = find_binary(os.path.join(a.build, "apps/lsvdag-render/lsvdag-render"), "lsvdag-render", "--build")
    sys.path.insert(0, os.path.join(build, "python"))
    import lsvdag
    import matplotlib.image
    import numpy as np

    print(f"{a.width}x{a.height} rays, one per pixel, all cores; best of {a.repeat}, interleaved\n")
    print("| model | L | rays | lsvdag-render rays/s | Python cast_rays rays/s | Python / render | same hits |")
    print("|---|---:|---:|---:|---:|---:|---|")
    with tempfile.TemporaryDirectory(prefix="bench_python_rays.") as work:
        for model in a.models:
            scene = os.path.join(work, f"{os.path.splitext(model)[0]}{a.level}.lsvdag")
            run([convert, os.path.join(data, model), scene, "--levels", a.level, "-q", "-f"])
            png = os.path.join(work, "render.png")
            size = ["--width", a.width, "--height", a.height]
            m = CAMERA.search(run([render, scene, "-o", png, "-f"] + size))
            eye, target = [float(x) for x in m.groups()[0:3]], [float(x) for x in m.groups()[3:6]]
            up, fov = m.group(7), float(m.group(8))
            camera = ["--eye", *m.groups()[0:3], "--target", *m.groups()[3:6], "--up", up, "--fov", m.group(8)]
            view = lsvdag.open(scene)
            origins, directions = lsvdag.camera_rays(view, eye, target, a.width, a.height, fov, up)
            best_render = best_python = 0.0
            hits = None
            for _ in range(a.repeat):
                out = run([render, scene, "-o", png, "-f", "--stats", "-q"] + size + camera)
                best_render = max(best_render, float(STATS.search(out).group(3)))
                start = time.perf_counter()
                hits = view.cast_rays(origins, directions)
                best_python = max(best_python, len(origins) / (time.perf_counter() - start))
            image = matplotlib.image.imread(png)[:, :, :3]
            background = np.all(np.abs(image - np.array([236, 239, 244]) / 255.0) < 1e-3, axis=2)
            same = bool((background.ravel() == ~hits.hit).all())
            print(f"| {model} ({SOURCE.get(model, 'see SOURCES.md')}) | {a.level} | {len(origins)} | "
                  f"{best_render:,.0f} | {best_python:,.0f} | {best_python / best_render:.3f} | "
                  f"{'yes' if same else 'NO'} |")


if __name__ == "__main__":
    main()
