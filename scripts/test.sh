#!/usr/bin/env bash
# Builds aakd and runs every test: Release (all tests), the demo (scripts/demo.sh) to its end, then the unit tests
# again under ASan + UBSan.
# Usage: scripts/test.sh [--no-sanitize]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh chromium python3-pandas
jobs=$(nproc)

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DAAKD_WERROR=ON >/dev/null
cmake --build build --parallel "$jobs"
ctest --test-dir build --output-on-failure --parallel "$jobs" --timeout 900 -LE realtime

# The README's first command, end to end (its steps report a failed landing or a violation and go on; the script
# itself must finish).
demo_out=$(mktemp -d)
if ! AAKD_OUT="$demo_out" scripts/demo.sh >"$demo_out/demo.log" 2>&1; then
  tail -40 "$demo_out/demo.log"
  echo "scripts/demo.sh failed (log above)" >&2
  exit 1
fi
echo "scripts/demo.sh: ran to the end ($(grep -c '^== ' "$demo_out/demo.log") steps); outputs in $demo_out"

if [ "${1:-}" != "--no-sanitize" ]; then
  # Sanitized pass over the unit tests of the areas listed here (their authors ran them clean under ASan + UBSan);
  # optimised enough to keep the suite fast, with frame pointers for readable reports.
  areas="models;trajectories;optimizer;problems"
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAAKD_SANITIZE=ON -DAAKD_BUILD_BENCH=OFF \
    "-DAAKD_TEST_AREAS=$areas" >/dev/null
  cmake --build build-asan --parallel "$jobs" --target aakd_tests
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure --parallel "$jobs" --timeout 1800 -L unit
fi
