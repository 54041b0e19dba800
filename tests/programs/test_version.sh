#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Usage: test_version.sh VERSION PROGRAM...: each PROGRAM --version prints "NAME VERSION" on
# stdout and exits 0; --help and -h print a usage naming the program on stdout and exit 0.
set -u
version="$1"
shift
[ $# -gt 0 ] || { echo "FAIL: no programs given" >&2; exit 1; }
failed=0
fail() { echo "FAIL: $*" >&2; failed=1; bad=1; }
for bin in "$@"; do
  name=$(basename "$bin")
  bad=0
  out=$("$bin" --version 2>&1); rc=$?
  [ $rc -eq 0 ] || fail "$name --version: exit $rc"
  [ "$out" = "$name $version" ] || fail "$name --version: '$out', not '$name $version'"
  for opt in --help -h; do
    out=$("$bin" $opt 2>/dev/null); rc=$?
    [ $rc -eq 0 ] || fail "$name $opt: exit $rc"
    case "$out" in
      *"$name"*) ;;
      *) fail "$name $opt: the usage on stdout does not name the program" ;;
    esac
  done
  [ $bad -eq 0 ] && echo "ok $name"
done
exit $failed
