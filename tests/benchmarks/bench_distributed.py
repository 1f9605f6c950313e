#!/usr/bin/python3
r"""The build across MPI ranks against one process, and the cost model of docs/distributed.md.

For one mesh and each level L, runs in a work folder, interleaved, REPEAT times each:
  one process: lsvdag-convert MESH one.lsvdag --levels L -j BASE_THREADS --memory-limit LIMIT
  N ranks:     mpirun -np N lsvdag-convert MESH rN.lsvdag --levels L -j THREADS --memory-limit LIMIT
(with --stats-json; every process under /usr/bin/time -v for its peak RSS), checks
with a byte comparison that every rank count wrote the one process's file, and
prints a Markdown table: wall time (the median of the repeats), the ratio to one
process, the peak RSS of each rank, the bytes the ranks sent one another
(stats JSON build.sent_bytes) and rank 0's merge time (build.merge_seconds).

With --lossy-method M every run adds --lossy --method M: the ranks share the lossy
pass too, and the table adds the pass's time (seconds.lossy) and the bytes the ranks
sent one another in it (lossy.sent_bytes); no cost model is fitted then.

Then it fits the cost model of docs/distributed.md to the rows of the smallest
two levels and prints its prediction, for --predict-levels at --predict-ranks, of
the wall time and the bytes sent, next to the measured run when that level was
run too (give it in --levels).

  /usr/bin/python3 tests/benchmarks/bench_distributed.py --data DIR \
      [--model dragon.ply] [--levels 13 14 15] [--ranks 1 2 3] [--repeat 2] \
      [--threads 1] [--base-threads 2] [--memory-limit 8G] [--workdir DIR] \
      [--predict-levels 15] [--predict-ranks 2] [--lossy-method rd|paper] \
      [--json-out results.json] \
      [--convert build/release/apps/lsvdag-convert/lsvdag-convert] [--mpirun mpirun]
DIR is the folder holding the models (tests/benchmarks/SOURCES.md names each
one's public source). The machine's cores bound what more ranks can gain:
on 2 cores, 3 ranks share them.
"""
import argparse
import filecmp
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_lossy import SOURCES, find_convert, find_data  # noqa: E402
from bench_scale import parse_size, parse_wall  # noqa: E402

DEFAULT_CONVERT = "build/release/apps/lsvdag-convert/lsvdag-convert"


def rss_and_wall(path):
    """(peak RSS in KiB, wall seconds) from a /usr/bin/time -v report."""
    rss, wall = 0, 0.0
    with open(path) as f:
        for line in f:
            if "Maximum resident set size" in line:
                rss = int(line.split(":")[-1])
            elif "Elapsed (wall clock)" in line:
                wall = parse_wall(line.split(": ")[-1].strip())
    return rss, wall


def run_one(args, convert, mesh, level, ranks, work, tag):
    """One conversion; ranks == 0 is the one process without mpirun."""
    out = os.path.join(work, f"{tag}.lsvdag")
    stats = os.path.join(work, f"{tag}.json")
    threads = args.base_threads if ranks == 0 else args.threads
    conv = [convert, mesh, out, "--levels", str(level), "-q", "-f", "-j", str(threads),
            "--memory-limit", args.memory_limit, "--stats-json", stats]
    if args.tmpdir:
        conv += ["--tmpdir", args.tmpdir]
    if args.lossy_method:
        conv += ["--lossy", "--method", args.lossy_method]
    timing = os.path.join(work, f"{tag}.time")
    if ranks == 0:
        cmd = ["/usr/bin/time", "-v", "-o", timing + ".0"] + conv
    else:
        # Each rank under its own /usr/bin/time: its peak RSS.
        inner = " ".join(["/usr/bin/time", "-v", "-o", timing + ".$OMPI_COMM_WORLD_RANK"] + conv)
        cmd = [args.mpirun, "--oversubscribe", "-np", str(ranks), "sh", "-c", inner]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        sys.exit(f"error: {' '.join(cmd)} failed ({p.returncode}):\n{p.stderr[-3000:]}")
    rss, walls = [], []
    for r in range(max(ranks, 1)):
        k, w = rss_and_wall(f"{timing}.{r}")
        rss.append(k)
        walls.append(w)
    with open(stats) as f:
        s = json.load(f)
    return {"wall": max(walls), "rss_kb": rss, "json": s, "out": out}


