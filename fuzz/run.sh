#!/usr/bin/env bash
# Runs each cargo-fuzz target for a bounded time on the stable toolchain (`-s none`: no
# sanitizer, which would need nightly; libFuzzer's coverage instrumentation is stable), seeded
# from the repository's own YAML and CSV files, and prints per target the inputs executed.
# Fails if any target crashes (a panic, a hang past -timeout, memory past -rss_limit_mb).
#   bash fuzz/run.sh [SECONDS_PER_TARGET]      (default 30; CI runs 30 x 2 targets)
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-30}
if ! cargo fuzz --version > /dev/null 2>&1; then
  cargo install cargo-fuzz --locked
fi
cargo fuzz build --fuzz-dir fuzz -s none 2>&1 | tail -n 1
declare -A seeds=(
  [scenario]="scenarios tests/data"
  [dispersion]="dispersions tests/data/malformed-dispersions tests/data"
)
status=0
for target in scenario dispersion; do
  corpus=$(mktemp -d)
  log=$(mktemp)
  set +e
  # shellcheck disable=SC2086 # the seed list is meant to split into directories
  timeout $((secs + 120)) cargo fuzz run --fuzz-dir fuzz -s none "$target" "$corpus" ${seeds[$target]} -- \
    -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 > "$log" 2>&1
  rc=$?
  set -e
  runs=$(awk '/stat::number_of_executed_units/ { n = $2 } END { print n + 0 }' "$log")
  if [ "$rc" -eq 0 ]; then
    echo "fuzz $target: $runs inputs executed in $secs s, no crash"
  else
    echo "fuzz $target: CRASH (exit $rc) after $runs inputs; the input is under fuzz/artifacts/$target/"
    grep -E "panicked|ERROR|SUMMARY|Test unit written" "$log" | head -n 20 || true
    status=1
  fi
  rm -rf "$corpus" "$log"
done
exit "$status"
