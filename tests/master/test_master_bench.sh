#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# tb-master end to end on the real programs: tb-benchsim (lock-step, the 30 t vehicle
# bench) and two tb-station processes over udpbus CAN, loopback DDS with their own domain
# and partition. The scenario (bench.yaml) must pass with every sample received.
set -uo pipefail
bin=$1 src=$2
work=$(mktemp -d /tmp/tb-master-bench-XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; rm -rf "$work"' EXIT
export CYCLONEDDS_URI="file://$src/deploy/cyclonedds/loopback.xml"
domain=$(( 10 + ($$ + 97) % 200 )) part="mb-$$"
common=(--domain $domain --partition "$part")
"$bin/tb-benchsim" --bench "$src/deploy/benches/vehicle.yaml" --bus left=udpbus:mbL$$ \
  --bus right=udpbus:mbR$$ --clock lockstep --quiet "${common[@]}" > "$work/benchsim.log" 2>&1 &
sleep 0.5
for side in left right; do
  bus=mbL$$; [ $side = right ] && bus=mbR$$
  "$bin/tb-station" --side $side --can udpbus:$bus --rate-hz 1000 --clock lockstep --no-rt \
    "${common[@]}" > "$work/$side.log" 2>&1 &
done
"$bin/tb-master" --scenario "$src/tests/master/bench.yaml" "${common[@]}" --run-id "mb-$$" --no-record \
  --discover-s 10 --json > "$work/v.json" 2> "$work/master.log"
rc=$?
cat "$work/master.log"
fail=0
check() { if "${@:2}"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
jq_py() { python3 -c "import json; v=json.load(open('$work/v.json')); $1"; }
check "exit 0" [ $rc = 0 ]
check "verdict pass" jq_py "assert v['verdict']=='pass', [s['reason'] for s in v['steps']]"
# 3 s of station time at 1 kHz on each side, every sample received
check "load run samples" jq_py "s=v['steps'][2]['sides']; assert all(x['samples']>=3000 and x['missing']==0 for x in s), s"
check "slope run samples" jq_py "s=v['steps'][5]['sides']; assert all(x['samples']>=2000 and x['missing']==0 for x in s), s"
if [ $fail != 0 ]; then tail -n 20 "$work/left.log" "$work/right.log" "$work/benchsim.log"; fi
exit $fail
