#!/usr/bin/env bash
# The main job on the shipped robot and motion, from a fresh Debian 12 machine: installs packages, builds, then runs
# the pipeline and prints what each stage did. Outputs go to out/ (override with AAKD_OUT=dir).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
AAKD=build/cli/aakd
OUT=${AAKD_OUT:-out}
mkdir -p "$OUT"
ROBOT=models/robots/mit_humanoid.urdf

echo "== 1. robot model: $ROBOT"
"$AAKD" model inspect "$ROBOT"
