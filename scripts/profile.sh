#!/usr/bin/env bash
# Runs `mbgen profile --json` on every example topology and on the test topology
# quadruped_spine (a 12-joint quadruped whose legs all hang from one spine chain) and writes
#   docs/profile.csv        one row per topology and function
#   docs/profile.md         the table (between its profile-table markers), the dense filter
#                           against the new one (profile-before-after), QEMU against the cost
#                           table (profile-m4-check) and the verdicts (profile-verdict)
#   docs/img/profile.png    cycles per function per processor (gnuplot, log scale) with the
#                           budgets of a 1 kHz sample on the Cortex-M4F and 100 Hz on the Blackfin
# Usage: scripts/profile.sh [BUILD_DIR]     (default: build; MBGEN_JOBS=2). Extra options for
# mbgen profile in MBGEN_PROFILE_OPTIONS (e.g. "--no-emulator").
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
out=$root/out/profile
mkdir -p "$out" "$root/docs/img"

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target mbgen -j"${MBGEN_JOBS:-2}"
mbgen=$build/cli/mbgen

jsons=()
for topology in "$root"/examples/topologies/*.json \
                "$root"/tests/data/topologies/good/quadruped_spine.json; do
  name=$(basename "$topology" .json)
  # shellcheck disable=SC2086
  "$mbgen" profile "$topology" --json ${MBGEN_PROFILE_OPTIONS:-} >"$out/$name.json"
  jsons+=("$out/$name.json")
done

python3 - "$root" "${jsons[@]}" <<'PY'
import json, re, sys
root, paths = sys.argv[1], sys.argv[2:]
profiles = [json.load(open(p)) for p in paths]

rows = ["topology,dof,function,add,mul,div,trig,sqrt,compare,neg,host_generated_ns,"
        "host_numeric_ns,blackfin_cycles,blackfin_hz,cortex_m4_cycles,cortex_m4_hz,"
        "cortex_m4_source"]
for p in profiles:
    for f in p["functions"]:
        o, x = f["ops"], f["other_ops"]
        rows.append(",".join(str(v) for v in [
            p["model"], p["dof"], f["name"], o["add"], o["mul"], o["div"], o["trig"], o["sqrt"],
            x["compare"], x["neg"], f"{f['host_ns']['generated']:.1f}",
            f"{f['host_ns']['numeric']:.1f}", f"{f['blackfin_cycles']:.0f}",
            f"{f['blackfin_hz']:.6g}", f"{f['cortex_m4_cycles']:.0f}", f"{f['cortex_m4_hz']:.6g}",
            f["cortex_m4_source"]]))
open(f"{root}/docs/profile.csv", "w").write("\n".join(rows) + "\n")

def hz(v):
    return f"{v / 1e3:.1f} k" if v >= 1e4 else (f"{v:.0f}" if v >= 100 else f"{v:.1f}")

def rng(f, key):
    r = f.get(key)
    return f" ({r[0]:.0f}..{r[1]:.0f})" if r else ""

table = ["| model | function | add | mul | div | trig | sqrt | cmp | host gen / num [ns] | "
         "BF561 cycles (range) | BF561 Hz | M4F instructions | M4F cycles (range) | M4F Hz |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
for p in profiles:
    for f in p["functions"]:
        o = f["ops"]
        src = "" if f["cortex_m4_source"] == "qemu" else " *"
        table.append(
            f"| {p['model']} ({p['dof']}) | {f['name']} | {o['add']} | {o['mul']} | {o['div']} | "
            f"{o['trig']} | {o['sqrt']} | {f['other_ops']['compare']} | "
            f"{f['host_ns']['generated']:.0f} / {f['host_ns']['numeric']:.0f} | "
            f"{f['blackfin_cycles']:.0f}{rng(f, 'blackfin_cycles_range')} | "
            f"{hz(f['blackfin_hz'])} | {f.get('cortex_m4_instructions', '-')} | "
            f"{f['cortex_m4_cycles']:.0f}{src}{rng(f, 'cortex_m4_cycles_range')} | "
            f"{hz(f['cortex_m4_hz'])} |")
sources = sorted({p["cortex_m4_source"] for p in profiles})
notes = [f"Cortex-M4F cycles: {', '.join(sources)} (`*`: cost table)."]
notes += sorted({p["emulator_note"] for p in profiles if p["emulator_note"]})
verdicts = []
for p in profiles:
    for key in ("cortex_m4", "blackfin"):
        verdicts.append(f"- **{p['model']}**: {p['goal'][key]['text']}.")

doc_path = f"{root}/docs/profile.md"
doc = open(doc_path).read()
def put(marker, text):
    global doc
    doc = re.sub(rf"(<!-- {marker} -->\n).*?(\n<!-- /{marker} -->)",
                 lambda m: m.group(1) + text + m.group(2), doc, flags=re.S)
put("profile-table", "\n".join(table) + "\n\n" + "\n".join(notes))
put("profile-verdict", "\n".join(verdicts))
check = ["| model | function | QEMU instructions | TRM-weighted cycles | cycles / instruction | "
         "cost-table cycles | table / weighted |", "|---|---|---|---|---|---|---|"]
for p in profiles:
    for f in p["functions"]:
        if f["cortex_m4_source"] != "qemu":
            continue
        q, c, t = f["cortex_m4_instructions"], f["cortex_m4_cycles"], f["cortex_m4_cost_table_cycles"]
        check.append(f"| {p['model']} | {f['name']} | {q} | {c:.0f} | {c / q:.2f} | {t:.0f} | "
                     f"{t / c:.2f} |")
put("profile-m4-check", "\n".join(check) if len(check) > 2 else "(no QEMU run)")
# The dense filter of the first version against the new one, measured in the same run.
versus = ["| model | function | M4F cycles, dense | M4F cycles, new | speed-up | BF561 cycles, dense | "
          "BF561 cycles, new | speed-up |", "|---|---|---|---|---|---|---|---|"]
for p in profiles:
    by_name = {f["name"]: f for f in p["functions"]}
    for name in ("ekf_predict", "ekf_correct", "control_step"):
        old, new = by_name[name + "_dense"], by_name[name]
        versus.append(
            f"| {p['model']} | {name} | {old['cortex_m4_cycles']:.0f} | "
            f"{new['cortex_m4_cycles']:.0f} | {old['cortex_m4_cycles'] / new['cortex_m4_cycles']:.1f} | "
            f"{old['blackfin_cycles']:.0f} | {new['blackfin_cycles']:.0f} | "
            f"{old['blackfin_cycles'] / new['blackfin_cycles']:.1f} |")
put("profile-before-after", "\n".join(versus))
open(doc_path, "w").write(doc)

# The chart's data: one line per model and function, cycles on each processor.
with open(f"{root}/out/profile/chart.dat", "w") as out:
    for p in profiles:
        for f in p["functions"]:
            out.write(f"\"{p['model']} {f['name']}\" {f['blackfin_cycles']:.0f} "
                      f"{f['cortex_m4_cycles']:.0f}\n")
    bf = profiles[0]["clocks_mhz"]["blackfin"] * 1e6 / 100
    m4 = profiles[0]["clocks_mhz"]["cortex_m4"] * 1e6 / 1000
    m4_source = "QEMU, TRM-weighted" if all(p["cortex_m4_source"] == "qemu" for p in profiles) \
        else "cost table where marked"
    open(f"{root}/out/profile/budgets.gp", "w").write(
        f"bf_budget = {bf}\nm4_budget = {m4}\nm4_source = \"{m4_source}\"\n")
PY

gnuplot <<GP
load "$out/budgets.gp"
set terminal pngcairo size 1200,680 font "Sans,10" noenhanced
set output "$root/docs/img/profile.png"
set title "Cycles per call, per function and processor (log scale)"
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set logscale y
set yrange [10:3e7]
set ylabel "cycles"
set xtics rotate by -60 scale 0 font ",8"
set key outside top center horizontal
set grid ytics
plot "$out/chart.dat" using 2:xtic(1) title "Blackfin BF561 (cost table)" lc rgb "#c0504d", \
     "" using 3 title sprintf("Cortex-M4F (%s)", m4_source) lc rgb "#4f81bd", \
     bf_budget with lines dashtype 2 lw 2 lc rgb "#c0504d" \
       title sprintf("BF561 budget at 100 Hz (%.0f cycles)", bf_budget), \
     m4_budget with lines dashtype 2 lw 2 lc rgb "#4f81bd" \
       title sprintf("Cortex-M4F budget at 1 kHz (%.0f cycles)", m4_budget)
GP
echo "profile.sh: wrote docs/profile.md, docs/profile.csv and docs/img/profile.png"
