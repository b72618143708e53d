#!/usr/bin/env bash
# Builds bench_dynamics (Release), runs it (5 repetitions, medians), and turns the result into
#   out/bench/bench_dynamics.json   Google Benchmark's raw output (aggregates)
#   docs/benchmarks.csv             per model, function and engine: CPU time median, mean, stddev
#   docs/benchmarks.md              the tables between its bench-table markers, with the machine
#                                   and the issue-11 targets checked
#   docs/img/bench_dynamics.png     ns per call against DOF, log scale (gnuplot)
# Usage: scripts/bench.sh [build-dir]        (default: build-bench; MBGEN_JOBS=2 build jobs)
#        scripts/bench.sh --report-only      (re-make the table and plot from the last run)
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
out=$root/out/bench
json=$out/bench_dynamics.json
mkdir -p "$out" "$root/docs/img"

status=0
if [[ "${1:-}" != "--report-only" ]]; then
  build=${1:-$root/build-bench}
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" --target bench_dynamics -j"${MBGEN_JOBS:-2}"
  compiler=$(grep '^CMAKE_CXX_COMPILER:' "$build/CMakeCache.txt" | cut -d= -f2)
  "$compiler" --version | head -n1 >"$out/compiler.txt"
  # bench_dynamics exits non-zero when a model is missing or the engines disagree; the table is
  # still made from what ran, and this script then fails.
  "$build/bench/bench_dynamics" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
    --benchmark_min_time="${MBGEN_BENCH_MIN_TIME:-0.2}" \
    --benchmark_out_format=json --benchmark_out="$json" || status=$?
fi
[[ -s "$json" ]] || { echo "bench.sh: no results in $json" >&2; exit 1; }

python3 - "$json" "$root" "$out" <<'PY'
import csv, json, os, platform, re, sys

path, root, out = sys.argv[1:4]
doc = json.load(open(path))
ctx = doc["context"]
ENGINES = ["numeric", "generated", "kdl", "mujoco"]
TITLE = {"numeric": "numeric", "generated": "generated", "kdl": "KDL", "mujoco": "MuJoCo"}

# run_name is <function>/<engine>/<model>; keep the median of the repetitions.
rows = {}
for b in doc["benchmarks"]:
    if b.get("run_type") != "aggregate" or b.get("error_occurred"):
        continue
    parts = b["run_name"].split("/")
    if len(parts) != 3:
        continue
    scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[b.get("time_unit", "ns")]
    r = rows.setdefault(tuple(parts), {"label": b.get("label", ""), "dof": int(b.get("dof", 0))})
    # CPU time: the machine may be shared, and wall time would count time spent preempted.
    r[b["aggregate_name"]] = b["cpu_time"] * scale
    r["real_" + b["aggregate_name"]] = b["real_time"] * scale
if not rows:
    sys.exit("bench.sh: no aggregate results in " + path)

def model_order(m):
    d = re.match(r"([a-z]+)(\d*)$", m)
    kind = {"snake": 0, "quadruped": 1, "tree": 2}.get(d.group(1), 3)
    return (kind, int(d.group(2) or 0), m)

models = sorted({k[2] for k in rows}, key=model_order)
functions = ["mass_matrix", "bias", "inverse_dynamics", "forward_dynamics",
             "forward_dynamics_aba", "forward_dynamics_ltdl", "coriolis_matrix",
             "inverse_dynamics_derivatives"]
functions += sorted({k[0] for k in rows} - set(functions))
dof = {m: next(r["dof"] for k, r in rows.items() if k[2] == m) for m in models}
def t(fn, eng, m):
    r = rows.get((fn, eng, m))
    return r["median"] if r else None

with open(os.path.join(root, "docs", "benchmarks.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["model", "dof", "function", "engine", "routine", "median_cpu_ns", "mean_cpu_ns",
                "stddev_cpu_ns", "median_real_ns"])
    for m in models:
        for fn in functions:
            for eng in ENGINES:
                r = rows.get((fn, eng, m))
                if r:
                    w.writerow([m, dof[m], fn, eng, r["label"], "%.1f" % r["median"],
                                "%.1f" % r.get("mean", float("nan")),
                                "%.1f" % r.get("stddev", float("nan")),
                                "%.1f" % r.get("real_median", float("nan"))])

def ns(x):
    return "-" if x is None else ("%.0f" % x if x >= 100 else "%.1f" % x)
def ratio(a, b):
    return "-" if a is None or b is None else "%.2f" % (a / b)

cpu = ""
try:
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
except OSError:
    pass
cfile = os.path.join(out, "compiler.txt")
compiler = open(cfile).read().strip() if os.path.exists(cfile) else "unknown compiler"
load = ctx.get("load_avg", [])
lines = ["Measured %s on `%s`: %s, %d CPUs at %s MHz, %s, %s; %s; %s. Load average at the "
         "start %s (the machine was shared with other jobs). Median of 5 repetitions of CPU "
         "time per call." % (
             ctx.get("date", "?"), ctx.get("host_name", "?"), cpu or "unknown CPU",
             ctx.get("num_cpus", 0), ctx.get("mhz_per_cpu", "?"),
             platform.system() + " " + platform.release(), compiler,
             ctx.get("kdl", "KDL"), ctx.get("mujoco", "no MuJoCo"),
             ", ".join("%.1f" % x for x in load) or "?"), ""]
