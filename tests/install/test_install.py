#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# The install: cmake --install of the build into a DESTDIR, the expected files, and the
# systemd units verified there by systemd-analyze, with the services' real stop exit codes.
"""Usage: test_install.py CMAKE BUILD_DIR SOURCE_DIR PREFIX

Installs BUILD_DIR (configured for PREFIX, /usr/local by default) into a fresh DESTDIR and
checks, against the layout of docs/install.md and the source tree rather than against the
install rules:
  1. every program, unit, bench file (byte for byte), the calibration table, the
     environment file and the host's configuration (SYSCONFDIR/trackbench: cyclonedds.xml,
     station.yaml, security/) are where docs/install.md says;
  2. every absolute path a unit or the environment file names exists in the DESTDIR, below
     the prefix or SYSCONFDIR; nothing is left unconfigured (@VAR@);
  3. the environment file's defaults are the units' defaults, and every variable a unit's
     command line uses is in it;
  4. systemd-analyze verify --root=DESTDIR reports nothing for the installed units (the
     templates as their left and right instances), and does report two planted errors (a
     missing program, a misspelt key), so a silent verify means something;
  5. each unit's program, run from the DESTDIR and stopped with SIGTERM and with SIGINT,
     exits 0 or with a status listed in the unit's SuccessExitStatus=.
Exit 77 (skipped) without systemd-analyze or without the host's systemd units (the default
dependencies, sysinit.target..., are resolved from them).
"""
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.dont_write_bytecode = True

CMAKE, BUILD, SRC, PREFIX = sys.argv[1:5]
PREFIX = PREFIX.rstrip("/") or "/"
FAILS = []
PROGRAMS = ["tb-benchsim", "tb-calib", "tb-canlog", "tb-ctlsim", "tb-master", "tb-recorder",
            "tb-report", "tb-station", "tb-vehicle", "tbctl"]
UNITS = ["tb-benchsim.service", "tb-master@.service", "tb-recorder.service",
         "tb-station@.service"]
# The instances systemd-analyze verifies of each template.
INSTANCES = {"tb-station@.service": ["left", "right"],
             "tb-master@.service": ["paper-5.2-load-test"]}
DATA_DIRS = ["benches", "calibration", "canopen", "cyclonedds", "fastdds", "profiles",
             "scenarios", "stations", "vehicles"]
# The layout of docs/install.md (GNUInstallDirs defaults; SYSCONFDIR is /etc for /usr).
BINDIR = PREFIX + "/bin"
UNITDIR = PREFIX + "/lib/systemd/system"
DATADIR = PREFIX + "/share/trackbench"
ETCDIR = "/etc" if PREFIX == "/usr" else PREFIX + "/etc"
ENVFILE = ETCDIR + "/default/trackbench"
CONFDIR = ETCDIR + "/trackbench"
# Variables the environment file sets that no unit line names: read by Cyclone's XML, and
# read by the programs themselves (DDS Security, common/topics).
ENV_FOR_XML = {"TB_BENCH_IF"}
ENV_FOR_PROGRAMS = {"TB_SECURITY_DIR", "TB_SECURITY_IDENTITY"}


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        FAILS.append(what)
    return cond


def skip(why):
    """Exit 77, unless a check has already failed."""
    if FAILS:
        print("(would skip: %s)" % why)
        finish()
    print("SKIP: " + why)
    sys.exit(77)


def finish():
    if FAILS:
        print("%d check(s) failed:" % len(FAILS))
        for f in FAILS:
            print("  " + f)
        sys.exit(1)
    print("all install checks passed")
    sys.exit(0)


def parse_unit(path):
    """[(section, key, value, line)] of a unit file, comments dropped."""
    out, section = [], None
    with open(path) as f:
        for n, line in enumerate(f, 1):
            s = line.strip()
            if not s or s[0] in "#;":
                continue
            if s.startswith("[") and s.endswith("]"):
                section = s[1:-1]
                continue
            key, _, value = s.partition("=")
            out.append((section, key.strip(), value.strip(), n))
    return out


def unit_env(entries):
    env = {}
    for _, key, value, _ in entries:
        if key == "Environment":
            k, _, v = value.partition("=")
            env[k] = v
    return env


