#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# tb-security on its own (no DDS): --help and --version; the roles name exactly the topics
# of common/topics; a bench it makes verifies with openssl; a changed permissions document,
# an expired certificate and an identity of another CA fail `check`; bad usage exits 2. And
# every participant of ours goes through tb_topic_participant (none made plain by accident).
set -uo pipefail
tool=$1 src=$2
work=$(mktemp -d /tmp/tb-sectool-XXXXXX)
trap 'rm -rf "$work"' EXIT
fail=0
check() { if "${@:2}"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }

check "--version names the program" bash -c "'$tool' --version | grep -q '^tb-security [0-9]'"
check "--help shows the usage" bash -c "'$tool' --help | grep -q '^Usage: tb-security bench DIR'"

# The topics of common/topics/src/topics.c, and the ones tb-security grants.
ours=$(grep -o '{"tb_[a-z_]*", &tb_' "$src/common/topics/src/topics.c" | sed 's/{"\(tb_[a-z_]*\)".*/\1/' | sort)
granted=$("$tool" roles | sed -n 's/^topics: //p' | tr ' ' '\n' | sort)
check "tb-security knows every topic of common/topics and no other ($(echo $ours | wc -w) topics)" \
  [ "$ours" = "$granted" ]
pubs=$("$tool" roles | sed -n 's/^[a-z]* *publish: //p' | tr ' ' '\n' | sed '/^$/d' | sort -u)
check "every topic has a role that may publish it" [ "$(comm -23 <(echo "$ours") <(echo "$pubs"))" = "" ]

"$tool" bench "$work/b" > /dev/null 2>&1
check "bench makes the CA, governance and 7 identities" [ "$(ls "$work/b/identities" | wc -l)" = 7 ]
check "check passes on a fresh bench" "$tool" check "$work/b"
check "the certificates verify with openssl against the identity CA" \
  openssl verify -CAfile "$work/b/ca/identity_ca.pem" "$work/b/identities/master/cert.pem"
check "a station's grant publishes samples and status only" \
  bash -c "grep -A1 '<publish>' '$work/b/identities/station-left/permissions.xml' | grep -q '<topics><topic>tb_station_samples</topic><topic>tb_station_status</topic></topics>'"
check "a viewer's grant publishes nothing" bash -c "! grep -q '<publish>' '$work/b/identities/viewer/permissions.xml'"
check "the governance admits no unauthenticated participant" \
  grep -q '<allow_unauthenticated_participants>false<' "$work/b/governance.xml"
check "the key of an identity is private to its owner" [ "$(stat -c %a "$work/b/identities/master/key.pem")" = 600 ]

# A permissions document changed after signing: check refuses it.
cp -r "$work/b" "$work/t"
sed -i 's/tb_station_status</tb_run_control</' "$work/t/identities/station-left/permissions.p7s"
check "a changed permissions document fails check" bash -c "! '$tool' check '$work/t' station-left > /dev/null"
"$tool" identity "$work/b" old --role viewer --expired > /dev/null 2>&1
out=$("$tool" check "$work/b" old)
check "an expired certificate fails check ($out)" bash -c "! '$tool' check '$work/b' old > /dev/null && grep -q expired <<< '$out'"
"$tool" init "$work/f" > /dev/null 2>&1 && "$tool" identity "$work/f" master --role master > /dev/null 2>&1
mkdir -p "$work/b/identities/alien" && cp "$work/f/identities/master/"* "$work/b/identities/alien/"
check "an identity of another CA fails check" bash -c "! '$tool' check '$work/b' alien > /dev/null"
check "init refuses to overwrite a bench CA" bash -c "! '$tool' init '$work/b' 2> /dev/null"

"$tool" identity "$work/b" x --role admin > /dev/null 2>&1; rc=$?
check "an unknown role is bad usage (exit $rc)" [ $rc = 2 ]
"$tool" bench "$work/c" --days 0 > /dev/null 2>&1; rc=$?
check "--days 0 is bad usage (exit $rc)" [ $rc = 2 ]
"$tool" frobnicate > /dev/null 2>&1; rc=$?
check "an unknown command is bad usage (exit $rc)" [ $rc = 2 ]

# No plain participant: our programs and helpers make theirs with tb_topic_participant. Only
# the participant code itself, the probe (not ours by role) and the topics unit test may not.
plain=$(cd "$src" && grep -rln 'dds_create_participant' --include='*.c' common services tests tools 2> /dev/null |
  grep -vx -e common/topics/src/security.c -e common/topics/tests/test_topics.c -e tests/security/sec_probe.c)
check "no program of ours makes a participant without tb_topic_participant (${plain:-none})" [ -z "$plain" ]
exit $fail
