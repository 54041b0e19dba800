#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# One stage's lines of the tests/run summary, from the JUnit file ctest wrote for it
# (ctest --output-junit): counts, each failed test with its reason, each skipped test with
# its skip line.
"""Usage: ctest_junit.py STAGE JUNIT_FILE [CTEST_EXIT_STATUS]

Prints "STAGE: N tests, F failed, S skipped" and, indented, one line per failed test
(ctest's status and the line of its output that says why) and per skipped test (its SKIP
line, or its last line). Exit status: 0 when the stage passed, 1 when a test
failed or ctest did not run to the end (no JUnit file, or its exit status is not 0 with no
failed test in the file).
"""
import re
import sys
import xml.etree.ElementTree as ET

WIDTH = 240  # a reason line is cut to this many characters


def cut(line):
    line = " ".join(line.split())
    return line if len(line) <= WIDTH else line[:WIDTH - 3] + "..."


# The line that says why, tried in order: the Python and shell tests' "FAIL ..." and
# "SKIP ..." lines, cmocka's "file.c:32: error: ...", sanitizers' "ERROR: ...", cmocka's
# first "[  FAILED  ] test". Otherwise the last line.
FAIL_LINES = (re.compile(r"^\s*FAIL\b"), re.compile(r"\berror:|\bERROR:"),
              re.compile(r"\[  FAILED  \]"))
SKIP_LINES = (re.compile(r"^\s*SKIP\b"),)


def reason(out, patterns):
    """The first line of out that a pattern matches (patterns in order), else its last
    non-empty line."""
    lines = [x for x in out.splitlines() if x.strip()]
    for pat in patterns:
        for x in lines:
            if pat.search(x):
                return cut(x)
    return cut(lines[-1]) if lines else "(no output)"


def main(argv):
    if len(argv) not in (3, 4):
        print(__doc__, file=sys.stderr)
        return 2
    stage, path = argv[1], argv[2]
    rc = int(argv[3]) if len(argv) == 4 else 0
    try:
        cases = ET.parse(path).getroot().iter("testcase")
    except (OSError, ET.ParseError) as e:
        print("%s: no results (ctest exit %d; %s)" % (stage, rc, e))
        return 1
    failed, skipped, n = [], [], 0
    for c in cases:
        n += 1
        name = c.get("name")
        out = c.findtext("system-out") or ""
        f = c.find("failure")
        if c.get("status") == "fail" or f is not None:
            msg = (f.get("message") if f is not None else "") or "Failed"
            failed.append("FAILED  %s (%s): %s" % (name, msg, reason(out, FAIL_LINES)))
        elif c.get("status") in ("notrun", "disabled") or c.find("skipped") is not None:
            skipped.append("skipped %s: %s" % (name, reason(out, SKIP_LINES)))
    line = "%s: %d tests, %d failed, %d skipped" % (stage, n, len(failed), len(skipped))
    if n == 0:
        line += " (no test has this label)"
    if rc != 0 and not failed:
        line += "; ctest exit %d" % rc
    print(line)
    for x in failed + skipped:
        print("    " + x)
    return 1 if failed or rc != 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
