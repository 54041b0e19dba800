#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# One master at a time (issue 15): with a master running its scenario on two stand-in
# stations, a second master refuses before sending anything, naming the holder; the first
# passes undisturbed. Then two masters started in the same instant: exactly one runs.
set -uo pipefail
bin=$1 src=$2 standin=$3
work=$(mktemp -d /tmp/tb-masters-XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; rm -rf "$work"' EXIT
export CYCLONEDDS_URI="file://$src/deploy/cyclonedds/loopback.xml"
domain=$(( 10 + $$ % 200 ))
part="tb-two-masters-$$"
scenario="$src/tests/master/short.yaml"
fail=0
check() { if "${@:2}"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }

"$standin" --domain $domain --partition "$part" --side left > "$work/left.log" 2>&1 &
"$standin" --domain $domain --partition "$part" --side right > "$work/right.log" 2>&1 &
sleep 0.5
"$bin/tb-master" --scenario "$scenario" --domain $domain --partition "$part" --no-record --run-id first \
  > "$work/a.json" 2> "$work/a.log" &
a=$!
sleep 1.5
"$bin/tbctl" --domain $domain --partition "$part" status > "$work/status.txt" 2>&1
check "tbctl status shows the holder: $(grep 'bench held' "$work/status.txt")" \
  grep -q "bench held by tb-master .*:$a (scenario master-test)" "$work/status.txt"
"$bin/tb-master" --scenario "$scenario" --domain $domain --partition "$part" --no-record --run-id second \
  > "$work/b.json" 2> "$work/b.log"
brc=$?
wait $a
arc=$?
check "the second master exits 1 (exit $brc)" [ $brc -eq 1 ]
check "it names the holder: $(grep -o 'held by.*' "$work/b.log" | head -1)" \
  grep -q "the bench is held by tb-master .*:$a (scenario master-test" "$work/b.log"
check "it sent nothing (no step of its own)" bash -c "! grep -q 'step 1/' '$work/b.log'"
check "the first master passes undisturbed (exit $arc)" [ $arc -eq 0 ]

# Two at once: the older claim (or, as old, the first name) holds; the other refuses.
"$bin/tb-master" --scenario "$scenario" --domain $domain --partition "$part" --no-record --run-id c1 \
  > /dev/null 2> "$work/c1.log" &
c1=$!
"$bin/tb-master" --scenario "$scenario" --domain $domain --partition "$part" --no-record --run-id c2 \
  > /dev/null 2> "$work/c2.log" &
c2=$!
wait $c1; r1=$?
wait $c2; r2=$?
refused=$(grep -l "the bench is held by" "$work/c1.log" "$work/c2.log" | wc -l)
check "two masters at once: exactly one refuses ($refused; exits $r1 $r2)" [ "$refused" -eq 1 ]
check "and the other passes (exits $r1 $r2)" [ $(( r1 == 0 ? 1 : 0 )) -ne $(( r2 == 0 ? 1 : 0 )) ]
[ $fail -eq 0 ] || { echo "logs:"; tail -n 5 "$work"/*.log; }
exit $fail
