#!/usr/bin/python3
r"""Lossless build vs. lossy pass benchmark: prints Markdown tables.

For each model and level, in a temporary folder:
  (a) builds the lossless .lsvdag from the mesh
      (`lsvdag-convert MESH A.lsvdag --levels L`), and
  (b) runs the lossy pass alone on that file with the paper's defaults
      (`lsvdag-convert A.lsvdag B.lsvdag --lossy`: p=1, r=2, R=1).
Both runs go under /usr/bin/time -v (wall time and peak RSS of the whole
process) and write --stats-json; the table's "lossless build s" is
seconds.build (voxelization and DAG construction) of run (a), its "lossy pass s"
is seconds.lossy of run (b). Sizes are in the paper's accounting
(bytes_paper); reduction is 1 - lossy/lossless; the exact error is the
fraction of the input's voxels that the lossy pass changed.

When the paper tool's results (paper-tool-sweep-L12.tsv in the data folder)
have a defaults row (inflation 2, diff_factor 1, max_refcount 1) for a model
and level, a second table compares with it. The tool's figures were measured
separately (tests/benchmarks/SOURCES.md: a 2-core machine): compare speeds with care.

Run from anywhere (relative paths are taken from the repository root), with the
Debian python (numpy is not needed here):
  /usr/bin/python3 tests/benchmarks/bench_lossy.py --data DIR \
      [--models bunny.obj dragon.ply] [--levels 10 11 12] [--threads N] [--repeat 3] \
      [--convert build/release/apps/lsvdag-convert/lsvdag-convert] \
      [--json-out results.json]
DIR is the folder holding the models; tests/benchmarks/SOURCES.md lists them,
where to download each and their checksums.
"""
import argparse
import csv
import json
import os
import re
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_CONVERT = "build/release/apps/lsvdag-convert/lsvdag-convert"
SOURCES = "tests/benchmarks/SOURCES.md"  # the models, where to get them, their checksums
PAPER_TSV = "paper-tool-sweep-L12.tsv"
MODELS = ["bunny.obj", "dragon.ply", "nefertiti.obj", "beast.obj", "fandisk.obj",
          "rocker-arm.obj", "gvdb-city.obj"]


def repo_path(p):
    """A path given relative to the repository root (absolute paths stay)."""
    return p if os.path.isabs(p) else os.path.normpath(os.path.join(REPO, p))


def find_binary(path, target, option):
    """The built executable `target` at `path` (relative to the repository), or exit."""
    exe = repo_path(path)
    if not (os.path.isfile(exe) and os.access(exe, os.X_OK)):
        sys.exit(f"error: {target} binary not found or not executable: {exe}\n"
                 f"Build it first, e.g.\n"
                 f"  cmake -S {REPO} -B {REPO}/build/release -DCMAKE_BUILD_TYPE=Release\n"
                 f"  cmake --build {REPO}/build/release --target {target}\n"
                 f"or pass {option} PATH.")
    return exe


def find_convert(path):
    convert = find_binary(path, "lsvdag-convert", "--convert")
    if not os.access("/usr/bin/time", os.X_OK):
        sys.exit("error: /usr/bin/time is missing (Debian package 'time'); it measures peak RSS")
    return convert


def add_data_argument(ap, relative_to="the repository root"):
    """The --data DIR option that every benchmark script takes (required)."""
    ap.add_argument("--data", metavar="DIR", required=True,
                    help=f"folder holding the benchmark models, relative to {relative_to} "
                         f"({SOURCES} lists them and where to download each)")


def find_data(path, files=(), from_repo=True):
    """The data folder PATH (relative to the repository root, or as given when
    from_repo is False), checked to hold FILES, or exit naming what is missing."""
    data = repo_path(path) if from_repo else path
    if not os.path.isdir(data):
        sys.exit(f"error: data folder not found: {data}\n"
                 f"Pass --data DIR, the folder holding the benchmark models; {SOURCES} "
                 f"lists them and where to download each.")
    for name in files:
        f = os.path.join(data, name)
        if not os.path.isfile(f):
            sys.exit(f"error: {os.path.basename(name)} not found in the data folder: {f}\n"
                     f"{SOURCES} says where to get it and gives its checksum.")
    return data


