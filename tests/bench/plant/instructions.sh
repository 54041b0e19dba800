#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Instructions per 1 ms control period of each bench_plant_speed case, counted by callgrind
# between simulated times T1 and T2: the difference of a run to T2 and a run to T1 over the
# periods between (so neither the set-up nor the launch of the first second counts). Unlike
# wall time it does not depend on what else runs on the machine.
# usage: instructions.sh VALGRIND BENCH_PLANT_SPEED VEHICLE_YAML T1 T2
set -eu
valgrind=$1 prog=$2 bench=$3 t1=$4 t2=$5

count() { # case seconds -> instructions
  "$valgrind" --tool=callgrind --callgrind-out-file=/dev/null "$prog" --bench "$bench" \
    --case "$1" --seconds "$2" 2>&1 >/dev/null | sed -n 's/.*refs: *//p' | tr -d ,
}

periods=$(awk -v a="$t1" -v b="$t2" 'BEGIN { printf "%d", (b - a) / 0.001 + 0.5 }')
for c in rigid compliant rigid-bdf compliant-bdf empty; do
  a=$(count "$c" "$t1")
  b=$(count "$c" "$t2")
  per=$(awk -v a="$a" -v b="$b" -v n="$periods" 'BEGIN { printf "%.0f", (b - a) / n }')
  eval "ir_$(echo "$c" | tr - _)=$per"
  printf '%-14s %9s instructions per period (%s..%s s simulated, callgrind)\n' "$c" "$per" \
    "$t1" "$t2"
done
# shellcheck disable=SC2154 # set by eval above
awk -v r="$ir_rigid" -v rb="$ir_rigid_bdf" -v c="$ir_compliant" -v cb="$ir_compliant_bdf" \
  'BEGIN { printf "earlier solver / new: rigid %.1fx, compliant %.1fx the instructions\n", rb / r, cb / c }'
