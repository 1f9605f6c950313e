#!/usr/bin/python3
r"""Scaling benchmark: wall time and peak RSS of mesh conversion against the level L.

For one mesh and each level L and mode, in a work folder, runs under
/usr/bin/time -v (wall time and peak RSS of the whole process):
  lossless: lsvdag-convert MESH out.lsvdag --levels L --memory-limit LIMIT -q --stats-json s.json
  lossy:    the same plus --lossy --method M (--lossy-method: paper, the default here, or rd)
(plus --tmpdir DIR and -j N when given). Each output file's size is recorded
and the file deleted right after its run (to save disk); the stats JSON is kept
in memory. Prints a Markdown table: voxels and nodes of the output, output file
size, bytes spilled to --tmpdir (zstd-compressed level tables, when the level
tables pass --memory-limit), wall time, peak RSS, and whether the peak RSS
stayed within the limit. The limit is for the whole process (docs/user-guide.md,
--memory-limit), but a target rather than a hard cap: the scene's Dag, and for
--lossy both Dags of the pass, must fit in it. For lossy rows the exact error
is the fraction of the input's voxels that the lossy pass changed (the stats JSON's lossy.error,
i.e. lossy.voxels_changed / lossy.voxels_input). MB are MiB (2^20 bytes), as
--memory-limit counts them.

--tsv-out writes the rows as TSV; --plot writes a PNG (needs matplotlib):
wall time (log scale) and peak RSS against L, one line per mode, the memory
limit dashed. --from-tsv re-prints the table (and re-plots) from a saved TSV
without running anything.

Run from anywhere (relative paths are taken from the repository root), with the
Debian python:
  /usr/bin/python3 tests/benchmarks/bench_scale.py --data DIR \
      [--model dragon.ply] [--levels 13 14 15 16] [--modes lossless lossy] \
      [--memory-limit 4G|none] [--tmpdir DIR] [--threads N] [--workdir DIR] \
      [--convert build/release/apps/lsvdag-convert/lsvdag-convert] \
      [--tsv-out results.tsv] [--plot results.png] [--json-out results.json]
  /usr/bin/python3 tests/benchmarks/bench_scale.py --from-tsv results.tsv [--plot results.png]
DIR is the folder holding the models (tests/benchmarks/SOURCES.md lists them and
where to download each); --model names a file in it. --from-tsv needs no --data.
Large levels take long and much disk (the output, and spill files in --tmpdir).
"""
import argparse
import csv
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_lossy import SOURCES, find_convert, find_data  # noqa: E402  (shared checks)

DEFAULT_CONVERT = "build/release/apps/lsvdag-convert/lsvdag-convert"
DEFAULT_MODEL = "dragon.ply"
MODES = ("lossless", "lossy")
MIB = 1 << 20
TSV_FIELDS = ["model", "L", "mode", "threads", "memory_limit", "limit_bytes", "voxels", "nodes",
              "file_bytes", "bytes_svdag", "bytes_paper", "spill_bytes", "spill_runs", "wall_s",
              "peak_rss_kb", "within_limit", "error", "voxels_changed", "voxels_input",
              "seconds_total", "seconds_build", "seconds_lossy"]


def parse_size(text):
    """'4G', '512M', '100K' or a number of bytes -> bytes (binary units, as the
    converter's --memory-limit); 'none' -> None."""
    if text.lower() == "none":
        return None
    m = re.fullmatch(r"(\d+)([KMGTkmgt]?)", text)
    if not m or int(m.group(1)) == 0:
        raise argparse.ArgumentTypeError(f"not a size > 0 such as 4G, 512M, 100K, bytes, or 'none': {text!r}")
    return int(m.group(1)) << {"": 0, "K": 10, "M": 20, "G": 30, "T": 40}[m.group(2).upper()]


def parse_wall(text):
    """/usr/bin/time's elapsed time, h:mm:ss or m:ss.ss -> seconds."""
    parts = [float(x) for x in text.split(":")]
    return sum(v * 60 ** (len(parts) - 1 - i) for i, v in enumerate(parts))


