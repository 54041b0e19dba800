#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The whole bench across PCs: tb-benchsim, tb-station left, tb-station right and
# tb-master + tb-recorder + tbctl each on a "PC" of its own (network namespaces on one
# bridge, netns.sh), DDS with deploy/cyclonedds/multi-pc.xml (multicast discovery, no peer
# list), each station's CAN bus on its own link to the simulator (udpbus:NAME@IFNAME).
# The paper's load test (§5.2) in lock-step. docs/deployment.md describes it.
#
# Usage: test_full_bench.sh SRC_DIR BUILD_DIR nominal|loss|faults
#   nominal  the load test on one host (scripts/run-scenario) and across the PCs, then across
#            the PCs with the control PC cut for 1.5 s in the run (less than the liveliness
#            lease): each time the master and the report pass, the samples are those of the
#            one-host run bit for bit (lock-step: no tolerance), the report's figures are
#            equal, and the recorder has every sample each station published.
#   loss     the same against a one-host run, across the PCs with 1 % random loss on every
#            PC's bench link (nftables), discovery included.
#   faults   the load test with the control PC's link cut for 3 s in the run, then with the
#            left station's PC cut for 5 s: each ends as docs/station.md says (below), the
#            simulator's drives are disabled, and the recorder has every sample each station
#            published, those stamped during the cut included (its catch-up from the
#            stations' 10 s history).
# Skipped (77) where network namespaces or nftables cannot be used.
set -euo pipefail
SRC=$(cd "$1" && pwd) BUILD=$(cd "$2" && pwd) mode=$3
BIN=$BUILD/bin
here=$SRC/tests/multipc
. "$here/netns.sh"
. "$here/mpc_run.sh"
case $mode in nominal | loss | faults) ;; *) echo "usage: $0 SRC BUILD nominal|loss|faults" >&2; exit 2 ;; esac
mpc_skip_unless_permitted
for p in tb-benchsim tb-station tb-recorder tb-master tb-report tbctl; do
  [ -x "$BIN/$p" ] || { echo "FAIL: $BIN/$p not built"; exit 1; }
done
command -v sqlite3 >/dev/null || { echo "SKIP: no sqlite3"; exit 77; }
# Secured with the build's bench set unless told otherwise (ctest sets it; by hand too).
[ -n "${TB_SECURITY_DIR:-}" ] || [ ! -f "$BUILD/security/governance.p7s" ] ||
  export TB_SECURITY_DIR=$BUILD/security

