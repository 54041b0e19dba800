#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Two "PCs" in network namespaces joined by a veth pair, each with only its bench
# interface and lo: a station stand-in on one publishes 1 kHz samples, the recorder on the
# other stores them, discovering each other by multicast with deploy/cyclonedds/multi-pc.xml
# (no peer list). Needs root for ip netns; skipped (77) otherwise.
set -euo pipefail
bin=$1 src=$2
[ "$(id -u)" = 0 ] || { echo "SKIP: needs root for network namespaces"; exit 77; }
command -v ip >/dev/null || { echo "SKIP: no iproute2"; exit 77; }
ns1="tb-pc1-$$" ns2="tb-pc2-$$" work=$(mktemp -d /tmp/tb-mpc-XXXXXX)
cleanup() { ip netns del "$ns1" 2>/dev/null || true; ip netns del "$ns2" 2>/dev/null || true; rm -rf "$work"; }
trap cleanup EXIT
ip netns add "$ns1"
ip netns add "$ns2"
# Addresses exist only inside these two namespaces, which this test creates and removes.
ip link add tbveth0 netns "$ns1" type veth peer name tbveth1 netns "$ns2"
ip -n "$ns1" addr add 10.231.0.1/24 dev tbveth0
ip -n "$ns2" addr add 10.231.0.2/24 dev tbveth1
for ns in "$ns1" "$ns2"; do ip -n "$ns" link set lo up; done
ip -n "$ns1" link set tbveth0 up
ip -n "$ns2" link set tbveth1 up

export CYCLONEDDS_URI="file://$src/deploy/cyclonedds/multi-pc.xml"
run="mpc-$$" db="$work/mpc.db" part="mpc-$$"
TB_BENCH_IF=tbveth1 ip netns exec "$ns2" "$bin/tb-recorder" --db "$db" --domain 7 \
  --partition "$part" --quiet &
rec=$!
sleep 1
TB_BENCH_IF=tbveth0 ip netns exec "$ns1" "$bin/../tests/fake_station" 7 "$part" "$run" left 1000 3 \
  > "$work/count"
sleep 0.5
kill -TERM $rec
wait $rec || true
want=$(cat "$work/count")
got=$(sqlite3 "$db" "SELECT count(*) FROM samples WHERE run_id='$run'")
echo "published $want, stored on the other PC $got"
[ "$want" = 3000 ] && [ "$got" = "$want" ]
