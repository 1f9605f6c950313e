#!/usr/bin/python3
r"""The rate-distortion lossy method against the paper tool and our paper method.

Sections (each prints a Markdown table; --sections picks some):

  tool    Bunny and dragon at L = 12 on the paper tool's own voxel sets (its
          lossless .svdag imported): the tool's lossy .svdag (reachable bytes
          in the paper's accounting, exact error against its lossless file)
          against ours at the tool's exact error (--max-error), with the
          defaults and with one option changed at a time.
  sweep   The same scenes: --max-error from 0.5 to 10 % for the rate-distortion
          method (defaults) and the paper method's own budget, plus the paper
          method's p sweep; with --png-out, reduction against exact error with
          the tool's sweep (paper-tool-sweep-L12.tsv) drawn beside.
  models  Every model built from its mesh at the given levels: the paper method's
          defaults against the rate-distortion method at that exact error, and
          the rate-distortion defaults (--min-gain 2.5) alone.
  time    Bunny and dragon from their meshes at L = 12 with --lossy, both methods
          interleaved (--repeat runs each): the pass against the lossless build
          of the same run, and the seconds per height and per step of the
          median run.
  bytes   Every model at L = 12: three --max-bytes budgets in svdag and in
          compact (95, 85 and 75 % of the lossless size, as far as the
          merges reach), the bytes reached and the error; with --bytes-png, the
          error against the budget. --byte-encodings and --byte-models pick
          others (symmetric-cross merges up to a symmetry, as the CLI does).
  transforms
          Merges up to a symmetry (--transforms) in the symmetric-cross
          encoding: bunny and dragon at L = 12 on the tool's voxel sets at 1 %,
          2 % and the tool's exact error, and every model from its mesh at
          L = 12 at 1 % and 2 %; none, reflections and all at each budget.

Bytes are the paper's accounting (lsvdag-info's bytes_paper) unless a column
says otherwise; errors are exact (lsvdag-diff / the pass's own count).

  /usr/bin/python3 tests/benchmarks/bench_rd.py --data DIR
      [--sections tool sweep models bytes time transforms]
      [--levels 12 13] [--threads N] [--png-out docs/rate-distortion-L12.png]
      [--tsv-out docs/rate-distortion-L12.tsv] [--bytes-png docs/max-bytes-L12.png]

DIR holds the models and the paper tool's files (tests/benchmarks/SOURCES.md).
--sweep-from TSV --png-out PNG redraws the sweep's plot from its TSV alone.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_lossy import (DEFAULT_CONVERT, MODELS, PAPER_TSV, add_data_argument, find_binary,  # noqa: E402
                         find_convert, find_data, model_name, read_paper_tsv, repo_path,
                         run_convert)

TOOL_ERROR_MODELS = ["bunny", "dragon"]
SWEEP = [0.005, 0.01, 0.015, 0.02, 0.03, 0.04, 0.05, 0.06, 0.08, 0.10]
P_SWEEP = [0.5, 1, 2, 4]
# The budgets of the bytes section by default; symmetric-cross works too (--byte-encodings;
# its encoding takes about a second per selection tried at L = 12, so each budget takes half
# a minute).
BYTE_ENCODINGS = ("svdag", "compact")
ABLATIONS = [
    ("defaults (p=2, R=16, loose 1)", []),
    ("loose topology 0", ["--loose-topology", "0"]),
    ("loose topology 2", ["--loose-topology", "2"]),
    ("R = 1", ["--max-refcount", "1"]),
    ("R = 4", ["--max-refcount", "4"]),
    ("p = 1.5", ["--diff-factor", "1.5"]),
    ("p = 3", ["--diff-factor", "3"]),
    ("p = 4", ["--diff-factor", "4"]),
    ("paper method, its budget", ["--method", "paper"]),
]


def info(tool, path):
    p = subprocess.run([tool, "--json", path], capture_output=True, text=True, check=True)
    return json.loads(p.stdout)


def diff_error(tool, a, b):
    p = subprocess.run([tool, a, b], capture_output=True, text=True)
    for line in p.stdout.splitlines():
        if line.startswith("differing"):
            differing = int(line.split()[1])
        if line.startswith("voxels in A"):
            voxels = int(line.split()[3])
    return differing / voxels


def unpack(data, name, work):
    """The tool's .svdag, decompressed into WORK."""
    src = os.path.join(data, name + ".zst")
    out = os.path.join(work, name)
    if not os.path.exists(out):
        subprocess.run(["zstd", "-dq", src, "-o", out], check=True)
    return out