scenario=$SRC/deploy/scenarios/paper-5.2-load-test.yaml
run_id=paper-5.2-load-test-r1
MPC_WORK=$(mktemp -d /tmp/tb-mpc-full-XXXXXX)
cleanup() {
  mpc_net_down
  if [ "${keep:-0}" = 1 ]; then echo "results kept in $MPC_WORK"; else rm -rf "$MPC_WORK"; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM
keep=1 # until every check has passed
t_start=$(date +%s)
mpc_net_up "$$"
export NS_SW NS_BENCH NS_LEFT NS_RIGHT NS_CONTROL
mpc_security "$MPC_WORK"
if [ -n "${MPC_SEC:-}" ]; then
  echo "DDS Security on: each PC has only its own identities ($(ls "$MPC_SEC/control/identities" | tr '\n' ' ')on control)"
else
  echo "DDS Security off (TB_INSECURE or no TB_SECURITY_DIR)"
fi
echo "PCs: $NS_BENCH, $NS_LEFT, $NS_RIGHT, $NS_CONTROL on a bridge in $NS_SW ($(($(date +%s) - t_start)) s)"
fails=0
run_checks() { python3 "$here/check_run.py" "$@" || fails=$((fails + 1)); }

report() { # DIR: the report of the run, as run-scenario makes it
  "$BIN/tb-report" --db "$1/run.db" --run "$run_id" --scenario "$scenario" --json \
    > "$1/report.json" 2> "$1/report.log" || true
}

# Where security is on, no program of the run was unsecured or refused.
secured() {
  local d=$MPC_WORK/$1
  [ -n "${MPC_SEC:-}" ] || return 0
  if mpc_secured "$d" > /dev/null; then
    echo "ok   $1: every program secured with its PC's identity"
  else
    echo "FAIL $1: a program ran unsecured or was refused: $(mpc_secured "$d" | tr '\n' ' ')"
    fails=$((fails + 1))
  fi
}

# The master passed and so did the report.
passed() {
  local d=$MPC_WORK/$1 rc
  secured "$1"
  rc=$(cat "$d/master.rc")
  if [ "$rc" != 0 ]; then
    echo "FAIL $1: tb-master exit $rc"
    tail -n 15 "$d/master.log"
    fails=$((fails + 1))
  else
    echo "ok   $1: tb-master passed every step"
  fi
}

# Fault hooks (run beside the master by mpc_run; MPC_OUT is the run's folder).
wait_log() { # FILE TEXT: until TEXT is in FILE, at most 120 s
  local i=0
  until grep -q "$2" "$1" 2>/dev/null; do
    [ ! -e "$MPC_OUT/master.rc" ] || { echo "the master ended before '$2'"; return 1; }
    sleep 0.05
    i=$((i + 1))
    [ $i -lt 2400 ] || { echo "no '$2' in $1 within 120 s"; return 1; }
  done
}
cut_for() { # PC SECONDS: cut at the run's station time 5 s, plug back after SECONDS
  wait_log "$MPC_OUT/master.log" "station time 5.0 s" || return 1
  date +%s%N > "$MPC_OUT/cut.start"
  mpc_cut "$1"
  sleep "$2"
  mpc_uncut "$1"
  date +%s%N > "$MPC_OUT/cut.end"
  echo "$1 cut for $(( ($(cat "$MPC_OUT/cut.end") - $(cat "$MPC_OUT/cut.start")) / 1000000 )) ms"
}
export -f wait_log cut_for mpc_cut mpc_uncut

# Samples stamped (station clock, t_real_ns) while the cut lasted: the recorder got them
# only after it.
during_cut() {
  local d=$MPC_WORK/$1
  sqlite3 "$d/run.db" "SELECT count(*) FROM samples WHERE t_real_ns BETWEEN
    $(cat "$d/cut.start") AND $(cat "$d/cut.end") ${2:+AND side=$2}"
}

if [ "$mode" != faults ]; then
  t0=$(date +%s)
  if ! "$SRC/scripts/run-scenario" "$scenario" --build "$BUILD" --out "$MPC_WORK/onehost" \
      --quiet > "$MPC_WORK/onehost.log" 2>&1; then
    echo "FAIL: the one-host run did not pass:"
    tail -n 20 "$MPC_WORK/onehost.log"
    exit 1
  fi
  report "$MPC_WORK/onehost"
  echo "one host: passed ($(($(date +%s) - t0)) s)"

fi
if [ "$mode" = nominal ]; then
  t0=$(date +%s)
  mpc_run nominal "$scenario"
  report "$MPC_WORK/nominal"
  echo "four PCs: run in $(($(date +%s) - t0)) s"
  passed nominal
  run_checks same "$MPC_WORK/onehost" "$MPC_WORK/nominal"
  run_checks complete "$MPC_WORK/nominal"

  # The control PC cut for 1.5 s, half the liveliness lease (3 s; the margin is for a
  # loaded machine, where the cut itself lasts longer than asked): nobody counts
  # anybody lost; the stations hold at their grant until the master is back (lock-step),
  # the run goes on as if nothing had happened: the same samples again.
  t0=$(date +%s)
  mpc_run cut-short "$scenario" "cut_for control 1.5"
  report "$MPC_WORK/cut-short"
  echo "four PCs, control cut $(cat "$MPC_WORK/cut-short/hook.log" | sed 's/^control cut for //'): run in $(($(date +%s) - t0)) s"
  passed cut-short
  run_checks same "$MPC_WORK/onehost" "$MPC_WORK/cut-short"
  run_checks complete "$MPC_WORK/cut-short"
elif [ "$mode" = loss ]; then
  # 1 % loss from the start, discovery included.
  t0=$(date +%s)
  mpc_loss_on 1
  mpc_run loss "$scenario"
  read -r received dropped <<<"$(mpc_loss_count)"
  mpc_loss_off
  report "$MPC_WORK/loss"
  echo "four PCs, 1 % loss on every link: run in $(($(date +%s) - t0)) s"
  passed loss
  # The rules act: 0.5..1.5 % of what came in was dropped (about 10 000 packets a run:
  # 1 % is about 100 +- 10, so this range is six standard deviations wide either way).
  if [ "$received" -gt 0 ] && [ $((dropped * 1000 / received)) -ge 5 ] &&
    [ $((dropped * 1000 / received)) -le 15 ]; then
    echo "ok   loss: $dropped of $received packets dropped (0.5..1.5 % wanted)"
  else
    echo "FAIL loss: $dropped of $received packets dropped (0.5..1.5 % wanted)"
    fails=$((fails + 1))
  fi
  run_checks same "$MPC_WORK/onehost" "$MPC_WORK/loss"
  run_checks complete "$MPC_WORK/loss"
else
  # The control PC (master, recorder) cut for 4 s, beyond the liveliness lease (3 s; a
  # 3 s cut is the lease itself, and whether a station counts the master lost then depends
  # on a few ms): both stations lose the master and stop by themselves (docs/station.md:
  # "scenario master lost ... controlled stop"), FAULT; the simulator, which lost the
  # master too, lets them run on freely for it; the master fails the run; the recorder,
  # back on the network, gets what the stations wrote meanwhile.
  t0=$(date +%s)
  mpc_run cut-control "$scenario" "cut_for control 4"
  echo "control cut: $(cat "$MPC_WORK/cut-control/hook.log"), run in $(($(date +%s) - t0)) s"
  secured cut-control
  run_checks end "$MPC_WORK/cut-control" left fault,estop ALARM_MASTER_LOST --master-fails ALARM_MASTER_LOST
  run_checks end "$MPC_WORK/cut-control" right fault,estop ALARM_MASTER_LOST
  run_checks complete "$MPC_WORK/cut-control"
  n=$(during_cut cut-control)
  if [ "$n" -gt 0 ]; then
    echo "ok   cut-control: $n samples stamped during the cut, recorded after it"
  else
    echo "FAIL cut-control: no sample stamped during the cut: the stations' stop was not seen"
    fails=$((fails + 1))
  fi

  # The left station's PC cut for 5 s: it loses the master and stops by itself
  # (ALARM_MASTER_LOST first). Its simulated time stands still meanwhile (the simulator
  # still has the master, which holds the right station at the grant), and if that lasts
  # about 4 s it e-stops on the heartbeat timeout (docs/station.md); either way its drive
  # ends disabled. The master fails the run on the left station and stops the right one.
  # Nothing either wrote is lost.
  t0=$(date +%s)
  mpc_run cut-left "$scenario" "cut_for left 5"
  echo "left station cut: $(cat "$MPC_WORK/cut-left/hook.log"), run in $(($(date +%s) - t0)) s"
  secured cut-left
  run_checks end "$MPC_WORK/cut-left" left fault,estop ALARM_MASTER_LOST --master-fails "left station"
  run_checks end "$MPC_WORK/cut-left" right configured,fault,estop '*'
  run_checks complete "$MPC_WORK/cut-left"
  echo "     cut-left: $(during_cut cut-left 0) left samples stamped during the cut"
fi

echo "$(($(date +%s) - t_start)) s in all"
if [ $fails -gt 0 ]; then
  echo "FAIL: $fails check group(s) failed"
  exit 1
fi
keep=0
echo "PASS: $mode"
