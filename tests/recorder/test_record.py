# SPDX-License-Identifier: Apache-2.0
# The record is part of the run (issue 15 item 4): the real tb-benchsim (two flywheel rigs,
# lock-step), both tb-station processes, tb-recorder and tb-master on a domain, partition and
# buses of the test's own (tests/station/stationtest.py). Cases:
#   sigstop     the recorder stopped (SIGSTOP) mid-run: tb-master fails the run naming the
#               recorder before anything is lost (after SIGCONT every sample is there);
#               in a run that does not require the record, a recorder stopped for longer
#               than the history makes each station raise ALARM_RECORD_LOST naming the lost
#               seq range, and the recorder reports the gap once it goes on
#   disk-full   the database on a small tmpfs: the recorder publishes its error ("run.db:
#               ... database or disk is full") and exits 1, tb-master fails the run with that
#               reason, every committed row is intact (sqlite3: integrity, contiguous seq)
#   no-recorder no recorder at all: tb-master fails the run step before its START
import os
import signal
import sqlite3
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "station"))
from stationtest import Bench, SIDES, alarm, main  # noqa: E402

SCENARIO = "tests/recorder/record.yaml"
# 50 batches of 100 samples (lock-step batches hold one 0.1 s grant at 1 kHz): 5000 samples,
# 5 s of station time; tb-master fails a run once the record lags by half of it.
HISTORY = ["--sample-history-batches", "50"]
HISTORY_SAMPLES = 5000


def bench(b, *station_args):
    b.benchsim("deploy/benches/flywheel.yaml", {"left": "L"}, name="sim-left")
    b.benchsim("deploy/benches/flywheel.yaml", {"left": "R"}, name="sim-right", dds=False)
    b.station("left", "L", *station_args)
    b.station("right", "R", *station_args)


def run_step(v):
    steps = v.get("steps", [])
    return steps[2] if len(steps) > 2 else {}


def wait_running(b, deadline_s=90):
    return b.wait_state(list(SIDES), ["running"], deadline_s)


def run_samples(b, side, deadline_s=60):
    """A station's run_samples once it is no longer running (stopped or not there)."""
    st = b.wait_state([side], ["configured", "ready", "idle", "fault", "estop"], deadline_s)
    return (b.side_status(side, st or {}) or {}).get("run_samples")


def case_sigstop(b):
    b.recorder()
    bench(b, *HISTORY)
    rec = b.procs["recorder"]
    # 1. The record required: a stopped recorder fails the run before a sample is lost.
    m = b.master(SCENARIO, "ss")
    b.check(wait_running(b) is not None, "both stations running")
    b.check(b.wait_rows("SELECT count(*) FROM samples WHERE run_id = 'ss-r1'", n=200),
            "the recorder stores the run")
    os.kill(rec.pid, signal.SIGSTOP)
    rc, v = b.verdict(m, 200)
    run = run_step(v)
    reason = run.get("reason", "")
    b.check(rc == 1 and v.get("verdict") == "fail" and run.get("result") == "fail",
            "tb-master fails the run (exit %d, verdict %s)" % (rc, v.get("verdict")))
    b.check(reason.startswith("recorder ") and (" lags the " in reason or " lost " in reason),
            "the reason names the recorder: %r" % reason)
    b.check("FAIL" in b.log("master") and reason in b.log("master"),
            "the master's output says FAIL and why")
    os.kill(rec.pid, signal.SIGCONT)
    made = {k: run_samples(b, s) for k, s in enumerate(SIDES)}
    # half the history: tb-master stopped the run before the stations wrote a whole history
    # past the record, so the recorder, going on, gets every sample from it
    for k, s in enumerate(SIDES):
        ok = made[k] and b.wait_rows("SELECT count(*) FROM samples WHERE run_id = 'ss-r1' AND "
                                     "side = ?", (k,), n=made[k], deadline_s=30)
        b.check(bool(ok), "%s: all %s samples of the failed run stored after SIGCONT" % (s, made[k]))
    b.check(b.query("SELECT count(*) FROM gaps WHERE run_id = 'ss-r1'")[0][0] == 0,
            "no gap in the failed run: it was stopped in time")
    # 2. The stations' own alarm, in a run that does not require the record: the recorder
    #    stopped for longer than the history.
    m = b.spawn("master2", [os.path.join(b.bin, "tb-master"), "--scenario", b.path(SCENARIO),
                            "--json", "--discover-s", "10", "--run-id", "sn", "--no-record"]
                + b.dds(), stdout=subprocess.PIPE)
    b.check(wait_running(b) is not None, "second run: both stations running")
    b.check(b.wait_rows("SELECT count(*) FROM samples WHERE run_id = 'sn-r1'", n=200),
            "the recorder stores the second run")
    os.kill(rec.pid, signal.SIGSTOP)

    def both_alarmed(st):
        return all(alarm(b.side_status(s, st), "ALARM_RECORD_LOST") for s in SIDES)
    st = b.wait_for("ALARM_RECORD_LOST on both sides", both_alarmed, 120)
    b.check(st is not None, "both stations raise ALARM_RECORD_LOST while the recorder is stopped")
    for s in SIDES:
        a = alarm(b.side_status(s, st or {}), "ALARM_RECORD_LOST") or {}
        me = b.side_status(s, st or {}) or {}
        b.check(a.get("severity") == "warn" and "left the history uncommitted" in a.get("text", ""),
                "%s: %s (%s)" % (s, a.get("text"), a.get("severity")))
        # 50 batches of about 100 (a batch ends at each 0.1 s grant; the first and an idle
        # flush are shorter): the run's mean batch size times 50, within 5 %
        hs = me.get("history_samples") or 0
        b.check(0.95 * HISTORY_SAMPLES <= hs <= HISTORY_SAMPLES,
                "%s: its history holds %s samples (50 batches of about 100)" % (s, hs))
    # What left the history is what a restarted recorder cannot get back (Cyclone may still
    # hold it for the stopped one while its reader stays matched): kill the stopped recorder
    # and start another on the same database; it resumes the run and finds the hole.
    os.kill(rec.pid, signal.SIGKILL)
    b.stop("recorder")
    b.recorder()
    b.check(b.wait_rows("SELECT count(*) FROM gaps WHERE run_id = 'sn-r1'", n=2, deadline_s=60),
            "the restarted recorder reports the lost samples as gaps, one per side")
    gaps = b.query("SELECT side, from_seq, to_seq FROM gaps WHERE run_id = 'sn-r1' ORDER BY side")
    for side, lo, hi in gaps:
        text = (alarm(b.side_status(SIDES[side], st or {}), "ALARM_RECORD_LOST") or {}).get("text", "")
        try:
            a, z = [int(x) for x in text.split("seq ")[1].split(" ")[0].split("..")]
        except (IndexError, ValueError):
            a, z = -1, -1
        # the station named seq A..B when they left the history uncommitted; the gap starts
        # at or after A (Cyclone may still have delivered some of them to the matched
        # recorder before it stopped) and reaches past B: it is what the history no longer had
        b.check(a >= 0 and lo >= a and hi >= z,
                "%s: the gap %d..%d starts at or after seq %d and covers %d, as the station said "
                "(%r)" % (SIDES[side], lo, hi, a, z, text))
    rc, v = b.verdict(m, 200)
    reason = run_step(v).get("reason", "")
    b.check(v.get("record_required") is False and "recorder" not in reason,
            "--no-record: the master did not judge the record (exit %d %r)" % (rc, reason))
    rows = b.query("SELECT count(*) FROM alarms WHERE code = 13")
    b.check(rows[0][0] >= 1, "the recorder stored the ALARM_RECORD_LOST alarms (%d)" % rows[0][0])