def lossy(convert, src, dst, work, extra, threads):
    _, rss, s = run_convert(convert, [src, dst, "--lossy", "-j", threads] + extra, work)
    return s, rss


def table_head(title, columns):
    """Prints a section's title and its table's header."""
    print(f"\n### {title}\n")
    print("| " + " | ".join(columns) + " |")
    print("|" + "---|" * len(columns), flush=True)


def tool_scene(tools, data, work, m):
    """The tool's lossless and lossy L = 12 files of model M as .lsvdag in WORK."""
    lossless_svdag = unpack(data, f"{m}-L12-paper-tool.svdag", work)
    tool_svdag = unpack(data, f"{m}-L12-paper-tool-lossy.svdag", work)
    base = os.path.join(work, f"{m}-L12.lsvdag")
    tool_lsvdag = os.path.join(work, f"{m}-L12-tool-lossy.lsvdag")
    run_convert(tools["convert"], [lossless_svdag, base], work)
    run_convert(tools["convert"], [tool_svdag, tool_lsvdag], work)
    return base, tool_lsvdag


def section_tool(tools, data, work, threads, rows):
    print("\n### Against the paper tool at its exact error, L = 12 (the tool's voxel sets)\n")
    print("| model | variant | bytes (paper) | × tool | reduction % | exact error % | gain | "
          "selections | lossy s |")
    print("|---|---|---|---|---|---|---|---|---|", flush=True)
    for m in TOOL_ERROR_MODELS:
        base, tool_lsvdag = tool_scene(tools, data, work, m)
        lossless_bytes = info(tools["info"], base)["bytes_paper"]
        tool_bytes = info(tools["info"], tool_lsvdag)["bytes_paper"]
        tool_error = diff_error(tools["diff"], base, tool_lsvdag)
        print(f"| {m} | paper tool, defaults (reachable) | {tool_bytes:,} | 1.000 | "
              f"{100 * (1 - tool_bytes / lossless_bytes):.2f} | {100 * tool_error:.3f} | | | |")
        for name, extra in ABLATIONS:
            out = os.path.join(work, "out.lsvdag")
            s, _ = lossy(tools["convert"], base, out, work, extra + ["--max-error", repr(tool_error)],
                         threads)
            b = s["bytes_paper"]
            L = s["lossy"]
            rows.append({"section": "tool", "model": m, "variant": name, "bytes": b,
                         "tool_bytes": tool_bytes, "error": L["error"]})
            print(f"| {m} | {name} | {b:,} | {b / tool_bytes:.3f} | {100 * (1 - b / lossless_bytes):.2f} | "
                  f"{100 * L['error']:.3f} | {L.get('gain', 0):.3g} | {L.get('selections', '')} | "
                  f"{s['seconds']['lossy']:.2f} |", flush=True)