def model_name(model):
    """'bunny.obj' -> 'bunny', as the paper tool's TSV names models."""
    return os.path.splitext(os.path.basename(model))[0]


def run_convert(convert, args, workdir):
    """Runs lsvdag-convert ARGS -q --stats-json under /usr/bin/time -v.
    Returns (wall seconds, peak RSS in kB, stats dict)."""
    stats = os.path.join(workdir, "stats.json")
    if os.path.exists(stats):
        os.remove(stats)
    cmd = ["/usr/bin/time", "-v", convert] + [str(a) for a in args] + ["-q", "-f", "--stats-json", stats]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"error: command failed (exit {p.returncode}): {' '.join(cmd)}\n{p.stderr}")
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", p.stderr).group(1)
    parts = [float(x) for x in wall.split(":")]
    seconds = sum(v * 60 ** (len(parts) - 1 - i) for i, v in enumerate(parts))
    rss_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1))
    with open(stats) as f:
        s = json.load(f)
    return seconds, rss_kb, s


def lossy_args(diff_factor=None, inflation=None, max_refcount=None, max_error=None, strict=False,
               method="paper"):
    """The --lossy options; None leaves the converter's default. This script
    measures the paper's method (--method paper); bench_rd.py the default."""
    a = ["--lossy", "--method", method]
    if diff_factor is not None:
        a += ["--diff-factor", repr(float(diff_factor))]
    if inflation is not None:
        a += ["--inflation", repr(float(inflation))]
    if max_refcount is not None:
        a += ["--max-refcount", str(int(max_refcount))]
    if max_error is not None:
        a += ["--max-error", repr(float(max_error))]
    if strict:
        a.append("--strict")
    return a


def best_of(runs, phase):
    """Several runs of one command: the fastest (by seconds.PHASE) with the
    largest peak RSS of all, and a check that the output did not change."""
    best = min(runs, key=lambda r: r[2]["seconds"][phase])
    sizes = {(r[2]["voxels"], r[2]["bytes_paper"]) for r in runs}
    if len(sizes) > 1:
        print(f"warning: repeated runs gave different results: {sorted(sizes)}", file=sys.stderr)
    return {"wall_s": min(r[0] for r in runs), "peak_rss_kb": max(r[1] for r in runs),
            "stats": best[2]}


def read_paper_tsv(path):
    """The paper tool's rows as dicts with numbers converted; [] when absent."""
    if not os.path.isfile(path):
        return []
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f, delimiter="\t"):
            out = {"model": r["model"]}
            for k, v in r.items():
                if k != "model":
                    out[k] = float(v)
            rows.append(out)
    return rows


