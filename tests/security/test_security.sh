#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# DDS Security on the real programs (issue 15): tb-benchsim, two tb-station and tb-master run
# a scenario secured (the build's bench CA, copied to this test's folder); probes that are
# not ours by role (sec_probe, secured only through CYCLONEDDS_URI) try what an intruder
# would. Asserted: the secured run passes; a viewer reads samples and statuses; an
# unauthenticated participant and one of another CA read nothing and match no station with
# their commands; a viewer and a station identity cannot create a run-control or e-stop
# writer; an expired certificate is refused; an operator's e-stop does reach both stations
# (so the probe's refusals are the security's, not a probe that cannot command).
set -uo pipefail
bin=$1 src=$2 probe=$3 cached=$4 libdir=${5:-}
work=$(mktemp -d /tmp/tb-security-XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; rm -rf "$work"' EXIT
loop="file://$src/deploy/cyclonedds/loopback.xml"
secxml="file://$src/deploy/cyclonedds/security.xml"
export CYCLONEDDS_URI="$loop"
[ -n "$libdir" ] && export TB_DDS_SECURITY_LIBDIR="$libdir"
unset TB_INSECURE TB_SECURITY_IDENTITY
domain=$(( 10 + ($$ + 31) % 200 )) part="sec-$$"
common=(--domain $domain --partition "$part")
fail=0
check() { if "${@:2}"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
field() { sed -n "s/.*\b$1=\([^ ]*\).*/\1/p" <<< "$2"; }

# The bench's files (a copy of the build's set), an expired identity of the same CA, and a
# foreign bench: its own CAs and governance, and an operator that its own CA grants all.
cp -r "$cached" "$work/bench"
export TB_SECURITY_DIR="$work/bench"
"$bin/tb-security" identity "$work/bench" expired --role viewer --expired > /dev/null || exit 1
"$bin/tb-security" init "$work/foreign" > /dev/null &&
  "$bin/tb-security" identity "$work/foreign" operator --role operator > /dev/null || exit 1

# probe AS DIR ARGS...: sec_probe with DIR's identity AS ("none": no security at all)
probe() {
  local as=$1 dir=$2; shift 2
  if [ "$as" = none ]; then
    CYCLONEDDS_URI="$loop" "$probe" $domain "$part" "$@" 2> "$work/probe-$as.err"
  else
    TB_SECURITY_DIR="$dir" TB_SECURITY_IDENTITY="$as" CYCLONEDDS_URI="$loop,$secxml" \
      "$probe" $domain "$part" "$@" 2> "$work/probe-$as-$(basename "$dir").err"
  fi
}

t0=$(date +%s%N)
"$bin/tb-benchsim" --bench "$src/deploy/benches/vehicle.yaml" --bus left=udpbus:scL$$ \
  --bus right=udpbus:scR$$ --clock lockstep --quiet "${common[@]}" > "$work/benchsim.log" 2>&1 &
sleep 0.5
for side in left right; do
  bus=scL$$; [ $side = right ] && bus=scR$$
  "$bin/tb-station" --side $side --can udpbus:$bus --rate-hz 1000 --clock lockstep --no-rt \
    "${common[@]}" > "$work/$side.log" 2>&1 &
done

# Readers during the run: a viewer, an unauthenticated participant, a foreign viewer.
probe viewer "$work/bench" read 14 > "$work/read-viewer" &
pv=$!
probe none "" read 14 > "$work/read-none" &
pn=$!
probe operator "$work/foreign" read 14 > "$work/read-foreign" &
pf=$!
sleep 1
"$bin/tb-master" --scenario "$src/tests/master/bench.yaml" "${common[@]}" --run-id "sec-$$" --no-record \
  --discover-s 10 --json > "$work/v.json" 2> "$work/master.log"
mrc=$?
t_run=$(awk -v a="$t0" -v b="$(date +%s%N)" 'BEGIN { printf "%.1f", (b - a) / 1e9 }')
check "the secured scenario passes (tb-master exit $mrc, $t_run s from start)" [ $mrc = 0 ]
wait $pv $pn $pf
rv=$(cat "$work/read-viewer") rn=$(cat "$work/read-none") rf=$(cat "$work/read-foreign")
echo "viewer:  $rv"
echo "none:    $rn"
echo "foreign: $rf"
check "a viewer reads station samples ($(field samples "$rv"))" [ "$(field samples "$rv")" -gt 1000 ]
check "a viewer reads station statuses ($(field statuses "$rv"))" [ "$(field statuses "$rv")" -gt 10 ]
check "an unauthenticated participant reads no sample ($(field samples "$rn")) and no status ($(field statuses "$rn"))" \
  [ "$(field samples "$rn")" = 0 ] && [ "$(field statuses "$rn")" = 0 ]
check "it matched no station writer ($(field matched_samples "$rn"), $(field matched_status "$rn"))" \
  [ "$(field matched_samples "$rn")" = 0 ] && [ "$(field matched_status "$rn")" = 0 ]
check "a participant of another CA reads nothing ($(field samples "$rf") samples, $(field statuses "$rf") statuses, matched $(field matched_status "$rf"))" \
  [ "$(field samples "$rf")" = 0 ] && [ "$(field statuses "$rf")" = 0 ] && [ "$(field matched_status "$rf")" = 0 ]

# An expired certificate: Cyclone refuses to make the participant at all.
re=$(probe expired "$work/bench" read 1); rce=$?
check "an expired certificate is refused (exit $rce: $re)" [ $rce = 3 ]
check "for its date: $(grep -io -m1 "certificate has expired" "$work/probe-expired-bench.err")" \
  grep -qi "certificate has expired" "$work/probe-expired-bench.err"

# Commands after the run: the intruders at once, then a look at both stations.
probe none "" command estop 3 > "$work/cmd-none" &
p1=$!
probe operator "$work/foreign" command estop 3 > "$work/cmd-foreign" &
p2=$!
probe viewer "$work/bench" command estop 3 > "$work/cmd-viewer" &
p3=$!
probe station-left "$work/bench" command estop 3 > "$work/cmd-station" &
p4=$!
wait $p1 $p2 $p3 $p4
cn=$(cat "$work/cmd-none") cf=$(cat "$work/cmd-foreign") cv=$(cat "$work/cmd-viewer") cs=$(cat "$work/cmd-station")
echo "none:    $cn"; echo "foreign: $cf"; echo "viewer:  $cv"; echo "station: $cs"
check "an unauthenticated e-stop matches no station (run control $(field matched_run_control "$cn"), e-stop $(field matched_estop "$cn"))" \
  [ "$(field matched_run_control "$cn")" = 0 ] && [ "$(field matched_estop "$cn")" = 0 ]
check "a foreign-CA operator (its own CA grants it all) creates its writers ($(field run_control_writer "$cf"))" \
  [ "$(field run_control_writer "$cf")" = ok ]
check "but its e-stop matches no station ($(field matched_run_control "$cf"), $(field matched_estop "$cf"))" \
  [ "$(field matched_run_control "$cf")" = 0 ] && [ "$(field matched_estop "$cf")" = 0 ]
check "a viewer cannot command: run control writer $(field run_control_writer "$cv"), e-stop writer $(field estop_writer "$cv")" \
  [ "$(field run_control_writer "$cv")" != ok ] && [ "$(field estop_writer "$cv")" != ok ]
check "a station identity cannot publish run control ($(field run_control_writer "$cs")) or e-stops ($(field estop_writer "$cs"))" \
  [ "$(field run_control_writer "$cs")" != ok ] && [ "$(field estop_writer "$cs")" != ok ]
after=$(probe viewer "$work/bench" read 1.5)
check "after the intruders both stations are still not in e-stop ($(field left "$after"), $(field right "$after"))" \
  [ "$(field left "$after")" != estop ] && [ "$(field right "$after")" != estop ] && [ "$(field left "$after")" != none ]

# The positive control: the operator's e-stop reaches both stations.
co=$(probe operator "$work/bench" command estop 2)
echo "operator: $co"
final=$(probe viewer "$work/bench" read 1.5)
check "an operator's e-stop is matched by both stations ($(field matched_estop "$co"))" [ "$(field matched_estop "$co")" -ge 2 ]
check "and both stations are in e-stop ($(field left "$final"), $(field right "$final"))" \
  [ "$(field left "$final")" = estop ] && [ "$(field right "$final")" = estop ]
if [ $fail != 0 ]; then tail -n 8 "$work"/*.log "$work"/*.err; fi
exit $fail