def section_sweep(tools, data, work, threads, rows, paper_rows, png, tsv):
    print("\n### Rate-distortion sweep, L = 12 (the tool's voxel sets)\n")
    print("| model | family | setting | bytes (paper) | reduction % | exact error % | lossy s |")
    print("|---|---|---|---|---|---|---|", flush=True)
    points = []
    for m in TOOL_ERROR_MODELS:
        base = os.path.join(work, f"{m}-L12.lsvdag")
        if not os.path.exists(base):
            run_convert(tools["convert"], [unpack(data, f"{m}-L12-paper-tool.svdag", work), base], work)
        lossless_bytes = info(tools["info"], base)["bytes_paper"]
        runs = [("rate-distortion, --max-error", f"{100 * e:g} %", ["--max-error", repr(e)])
                for e in SWEEP]
        runs += [("paper method, --max-error", f"{100 * e:g} %",
                  ["--method", "paper", "--max-error", repr(e)]) for e in SWEEP if e <= 0.04]
        runs += [("paper method, p sweep", f"p={p:g}", ["--method", "paper", "--diff-factor", repr(p)])
                 for p in P_SWEEP]
        for fam, setting, extra in runs:
            out = os.path.join(work, "out.lsvdag")
            s, _ = lossy(tools["convert"], base, out, work, extra, threads)
            b = s["bytes_paper"]
            pt = {"section": "sweep", "model": m, "family": fam, "setting": setting, "bytes": b,
                  "lossless_bytes": lossless_bytes, "reduction": 1 - b / lossless_bytes,
                  "error": s["lossy"]["error"], "seconds": s["seconds"]["lossy"]}
            points.append(pt)
            print(f"| {m} | {fam} | {setting} | {b:,} | {100 * pt['reduction']:.2f} | "
                  f"{100 * pt['error']:.3f} | {pt['seconds']:.2f} |", flush=True)
    # Against the tool's sweep: our curve interpolated at each of its points.
    print("\n| model | tool p | tool R | tool r | tool error % | tool reduction % (its bytes) | "
          "rate-distortion at that error % | paper method (budget) at that error % |")
    print("|---|---|---|---|---|---|---|---|")
    for m in TOOL_ERROR_MODELS:
        for t in sorted((t for t in paper_rows if t["model"] == m), key=lambda t: t["exact_error"]):
            cells = []
            for fam in ("rate-distortion, --max-error", "paper method, --max-error"):
                curve = sorted([(0.0, 0.0)] + [(p["error"], p["reduction"]) for p in points
                                               if p["model"] == m and p["family"] == fam])
                y = interpolate(curve, t["exact_error"])
                cells.append("–" if y is None else f"{100 * y:.2f}")
            print(f"| {m} | {t['diff_factor']:g} | {int(t['max_refcount'])} | {t['inflation']:g} | "
                  f"{100 * t['exact_error']:.3f} | {100 * t['reduction']:.2f} | {cells[0]} | {cells[1]} |")
    rows.extend(points)
    if tsv:
        with open(tsv, "w", newline="") as f:
            w = csv.writer(f, delimiter="\t", lineterminator="\n")
            w.writerow(["model", "family", "setting", "lossless_bytes", "lossy_bytes", "reduction",
                        "exact_error", "lossy_s"])
            for p in points:
                w.writerow([p["model"], p["family"], p["setting"], p["lossless_bytes"], p["bytes"],
                            f"{p['reduction']:.6f}", f"{p['error']:.6f}", f"{p['seconds']:.3f}"])
        print(f"\nwrote {tsv}")
    if png:
        plot_sweep(png, points, paper_rows)
        print(f"wrote {png}")


def interpolate(curve, x):
    if not curve or x < curve[0][0] or x > curve[-1][0]:
        return None
    for (x0, y0), (x1, y1) in zip(curve, curve[1:]):
        if x0 <= x <= x1:
            return y0 if x1 == x0 else y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    return curve[-1][1]


def plot_sweep(png, points, paper_rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(TOOL_ERROR_MODELS), figsize=(6.4 * len(TOOL_ERROR_MODELS), 5.2),
                             squeeze=False)
    styles = {"rate-distortion, --max-error": dict(color="tab:red", marker="o", lw=1.8),
              "paper method, --max-error": dict(color="tab:green", marker="^", lw=1.2, ls="--"),
              "paper method, p sweep": dict(color="tab:blue", marker="s", lw=1.2, ls=":")}
    for ax, m in zip(axes[0], TOOL_ERROR_MODELS):
        tool = [t for t in paper_rows if t["model"] == m]
        ax.scatter([100 * t["exact_error"] for t in tool], [100 * t["reduction"] for t in tool],
                   marker="x", color="grey", s=45, zorder=2, label="paper tool (its sweep)")
        for fam, st in styles.items():
            pts = sorted((p for p in points if p["model"] == m and p["family"] == fam),
                         key=lambda p: p["error"])
            ax.plot([100 * p["error"] for p in pts], [100 * p["reduction"] for p in pts], label=fam,
                    ms=4, zorder=4, **st)
        ax.set_title(f"{m}, L=12 (the tool's voxel set)")
        ax.set_xlabel("exact error (% of voxels changed)")
        ax.set_ylabel("size reduction (%, paper accounting)")
        ax.set_xlim(0, 11)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(png, dpi=130)
    plt.close(fig)


