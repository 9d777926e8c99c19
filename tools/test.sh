#!/usr/bin/env bash
# Runs every test: the optimised build, then the same tests built with
# AddressSanitizer and UndefinedBehaviorSanitizer, then the threaded parts
# (the cell's hand-off, the daemon end to end) under ThreadSanitizer. Slow
# soak and benchmark
# runs carry the labels "soak" and "bench" and are left out; run them with
#   ctest --test-dir build -L soak
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
jobs=$(nproc)
"$root/tools/install-deps.sh"

echo "== format"
"$root/tools/check-format.sh"
echo "== build (RelWithDebInfo, -Werror)"
"$root/tools/build.sh" "$root/build"
echo "== tests"
ctest --test-dir "$root/build" -j "$jobs" -LE 'soak|bench' --output-on-failure --timeout 600

echo "== build (ASan + UBSan)"
"$root/tools/build.sh" "$root/build-sanitize" -DBINLIGHT_SANITIZE=address,undefined
echo "== tests under ASan + UBSan"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir "$root/build-sanitize" -j "$jobs" -LE 'soak|bench|no-sanitize' --output-on-failure --timeout 1200

echo "== build (TSan: the cell's threads and the daemon)"
"$root/tools/build.sh" "$root/build-tsan" -DBINLIGHT_SANITIZE=thread -- cell_test daemon_test calibration_cell_test \
  binlightd binlight
echo "== threaded tests under TSan"
TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
  ctest --test-dir "$root/build-tsan" -j "$jobs" --output-on-failure --timeout 1200 \
  -R '^cell\.|^daemon\.CalibrationCell\.|^daemon\.DaemonTest\.(ScansAndOffers|ACameraThatStops|ServesTheRegisterMap|TheTechnicians|ServesTheTextDialectOnASerial)'