for fn in functions:
    present = [m for m in models if any((fn, e, m) in rows for e in ENGINES)]
    if not present:
        continue
    engines = [e for e in ENGINES if any((fn, e, m) in rows for m in present)]
    lines += ["### `%s`" % fn, ""]
    head = ["model", "dof"] + ["%s (ns)" % TITLE[e] for e in engines]
    ratios = [("mujoco", "MuJoCo / numeric"), ("kdl", "KDL / numeric"),
              ("generated", "numeric / generated")]
    ratios = [(e, h) for e, h in ratios if e in engines and "numeric" in engines]
    head += [h for _, h in ratios]
    lines.append("| " + " | ".join(head) + " |")
    lines.append("| --- | ---: |" + " ---: |" * (len(head) - 2))
    for m in present:
        cells = [m, str(dof[m])] + [ns(t(fn, e, m)) for e in engines]
        for e, _ in ratios:
            a, b = (t(fn, "numeric", m), t(fn, e, m))
            cells.append(ratio(a, b) if e == "generated" else ratio(b, a))
        lines.append("| " + " | ".join(cells) + " |")
    labels = {e: rows[(fn, e, m)]["label"] for e in engines for m in present if (fn, e, m) in rows}
    lines += ["", "Routines: " + "; ".join("%s: %s" % (TITLE[e], labels[e]) for e in engines
                                           if e in labels) + ".", ""]

# The targets of issue 11: numeric at least 2.5x faster than MuJoCo and 3x than KDL on M, b, ID,
# FD on every model; C and the RNEA derivatives within 4x of the generated code on the quadruped.
lines += ["### Targets", ""]
for eng, goal in (("mujoco", 2.5), ("kdl", 3.0)):
    got = [(t(fn, eng, m) / t(fn, "numeric", m), fn, m)
           for fn in functions[:4] for m in models
           if t(fn, eng, m) is not None and t(fn, "numeric", m) is not None]
    if not got:
        continue
    low = min(got)
    short = sorted(g for g in got if g[0] < goal)
    lines.append("- %s / numeric on M, b, ID, FD: at least %.2f (`%s`, %s), goal %.1f: %s" % (
        TITLE[eng], low[0], low[1], low[2], goal, "met." if not short else
        "missed in %d of %d cases: %s." % (len(short), len(got), ", ".join(
            "`%s` on %s (%.2f)" % (f, m, r) for r, f, m in short))))
for fn in ("coriolis_matrix", "inverse_dynamics_derivatives"):
    a, b = t(fn, "numeric", "quadruped"), t(fn, "generated", "quadruped")
    if a is not None and b is not None:
        lines.append("- numeric / generated, `%s` on the quadruped: %.2f, goal at most 4: %s" % (
            fn, a / b, "met." if a / b <= 4.0 else "missed."))
lines.append("")

md = os.path.join(root, "docs", "benchmarks.md")
text = open(md).read() if os.path.exists(md) else ""
begin, end = "<!-- bench-table:begin -->", "<!-- bench-table:end -->"
if begin not in text or end not in text:
    sys.exit("bench.sh: %s lacks the %s ... %s markers" % (md, begin, end))
head, rest = text.split(begin, 1)
_, tail = rest.split(end, 1)
open(md, "w").write(head + begin + "\n" + "\n".join(lines) + end + tail)

# gnuplot: M, b, ID, FD against DOF on the snakes, one colour per function, one dash per engine.
palette = [0x1f77b4, 0xd62728, 0x2ca02c, 0xff7f0e]
dash = {"numeric": 1, "generated": 3, "kdl": 2, "mujoco": 4}
plots = []
for i, fn in enumerate(functions[:4]):
    for eng in ENGINES:
        pts = [(dof[m], t(fn, eng, m)) for m in models
               if m.startswith("snake") and t(fn, eng, m) is not None]
        if len(pts) < 2:
            continue
        name = os.path.join(out, "plot_%s_%s.dat" % (fn, eng))
        with open(name, "w") as f:
            for d, x in sorted(pts):
                f.write("%d %.3f\n" % (d, x))
        plots.append("'%s' using 1:2 with linespoints lc rgb '#%06x' lw 1.5 dt %d pt 7 ps 0.6 "
                     "title '%s %s'" % (name, palette[i], dash[eng], fn, TITLE[eng]))
snake_dofs = sorted({dof[m] for m in models if m.startswith("snake")})
gp = ["set terminal pngcairo size 1100,720 noenhanced font 'sans,10'",
      "set output '%s'" % os.path.join(root, "docs", "img", "bench_dynamics.png"),
      "set title 'Time per call on the snakes: numeric (solid), generated (dots), KDL (dashes), "
      "MuJoCo (dash-dot)'",
      "set xlabel 'degrees of freedom'", "set ylabel 'CPU ns per call (median of 5)'",
      "set logscale xy", "set grid", "set key outside right top",
      "set xtics (%s)" % ", ".join(str(d) for d in snake_dofs),
      "set xrange [%g:%g]" % (snake_dofs[0] * 0.8, snake_dofs[-1] * 1.25),
      "plot " + ", \\\n     ".join(plots)]
open(os.path.join(out, "bench_dynamics.gp"), "w").write("\n".join(gp) + "\n")
print("bench.sh: wrote docs/benchmarks.md tables, docs/benchmarks.csv, %s" %
      os.path.join(out, "bench_dynamics.gp"))
PY

gnuplot "$out/bench_dynamics.gp"
echo "bench.sh: wrote docs/img/bench_dynamics.png"
exit "$status"