def section_models(tools, data, work, threads, levels, rows):
    print("\n### Every model: the paper method's defaults against the rate-distortion method\n")
    print("| model | L | lossless bytes | paper defaults: bytes | error % | rate-distortion at that "
          "error: bytes | × paper | error % | rate-distortion defaults: bytes | error % | "
          "paper s | rd at error s | rd defaults s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|", flush=True)
    for model in MODELS:
        m = model_name(model)
        for L in levels:
            base = os.path.join(work, f"{m}-{L}.lsvdag")
            _, _, b = run_convert(tools["convert"], [os.path.join(data, model), base, "--levels", L,
                                                     "-j", threads], work)
            out = os.path.join(work, "out.lsvdag")
            p, _ = lossy(tools["convert"], base, out, work, ["--method", "paper"], threads)
            e = p["lossy"]["error"]
            r, _ = lossy(tools["convert"], base, out, work, ["--max-error", repr(e)], threads)
            d, _ = lossy(tools["convert"], base, out, work, [], threads)
            row = {"section": "models", "model": m, "L": L, "lossless": b["bytes_paper"],
                   "paper": p["bytes_paper"], "paper_error": e, "rd": r["bytes_paper"],
                   "rd_error": r["lossy"]["error"], "rd_default": d["bytes_paper"],
                   "rd_default_error": d["lossy"]["error"]}
            rows.append(row)
            print(f"| {m} | {L} | {b['bytes_paper']:,} | {p['bytes_paper']:,} | {100 * e:.3f} | "
                  f"{r['bytes_paper']:,} | {r['bytes_paper'] / p['bytes_paper']:.3f} | "
                  f"{100 * r['lossy']['error']:.3f} | {d['bytes_paper']:,} | "
                  f"{100 * d['lossy']['error']:.3f} | {p['seconds']['lossy']:.2f} | "
                  f"{r['seconds']['lossy']:.2f} | {d['seconds']['lossy']:.2f} |", flush=True)


def section_bytes(tools, data, work, threads, rows, png, encodings=BYTE_ENCODINGS, only=None):
    table_head("--max-bytes, L = 12",
               ["model", "encoding", "lossless bytes", "budget", "× lossless", "bytes reached",
                "below the budget %", "exact error %", "selections", "lossy s"])
    points = []
    for model in MODELS:
        m = model_name(model)
        if only and m not in only:
            continue
        base = os.path.join(work, f"{m}-12.lsvdag")
        if not os.path.exists(base):
            run_convert(tools["convert"], [os.path.join(data, model), base, "--levels", 12, "-j",
                                           threads], work)
        sizes = info(tools["info"], base)["bytes_by_encoding"]
        for enc in encodings:
            full = sizes[enc]
            for frac in (0.95, 0.85, 0.75):
                budget = int(full * frac)
                out = os.path.join(work, "out.lsvdag")
                cmd = [base, out, "--lossy", "-j", threads, "--max-bytes", budget, "--encoding", enc]
                p = subprocess.run([tools["convert"]] + [str(c) for c in cmd] +
                                   ["-q", "-f", "--stats-json", os.path.join(work, "s.json")],
                                   capture_output=True, text=True)
                if p.returncode != 0:
                    print(f"| {m} | {enc} | {full:,} | {budget:,} | {frac:.2f} | not reached | | | | |")
                    continue
                with open(os.path.join(work, "s.json")) as f:
                    s = json.load(f)
                got = info(tools["info"], out)["bytes_by_encoding"][enc]
                pt = {"section": "bytes", "model": m, "encoding": enc, "budget": budget, "full": full,
                      "bytes": got, "error": s["lossy"]["error"]}
                points.append(pt)
                print(f"| {m} | {enc} | {full:,} | {budget:,} | {frac:.2f} | {got:,} | "
                      f"{100 * (1 - got / budget):.2f} | {100 * s['lossy']['error']:.3f} | "
                      f"{s['lossy'].get('selections', '')} | {s['seconds']['lossy']:.2f} |", flush=True)
    rows.extend(points)
    if png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, len(encodings), figsize=(6.4 * len(encodings), 5.0),
                                 squeeze=False)
        for ax, enc in zip(axes[0], encodings):
            for m in sorted({p["model"] for p in points}):
                pts = sorted((p for p in points if p["model"] == m and p["encoding"] == enc),
                             key=lambda p: p["budget"])
                if pts:
                    ax.plot([p["budget"] / p["full"] for p in pts], [100 * p["error"] for p in pts],
                            marker="o", label=m)
            ax.set_title(f"--max-bytes in {enc}, L=12")
            ax.set_xlabel("budget / lossless bytes")
            ax.set_ylabel("exact error (%)")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(png, dpi=130)
        plt.close(fig)
        print(f"wrote {png}")