def case_disk_full(b):
    mnt = os.path.join(b.work, "disk")
    os.makedirs(mnt)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", mnt],
                       capture_output=True, text=True)
    if r.returncode != 0:
        print("SKIP: cannot mount a 1 MiB tmpfs (%s): the disk-full case needs root"
              % r.stderr.strip())
        sys.exit(77)
    try:
        db = os.path.join(mnt, "run.db")
        rec = b.spawn("recorder", [os.path.join(b.bin, "tb-recorder"), "--db", db, "--quiet"]
                      + b.dds())
        bench(b)
        rc, v = b.verdict(b.master(SCENARIO, "df"), 200)
        run = run_step(v)
        reason = run.get("reason", "")
        b.check(rc == 1 and run.get("result") == "fail", "tb-master fails the run (exit %d)" % rc)
        b.check(("recorder" in reason and db in reason and "database or disk is full" in reason),
                "the reason is the recorder's error, with the path: %r" % reason)
        try:
            rrc = rec.wait(30)
        except subprocess.TimeoutExpired:
            rrc = None
        b.procs.pop("recorder", None)
        log = b.log("recorder")
        b.check(rrc == 1 and ("%s: commit: database or disk is full" % db) in log,
                "the recorder exits 1 saying why (exit %s: %r)" % (rrc, log.strip()[-200:]))
        con = sqlite3.connect(db)
        try:
            integrity = con.execute("PRAGMA integrity_check").fetchone()[0]
            per_side = con.execute("SELECT side, count(*), min(seq), max(seq) FROM samples "
                                   "WHERE run_id = 'df-r1' GROUP BY side").fetchall()
        finally:
            con.close()
        b.check(integrity == "ok", "the database passes the integrity check (%s)" % integrity)
        b.check(len(per_side) == 2 and all(n > 0 and lo == 0 and hi == n - 1
                                           for _, n, lo, hi in per_side),
                "every committed row is there, seq 0..n-1 without a hole: %s" % per_side)
    finally:
        for name in list(b.procs):
            b.stop(name, timeout=10)
        subprocess.run(["umount", "-l", mnt], capture_output=True)


def case_no_recorder(b):
    bench(b)
    args = [os.path.join(b.bin, "tb-master"), "--scenario", b.path(SCENARIO), "--json",
            "--discover-s", "3", "--run-id", "nr"] + b.dds()
    m = b.spawn("master", args, stdout=subprocess.PIPE)
    rc, v = b.verdict(m, 200)
    steps = v.get("steps", [])
    run = run_step(v)
    b.check(rc == 1 and v.get("verdict") == "fail", "tb-master fails (exit %d)" % rc)
    b.check([x.get("result") for x in steps[:2]] == ["pass", "pass"],
            "configure and wait_ready pass without a recorder")
    b.check(run.get("result") == "fail" and
            run.get("reason") == "not started: no recorder: the run would not be recorded",
            "the run step fails before its START: %r" % run.get("reason"))
    b.check("not started: no recorder" in b.log("master"), "the master's output says so")
    st = b.status()
    b.check(all((b.side_status(s, st) or {}).get("run_samples", 0) == 0 for s in SIDES) and
            all((b.side_status(s, st) or {}).get("state") != "running" for s in SIDES),
            "neither station ran: %s" % [((b.side_status(s, st) or {}).get("state"),
                                          (b.side_status(s, st) or {}).get("run_samples"))
                                         for s in SIDES])


CASES = {"sigstop": case_sigstop, "disk-full": case_disk_full, "no-recorder": case_no_recorder}

if __name__ == "__main__":
    sys.exit(main(CASES))
