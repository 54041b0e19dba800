#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Init (PID 1) of the User-Mode Linux test guest: CAN modules, vcan0, one job, exit status, power off.
# The kernel passes TB_UML_OUT (host folder for results, holds job.sh) and TB_UML_HELPER
# (path of tb_uml_helper) from its command line; see run-in-uml.sh.
PATH=/usr/sbin:/usr/bin:/sbin:/bin
export PATH
out="$TB_UML_OUT"
helper="$TB_UML_HELPER"

finish() {
  # $1: status to report. A missing status file means the guest failed.
  echo "$1" >"$out/status.tmp" && mv "$out/status.tmp" "$out/status"
  sync
  "$helper" poweroff
  echo o >/proc/sysrq-trigger 2>/dev/null
  sleep 5
}

mount -t proc proc /proc
mount -t sysfs sysfs /sys
exec >"$out/guest.log" 2>&1
echo "uml-init: kernel $(uname -r)"

mods=/usr/lib/uml/modules/$(uname -r)/kernel
if ! "$helper" insmod "$mods/net/can/can.ko" "$mods/net/can/can-raw.ko" \
  "$mods/drivers/net/can/dev/can-dev.ko" "$mods/drivers/net/can/vcan.ko"; then
  echo "uml-init: loading the CAN modules failed"
  finish 90
fi
if ! ip link add dev vcan0 type vcan || ! ip link set up vcan0; then
  echo "uml-init: creating vcan0 failed"
  finish 91
fi
ip link set lo up
cd "$out" || finish 92
sh "$out/job.sh"
st=$?
echo "uml-init: job exit status $st"
finish "$st"