def stderr_tail(text, lines=30):
    """The converter's own stderr (the last LINES lines), without /usr/bin/time -v's
    report, but with its 'Command exited/terminated ...' line and the peak RSS."""
    m = re.search(r"^(Command (exited|terminated)[^\n]*\n)?\tCommand being timed:", text, re.M)
    own, report = (text[:m.start()], text[m.start():]) if m else (text, "")
    out = own.rstrip("\n").split("\n")[-lines:]
    out += [ln.strip() for ln in report.split("\n")
            if ln.startswith("Command ") or "Maximum resident set size" in ln]
    return "\n".join(out)


def run_one(convert, model, level, mode, a, work):
    """One conversion under /usr/bin/time -v; returns a row dict (see TSV_FIELDS)."""
    out = os.path.join(work, "out.lsvdag")
    stats = os.path.join(work, "stats.json")
    for p in (out, stats):
        if os.path.exists(p):
            os.remove(p)
    args = [model, out, "--levels", str(level)]
    if a.memory_limit != "none":
        args += ["--memory-limit", a.memory_limit]
    if a.tmpdir:
        args += ["--tmpdir", a.tmpdir]
    if a.threads is not None:
        args += ["-j", str(a.threads)]
    if mode == "lossy":
        args += ["--lossy", "--method", a.lossy_method]
    cmd = ["/usr/bin/time", "-v", convert] + args + ["-q", "-f", "--stats-json", stats]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        if os.path.exists(out):
            os.remove(out)
        sys.exit(f"error: command failed (exit {p.returncode}): {' '.join(cmd)}\n"
                 f"stderr (last lines):\n{stderr_tail(p.stderr)}")
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", p.stderr)
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr)
    if not (wall and rss):
        sys.exit(f"error: could not parse /usr/bin/time -v output:\n{stderr_tail(p.stderr)}")
    with open(stats) as f:
        s = json.load(f)
    file_bytes = os.path.getsize(out)
    os.remove(out)
    os.remove(stats)
    row = {"model": os.path.basename(model), "L": level, "mode": mode, "threads": s.get("threads", ""),
           "memory_limit": a.memory_limit, "limit_bytes": a.limit_bytes,
           "voxels": s["voxels"], "nodes": s["nodes"], "file_bytes": file_bytes,
           "bytes_svdag": s["bytes_svdag"], "bytes_paper": s["bytes_paper"],
           "spill_bytes": s.get("spill_bytes", 0), "spill_runs": s.get("spill_runs", 0),
           "wall_s": parse_wall(wall.group(1)), "peak_rss_kb": int(rss.group(1)),
           "error": None, "voxels_changed": None, "voxels_input": None,
           "seconds_total": s["seconds"]["total"], "seconds_build": s["seconds"].get("build"),
           "seconds_lossy": s["seconds"].get("lossy")}
    row["within_limit"] = (None if a.limit_bytes is None
                           else row["peak_rss_kb"] * 1024 <= a.limit_bytes)
    if mode == "lossy":
        lo = s["lossy"]
        row["error"] = lo["error"]
        row["voxels_changed"] = lo["voxels_changed"]
        row["voxels_input"] = lo["voxels_input"]
    return row, s


def fmt_row(r):
    limit = "–" if r["limit_bytes"] is None else f"{r['limit_bytes'] / MIB:,.0f}"
    within = "–" if r["within_limit"] is None else ("yes" if r["within_limit"] else "no")
    err = "–" if r["error"] is None else f"{100 * r['error']:.3f}"
    return (f"| {r['L']} | {r['mode']} | {r['voxels']:,} | {r['nodes']:,} | {r['file_bytes']:,} "
            f"| {r['spill_bytes'] / MIB:,.1f} | {r['wall_s']:,.2f} | {r['peak_rss_kb'] / 1024:,.0f} "
            f"| {limit} | {within} | {err} |")


TABLE_HEAD = ("| L | mode | voxels | nodes | file bytes | spill MB | wall s | peak RSS MB "
              "| limit MB | RSS within limit | error % |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|")