def example_env(path):
    """The environment file's VAR=value lines, commented out or not."""
    env = {}
    with open(path) as f:
        for line in f:
            m = re.match(r"^#?([A-Z][A-Z0-9_]*)=(.*)$", line.rstrip("\n"))
            if m:
                env[m.group(1)] = m.group(2)
    return env


def abs_paths(value):
    """Absolute paths in a unit value; ones with a specifier or a variable are skipped."""
    value = value.replace("file://", " ")
    return [p for p in re.findall(r"(?:^|[\s=-])(/[^\s]+)", value) if "%" not in p and "$" not in p]


def in_root(root, path):
    return os.path.join(root, path.lstrip("/"))


def verify(root, units):
    """systemd-analyze verify under ROOT: (exit status, output lines)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("SYSTEMD_")}
    env.update(SYSTEMD_LOG_COLOR="0", SYSTEMD_PAGER="")
    p = subprocess.run(["systemd-analyze", "verify", "--root=" + root, "--man=no",
                        "--recursive-errors=no"] + units,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                       timeout=60)
    return p.returncode, [ln for ln in p.stdout.splitlines() if ln.strip()]


def install(root):
    env = dict(os.environ, DESTDIR=root)
    assert root.startswith("/tmp/") and os.path.isdir(root)  # never the real prefix
    p = subprocess.run([CMAKE, "--install", BUILD], env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=120)
    if not check(p.returncode == 0, "cmake --install %s with DESTDIR (prefix %s)" % (BUILD, PREFIX)):
        print(p.stdout)
        finish()


def check_files(root):
    for prog in PROGRAMS:
        path = in_root(root, BINDIR + "/" + prog)
        check(os.path.isfile(path) and os.access(path, os.X_OK), "program %s/%s" % (BINDIR, prog))
    for unit in UNITS:
        check(os.path.isfile(in_root(root, UNITDIR + "/" + unit)), "unit %s/%s" % (UNITDIR, unit))
    check(os.path.isfile(in_root(root, ENVFILE)), "environment file " + ENVFILE)
    check(os.path.isfile(in_root(root, DATADIR + "/default/trackbench")),
          "example environment file %s/default/trackbench" % DATADIR)
    check(os.path.isfile(in_root(root, DATADIR + "/calibration/calib-back-to-back.yaml")),
          "calibration table %s/calibration/calib-back-to-back.yaml" % DATADIR)
    for name, src in (("cyclonedds.xml", "cyclonedds/multi-pc.xml"),
                      ("station.yaml", "stations/station.yaml")):
        dst = in_root(root, CONFDIR + "/" + name)
        check(os.path.isfile(dst) and open(dst, "rb").read() ==
              open(os.path.join(SRC, "deploy", src), "rb").read(),
              "host configuration %s/%s (deploy/%s)" % (CONFDIR, name, src))
    sec = in_root(root, CONFDIR + "/security")
    check(os.path.isdir(sec) and (os.stat(sec).st_mode & 0o777) == 0o750,
          "the place for the security files, %s/security, mode 0750" % CONFDIR)
    n, bad = 0, []
    for d in DATA_DIRS:
        for dirpath, _, files in os.walk(os.path.join(SRC, "deploy", d)):
            for name in files:
                src = os.path.join(dirpath, name)
                rel = os.path.relpath(src, os.path.join(SRC, "deploy"))
                dst = in_root(root, DATADIR + "/" + rel)
                n += 1
                if not os.path.isfile(dst) or open(src, "rb").read() != open(dst, "rb").read():
                    bad.append(rel)
    check(n > 0 and not bad, "%d files of deploy/{%s} installed unchanged below %s%s"
          % (n, ",".join(DATA_DIRS), DATADIR, " (missing or different: %s)" % bad if bad else ""))


def check_contents(root, units):
    """Paths, configuration, consistency of the units with the environment file."""
    example = example_env(in_root(root, ENVFILE))
    check(len(example) >= 5, "environment file lists its variables (%s)" % sorted(example))
    defaults = {}
    for unit in units:
        path = in_root(root, UNITDIR + "/" + unit)
        text = open(path).read()
        check("@" not in re.sub(r"(?m)^#.*$", "", text).replace("%i", ""),
              "%s: nothing left unconfigured (@VAR@)" % unit)
        entries = parse_unit(path)
        paths = []
        for _, key, value, n in entries:
            for p in abs_paths(value):
                paths.append(p)
                check(p.startswith(PREFIX + "/") or p.startswith(ETCDIR + "/"),
                      "%s:%d: %s is below %s or %s" % (unit, n, p, PREFIX, ETCDIR))
                check(os.path.exists(in_root(root, p)), "%s:%d: %s is installed" % (unit, n, p))
        exec_start = [v for s, k, v, _ in entries if k == "ExecStart"]
        check(len(exec_start) == 1 and os.path.dirname(exec_start[0].split()[0]) == BINDIR,
              "%s: ExecStart runs a program from %s" % (unit, BINDIR))
        check(any(k == "EnvironmentFile" and v.lstrip("-") == ENVFILE for _, k, v, _ in entries),
              "%s: EnvironmentFile=-%s" % (unit, ENVFILE))
        env = unit_env(entries)
        for k, v in env.items():
            check(example.get(k) == v, "%s: default %s=%s is the environment file's (%s)"
                  % (unit, k, v, example.get(k)))
            defaults[k] = v
        for var in re.findall(r"\$\{?([A-Za-z_][A-Za-z0-9_]*)\}?", " ".join(exec_start)):
            check(var in example, "%s: ExecStart's $%s is in the environment file" % (unit, var))
            defaults.setdefault(var, "")
    for k, v in example.items():
        for p in abs_paths(v):
            check(os.path.exists(in_root(root, p)), "environment file: %s=%s is installed" % (k, p))
        if k in ENV_FOR_XML:
            xml = open(in_root(root, DATADIR + "/cyclonedds/multi-pc.xml")).read()
            check("${" + k in xml, "environment file: %s is read by multi-pc.xml" % k)
        elif k in ENV_FOR_PROGRAMS:
            check(k in open(os.path.join(SRC, "common/topics/src/security.c")).read(),
                  "environment file: %s is read by common/topics" % k)
        elif k != "CYCLONEDDS_URI":
            check(k in defaults, "environment file: %s is used by a unit" % k)


def systemd_units_of_host():
    for d in ("/usr/lib/systemd/system", "/lib/systemd/system"):
        if os.path.isfile(os.path.join(d, "sysinit.target")):
            return d
    return None


def check_verify(root, units):
    host = systemd_units_of_host()
    if host is None:
        skip("the host has no systemd units (sysinit.target) for the units' default dependencies")
    # The standard targets the units depend on, from the host, beside (never over) ours.
    dest = in_root(root, "/usr/lib/systemd/system")
    os.makedirs(dest, exist_ok=True)
    subprocess.run(["cp", "-a", "-n", host + "/.", dest], check=True)
    if os.path.islink("/lib") and not os.path.lexists(in_root(root, "/lib")):
        os.symlink(os.readlink("/lib"), in_root(root, "/lib"))
    names = []
    for u in units:
        names += [u.replace("@.", "@%s." % i) for i in INSTANCES[u]] if "@." in u else [u]
    # By name: this also proves that systemd finds them where they are installed.
    rc, out = verify(root, names)
    for line in out:
        print("     systemd-analyze: " + line)
    check(len(names) >= len(UNITS) and rc == 0 and not out,
          "systemd-analyze verify --root: nothing reported for %s (exit %d, %d lines)"
          % (" ".join(names), rc, len(out)))

    # Planted errors: the same verify must report them.
    unitdir = in_root(root, UNITDIR)
    base = open(os.path.join(unitdir, "tb-recorder.service")).read()
    missing = BINDIR + "/tb-no-such-program"
    with open(os.path.join(unitdir, "tb-planted-missing.service"), "w") as f:
        f.write(re.sub(r"(?m)^ExecStart=\S+", "ExecStart=" + missing, base))
    with open(os.path.join(unitdir, "tb-planted-typo.service"), "w") as f:
        f.write(base.replace("SuccessExitStatus=", "SuccesExitStatus="))
    rc, out = verify(root, ["tb-planted-missing.service"])
    check(rc != 0 and any(missing in ln and "not executable" in ln for ln in out),
          "planted: a missing program is reported (exit %d: %s)" % (rc, out))
    rc, out = verify(root, ["tb-planted-typo.service"])
    check(rc != 0 and any("SuccesExitStatus" in ln for ln in out),
          "planted: a misspelt key is reported (exit %d: %s)" % (rc, out))
    for name in ("tb-planted-missing.service", "tb-planted-typo.service"):
        os.unlink(os.path.join(unitdir, name))


def success_statuses(entries):
    codes = set()
    for _, key, value, _ in entries:
        if key == "SuccessExitStatus":
            codes |= {int(t) for t in value.split() if t.isdigit()}
    return codes


def stop_args(prog, root, work, tag):
    """Command line and the stderr line that says the program is running, per program."""
    part = "tb-inst-%d-%s" % (os.getpid(), tag)
    domain = str(10 + os.getpid() % 200)
    if prog == "tb-station":
        return ["--side", "left", "--no-rt", "--domain", domain, "--partition", part,
                "--config", in_root(root, DATADIR + "/stations/station.yaml"),
                "--can", "udpbus:" + part], "running at"
    if prog == "tb-recorder":
        return ["--db", os.path.join(work, part + ".db"), "--domain", domain,
                "--partition", part], "1 s:"
    if prog == "tb-master":
        return ["--scenario", in_root(root, DATADIR + "/scenarios/paper-5.2-load-test.yaml"),
                "--domain", domain, "--partition", part], "tb-master: scenario"
    if prog == "tb-benchsim":
        return ["--bench", in_root(root, DATADIR + "/benches/vehicle.yaml"), "--bus",
                "left=udpbus:%s-l" % part, "--bus", "right=udpbus:%s-r" % part, "--clock",
                "realtime", "--domain", domain, "--partition", part], "real-time clock"
    return None, None


def check_stop(root, work, units):
    """Each unit's program from the DESTDIR, stopped as systemctl stop (SIGTERM) and by
    SIGINT: its exit status must be one that systemd counts as success for the unit."""
    env = dict(os.environ, CYCLONEDDS_URI="file://" + in_root(root, DATADIR + "/cyclonedds/loopback.xml"))
    runs = []
    for unit in units:
        entries = parse_unit(in_root(root, UNITDIR + "/" + unit))
        prog_path = [v for _, k, v, _ in entries if k == "ExecStart"][0].split()[0]
        prog = os.path.basename(prog_path)
        ok = success_statuses(entries) | {0}
        for sig in (signal.SIGTERM, signal.SIGINT):
            args, ready = stop_args(prog, root, work, "%s-%d" % (prog, sig))
            if not check(args is not None, "%s: a stop check for %s (add one to stop_args)" % (unit, prog)):
                continue
            if not check(os.access(in_root(root, prog_path), os.X_OK),
                         "%s: %s can be run for the stop check" % (unit, prog_path)):
                continue
            log = open(os.path.join(work, "%s-%d.log" % (prog, sig)), "w+")
            p = subprocess.Popen([in_root(root, prog_path)] + args, stdout=log,
                                 stderr=subprocess.STDOUT, env=env)
            runs.append((unit, prog, sig, ok, ready, p, log))
    for unit, prog, sig, ok, ready, p, log in runs:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and p.poll() is None:
            log.seek(0)
            if ready in log.read():
                break
            time.sleep(0.05)
        p.send_signal(sig)
        try:
            rc = p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
            rc = p.wait()
        log.seek(0)
        text = log.read().strip()
        name = signal.Signals(sig).name
        check(rc in ok, "%s: %s stopped by %s exits %s, which SuccessExitStatus= counts as "
              "success (%s)%s" % (unit, prog, name, rc, " ".join(map(str, sorted(ok))),
                                  "" if rc in ok else "\n" + text))


def main():
    if shutil.which("systemd-analyze") is None:
        skip("no systemd-analyze (Debian: apt-get install systemd)")
    work = tempfile.mkdtemp(prefix="tb-install-", dir="/tmp")
    root = os.path.join(work, "root")
    os.mkdir(root)
    t0 = time.monotonic()
    try:
        print("prefix %s, DESTDIR %s" % (PREFIX, root))
        install(root)
        check_files(root)
        units = sorted(os.listdir(in_root(root, UNITDIR))) if os.path.isdir(in_root(root, UNITDIR)) else []
        check(set(UNITS) <= set(units), "installed units %s include %s" % (units, UNITS))
        check_contents(root, units)
        check_stop(root, work, units)
        check_verify(root, units)  # last: it adds the host's units to the DESTDIR
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("%.1f s" % (time.monotonic() - t0))
    finish()


if __name__ == "__main__":
    main()