TRANSFORM_VARIANTS = ("none", "reflections", "all")


def section_transforms(tools, data, work, threads, rows):
    table_head("Merges up to a symmetry, symmetric-cross encoding, L = 12",
               ["model", "budget", "lossless bytes", "none: bytes", "error %", "reflections: bytes",
                "error %", "all: bytes", "error %", "all / none", "none s", "all s"])
    scenes = []
    for m in TOOL_ERROR_MODELS:
        base, tool_lsvdag = tool_scene(tools, data, work, m)
        tool_error = diff_error(tools["diff"], base, tool_lsvdag)
        scenes.append((f"{m} (tool's voxels)", base, [0.01, 0.02, tool_error]))
    for model in MODELS:
        m = model_name(model)
        if m in TOOL_ERROR_MODELS:
            continue
        base = os.path.join(work, f"{m}-12.lsvdag")
        run_convert(tools["convert"], [os.path.join(data, model), base, "--levels", 12, "-j", threads],
                    work)
        scenes.append((m, base, [0.01, 0.02]))
    out = os.path.join(work, "out.lsvdag")
    for name, base, budgets in scenes:
        full = info(tools["info"], base)["bytes_by_encoding"]["symmetric-cross"]
        for e in budgets:
            got = {}
            for t in TRANSFORM_VARIANTS:
                s, _ = lossy(tools["convert"], base, out, work,
                             ["--encoding", "symmetric-cross", "--transforms", t, "--max-error", repr(e)],
                             threads)
                got[t] = (info(tools["info"], out)["bytes_by_encoding"]["symmetric-cross"],
                          s["lossy"]["error"], s["seconds"]["lossy"])
            rows.append({"section": "transforms", "model": name, "budget": e, "lossless": full,
                         **{f"{t}_bytes": got[t][0] for t in TRANSFORM_VARIANTS},
                         **{f"{t}_error": got[t][1] for t in TRANSFORM_VARIANTS}})
            cells = " | ".join(f"{got[t][0]:,} | {100 * got[t][1]:.3f}" for t in TRANSFORM_VARIANTS)
            print(f"| {name} | {100 * e:.3f} % | {full:,} | {cells} | "
                  f"{got['all'][0] / got['none'][0]:.3f} | {got['none'][2]:.2f} | {got['all'][2]:.2f} |",
                  flush=True)