def write_tsv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=TSV_FIELDS, delimiter="\t", lineterminator="\n")
        w.writeheader()
        for r in rows:
            out = {}
            for k in TSV_FIELDS:
                v = r[k]
                if v is None:
                    v = ""
                elif isinstance(v, bool):
                    v = "yes" if v else "no"
                elif isinstance(v, float):
                    v = repr(v)
                out[k] = v
            w.writerow(out)


def read_tsv(path):
    ints = {"L", "voxels", "nodes", "file_bytes", "bytes_svdag", "bytes_paper", "spill_bytes",
            "spill_runs", "peak_rss_kb", "limit_bytes", "voxels_changed", "voxels_input"}
    floats = {"wall_s", "error", "seconds_total", "seconds_build", "seconds_lossy"}
    rows = []
    with open(path, newline="") as f:
        for raw in csv.DictReader(f, delimiter="\t"):
            r = {}
            for k in TSV_FIELDS:
                v = raw.get(k, "")
                if v == "" and k not in ("model", "mode", "memory_limit", "threads"):
                    r[k] = None
                elif k in ints:
                    r[k] = int(v)
                elif k in floats:
                    r[k] = float(v)
                elif k == "within_limit":
                    r[k] = v == "yes"
                else:
                    r[k] = v
            rows.append(r)
    if not rows:
        sys.exit(f"error: no rows in {path}")
    return rows


