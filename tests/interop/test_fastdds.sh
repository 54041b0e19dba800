#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Another vendor writes to the bench (issue 17): a Fast DDS 2.9 writer, its types generated
# by fastddsgen from idl/tb.idl and built here, publishes a run command and station status
# on the bench's domain and partition with the profiles of deploy/fastdds/trackbench.xml; tb-recorder, a bench reader with the QoS of
# common/topics, must take both: the command with every value (and the run it starts in
# the runs table), and the last status sample. Before issue 17 the bench's readers asked for
# destination order by source time stamp, which Fast DDS does not offer: nothing matched.
# Skips (77) where Fast DDS or fastddsgen is not installed (Debian: libfastrtps-dev,
# fastddsgen; not in deploy/install-deps.sh: 49 packages with a Java runtime).
set -uo pipefail
bin=$1 src=$2 cache=$3
command -v fastddsgen > /dev/null && [ -e /usr/include/fastdds/dds/domain/DomainParticipant.hpp ] \
  || { echo "SKIP: Fast DDS absent (apt-get install libfastrtps-dev fastddsgen)"; exit 77; }
command -v g++ > /dev/null || { echo "SKIP: no g++"; exit 77; }
work=$(mktemp -d /tmp/tb-interop-XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$work"' EXIT

# Build the writer once per change of the IDL or its source (about 40 s of g++).
writer="$cache/fastdds_writer"
if [ ! -x "$writer" ] || [ "$src/idl/tb.idl" -nt "$writer" ] \
   || [ "$src/tests/interop/fastdds_writer.cpp" -nt "$writer" ]; then
  echo "building the Fast DDS writer (fastddsgen, g++: about a minute)"
  mkdir -p "$cache/gen"
  fastddsgen -d "$cache/gen" -replace "$src/idl/tb.idl" > "$cache/fastddsgen.log" 2>&1 \
    || { echo "FAIL: fastddsgen: $(tail -3 "$cache/fastddsgen.log")"; exit 1; }
  g++ -std=c++14 -O1 -I"$cache/gen" "$src/tests/interop/fastdds_writer.cpp" "$cache/gen/tb.cxx" \
    "$cache/gen/tbPubSubTypes.cxx" -lfastrtps -lfastcdr -o "$writer.new" 2> "$cache/g++.log" \
    || { echo "FAIL: building the Fast DDS writer: $(grep -m3 error "$cache/g++.log")"; exit 1; }
  mv "$writer.new" "$writer"
fi

export CYCLONEDDS_URI="file://$src/deploy/cyclonedds/loopback.xml"
domain=$(( 10 + $$ % 200 )) part="interop-$$" run="fastdds-$$" db="$work/rec.db"
"$bin/tb-recorder" --db "$db" --domain $domain --partition $part --quiet &
rec=$!
timeout 90 "$writer" "$src/deploy/fastdds/trackbench.xml" $domain $part $run; wrc=$?
sleep 0.5
kill -TERM $rec; wait $rec
fail=0
[ $wrc = 0 ] || { echo "FAIL: the Fast DDS writer exited $wrc (no match or no acknowledgement)"; fail=1; }
q() { sqlite3 "$db" "$1"; }
cmd=$(q "SELECT run_id, command_seq, command, scenario, vehicle_id, profile_id, left_mode,
                right_mode, right_torque_setpoint_nm, issued_realtime_ns FROM run_control")
want="$run|41|2|fastdds-interop|fastdds-vehicle|flat|1|2|1234.5|1700000000123456789"
echo "run_control: $cmd"
[ "$cmd" = "$want" ] || { echo "FAIL: run_control row, want $want"; fail=1; }
runs=$(q "SELECT run_id, scenario, vehicle_id FROM runs")
[ "$runs" = "$run|fastdds-interop|fastdds-vehicle" ] || { echo "FAIL: runs: '$runs'"; fail=1; }
st=$(q "SELECT count(*), max(cycles), side, state, mode, command_seq, control_rate_hz, message
        FROM status WHERE run_id = '$run'")
echo "status: $st (rows, last cycles, side, state, mode, command_seq, rate, message)"
case "$st" in
  *"|900|0|3|1|41|1000.0|written by Fast DDS") ;;
  *) echo "FAIL: status: the last sample (cycles 900) with its values"; fail=1 ;;
esac
[ $fail = 0 ] && echo "a Fast DDS writer's run command and status are taken by the bench"
exit $fail
