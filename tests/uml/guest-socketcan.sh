#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Runs inside the UML guest: candump logs vcan0 while a master and a device exchange SYNC and PDOs.
# usage: guest-socketcan.sh BINDIR [DURATION_S]   (run from the output folder)
bin="$1"
dur="${2:-1.2}"
rm -f candump.log master-sent.log master-received.log device-sent.log \
  device-received.log device.ready master.json device.json checks.tap

listeners() {
  # Number of receivers registered on vcan0 (CAN_RAW sockets with filters).
  awk '/^ +vcan0 /{n++} END{print n+0}' /proc/net/can/rcvlist_all /proc/net/can/rcvlist_fil \
    2>/dev/null
}
wait_listeners() {
  i=0
  while [ "$(listeners)" -lt "$1" ]; do
    i=$((i + 1))
    if [ $i -gt 500 ]; then
      echo "guest: timed out waiting for $1 receivers on vcan0"
      cat /proc/net/can/rcvlist_all /proc/net/can/rcvlist_fil
      exit 20
    fi
    sleep 0.01
  done
}

# A deep default receive queue for candump (this is the guest's own kernel), so that a
# loaded host cannot make the independent logger drop frames.
echo 4194304 >/proc/sys/net/core/rmem_max
echo 4194304 >/proc/sys/net/core/rmem_default
base=$(listeners)
# Line-buffered, so that the log can be watched for completeness below.
stdbuf -oL candump -L vcan0 >candump.log &
cpid=$!
wait_listeners $((base + 1))

"$bin/tb_can_pdo_peer" device --node 5 --sent device-sent.log --received device-received.log \
  --ready device.ready --json >device.json &
dpid=$!
i=0
while [ ! -f device.ready ]; do
  i=$((i + 1))
  [ $i -gt 500 ] && { echo "guest: device never became ready"; exit 21; }
  sleep 0.01
done
"$bin/tb_can_pdo_peer" master --node 5 --duration-s "$dur" --sent master-sent.log \
  --received master-received.log --json >master.json
mst=$?
wait $dpid
dst=$?
# Both peers have exited, so every frame is on vcan0; candump may still be reading
# (a loaded host slows the guest). Stop it once it logged as many frames as both sides
# sent, or after 30 s; the comparison on the host then reports anything missing.
want=$(cat master-sent.log device-sent.log | wc -l)
i=0
while [ "$(wc -l <candump.log)" -lt "$want" ] && [ $i -lt 600 ]; do
  i=$((i + 1))
  sleep 0.05
done
sleep 0.1 # and anything extra that may follow
kill -TERM $cpid
wait $cpid
echo "guest: master exit $mst, device exit $dst"
cat master.json device.json

"$bin/tb_can_socketcan_checks" >checks.tap
cst=$?
cat checks.tap
echo "guest: checks exit $cst"
[ $mst -eq 0 ] || exit 10
[ $dst -eq 0 ] || exit 11
[ $cst -eq 0 ] || exit 12
exit 0
