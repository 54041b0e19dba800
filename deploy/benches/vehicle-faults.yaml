# SPDX-License-Identifier: Apache-2.0
# Vehicle bench with one of every injectable fault, for the bench simulator's fault tests.
#
# Faults use the text form of tb/plant_fault.h: t=<s>:<kind>[:key=value]...; the plant
# applies stuck sensors, torque spikes and the drive fault's loss of torque, the bench
# simulator service the bus faults and the drive fault's EMCY.
name: vehicle-faults
description: the vehicle bench with a fault schedule
rig: vehicle
seed: 7
vehicle:
  drive: engine
  driver: throttle
faults:
  - t=2:frame-drop:rate=0.1:node=drive:dur=1
  - t=4:frame-delay:delay=0.002:node=torque:dur=1
  - t=6:stuck-sensor:node=torque:side=left:dur=0.5
  - t=7:stuck-sensor:node=encoder:side=right:dur=0.5
  - t=8:silent-node:node=encoder:side=left:dur=0.2
  - t=9:torque-spike:torque=5000:side=right:dur=0.05
  - t=10:drive-fault:code=0x2310:side=left:dur=0.5
  - t=12:bus-off:side=right:dur=0.3
