#!/usr/bin/env bash
# Solve time of the five shipped motions with KD and AAKD, beside the paper's Table III, in one run, and whether each
# plan passes `aakd validate` (exact inverse-dynamics torques against the envelope): the paper's KD-vs-AAKD study.
# Usage: [AAKD_BIN=CLI] scripts/bench-planner.sh [REPEATS]   (default 3; prints a Markdown table of medians)
set -euo pipefail
cd "$(dirname "$0")/.."
repeats=${1:-3}
aakd=${AAKD_BIN:-build/cli/aakd}  # AAKD_BIN: another build of the CLI, for an A/B run
[ -x "$aakd" ] || { echo "bench-planner: build first (scripts/build.sh)" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cut -d' ' -f1-3 /proc/loadavg > "$out/load-start"  # the VM is shared: timings are read against its load
for motion in spin180 forward_jump lateral_jump frontflip backflip; do
  for planner in kd aakd; do
    for r in $(seq "$repeats"); do
      "$aakd" plan "problems/motions/$motion.yaml" --planner "$planner" --quiet --json \
        -o "$out/$motion-$planner.csv" > "$out/$motion-$planner-$r.json" || true
    done
    if [ -f "$out/$motion-$planner.csv" ]; then
      "$aakd" validate "$out/$motion-$planner.csv" --json > "$out/$motion-$planner-validate.json" || true
    fi
    echo "bench-planner: $motion $planner done" >&2
  done
done
cut -d' ' -f1-3 /proc/loadavg > "$out/load-end"
/usr/bin/python3 - "$out" "$repeats" <<'PY'
import json, statistics, sys, platform
out, repeats = sys.argv[1], int(sys.argv[2])
paper = {"spin180": (4.09, 4.67), "forward_jump": (2.43, 3.10), "lateral_jump": (2.98, 3.24),
         "frontflip": (3.35, 5.29), "backflip": (6.51, 8.77)}
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
print(f"machine: {cpu}, {len([l for l in open('/proc/cpuinfo') if l.startswith('processor')])} cores; "
      f"median of {repeats} solves each; load average (1, 5, 15 min) {open(out + '/load-start').read().strip()} "
      f"at the start, {open(out + '/load-end').read().strip()} at the end")
print()
def verdict(motion, planner):
    try:
        v = json.load(open(f"{out}/{motion}-{planner}-validate.json"))
    except (OSError, ValueError):
        return "no plan"
    if v["ok"]:
        return "passes"
    worst = min(v["joints"], key=lambda j: j["worst_margin_Nm"])
    return f"{v['violation_intervals']} violations; {worst['joint']} {-worst['worst_margin_Nm']:.0f} N·m over"

print("| motion | KD (s) | KD iters | AAKD (s) | AAKD iters | AAKD rounds | AAKD / KD | paper KD | paper AAKD | KD plan vs envelope | AAKD plan vs envelope |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for motion, (pkd, paakd) in paper.items():
    row = {}
    for planner in ("kd", "aakd"):
        runs = [json.load(open(f"{out}/{motion}-{planner}-{r}.json")) for r in range(1, repeats + 1)]
        ok = all(r["succeeded"] for r in runs)
        t = statistics.median(r["solve_time_s"] for r in runs)
        it = statistics.median(r["iterations"] for r in runs)
        rounds = statistics.median(r.get("refinement_rounds", 0) for r in runs)
        row[planner] = (t, it, ok, rounds)
    kd, aakd = row["kd"], row["aakd"]
    mark = lambda r: f"{r[0]:.2f}" + ("" if r[2] else " (failed)")
    print(f"| {motion} | {mark(kd)} | {kd[1]:.0f} | {mark(aakd)} | {aakd[1]:.0f} | {aakd[3]:.0f} | "
          f"{aakd[0] / kd[0]:.2f} | {pkd} | {paakd} | {verdict(motion, 'kd')} | {verdict(motion, 'aakd')} |")
PY