def fit(rows, levels):
    """The cost model's constants from the measured rows (docs/distributed.md):
      wall(N)  = start + read + chunks / N + merge(N) + rest
      merge(N) = p * nodes / N + g * nodes
      sent(N)  = bytes_per_node * nodes * (N - 1) / N
    start: mpirun's start (one rank's wall time less its own total); read, chunks,
    rest: the one-rank run's reading, building and writing seconds; nodes: the
    nodes of heights 2..C (the merged tables), from the stats JSON; g: rank 0's
    gather and append per node (gather_seconds), the part that does not shrink with
    N; p: the rest of the merge per node, shared by the ranks (from the runs with at
    most one rank per core); the growth per level of nodes, chunk time, read and
    rest from the two smallest levels."""
    lo, hi = sorted(levels)[:2]
    cores = os.cpu_count() or 1

    def row(level, ranks):
        return next(r for r in rows if r["L"] == level and r["ranks"] == ranks)

    model = {}
    for level in (lo, hi):
        one = row(level, 1)["json"]
        c = one["chunk_levels"]
        nodes = sum(one["nodes_per_height"][2:c + 1])
        multi = [r for r in rows if r["L"] == level and r["ranks"] > 1]
        fair = [r for r in multi if r["ranks"] <= cores] or multi
        per_node = statistics.mean(
            r["json"]["sent_bytes"] / (nodes * (r["ranks"] - 1) / r["ranks"]) for r in multi)
        g = statistics.mean(r["json"]["gather_seconds"] / nodes for r in fair)
        p = statistics.mean((r["json"]["merge_seconds"] - r["json"]["gather_seconds"]) *
                            r["ranks"] / nodes for r in fair)
        model[level] = {"nodes": nodes, "bytes_per_node": per_node,
                        "read": one["seconds"]["read"], "chunks": one["seconds"]["build"],
                        "rest": one["seconds"]["total"] - one["seconds"]["load"],
                        "p": p, "g": g, "wall_one": row(level, 1)["wall"],
                        "total_one": one["seconds"]["total"]}
    growth = {k: model[hi][k] / model[lo][k] for k in ("nodes", "chunks", "read", "rest")}
    growth = {k: v ** (1.0 / (hi - lo)) for k, v in growth.items()}
    return model, growth, hi


