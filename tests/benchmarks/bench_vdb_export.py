#!/usr/bin/env python3
"""OpenVDB export benchmark: prints a Markdown table.

For each model and level: mesh -> .lsvdag, then .lsvdag -> .vdb (MaskGrid and
BoolGrid) under /usr/bin/time -v. Export time is the tool's own "write" phase
(building the grid from the DAG and writing the file; reading the .lsvdag is
not included); leaves/s = OpenVDB leaf nodes written / export seconds. The
leaf count comes from vdb_print.

usage: bench_vdb_export.py --bin BUILD/apps --data DIR \
           [--models dragon.ply] [--levels 12 13] [--repeat 3]

DIR is the folder holding the models; tests/benchmarks/SOURCES.md lists them and
where to download each.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_lossy import add_data_argument, find_data  # noqa: E402  (shared checks)


def run(cmd):
    p = subprocess.run(["/usr/bin/time", "-v"] + cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{p.stderr}")
    rss_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1))
    return rss_kb


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True)
    add_data_argument(ap, relative_to="the current folder")
    ap.add_argument("--models", nargs="+", default=["dragon.ply"])
    ap.add_argument("--levels", nargs="+", type=int, default=[12, 13])
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    convert = os.path.join(a.bin, "lsvdag-convert", "lsvdag-convert")
    find_data(a.data, a.models, from_repo=False)
    print("| model | L | voxels | grid | OpenVDB leaves | export s | leaves/s | .lsvdag bytes | .vdb bytes "
          "| .vdb / .lsvdag | peak RSS MB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as work:
        for model in a.models:
            for level in a.levels:
                lsv = os.path.join(work, "scene.lsvdag")
                run([convert, os.path.join(a.data, model), lsv, "--levels", str(level), "--quiet", "-f"])
                for grid in ["mask", "bool"]:
                    vdb = os.path.join(work, f"scene-{grid}.vdb")
                    stats = os.path.join(work, "stats.json")
                    best, rss = None, 0
                    for _ in range(a.repeat):
                        rss = max(rss, run([convert, lsv, vdb, "--vdb-type", grid, "--quiet", "-f",
                                            "--stats-json", stats]))
                        with open(stats) as f:
                            s = json.load(f)
                        best = s if best is None or s["seconds"]["write"] < best["seconds"]["write"] else best
                    printed = subprocess.run(["vdb_print", "-l", vdb], capture_output=True, text=True).stdout
                    leaves = int(re.search(r"Leaf\(([\d,]+) x 8\^3\)", printed).group(1).replace(",", ""))
                    sec = best["seconds"]["write"]
                    lb, vb = os.path.getsize(lsv), os.path.getsize(vdb)
                    print(f"| {model} | {level} | {best['voxels']:,} | {grid} | {leaves:,} | {sec:.2f} "
                          f"| {leaves / sec:,.0f} | {lb:,} | {vb:,} | {vb / lb:.2f} | {rss / 1024:.0f} |",
                          flush=True)


if __name__ == "__main__":
    main()
