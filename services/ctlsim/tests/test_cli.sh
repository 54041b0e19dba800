#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# tb-ctlsim command line: help, bad input, JSON keys, determinism, CSV and PNG output.
set -u
bin="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" --help >"$tmp/help" || fail "--help exit code"
grep -q -- "--rate-hz" "$tmp/help" || fail "--help text"

"$bin" --rate-hz 50 2>"$tmp/err"; [ $? -eq 2 ] || fail "bad --rate-hz exit code"
grep -q -- "--rate-hz: 50 is outside the allowed range \[100, 20000\]" "$tmp/err" || fail "bad --rate-hz message: $(cat "$tmp/err")"
"$bin" --duration-s abc 2>"$tmp/err"; [ $? -eq 2 ] || fail "non-numeric exit code"
grep -q "'abc' is not a number" "$tmp/err" || fail "non-numeric message"
"$bin" --bogus 2>"$tmp/err"; [ $? -eq 2 ] || fail "unknown option exit code"
"$bin" --torque-bw-hz 0 2>"$tmp/err"; [ $? -eq 2 ] || fail "bad --torque-bw-hz exit code"
grep -q -- "--torque-bw-hz: 0 is outside the allowed range \[0.1, 50\]" "$tmp/err" || fail "bad --torque-bw-hz message: $(cat "$tmp/err")"
"$bin" --seed -3 2>"$tmp/err"; [ $? -eq 2 ] || fail "negative seed exit code"
"$bin" --seed 18446744073709551615 2>"$tmp/err"; [ $? -eq 2 ] || fail "huge seed exit code"

args=(--duration-s 2 --no-robust --seed 9 --json)
"$bin" "${args[@]}" >"$tmp/a.json" || fail "run 1"
"$bin" "${args[@]}" >"$tmp/b.json" || fail "run 2"
cmp -s "$tmp/a.json" "$tmp/b.json" || fail "not deterministic for a seed"
python3 - "$tmp/a.json" <<'PY' || fail "JSON content"
import json, sys
d = json.load(open(sys.argv[1]))
c = d["controllers"]
for k in ("ct_pi", "ct_pi_dob", "pi", "pi_dob", "pi_dob_ff"):
    assert c[k]["rms_error_rad_s"] > 0 and c[k]["max_error_rad_s"] >= c[k]["rms_error_rad_s"], k
assert c["pi_dob_ff"]["rms_error_rad_s"] < c["pi"]["rms_error_rad_s"] / 3
assert len(d["noise"]) == 4
PY
"$bin" --duration-s 2 --no-robust --seed 10 --json >"$tmp/c.json" || fail "run 3"
cmp -s "$tmp/a.json" "$tmp/c.json" && fail "a different seed gave the same output"

"$bin" --duration-s 2 --no-robust --csv "$tmp/out.csv" >/dev/null || fail "csv run"
head -1 "$tmp/out.csv" | grep -q "^t_s,target_ct_rad_s" || fail "csv header"
[ "$(wc -l <"$tmp/out.csv")" -eq 2002 ] || fail "csv rows: $(wc -l <"$tmp/out.csv")"

"$bin" --duration-s 2 --no-robust --csv /nonexistent/dir/x.csv 2>"$tmp/err" >/dev/null
[ $? -eq 1 ] || fail "unwritable csv exit code"
grep -q "/nonexistent/dir/x.csv: cannot open" "$tmp/err" || fail "unwritable csv message"

if command -v gnuplot >/dev/null; then
  "$bin" --duration-s 2 --no-robust --png "$tmp/out.png" >/dev/null || fail "png run"
  [ "$(head -c 8 "$tmp/out.png" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || fail "not a PNG"
  [ "$(stat -c %s "$tmp/out.png")" -gt 20000 ] || fail "PNG too small to hold the plot"
fi
echo "ok"