def section_time(tools, data, work, threads, repeat):
    print("\n### Time, L = 12 from the mesh: the pass against the lossless build of the same run\n")
    print("| model | method | runs | build s (median) | lossy s (median) | lossy / build (median) | "
          "peak RSS MB (max) |")
    print("|---|---|---|---|---|---|---|", flush=True)
    medians = {}
    for model in ("bunny.obj", "dragon.ply"):
        m = model_name(model)
        runs = {"rd": [], "paper": []}
        for _ in range(repeat):
            for method in ("rd", "paper"):
                out = os.path.join(work, "out.lsvdag")
                _, rss, s = run_convert(tools["convert"], [os.path.join(data, model), out, "--levels", 12,
                                                           "--lossy", "--method", method, "-j", threads],
                                        work)
                runs[method].append((s["seconds"]["lossy"] / s["seconds"]["build"], s, rss))
        for method in ("rd", "paper"):
            rs = sorted(runs[method], key=lambda r: r[0])
            ratio, s, _ = rs[len(rs) // 2]
            medians[(m, method)] = s
            builds = sorted(r[1]["seconds"]["build"] for r in rs)
            lossy = sorted(r[1]["seconds"]["lossy"] for r in rs)
            print(f"| {m} | {method} | {len(rs)} | {builds[len(rs) // 2]:.2f} | {lossy[len(rs) // 2]:.2f} | "
                  f"{ratio:.2f} | {max(r[2] for r in rs) / 1024:.0f} |", flush=True)
    print("\nPer height, the median run (similarity: the paper's comparisons and one-bit flips, "
          "or the target search; clustering: the paper's islands and Markov clustering, or the "
          "selection):\n")
    print("| model | height | paper: similarity s | clustering s | rd: search s | selection s |")
    print("|---|---|---|---|---|---|")
    for m in ("bunny", "dragon"):
        p, r = medians[(m, "paper")], medians[(m, "rd")]
        for hp, hr in zip(p["lossy"]["heights"], r["lossy"]["heights"]):
            if hp["similarity_seconds"] + hp["clustering_seconds"] + hr["similarity_seconds"] + \
                    hr["clustering_seconds"] < 0.005:
                continue
            print(f"| {m} | {hp['height']} | {hp['similarity_seconds']:.3f} | {hp['clustering_seconds']:.3f} "
                  f"| {hr['similarity_seconds']:.3f} | {hr['clustering_seconds']:.3f} |")
        for key, name in (("rewiring_seconds", "rewiring, re-merge, canonical order"),
                          ("measure_seconds", "exact error walk")):
            print(f"| {m} | {name} | {p['lossy'][key]:.3f} | | {r['lossy'][key]:.3f} | |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sections", nargs="+",
                    default=["tool", "sweep", "models", "bytes", "time", "transforms"],
                    choices=["tool", "sweep", "models", "bytes", "time", "transforms"])
    ap.add_argument("--repeat", type=int, default=3, help="runs per method in the time section")
    ap.add_argument("--levels", nargs="+", type=int, default=[12, 13])
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--convert", default=DEFAULT_CONVERT)
    add_data_argument(ap)
    ap.add_argument("--png-out", default="", help="the sweep's plot")
    ap.add_argument("--tsv-out", default="", help="the sweep's points")
    ap.add_argument("--bytes-png", default="", help="the byte budgets' plot")
    ap.add_argument("--byte-encodings", nargs="+", default=list(BYTE_ENCODINGS),
                    help="the bytes section's encodings (default: svdag compact)")
    ap.add_argument("--byte-models", nargs="+", default=None, metavar="NAME",
                    help="the bytes section's models by name (bunny dragon ...; default: all)")
    ap.add_argument("--sweep-from", default="", metavar="TSV",
                    help="only draw --png-out from a sweep's --tsv-out (no runs)")
    a = ap.parse_args()
    convert = find_convert(a.convert)
    build = os.path.dirname(os.path.dirname(os.path.dirname(convert)))
    tools = {"convert": convert,
             "info": find_binary(os.path.join(build, "apps/lsvdag-info/lsvdag-info"), "lsvdag-info",
                                 "--convert"),
             "diff": find_binary(os.path.join(build, "apps/lsvdag-diff/lsvdag-diff"), "lsvdag-diff",
                                 "--convert")}
    data = find_data(a.data)
    paper_rows = read_paper_tsv(os.path.join(data, PAPER_TSV))
    if a.sweep_from:
        with open(repo_path(a.sweep_from), newline="") as f:
            points = [{"model": r["model"], "family": r["family"],
                       "reduction": float(r["reduction"]), "error": float(r["exact_error"])}
                      for r in csv.DictReader(f, delimiter="\t")]
        plot_sweep(repo_path(a.png_out), points, paper_rows)
        print(f"wrote {repo_path(a.png_out)}")
        return
    rows = []
    print(f"converter: {convert}; threads {a.threads}")
    with tempfile.TemporaryDirectory(prefix="bench_rd.") as work:
        if "tool" in a.sections:
            section_tool(tools, data, work, a.threads, rows)
        if "sweep" in a.sections:
            section_sweep(tools, data, work, a.threads, rows, paper_rows,
                          repo_path(a.png_out) if a.png_out else "",
                          repo_path(a.tsv_out) if a.tsv_out else "")
        if "models" in a.sections:
            section_models(tools, data, work, a.threads, a.levels, rows)
        if "time" in a.sections:
            section_time(tools, data, work, a.threads, a.repeat)
        if "transforms" in a.sections:
            section_transforms(tools, data, work, a.threads, rows)
        if "bytes" in a.sections:
            section_bytes(tools, data, work, a.threads, rows,
                          repo_path(a.bytes_png) if a.bytes_png else "", a.byte_encodings,
                          a.byte_models)


if __name__ == "__main__":
    main()
