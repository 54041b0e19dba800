#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# The Debian package: built from a fresh tree for the prefix /usr with cpack -G DEB, installed
# by dpkg into a fresh root, its conffiles kept across a reinstall and a removal, its units
# verified there by systemd-analyze.
"""Usage: test_package.py SOURCE_DIR PROGRAM...

1. configures SOURCE_DIR into a fresh tree under /tmp for the prefix /usr (Ninja, tests
   off), builds the PROGRAMs (the build's tb_add_program list) and runs cpack -G DEB;
2. the package: one trackbench_*.deb; its conffiles are exactly the files under /etc in it
   (every file an administrator edits is kept by dpkg, nothing else is); its maintainer
   scripts pass sh -n; Depends has the shared libraries' packages (libddsc0debian);
3. dpkg --root=ROOT -i into a fresh root (scripts without chroot, DPKG_ROOT set: they leave
   the host's systemd alone): installed ok, every program, the four units, the Cyclone XML,
   the station file and the security directory (mode 0750) where docs/deployment.md says;
4. an edited conffile survives a reinstall of the package and its removal (dpkg -r), and goes
   with dpkg --purge;
5. systemd-analyze verify --root=ROOT on the installed units (tb-station@left,
   tb-station@right, tb-recorder, tb-master@paper-5.2-load-test, tb-benchsim) reports
   nothing.
Exit 77 (skipped) without dpkg-deb, dpkg-shlibdeps, cpack, ninja or systemd-analyze.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

sys.dont_write_bytecode = True
SRC = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else ""
PROGRAMS = sys.argv[2:]
FAILS = []
UNITS = ["tb-station@left.service", "tb-station@right.service", "tb-recorder.service",
         "tb-master@paper-5.2-load-test.service", "tb-benchsim.service"]
ETC_EXPECTED = ["/etc/default/trackbench", "/etc/trackbench/cyclonedds.xml",
                "/etc/trackbench/station.yaml"]


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        FAILS.append(what)
    return cond


def finish():
    if FAILS:
        print("%d check(s) failed:" % len(FAILS))
        for f in FAILS:
            print("  " + f)
        sys.exit(1)
    print("all package checks passed")
    sys.exit(0)


def run(cmd, what, env=None, cwd=None, timeout=900):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       env=env, cwd=cwd, timeout=timeout)
    if not check(p.returncode == 0, "%s (exit %d)" % (what, p.returncode)):
        print(p.stdout[-3000:])
        finish()
    return p.stdout


def build(work):
    tree = os.path.join(work, "build-deb")
    t0 = time.monotonic()
    run(["cmake", "-S", SRC, "-B", tree, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=RelWithDebInfo",
         "-DCMAKE_INSTALL_PREFIX=/usr", "-DBUILD_TESTING=OFF"], "configure for the prefix /usr")
    run(["cmake", "--build", tree, "-j2", "--target"] + PROGRAMS,
        "build the %d programs" % len(PROGRAMS))
    out = run(["cpack", "-G", "DEB"], "cpack -G DEB", cwd=tree)
    debs = [f for f in os.listdir(tree) if re.match(r"trackbench_.*\.deb$", f)]
    check(len(debs) == 1, "one package: %s" % debs)
    print("     built and packaged in %.0f s" % (time.monotonic() - t0))
    del out
    return os.path.join(tree, debs[0])


def check_package(deb):
    fields = run(["dpkg-deb", "-f", deb], "dpkg-deb -f")
    check(re.search(r"(?m)^Package: trackbench$", fields) is not None, "Package: trackbench")
    depends = re.search(r"(?m)^Depends: (.*)$", fields)
    check(depends is not None and "libddsc0debian" in depends.group(1) and
          "systemd" in depends.group(1), "Depends: %s" % (depends.group(1) if depends else None))
    listing = run(["dpkg-deb", "-c", deb], "dpkg-deb -c")
    files = set()
    for line in listing.splitlines():
        parts = line.split()
        if parts and parts[0].startswith("-"):
            files.add(parts[-1].lstrip("."))
    etc = sorted(f for f in files if f.startswith("/etc/"))
    ctrl = tempfile.mkdtemp(prefix="tb-deb-ctrl-", dir="/tmp")
    try:
        run(["dpkg-deb", "-e", deb, ctrl], "dpkg-deb -e")
        conffiles = sorted(open(os.path.join(ctrl, "conffiles")).read().split())
        check(conffiles == etc and set(ETC_EXPECTED) <= set(etc),
              "conffiles %s are the package's files under /etc %s" % (conffiles, etc))
        for script in ("postinst", "prerm", "postrm"):
            path = os.path.join(ctrl, script)
            ok = os.access(path, os.X_OK) and subprocess.run(["sh", "-n", path]).returncode == 0
            check(ok, "maintainer script %s: executable, sh -n passes" % script)
    finally:
        shutil.rmtree(ctrl, ignore_errors=True)
    return files


def dpkg(root, *args):
    env = {k: v for k, v in os.environ.items() if not k.startswith("DPKG_")}
    return subprocess.run(["dpkg", "--root=" + root, "--force-script-chrootless",
                           "--force-depends", "--force-not-root"] + list(args),
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                          timeout=120)


def fresh_root(root):
    for d in ("var/lib/dpkg/info", "var/lib/dpkg/updates", "var/lib/dpkg/triggers"):
        os.makedirs(os.path.join(root, d))
    open(os.path.join(root, "var/lib/dpkg/status"), "w").close()
    open(os.path.join(root, "var/lib/dpkg/available"), "w").close()


def in_root(root, path):
    return os.path.join(root, path.lstrip("/"))


def check_install(root, deb, files):
    p = dpkg(root, "-i", deb)
    if not check(p.returncode == 0, "dpkg --root -i (exit %d)" % p.returncode):
        print(p.stdout)
        finish()
    status = dpkg(root, "-s", "trackbench").stdout
    check("Status: install ok installed" in status, "dpkg -s: install ok installed")
    check(all(os.path.exists(in_root(root, f)) for f in files),
          "every file of the package is in the root (%d)" % len(files))
    for prog in PROGRAMS + ["tb-security"]:
        path = in_root(root, "/usr/bin/" + prog)
        check(os.access(path, os.X_OK), "/usr/bin/%s" % prog)
    for unit in ("tb-station@", "tb-recorder", "tb-master@", "tb-benchsim"):
        check(os.path.isfile(in_root(root, "/usr/lib/systemd/system/%s.service" % unit)),
              "/usr/lib/systemd/system/%s.service" % unit)
    sec = in_root(root, "/etc/trackbench/security")
    check(os.path.isdir(sec) and (os.stat(sec).st_mode & 0o777) == 0o750,
          "/etc/trackbench/security, mode 0750 (%s)" %
          (oct(os.stat(sec).st_mode & 0o777) if os.path.isdir(sec) else "missing"))
    # The units name the host's configuration, not the data directory.
    unit = open(in_root(root, "/usr/lib/systemd/system/tb-station@.service")).read()
    check("CYCLONEDDS_URI=file:///etc/trackbench/cyclonedds.xml" in unit and
          "TB_STATION_CONFIG=/etc/trackbench/station.yaml" in unit,
          "tb-station@: Cyclone XML and station file from /etc/trackbench")


def check_conffiles(root, deb):
    station = in_root(root, "/etc/trackbench/station.yaml")
    mark = "\n# edited on this PC (test_package)\n"
    with open(station, "a") as f:
        f.write(mark)
    p = dpkg(root, "-i", deb)
    check(p.returncode == 0 and mark in open(station).read(),
          "an edited /etc/trackbench/station.yaml survives a reinstall (exit %d)" % p.returncode)
    p = dpkg(root, "-r", "trackbench")
    check(p.returncode == 0 and os.path.isfile(station) and mark in open(station).read() and
          not os.path.exists(in_root(root, "/usr/bin/tb-station")),
          "dpkg -r: programs gone, the edited conffile kept (exit %d)" % p.returncode)
    p = dpkg(root, "--purge", "trackbench")
    check(p.returncode == 0 and not os.path.exists(station),
          "dpkg --purge: the conffile gone (exit %d)" % p.returncode)
    p = dpkg(root, "-i", deb)  # back, for systemd-analyze
    check(p.returncode == 0, "installed again (exit %d)" % p.returncode)


def check_verify(root):
    host = next((d for d in ("/usr/lib/systemd/system", "/lib/systemd/system")
                 if os.path.isfile(os.path.join(d, "sysinit.target"))), None)
    if host is None:
        print("(no host systemd units: systemd-analyze verify left out)")
        return
    dest = in_root(root, "/usr/lib/systemd/system")
    subprocess.run(["cp", "-a", "-n", host + "/.", dest], check=True)
    env = {k: v for k, v in os.environ.items() if not k.startswith("SYSTEMD_")}
    env.update(SYSTEMD_LOG_COLOR="0", SYSTEMD_PAGER="")
    p = subprocess.run(["systemd-analyze", "verify", "--root=" + root, "--man=no",
                        "--recursive-errors=no"] + UNITS, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, env=env, timeout=60)
    out = [ln for ln in p.stdout.splitlines() if ln.strip()]
    for line in out:
        print("     systemd-analyze: " + line)
    check(p.returncode == 0 and not out, "systemd-analyze verify --root: nothing reported for %s"
          % " ".join(UNITS))


def main():
    if not SRC or not PROGRAMS:
        print(__doc__)
        sys.exit(2)
    for tool in ("dpkg-deb", "dpkg-shlibdeps", "dpkg", "cpack", "ninja", "systemd-analyze"):
        if shutil.which(tool) is None:
            print("SKIP: no %s" % tool)
            sys.exit(77)
    work = tempfile.mkdtemp(prefix="tb-package-", dir="/tmp")
    t0 = time.monotonic()
    try:
        deb = build(work)
        files = check_package(deb)
        root = os.path.join(work, "root")
        fresh_root(root)
        check_install(root, deb, files)
        check_conffiles(root, deb)
        check_verify(root)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("%.0f s" % (time.monotonic() - t0))
    finish()


if __name__ == "__main__":
    main()
