#!/usr/bin/python3
r"""Node encodings benchmark: bytes of every encoding, the encoding passes'
time and rays/s; prints Markdown tables and writes a TSV (and a PNG with
--plot).

Sizes are each encoding's node section plus its level table
(`lsvdag-info --json` bytes_by_encoding): the paper tool's accounting for its
own encodings (node data only, no file headers); for the -cross encodings
plus their XCRL section. "symmetry alone" is the symmetry pass without pointer
compression (bytes_symmetry_alone: the svdag layout of the symmetry-reduced
DAG); "cross-level alone" the cross-level pass without either, every match
taken (bytes_cross_level_alone, the same svdag-word accounting). The tool's figures below are
its stats.txt lines for the same voxel sets: its .svdag files of bunny and
dragon at L = 12 (in the data folder as *-L12-paper-tool.svdag.zst), whose
voxels are ours exactly; the lossy rows run our lossy pass (paper defaults) on
those voxels.

  /usr/bin/python3 tests/benchmarks/bench_encodings.py --data DIR \
      [--bin build/release/apps] [--models bunny.obj ...] [--levels 12 13] \
      [--plot-model dragon.ply --plot-levels 10 11 12 13 14 15 16 --memory-limit 4G] \
      [--plot-encodings compact-cross symmetric-cross] \
      [--rays 5] [--tsv docs/encodings.tsv] [--png docs/encodings-dragon.png]

DIR holds the models (tests/benchmarks/SOURCES.md: where to get each).
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_lossy import add_data_argument, find_binary, find_data  # noqa: E402  (shared checks)

ENCODINGS = ["svdag", "compact", "symmetric", "compact-cross", "symmetric-cross"]
SMALLEST = "symmetric-cross"
# The paper tool's stats.txt on the same voxel sets (bytes: SVDAG, ESVDAG, SSVDAG).
TOOL = {
    ("bunny", "lossless"): (22168236, 14562836, 11004384),
    ("bunny", "lossy"): (13928980, 9351022, 7607554),
    ("dragon", "lossless"): (18039572, 11585644, 8951706),
    ("dragon", "lossy"): (12142708, 7907466, 6370808),
}
TOOL_ERROR = {"bunny": 0.0366, "dragon": 0.0373}


def run(cmd, timed=False):
    """Runs cmd; returns (stdout, wall seconds, peak RSS MiB)."""
    full = ["/usr/bin/time", "-v"] + cmd if timed else cmd
    t0 = time.time()
    p = subprocess.run(full, capture_output=True, text=True)
    wall = time.time() - t0
    if p.returncode != 0:
        sys.exit(f"error: {' '.join(cmd)} failed:\n{p.stderr}")
    rss = 0.0
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr)
    if m:
        rss = int(m.group(1)) / 1024
    return p.stdout, wall, rss


class Tools:
    def __init__(self, bindir):
        self.convert, self.info, self.render = (
            find_binary(os.path.join(bindir, app, app), app, "--bin")
            for app in ("lsvdag-convert", "lsvdag-info", "lsvdag-render"))

    def info_json(self, path):
        out, _, _ = run([self.info, "--json", path])
        return json.loads(out)

    def rays_per_second(self, path, width=800):
        out, _, _ = run([self.render, "-q", "-f", "--stats", "--width", str(width), "--height",
                         str(width), "-o", path + ".png", path])
        m = re.search(r"rays/s (\d+)", out)
        return int(m.group(1)) if m else 0


def encode_all(tools, src, tmp, stem, extra=(), memory_limit=None, encodings=ENCODINGS):
    """Converts src to each encoding; returns {encoding: (bytes, seconds, peak RSS MiB, path)}
    and lsvdag-info's JSON of the svdag file, whose bytes_by_encoding gives every
    encoding's bytes at once (tests/format check that they are those of the files)."""
    runs = {}
    encodings = ["svdag"] + [e for e in encodings if e != "svdag"]
    for enc in encodings:
        out = os.path.join(tmp, f"{stem}-{enc}.lsvdag")
        cmd = [tools.convert, "-q", "-f", src, out, "--encoding", enc] + list(extra)
        if memory_limit:
            cmd += ["--memory-limit", memory_limit]
        _, wall, rss = run(cmd, timed=True)
        runs[enc] = (wall, rss, out)
    info = tools.info_json(runs["svdag"][2])
    res = {e: (info["bytes_by_encoding"][e],) + runs.get(e, (0.0, 0.0, None)) for e in ENCODINGS}
    return res, info


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_data_argument(ap)
    ap.add_argument("--bin", default="build/release/apps",
                    help="folder of the built apps, relative to the repository root")
    ap.add_argument("--models", nargs="*", default=["nefertiti.obj", "beast.obj", "fandisk.obj",
                                                     "rocker-arm.obj", "gvdb-city.obj"])
    ap.add_argument("--levels", nargs="*", type=int, default=[12, 13])
    ap.add_argument("--plot-model", default="dragon.ply")
    ap.add_argument("--plot-levels", nargs="*", type=int, default=[])
    ap.add_argument("--plot-encodings", nargs="*", default=ENCODINGS, choices=ENCODINGS,
                    help="encodings the plot levels convert to (time, RSS); bytes are all given")
    ap.add_argument("--memory-limit", default="4G")
    ap.add_argument("--rays", type=int, default=5, help="render runs per file (best of)")
    ap.add_argument("--no-tool-scenes", action="store_true",
                    help="skip the L = 12 tables on the paper tool's voxel sets")
    ap.add_argument("--tsv", default=None)
    ap.add_argument("--png", default=None)
    ap.add_argument("--png-from", default=None,
                    help="only draw --png from the lossless plot-model rows of this TSV")
    a = ap.parse_args()
    if a.png_from:
        with open(a.png_from) as f:
            head = next(f).rstrip("\n").split("\t")
            pts = [dict(zip(head, line.rstrip("\n").split("\t"))) for line in f]
        draw(a.png, a.plot_model, [(int(p["levels"]),) + tuple(int(p[e]) for e in ENCODINGS)
                                   for p in pts if p["model"] == a.plot_model and p["kind"] == "lossless"])
        return
    a.data = find_data(a.data)
    tools = Tools(a.bin)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        print("## The paper tool's voxel sets, L = 12 (bytes: node section + level table)\n")
        print("| scene | exact error | svdag | compact | symmetric | compact-cross | symmetric-cross "
              "| symmetry alone | cross-level alone | tool SVDAG | tool ESVDAG | tool SSVDAG "
              f"| {SMALLEST} / tool SSVDAG | {SMALLEST} / svdag |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        timing = []
        for model in [] if a.no_tool_scenes else ["bunny", "dragon"]:
            z = os.path.join(a.data, f"{model}-L12-paper-tool.svdag.zst")
            if not os.path.exists(z):
                print(f"(skipped {model}: {z} not found)")
                continue
            svdag = os.path.join(tmp, f"{model}.svdag")
            subprocess.run(["zstd", "-q", "-d", "-f", z, "-o", svdag], check=True)
            base = os.path.join(tmp, f"{model}-base.lsvdag")
            _, build_wall, _ = run([tools.convert, "-q", "-f", svdag, base], timed=True)
            lossy = os.path.join(tmp, f"{model}-lossy-base.lsvdag")
            run([tools.convert, "-q", "-f", "--lossy", "--method", "paper", base, lossy], timed=True)
            for kind, src in (("lossless", base), ("lossy", lossy)):
                res, info = encode_all(tools, src, tmp, f"{model}-{kind}")
                err = float(info["metadata"].get("error", "0"))
                t = TOOL[(model, kind)]
                small = res[SMALLEST][0]
                cells = " | ".join(f"{res[e][0]:,}" for e in ENCODINGS)
                print(f"| {model} {kind} | {100 * err:.3f} % | {cells} | {info['bytes_symmetry_alone']:,} | "
                      f"{info['bytes_cross_level_alone']:,} | {t[0]:,} | {t[1]:,} | {t[2]:,} | "
                      f"{small / t[2]:.3f} | {small / res['svdag'][0]:.3f} |")
                rows.append((model, 12, kind, err) + tuple(res[e][0] for e in ENCODINGS))
                if kind == "lossless":
                    timing.append((model, res))
                    # Rays/s, interleaved, best of N.
                    best = {e: 0 for e in ENCODINGS}
                    for _ in range(a.rays):
                        for e in ENCODINGS:
                            best[e] = max(best[e], tools.rays_per_second(res[e][3]))
                    timing[-1] = (model, res, best)
        print("\n## Encoding time and traversal, L = 12 lossless (convert .lsvdag -> .lsvdag)\n")
        print("| scene | " + " | ".join(f"{e} s" for e in ENCODINGS) +
              f" | {SMALLEST} - svdag s | peak RSS {SMALLEST} MiB | " +
              " | ".join(f"rays/s {e}" for e in ENCODINGS) + f" | {SMALLEST} / svdag |")
        print("|---" * (2 * len(ENCODINGS) + 4) + "|")
        for model, res, best in timing:
            print(f"| {model} | " + " | ".join(f"{res[e][1]:.2f}" for e in ENCODINGS) +
                  f" | {res[SMALLEST][1] - res['svdag'][1]:.2f} | {res[SMALLEST][2]:.0f} | " +
                  " | ".join(f"{best[e]:,}" for e in ENCODINGS) +
                  f" | {best[SMALLEST] / max(best['svdag'], 1):.3f} |")

        if a.models:
            print("\n## Other models (our voxelization), bytes per encoding\n")
            print("| model | L | kind | exact error | " + " | ".join(ENCODINGS) + f" | {SMALLEST} / svdag |")
            print("|---" * (len(ENCODINGS) + 5) + "|")
        for model in a.models:
            mesh = os.path.join(a.data, model)
            if not os.path.exists(mesh):
                continue
            for L in a.levels:
                base = os.path.join(tmp, f"{model}-{L}.lsvdag")
                run([tools.convert, "-q", "-f", mesh, base, "--levels", str(L)])
                lossy = os.path.join(tmp, f"{model}-{L}-lossy.lsvdag")
                run([tools.convert, "-q", "-f", "--lossy", "--method", "paper", base, lossy])
                for kind, src in (("lossless", base), ("lossy", lossy)):
                    j = tools.info_json(src)
                    b = j["bytes_by_encoding"]
                    err = float(j["metadata"].get("error", "0"))
                    print(f"| {model} | {L} | {kind} | {100 * err:.3f} % | " +
                          " | ".join(f"{b[e]:,}" for e in ENCODINGS) + f" | {b[SMALLEST] / b['svdag']:.3f} |")
                    rows.append((model, L, kind, err) + tuple(b[e] for e in ENCODINGS))
                for p in (base, lossy):
                    os.remove(p)

        plot = []
        if a.plot_levels:
            print(f"\n## {a.plot_model}, lossless, --memory-limit {a.memory_limit}: bytes, time and peak RSS per encoding\n")
            print("| L | " + " | ".join(ENCODINGS) + " | " + " | ".join(f"{e} s" for e in a.plot_encodings) +
                  " | " + " | ".join(f"{e} MiB" for e in a.plot_encodings) + " |")
            print("|---" * (1 + len(ENCODINGS) + 2 * len(a.plot_encodings)) + "|")
            mesh = os.path.join(a.data, a.plot_model)
            for L in a.plot_levels:
                base = os.path.join(tmp, f"plot-{L}.lsvdag")
                run([tools.convert, "-q", "-f", mesh, base, "--levels", str(L), "--memory-limit", a.memory_limit])
                res, _ = encode_all(tools, base, tmp, f"plot-{L}", memory_limit=a.memory_limit,
                                    encodings=a.plot_encodings)
                print(f"| {L} | " + " | ".join(f"{res[e][0]:,}" for e in ENCODINGS) + " | " +
                      " | ".join(f"{res[e][1]:.1f}" for e in a.plot_encodings) + " | " +
                      " | ".join(f"{res[e][2]:.0f}" for e in a.plot_encodings) + " |", flush=True)
                plot.append((L,) + tuple(res[e][0] for e in ENCODINGS))
                rows.append((a.plot_model, L, "lossless", 0.0) + tuple(res[e][0] for e in ENCODINGS))
                for e in ENCODINGS:
                    if res[e][3]:
                        os.remove(res[e][3])
                os.remove(base)
    if a.tsv:
        with open(a.tsv, "w") as f:
            f.write("model\tlevels\tkind\texact_error\t" + "\t".join(ENCODINGS) + "\n")
            for r in rows:
                f.write("\t".join(str(x) for x in r) + "\n")
    if a.png and plot:
        draw(a.png, a.plot_model, plot)


def draw(png, model, plot):
    """Bytes per encoding against L (log scale) as a PNG."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plot = sorted(plot)
    fig, ax = plt.subplots(figsize=(6, 4))
    for i, e in enumerate(ENCODINGS):
        ax.plot([p[0] for p in plot], [p[i + 1] for p in plot], marker="o", label=e)
    ax.set_yscale("log")
    ax.set_xlabel("levels L")
    ax.set_ylabel("bytes (node section + level table, + XCRL)")
    ax.set_title(f"{model}, lossless")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=120)


if __name__ == "__main__":
    main()
