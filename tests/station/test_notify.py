# SPDX-License-Identifier: Apache-2.0
"""tb-station and systemd (Type=notify, WatchdogSec): READY=1 only once the CANopen start-up
is through, and WATCHDOG=1 only while the control thread makes progress. The notify socket
is one of the test's own (NOTIFY_SOCKET); the bus is a udpbus with tb-benchsim on it, or
with nothing on it (the start-up never ends: no READY).
Usage: test_notify.py BIN_DIR SRC_DIR"""
import os
import socket
import subprocess
import sys
import tempfile
import time

BIN, SRC = sys.argv[1:3]
FAILS = []


def check(cond, what):
    print("%s %s" % ("ok  " if cond else "FAIL", what))
    if not cond:
        FAILS.append(what)


def listen(sock, seconds):
    """Notify messages received within seconds, with their arrival time."""
    got, end = [], time.monotonic() + seconds
    while time.monotonic() < end:
        sock.settimeout(max(0.01, end - time.monotonic()))
        try:
            data = sock.recv(4096).decode()
        except socket.timeout:
            break
        got.append((time.monotonic(), data))
    return got


def station(tag, work, sock_path):
    env = dict(os.environ, NOTIFY_SOCKET=sock_path, WATCHDOG_USEC="2000000",
               CYCLONEDDS_URI="file://%s/deploy/cyclonedds/loopback.xml" % SRC)
    log = open(os.path.join(work, "station-%s.log" % tag), "w")
    dom = str(100 + os.getpid() % 100)
    return subprocess.Popen([os.path.join(BIN, "tb-station"), "--side", "left", "--can",
                             "udpbus:nt%s%d" % (tag, os.getpid()), "--clock", "lockstep",
                             "--no-rt", "--quiet", "--domain", dom, "--partition",
                             "nt-%s-%d" % (tag, os.getpid())], env=env, stdout=log,
                            stderr=log)


def main():
    work = tempfile.mkdtemp(prefix="tb-notify-")
    for tag, with_bench in (("nobench", False), ("bench", True)):
        path = os.path.join(work, "notify-%s" % tag)
        sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        sock.bind(path)
        sim = None
        if with_bench:
            sim = subprocess.Popen([os.path.join(BIN, "tb-benchsim"), "--bench",
                                    os.path.join(SRC, "deploy/benches/flywheel.yaml"), "--bus",
                                    "left=udpbus:nt%s%d" % (tag, os.getpid()), "--no-dds",
                                    "--quiet"], stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL)
            time.sleep(0.3)
        st = station(tag, work, path)
        got = listen(sock, 6.0)
        ready = [t for t, m in got if "READY=1" in m]
        feeds = [t for t, m in got if "WATCHDOG=1" in m]
        if with_bench:
            # No master: the station holds at its first SYNC cycle (lock-step pacing), which
            # is waiting, not a hang: the watchdog goes on being fed.
            check(len(ready) == 1, "with the bench: READY=1 once (%d)" % len(ready))
            check(len(feeds) >= 20 and feeds[-1] > got[0][0] + 4.0,
                  "with the bench: the watchdog is fed while holding (%d feeds)" % len(feeds))
        else:
            check(not ready, "without a bench: no READY=1 (the CANopen start-up does not end)")
            check(len(feeds) >= 20, "without a bench: the start-up loop runs and is fed (%d)"
                  % len(feeds))
        st.terminate()
        rc = st.wait(10)
        check(rc == 143, "tb-station exits 143 on SIGTERM (%d)" % rc)
        if sim:
            sim.terminate()
            sim.wait(10)
        sock.close()
    sys.exit(1 if FAILS else 0)


if __name__ == "__main__":
    main()