def plot(path, rows):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import matplotlib.ticker
    except ImportError:
        sys.exit("error: --plot needs matplotlib (Debian package python3-matplotlib)")
    fig, (ax_t, ax_m) = plt.subplots(1, 2, figsize=(12, 4.8))
    modes = [m for m in MODES if any(r["mode"] == m for r in rows)]
    modes += sorted({r["mode"] for r in rows} - set(modes))
    # distinct markers and widths: the modes' RSS lines often coincide
    styles = [dict(marker="o", markersize=8, linewidth=2.5), dict(marker="s", markersize=5, linewidth=1.2)]
    for i, mode in enumerate(modes):
        rs = sorted((r for r in rows if r["mode"] == mode), key=lambda r: r["L"])
        ls = [r["L"] for r in rs]
        st = styles[i % len(styles)]
        ax_t.plot(ls, [r["wall_s"] for r in rs], label=mode, **st)
        ax_m.plot(ls, [r["peak_rss_kb"] / 1024 for r in rs], label=mode, **st)
    # Each limit dashed, over the levels run under it (all levels when there is one).
    limits = sorted({r["limit_bytes"] for r in rows if r["limit_bytes"]})
    for k, limit in enumerate(limits):
        ls = sorted({r["L"] for r in rows if r["limit_bytes"] == limit})
        label = f"--memory-limit ({limit / MIB:,.0f} MB)"
        if len(limits) == 1:
            ax_m.axhline(limit / MIB, color="gray", linestyle="--", label=label)
        else:
            ax_m.hlines(limit / MIB, ls[0] - 0.3, ls[-1] + 0.3, colors=["gray", "black"][k % 2],
                        linestyles="--", label=f"{label}, L = {', '.join(map(str, ls))}")
    levels = sorted({r["L"] for r in rows})
    for ax in (ax_t, ax_m):
        ax.set_xlabel("levels L (2^L voxels per side)")
        ax.set_xticks(levels)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    ax_t.set_yscale("log")
    plain = matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}")
    ax_t.yaxis.set_major_formatter(plain)
    ax_t.yaxis.set_minor_formatter(plain)
    ax_t.set_ylabel("wall time (s, log scale)")
    ax_t.set_title("wall time")
    ax_m.set_ylabel("peak RSS (MB)")
    ax_m.set_ylim(bottom=0)
    ax_m.set_title("peak RSS of the process")
    models = sorted({r["model"] for r in rows})
    lims = sorted({r["memory_limit"] for r in rows})
    fig.suptitle(f"lsvdag-convert scaling: {', '.join(models)}, --memory-limit {', '.join(lims)}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", metavar="DIR",
                    help=f"folder holding the benchmark models, relative to the repository root "
                         f"({SOURCES} lists them and where to download each); required unless --from-tsv")
    ap.add_argument("--model", default=DEFAULT_MODEL,
                    help=f"mesh file in the --data folder (default {DEFAULT_MODEL})")
    ap.add_argument("--levels", nargs="+", type=int, default=[13, 14, 15, 16])
    ap.add_argument("--modes", nargs="+", choices=MODES, default=list(MODES))
    ap.add_argument("--memory-limit", default="4G",
                    help="--memory-limit for the converter, e.g. 4G, 512M; 'none' omits it (default 4G)")
    ap.add_argument("--tmpdir", help="--tmpdir for the converter (spill files)")
    ap.add_argument("--lossy-method", choices=["rd", "paper"], default="paper",
                    help="--method of the lossy rows (default paper, as in docs/benchmarks.md)")
    ap.add_argument("--threads", type=int, help="-j for the converter (default: the converter's, all cores)")
    ap.add_argument("--workdir", help="folder for the outputs (default: a new temporary folder, removed at the end)")
    ap.add_argument("--convert", default=DEFAULT_CONVERT,
                    help=f"lsvdag-convert binary, relative to the repository root (default {DEFAULT_CONVERT})")
    ap.add_argument("--tsv-out", help="also write the rows as TSV to this file")
    ap.add_argument("--json-out", help="also write the rows and full stats JSON of every run to this file")
    ap.add_argument("--plot", help="write a PNG plot (wall time and peak RSS against L) to this file")
    ap.add_argument("--from-tsv", help="run nothing: print the table (and --plot) from this saved TSV")
    a = ap.parse_args()

    if a.from_tsv:
        rows = read_tsv(a.from_tsv)
        print(f"from {a.from_tsv}: model {', '.join(sorted({r['model'] for r in rows}))}, "
              f"--memory-limit {', '.join(sorted({r['memory_limit'] for r in rows}))}\n")
        print(TABLE_HEAD)
        for r in rows:
            print(fmt_row(r))
        if a.tsv_out:
            write_tsv(a.tsv_out, rows)
        if a.plot:
            plot(a.plot, rows)
        return

    try:
        a.limit_bytes = parse_size(a.memory_limit)
    except argparse.ArgumentTypeError as e:
        ap.error(f"--memory-limit: {e}")
    if a.memory_limit.lower() == "none":
        a.memory_limit = "none"
    if a.threads is not None and a.threads < 0:
        ap.error("--threads must be >= 0")
    if a.data is None:
        ap.error(f"--data DIR is required: the folder holding the benchmark models ({SOURCES})")
    convert = find_convert(a.convert)
    model = os.path.join(find_data(a.data, [a.model]), a.model)
    if a.tmpdir and not os.path.isdir(a.tmpdir):
        sys.exit(f"error: --tmpdir is not a folder: {a.tmpdir}")

    print(f"converter: {convert}\nmodel: {model}\n--memory-limit {a.memory_limit}"
          f"{', --tmpdir ' + a.tmpdir if a.tmpdir else ''}, threads: "
          f"{a.threads if a.threads is not None else 'converter default'}; lossy: --method "
          f"{a.lossy_method} with its defaults; peak RSS of the whole process; MB = MiB\n")
    print(TABLE_HEAD, flush=True)
    rows, full = [], []
    if a.workdir:
        os.makedirs(a.workdir, exist_ok=True)
        work = tempfile.mkdtemp(prefix="bench_scale.", dir=a.workdir)
    else:
        work = tempfile.mkdtemp(prefix="bench_scale.")
    try:
        for level in a.levels:
            for mode in a.modes:
                row, s = run_one(convert, model, level, mode, a, work)
                print(fmt_row(row), flush=True)
                rows.append(row)
                full.append({"row": row, "stats": s})
                if a.tsv_out:  # rewritten after each run: partial results survive a long sweep
                    write_tsv(a.tsv_out, rows)
    finally:
        shutil.rmtree(work, ignore_errors=True)

    if a.json_out:
        with open(a.json_out, "w") as f:
            json.dump({"converter": convert, "model": model, "runs": full}, f, indent=1)
            f.write("\n")
    if a.plot:
        plot(a.plot, rows)


if __name__ == "__main__":
    main()
