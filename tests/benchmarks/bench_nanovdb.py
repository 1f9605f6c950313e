#!/usr/bin/python3
r"""NanoVDB export benchmark: prints a Markdown table of sizes, times and peak memory.

For each model, in a temporary folder, each command under /usr/bin/time -v:
  (a) mesh -> .lsvdag at level L (lsvdag-convert MESH A.lsvdag --levels L);
  (b) .lsvdag -> .vdb (the default BoolGrid);
  (c) .lsvdag -> .nvdb (the default float fog volume) and .nvdb --nvdb-type mask.
"export s" is the tool's own "write" phase (--stats-json seconds.write: for
(b) and (c) building the grid from the DAG, converting it and writing the file;
reading the .lsvdag is not included); for (a) it is the build. "wall s" is the
whole run; peak RSS is /usr/bin/time's maximum resident set size. Best of
--repeat runs by export time, the largest peak RSS of them. When NanoVDB's
nanovdb_validate is installed, every .nvdb is validated.

  /usr/bin/python3 tests/benchmarks/bench_nanovdb.py --data DIR \
      [--models bunny.obj dragon.ply] [--level 11] [--repeat 3] [--build build/release]

--data DIR is the folder holding the models (tests/benchmarks/SOURCES.md lists
them and where to download each).
"""
import argparse
import os
import subprocess
import sys
import tempfile

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_lossy import REPO, add_data_argument, find_binary, find_data  # noqa: E402
from bench_lossy import run_convert as run_timed  # noqa: E402  (wall s, peak RSS kB, stats)

SOURCE = {"bunny.obj": "Stanford bunny (Stanford 3D Scanning Repository)",
          "dragon.ply": "Stanford dragon (Stanford 3D Scanning Repository)",
          "nefertiti.obj": "Nefertiti bust scan (common-3d-test-models)",
          "beast.obj": "beast character (common-3d-test-models, Autodesk)",
          "fandisk.obj": "fandisk CAD part (common-3d-test-models, Hoppe)",
          "rocker-arm.obj": "rocker arm CAD part (common-3d-test-models)",
          "gvdb-city.obj": "city blocks (NVIDIA gvdb-voxels shared assets)"}
VALIDATE = "/usr/bin/nanovdb_validate"


def best(runs, phase):
    """The fastest run by seconds.PHASE, with the largest peak RSS of all."""
    wall, _, stats = min(runs, key=lambda r: r[2]["seconds"][phase])
    return wall, max(r[1] for r in runs), stats


def commit():
    p = subprocess.run(["git", "-C", REPO, "describe", "--always", "--dirty", "--abbrev=12"],
                       capture_output=True, text=True)
    return p.stdout.strip() if p.returncode == 0 else "unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_data_argument(ap)
    ap.add_argument("--models", nargs="+", default=["bunny.obj", "dragon.ply"])
    ap.add_argument("--level", type=int, default=11)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--build", default="build/release", help="the build folder (default build/release)")
    a = ap.parse_args()
    data = find_data(a.data, a.models)
    convert = find_binary(os.path.join(a.build, "apps/lsvdag-convert/lsvdag-convert"), "lsvdag-convert", "--build")
    if not os.access("/usr/bin/time", os.X_OK):
        sys.exit("error: /usr/bin/time is missing (Debian package 'time'); it measures peak RSS")
    validate = os.access(VALIDATE, os.X_OK)

    print(f"commit {commit()}, L = {a.level}, all cores, best of {a.repeat}; "
          f"{os.cpu_count()} CPUs seen{'; every .nvdb passed nanovdb_validate' if validate else ''}\n")
    print("| model (source) | voxels | output | bytes | bytes / .lsvdag | export s | wall s | peak RSS MB |")
    print("|---|---:|---|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory(prefix="bench_nanovdb.") as work:
        for model in a.models:
            name = f"{model} ({SOURCE.get(model, 'see SOURCES.md')})"
            lsv = os.path.join(work, "scene.lsvdag")
            wall, rss, s = best([run_timed(convert, [os.path.join(data, model), lsv, "--levels", a.level], work)
                                 for _ in range(a.repeat)], "build")
            base = os.path.getsize(lsv)
            print(f"| {name} | {s['voxels']:,} | .lsvdag | {base:,} | 1.00 | {s['seconds']['build']:.2f} "
                  f"| {wall:.2f} | {rss / 1024:.0f} |", flush=True)
            outputs = [("scene.vdb", [], ".vdb (bool)"),
                       ("scene.nvdb", [], ".nvdb (float)"),
                       ("mask.nvdb", ["--nvdb-type", "mask"], ".nvdb (mask)")]
            for file, options, label in outputs:
                out = os.path.join(work, file)
                wall, rss, s = best([run_timed(convert, [lsv, out] + options, work) for _ in range(a.repeat)],
                                    "write")
                if validate and file.endswith(".nvdb"):
                    p = subprocess.run([VALIDATE, out], capture_output=True, text=True)
                    if p.returncode != 0:
                        sys.exit(f"error: nanovdb_validate failed on {out}:\n{p.stdout}{p.stderr}")
                size = os.path.getsize(out)
                print(f"| {name} | {s['voxels']:,} | {label} | {size:,} | {size / base:.2f} "
                      f"| {s['seconds']['write']:.2f} | {wall:.2f} | {rss / 1024:.0f} |", flush=True)


if __name__ == "__main__":
    main()
