# SPDX-License-Identifier: Apache-2.0
# The bench's PCs as network namespaces, sourced by the multi-PC tests (docs/deployment.md,
# "The test bench of tests/multipc"):
#   $NS_SW       the bench network's switch: a bridge, with one port per PC
#   $NS_BENCH    tb-benchsim; a CAN link to each station (veth tbcanl, tbcanr)
#   $NS_LEFT     tb-station --side left; its CAN link tbcan0 to the bench
#   $NS_RIGHT    tb-station --side right; likewise
#   $NS_CONTROL  tb-master, tb-recorder, tbctl
# Every PC has its bench (DDS) interface bench0 on 10.231.0.0/24 (bench .1, left .2,
# right .3, control .4) and lo. The CAN links are point-to-point veth pairs apart from the
# DDS network, as a CAN cable is apart from the Ethernet: a fault on the DDS network
# leaves the CAN buses alone. The udpbus runs on them as udpbus:NAME@IFNAME.
# Functions: mpc_skip_unless_permitted, mpc_net_up TAG, mpc_net_down, mpc_loss_on PCT,
# mpc_loss_off, mpc_cut PC, mpc_uncut PC. Addresses exist only in these namespaces.

MPC_PCS="bench left right control"

# Exit 77 (skipped) with the reason where network namespaces cannot be made here.
mpc_skip_unless_permitted() {
  [ "$(id -u)" = 0 ] || { echo "SKIP: needs root for ip netns"; exit 77; }
  command -v ip >/dev/null || { echo "SKIP: no iproute2 (ip)"; exit 77; }
  command -v nft >/dev/null || { echo "SKIP: no nft (Debian: apt-get install nftables)"; exit 77; }
  local probe="tb-probe-$$"
  if ! ip netns add "$probe" 2>/dev/null; then
    echo "SKIP: ip netns add is not permitted here (no CAP_SYS_ADMIN or no /run/netns)"
    exit 77
  fi
  if ! ip netns exec "$probe" nft add table inet tbprobe 2>/dev/null; then
    ip netns del "$probe"
    echo "SKIP: nftables is not usable in a network namespace here (no nf_tables)"
    exit 77
  fi
  ip netns del "$probe"
}

mpc_ns() { # PC -> namespace name
  case $1 in
    sw) echo "$NS_SW" ;; bench) echo "$NS_BENCH" ;; left) echo "$NS_LEFT" ;;
    right) echo "$NS_RIGHT" ;; control) echo "$NS_CONTROL" ;;
    *) echo "mpc_ns: unknown PC $1" >&2; return 1 ;;
  esac
}

# mpc_net_up TAG: the five namespaces, the bridge, the CAN links.
mpc_net_up() {
  local tag=$1 i=1 pc ns
  NS_SW="tb-$tag-sw" NS_BENCH="tb-$tag-bench" NS_LEFT="tb-$tag-left"
  NS_RIGHT="tb-$tag-right" NS_CONTROL="tb-$tag-control"
  for pc in sw $MPC_PCS; do
    ip netns add "$(mpc_ns $pc)"
    ip -n "$(mpc_ns $pc)" link set lo up
  done
  ip -n "$NS_SW" link add br0 type bridge
  # No STP (one switch), no multicast snooping: a plain switch floods multicast to every
  # port, as the unmanaged switches of a bench network do.
  ip -n "$NS_SW" link set br0 type bridge stp_state 0 mcast_snooping 0
  ip -n "$NS_SW" link set br0 up
  for pc in $MPC_PCS; do
    ns=$(mpc_ns $pc)
    ip link add bench0 netns "$ns" type veth peer name "p-$pc" netns "$NS_SW"
    ip -n "$NS_SW" link set "p-$pc" master br0
    ip -n "$NS_SW" link set "p-$pc" up
    ip -n "$ns" addr add "10.231.0.$i/24" dev bench0
    ip -n "$ns" link set bench0 multicast on up
    # Multicast leaves by bench0 even for a program that does not name the interface.
    ip -n "$ns" route add 224.0.0.0/4 dev bench0
    i=$((i + 1))
  done
  # The CAN "cables": bench tbcanl <-> left tbcan0, bench tbcanr <-> right tbcan0.
  ip link add tbcanl netns "$NS_BENCH" type veth peer name tbcan0 netns "$NS_LEFT"
  ip link add tbcanr netns "$NS_BENCH" type veth peer name tbcan0 netns "$NS_RIGHT"
  ip -n "$NS_BENCH" addr add 10.232.1.1/30 dev tbcanl
  ip -n "$NS_LEFT" addr add 10.232.1.2/30 dev tbcan0
  ip -n "$NS_BENCH" addr add 10.232.2.1/30 dev tbcanr
  ip -n "$NS_RIGHT" addr add 10.232.2.2/30 dev tbcan0
  for l in "$NS_BENCH tbcanl" "$NS_BENCH tbcanr" "$NS_LEFT tbcan0" "$NS_RIGHT tbcan0"; do
    set -- $l
    ip -n "$1" link set "$2" multicast on up
  done
  # One nftables table per PC for the faults: an input chain on bench0, empty until a
  # fault is set.
  for pc in $MPC_PCS; do
    ip netns exec "$(mpc_ns $pc)" nft -f - <<'NFT'
table inet tbfault {
  chain input { type filter hook input priority filter; policy accept; }
  chain output { type filter hook output priority filter; policy accept; }
}
NFT
  done
}

# mpc_net_down: every process still in a namespace is killed (a namespace outlives its
# name while a process is in it), then the namespaces go, and with them their links.
mpc_net_down() {
  local pc ns pids
  [ -n "${NS_SW:-}" ] || return 0
  for pc in sw $MPC_PCS; do
    ns=$(mpc_ns $pc)
    pids=$(ip netns pids "$ns" 2>/dev/null || true)
    [ -z "$pids" ] || kill -KILL $pids 2>/dev/null || true
  done
  for pc in sw $MPC_PCS; do ip netns del "$(mpc_ns $pc)" 2>/dev/null || true; done
}

# mpc_loss_on PCT: every PC drops PCT % of what it receives on bench0, at random, each
# packet on its own (nftables numgen random; this kernel has no netem). A datagram from
# one PC to another thus crosses one lossy link end.
mpc_loss_on() {
  local pc
  for pc in $MPC_PCS; do
    ip netns exec "$(mpc_ns $pc)" nft add rule inet tbfault input iifname bench0 counter
    ip netns exec "$(mpc_ns $pc)" nft add rule inet tbfault input \
      iifname bench0 numgen random mod 100 "<" "$1" counter drop
  done
}

mpc_loss_off() {
  local pc
  for pc in $MPC_PCS; do ip netns exec "$(mpc_ns $pc)" nft flush chain inet tbfault input; done
}

# mpc_loss_count: "RECEIVED DROPPED", packets that came in on bench0 and those of them the
# loss rules dropped, all PCs together.
mpc_loss_count() {
  local pc
  for pc in $MPC_PCS; do
    ip netns exec "$(mpc_ns $pc)" nft list chain inet tbfault input |
      sed -n 's/.*counter packets \([0-9]*\).*/\1/p' | paste -sd' '
  done | awk '{r += $1; d += $2} END {print r + 0, d + 0}'
}

# mpc_cut PC / mpc_uncut PC: the PC's bench cable pulled and plugged back: its switch
# port down, so that nothing passes either way (the PC's CAN links stay).
mpc_cut() { ip -n "$NS_SW" link set "p-$1" down; }
mpc_uncut() { ip -n "$NS_SW" link set "p-$1" up; }
