#!/usr/bin/env bash
# The main job on the shipped robot and motion, from a fresh Debian 12 machine: installs packages, builds, then
# plans the front flip (AAKD), validates the plan against the motor model, simulates it (open-loop replay), validates
# the simulated torques, executes it with the landing stack and writes an HTML report. Outputs go to out/ (override with AAKD_OUT=dir).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
AAKD=build/cli/aakd
OUT=${AAKD_OUT:-out}
mkdir -p "$OUT"
ROBOT=models/robots/mit_humanoid.urdf
MOTION=problems/motions/frontflip.yaml

echo "== 1. robot model: $ROBOT"
"$AAKD" model inspect "$ROBOT" | sed -n 1,4p  # not head: with pipefail its early exit (SIGPIPE, 141) ends the script
echo
echo "== 2. plan: $MOTION (AAKD, Ipopt; progress on stderr)"
"$AAKD" plan "$MOTION" -o "$OUT/frontflip.csv" --report "$OUT/frontflip.plan.html"
echo
echo "== 3. validate the plan: exact inverse-dynamics torques against the actuator envelope"
"$AAKD" validate "$OUT/frontflip.csv" --model "$ROBOT" --plot "$OUT/plots" || echo "(validation reported violations)"
echo
echo "== 4. simulate the plan (replay controller: joint PD + the plan's torques)"
"$AAKD" simulate "$OUT/frontflip.csv" --model "$ROBOT" -o "$OUT/frontflip.sim.csv" \
  --report "$OUT/frontflip.sim.html" || echo "(simulation reported a failure)"
echo
echo "== 5. validate the simulated torques"
"$AAKD" validate "$OUT/frontflip.sim.csv" --model "$ROBOT" || echo "(validation reported violations)"
echo
echo "== 6. execute the plan with the landing stack (WBIC + MPC, sensors and state estimation) in the simulator"
"$AAKD" execute "$OUT/frontflip.csv" --sim --model "$ROBOT" -o "$OUT/frontflip.exec.csv" \
  --report "$OUT/frontflip.exec.html" || echo "(the robot did not land and stand: see the report)"
echo
echo "== 7. report: $OUT/frontflip.html (open it in a browser)"
"$AAKD" report "$OUT/frontflip.csv" "$OUT/frontflip.sim.csv" "$OUT/frontflip.exec.csv" --model "$ROBOT" \
  -o "$OUT/frontflip.html"