def paper_defaults(rows, model, level):
    """The paper tool's defaults row (r=2, p=1, R=1) for MODEL at LEVEL, or None."""
    for r in rows:
        if (r["model"] == model and int(r["L"]) == level and r["inflation"] == 2.0
                and r["diff_factor"] == 1.0 and int(r["max_refcount"]) == 1):
            return r
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--models", nargs="+", default=MODELS, help="mesh files in the data folder")
    ap.add_argument("--levels", nargs="+", type=int, default=[10, 11, 12])
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1, help="-j for both runs (default: all cores)")
    ap.add_argument("--repeat", type=int, default=1, help="runs per command; the fastest is reported")
    ap.add_argument("--convert", default=DEFAULT_CONVERT,
                    help=f"lsvdag-convert binary, relative to the repository root (default {DEFAULT_CONVERT})")
    add_data_argument(ap)
    ap.add_argument("--json-out", help="also write all raw results (stats JSON, wall, RSS) to this file")
    a = ap.parse_args()
    if a.repeat < 1:
        ap.error("--repeat must be at least 1")
    convert = find_convert(a.convert)
    data = find_data(a.data, a.models)
    paper_rows = read_paper_tsv(os.path.join(data, PAPER_TSV))

    print(f"converter: {convert}\nthreads: {a.threads}, best of {a.repeat} run(s); lossy pass with "
          f"defaults (p=1, r=2, R=1) on the lossless .lsvdag; bytes in the paper's accounting; "
          f"peak RSS of the whole process\n")
    print("| model | L | voxels | lossless bytes (paper) | lossy bytes (paper) | reduction % "
          "| exact error % | lossless build s | lossy pass s | lossy/build ratio "
          "| peak RSS lossless MB | peak RSS lossy MB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|", flush=True)
    results = []
    with tempfile.TemporaryDirectory(prefix="bench_lossy.") as work:
        lossless = os.path.join(work, "lossless.lsvdag")
        lossy = os.path.join(work, "lossy.lsvdag")
        for model in a.models:
            mesh = os.path.join(data, model)
            for level in a.levels:
                build = best_of([run_convert(convert, [mesh, lossless, "--levels", level, "-j", a.threads], work)
                                 for _ in range(a.repeat)], "build")
                lo = best_of([run_convert(convert, [lossless, lossy, "-j", a.threads] + lossy_args(), work)
                              for _ in range(a.repeat)], "lossy")
                b, s = build["stats"], lo["stats"]
                red = 1 - s["bytes_paper"] / b["bytes_paper"] if b["bytes_paper"] else 0.0
                err = s["lossy"]["error"]
                tb, tl = b["seconds"]["build"], s["seconds"]["lossy"]
                ratio = f"{tl / tb:.2f}" if tb > 0 else "–"
                print(f"| {model} | {level} | {b['voxels']:,} | {b['bytes_paper']:,} | {s['bytes_paper']:,} "
                      f"| {100 * red:.2f} | {100 * err:.3f} | {tb:.2f} | {tl:.2f} | {ratio} "
                      f"| {build['peak_rss_kb'] / 1024:.0f} | {lo['peak_rss_kb'] / 1024:.0f} |", flush=True)
                results.append({"model": model, "L": level, "threads": a.threads, "repeat": a.repeat,
                                "reduction": red, "lossless": build, "lossy": lo})

    compared = [(r, paper_defaults(paper_rows, model_name(r["model"]), r["L"])) for r in results]
    compared = [(r, t) for r, t in compared if t is not None]
    if compared:
        print(f"\nCompared with the paper tool's defaults rows ({PAPER_TSV}; where its times were "
              f"measured: {SOURCES}). Bytes in the paper's accounting; "
              f"lossy s is the lossy pass alone.\n")
        print("| model | L | tool lossless | ours lossless | tool lossy | ours lossy | tool reduction "
              "| ours reduction | tool exact error | ours exact error | tool lossy s | ours lossy s "
              "| speed-up (tool/ours) |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r, t in compared:
            b, s = r["lossless"]["stats"], r["lossy"]["stats"]
            tl = s["seconds"]["lossy"]
            speed = f"{t['lossy_s'] / tl:.1f}×" if tl > 0 else "–"
            print(f"| {r['model']} | {r['L']} | {int(t['lossless_bytes']):,} | {b['bytes_paper']:,} "
                  f"| {int(t['lossy_bytes']):,} | {s['bytes_paper']:,} | {100 * t['reduction']:.2f} % "
                  f"| {100 * r['reduction']:.2f} % | {100 * t['exact_error']:.3f} % "
                  f"| {100 * s['lossy']['error']:.3f} % | {t['lossy_s']:.2f} | {tl:.2f} | {speed} |")
            r["paper_tool_defaults"] = t

    if a.json_out:
        with open(a.json_out, "w") as f:
            json.dump({"converter": convert, "results": results}, f, indent=1)
            f.write("\n")


if __name__ == "__main__":
    main()
