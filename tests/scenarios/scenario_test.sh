#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# One paper scenario end to end for ctest: scripts/run-scenario into a fresh results folder,
# then, with --max-load-error-pct, the load test of the recorded run against that limit.
#
#   scenario_test.sh SRC BUILD OUT SCENARIO [--max-load-error-pct P] [run-scenario options]
#
# The folder is emptied first: the run ids repeat from one ctest run to the next and the
# recorder keeps the first row of a (run id, side, seq) (INSERT OR IGNORE), so an old
# run.db would have the report judge the previous run's samples.
set -euo pipefail
[ $# -ge 4 ] || { echo "usage: $0 SRC BUILD OUT SCENARIO [--max-load-error-pct P] [...]" >&2; exit 2; }
src=$1 build=$2 out=$3 scenario=$4
shift 4
max_load=""
if [ "${1:-}" = --max-load-error-pct ]; then
  max_load=$2
  shift 2
fi
rm -rf "$out"
"$src/scripts/run-scenario" "$scenario" --build "$build" --out "$out" --quiet "$@"
[ -n "$max_load" ] || exit 0
# The master names the run it ran (one load-test run per scenario).
run=$(python3 -c 'import json,sys
print(next(s["run_id"] for s in json.load(open(sys.argv[1]))["steps"] if s.get("run_id")))' \
  "$out/verdict.json")
"$build/bin/tb-report" --db "$out/run.db" --run "$run" --scenario "$scenario" \
  --analysis load_test --max-load-error-pct "$max_load"