def predict(model, growth, base, level, ranks):
    m = model[base]
    steps = level - base
    nodes = m["nodes"] * growth["nodes"] ** steps
    share = (ranks - 1) / ranks
    chunks = m["chunks"] * growth["chunks"] ** steps
    merge = nodes * (m["p"] / ranks + m["g"]) if ranks > 1 else 0.0
    read = m["read"] * growth["read"] ** steps
    rest = m["rest"] * growth["rest"] ** steps
    start = m["wall_one"] - m["total_one"]
    return {"nodes": nodes, "sent": m["bytes_per_node"] * nodes * share,
            "wall": start + read + chunks / ranks + merge + rest, "merge": merge,
            "chunks": chunks / ranks, "rest": rest}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True)
    ap.add_argument("--model", default="dragon.ply")
    ap.add_argument("--levels", type=int, nargs="+", default=[13, 14])
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1, help="threads per rank (-j)")
    ap.add_argument("--base-threads", type=int, default=os.cpu_count(),
                    help="threads of the one-process run (-j)")
    ap.add_argument("--memory-limit", default="8G", type=str)
    ap.add_argument("--tmpdir")
    ap.add_argument("--workdir")
    ap.add_argument("--predict-levels", type=int, nargs="*", default=[15])
    ap.add_argument("--predict-ranks", type=int, nargs="*", default=[2])
    ap.add_argument("--lossy-method", choices=["rd", "paper"],
                    help="add --lossy --method M to every run")
    ap.add_argument("--json-out")
    ap.add_argument("--convert", default=DEFAULT_CONVERT)
    ap.add_argument("--mpirun", default="mpirun")
    args = ap.parse_args()
    parse_size(args.memory_limit)
    convert = find_convert(args.convert)
    if shutil.which(args.mpirun) is None:
        sys.exit(f"error: {args.mpirun} not found (Debian package openmpi-bin)")
    data = find_data(args.data, [args.model], from_repo=False)
    mesh = os.path.join(data, args.model)
    work = args.workdir or tempfile.mkdtemp(prefix="lsvdag-bench-dist-")
    os.makedirs(work, exist_ok=True)

    rows = []
    for level in args.levels:
        runs = {0: []}
        for n in args.ranks:
            runs[n] = []
        for rep in range(args.repeat):  # interleaved: each count once per round
            for n in [0] + args.ranks:
                r = run_one(args, convert, mesh, level, n, work, f"L{level}-n{n}-r{rep}")
                print(f"L={level} ranks={n or 'one process'} round {rep + 1}: {r['wall']:.2f} s",
                      file=sys.stderr)
                runs[n].append(r)
        base = runs[0][0]["out"]
        for n in [0] + args.ranks:
            same = all(filecmp.cmp(base, r["out"], shallow=False) for r in runs[n])
            last = runs[n][-1]
            rows.append({"L": level, "ranks": n, "wall": statistics.median(r["wall"] for r in runs[n]),
                         "walls": [r["wall"] for r in runs[n]], "rss_kb": last["rss_kb"],
                         "json": last["json"], "identical": same,
                         "bytes": os.path.getsize(last["out"])})
        for n in [0] + args.ranks:
            for r in runs[n]:
                os.remove(r["out"])

    lossy = bool(args.lossy_method)
    print(f"\n{args.model} (source: {SOURCES}), --memory-limit {args.memory_limit} per rank, "
          f"{os.cpu_count()} cores; one process -j {args.base_threads}, ranks -j {args.threads}; "
          f"median of {args.repeat}" + (f"; --lossy --method {args.lossy_method}" if lossy else "")
          + "\n")
    extra = " lossy pass s | lossy pass sent (MB) |" if lossy else ""
    print("| L | run | file bytes | cmp | wall s | vs one process | peak RSS per rank (MiB) "
          "| sent between ranks (MB) | rank 0 merge s |" + extra)
    print("|---:|---|---:|---|---:|---:|---|---:|---:|" + ("---:|---:|" if lossy else ""))
    for level in args.levels:
        one = next(r for r in rows if r["L"] == level and r["ranks"] == 0)
        for r in (x for x in rows if x["L"] == level):
            name = "one process" if r["ranks"] == 0 else f"mpirun -np {r['ranks']}"
            rss = " / ".join(f"{k / 1024:.0f}" for k in r["rss_kb"])
            sent = r["json"].get("sent_bytes", 0) / 1e6
            merge = r["json"].get("merge_seconds", 0)
            cells = ""
            if lossy:
                cells = (f" {r['json']['seconds']['lossy']:.2f} |"
                         f" {r['json']['lossy'].get('sent_bytes', 0) / 1e6:.1f} |")
            print(f"| {level} | {name} | {r['bytes']:,} | {'identical' if r['identical'] else 'DIFFERS'} "
                  f"| {r['wall']:.2f} | {one['wall'] / r['wall']:.2f}× | {rss} | {sent:.1f} | {merge:.2f} |"
                  + cells)

    fitted = [lv for lv in args.levels if all(any(r["L"] == lv and r["ranks"] == n for r in rows)
                                               for n in args.ranks)]
    predictions = []
    if not lossy and len(fitted) >= 2 and 1 in args.ranks and any(n > 1 for n in args.ranks):
        model, growth, base = fit([r for r in rows if r["L"] in sorted(fitted)[:2]], fitted)
        m = model[base]
        print(f"\nCost model from L = {sorted(fitted)[0]} and {base}: per level ×"
              f"{growth['nodes']:.2f} nodes (heights 2..C), ×{growth['chunks']:.2f} chunk time, "
              f"×{growth['rest']:.2f} writing; {m['bytes_per_node']:.1f} bytes sent per merged "
              f"node × (N-1)/N; merge {m['p'] * 1e9:.0f} ns per node / N + rank 0's gather "
              f"{m['g'] * 1e9:.0f} ns per node\n")
        print("| L | ranks | nodes (M) | predicted wall s (chunks / merge / write) | measured wall s "
              "| predicted sent MB | measured sent MB |")
        print("|---:|---:|---:|---:|---:|---:|---:|")
        for level in args.predict_levels:
            for n in args.predict_ranks:
                p = predict(model, growth, base, level, n)
                m = next((r for r in rows if r["L"] == level and r["ranks"] == n), None)
                mw = f"{m['wall']:.2f}" if m else "not run"
                ms = f"{m['json']['sent_bytes'] / 1e6:.1f}" if m else "not run"
                print(f"| {level} | {n} | {p['nodes'] / 1e6:,.1f} | {p['wall']:,.1f} ({p['chunks']:,.1f} / "
                      f"{p['merge']:,.1f} / {p['rest']:,.1f}) | {mw} | {p['sent'] / 1e6:,.1f} | {ms} |")
                predictions.append({"L": level, "ranks": n, **p})
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump({"rows": rows, "predictions": predictions}, f, indent=1)


if __name__ == "__main__":
    main()
