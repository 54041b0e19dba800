#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# Compares candump -L's log of vcan0 with what the master and the device say they sent.
"""usage: compare-candump.py OUTDIR [--node N] [--min-cycles N] [--min-span-s S] [--json]
                           [--no-candump]
       compare-candump.py --self-test

Reads OUTDIR/candump.log (candump -L), OUTDIR/master-sent.log and OUTDIR/device-sent.log
(one ID#DATA line per frame, in send order), the received logs and OUTDIR/master.json. Frames are attributed to their sender by
COB-ID: master NMT 0x000, SYNC 0x080, RPDO1 0x200+N; device TPDO1 0x180+N. Fails (exit 1)
on any difference per sender: missing, extra, reordered or changed frames, or a frame on
the bus that neither side sent; also when fewer than --min-cycles SYNCs were sent or the
SYNCs span less than --min-span-s seconds on candump's clock. Also checks that each
side received exactly what the other sent, that every SYNC got its TPDO1, and that
the master's tb_can statistics count exactly the bus bits of candump's frames. --no-candump: there is no logger (the udpbus run); only the sides' logs are checked
against each other. Exit 2 for bad usage or unreadable files."""
import json
import os
import re
import sys

LINE = re.compile(r"^\((\d+)\.(\d{6})\) (\S+) ([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#(R|[0-9A-Fa-f]*)$")


def parse_candump(text, where):
    frames = []
    for no, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        m = LINE.match(line.strip())
        if not m:
            raise ValueError(f"{where}:{no}: not a candump -L line: {line!r}")
        t = int(m.group(1)) + int(m.group(2)) * 1e-6
        frames.append((t, norm(m.group(4) + "#" + m.group(5))))
    return frames


def norm(s):
    ident, _, data = s.strip().partition("#")
    return ident.upper() + "#" + data.upper()


def parse_log(text, where):
    out = []
    for no, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        if "#" not in line:
            raise ValueError(f"{where}:{no}: not an ID#DATA line: {line!r}")
        out.append(norm(line))
    return out


def owner(frame, node):
    ident = int(frame.split("#")[0], 16)
    if ident in (0x000, 0x080, 0x200 + node):
        return "master"
    if ident == 0x180 + node:
        return "device"
    return None


def first_difference(want, got):
    """Describe the first difference between two frame sequences, or None."""
    for i, (w, g) in enumerate(zip(want, got)):
        if w != g:
            later_w = w in got[i + 1:]  # the sent frame comes later on the bus
            later_g = g in want[i + 1:]  # the bus frame was sent later
            kind = ("reordered" if later_w and later_g else "missing" if later_g
                    else "extra" if later_w else "changed")
            return f"frame {i + 1}: sent {w}, bus has {g} ({kind})"
    if len(got) < len(want):
        return f"{len(want) - len(got)} frame(s) missing on the bus from frame {len(got) + 1}: {want[len(got)]}"
    if len(got) > len(want):
        return f"{len(got) - len(want)} extra frame(s) on the bus from frame {len(want) + 1}: {got[len(want)]}"
    return None


def frame_bits(frame):
    """Worst-case bits on the wire, as tb_can_frame_bits (Davis et al. 2007, eq. 1)."""
    ident, _, data = frame.partition("#")
    n = 0 if data == "R" else len(data) // 2
    g = 54 if len(ident) == 8 else 34
    return 8 * n + g + 13 + (g + 8 * n - 1) // 4


def compare(bus, master_sent, device_sent, node, min_cycles=0, min_span_s=0.0,
            master_recv=None, device_recv=None, master_bus_bits=None):
    errors = []
    # The master sees every frame on this bus (its own and the device's): its bus-load
    # statistics must count exactly the bits of what candump logged (without a logger:
    # of what both sides sent).
    if bus is None:
        bits = sum(frame_bits(f) for f in master_sent + device_sent)
    else:
        bits = sum(frame_bits(f) for _, f in bus)
    if master_bus_bits is not None and master_bus_bits != bits:
        errors.append(f"master's tb_can stats count {master_bus_bits} bus bits, "
                      f"the frames make {bits}")
    per = {"master": [], "device": []}
    sync_t = []
    for t, f in bus or []:
        who = owner(f, node)
        if who is None:
            errors.append(f"bus frame {f} was sent by neither side")
            continue
        per[who].append(f)
        if f == "080#":
            sync_t.append(t)
    for who, sent in (("master", master_sent), ("device", device_sent)):
        if bus is None:
            break
        d = first_difference(sent, per[who])
        if d:
            errors.append(f"{who}: {d}")
    # What each side received must be what the other sent (vcan loses nothing).
    if master_recv is not None:
        d = first_difference(device_sent, master_recv)
        if d:
            errors.append(f"master received vs device sent: {d}")
    if device_recv is not None:
        d = first_difference(master_sent, device_recv)
        if d:
            errors.append(f"device received vs master sent: {d}")
    cycles = master_sent.count("080#")
    # The device answers every SYNC with one TPDO1 that carries its SYNC count 0, 1, ...
    tpdo = f"{0x180 + node:03X}#"
    answers = [f for f in device_sent if f.startswith(tpdo)]
    if len(answers) != cycles:
        errors.append(f"device sent {len(answers)} TPDO1 for {cycles} SYNCs")
    for k, f in enumerate(answers):
        data = f.split("#")[1]
        if len(data) != 16 or int.from_bytes(bytes.fromhex(data[:8]), "little") != k:
            errors.append(f"device TPDO1 {k + 1} ({f}) does not carry SYNC count {k}")
            break
    span = sync_t[-1] - sync_t[0] if len(sync_t) > 1 else 0.0
    if cycles < min_cycles:
        errors.append(f"only {cycles} SYNCs sent, below --min-cycles {min_cycles}")
    if bus is not None and span < min_span_s:
        errors.append(f"SYNCs span {span:.3f} s on the bus, below --min-span-s {min_span_s}")
    summary = {"bus_frames": len(bus) if bus is not None else None, "bus_bits": bits, "master_sent": len(master_sent),
               "device_sent": len(device_sent), "syncs": cycles, "span_s": round(span, 6),
               "rate_hz": round((len(sync_t) - 1) / span, 1) if span > 0 else 0.0,
               "errors": errors}
    return summary


def self_test():
    """The comparison must catch each kind of difference (it is a test that can fail)."""
    n = 5
    m = ["080#", "205#0000000000000F00", "080#", "205#0100000007000F00", "000#0205"]
    d = ["185#0000000000000000", "185#0100000000000000"]
    order = [m[0], m[1], d[0], m[2], m[3], d[1], m[4]]
    bus = [(1.0 + 0.001 * i, f) for i, f in enumerate(order)]
    ok = compare(bus, m, d, n, master_recv=d, device_recv=m)
    assert ok["errors"] == [], ok
    cases = {
        "missing": bus[:2] + bus[3:],
        "extra": bus + [(2.0, "185#00")],
        "foreign": bus + [(2.0, "123#00")],
        "reordered": [bus[0], bus[3], bus[2], bus[1]] + bus[4:],
        "payload": bus[:1] + [(bus[1][0], "205#0000000000000F01")] + bus[2:],
    }
    for name, b in cases.items():
        r = compare(b, m, d, n)
        assert r["errors"], f"self-test: '{name}' not detected"
    r = compare(bus, m, d, n, min_cycles=3)
    assert r["errors"], "self-test: min-cycles not enforced"
    r = compare(bus, m, d, n, min_span_s=1.0)
    assert r["errors"], "self-test: min-span not enforced"
    assert frame_bits("080#") == 55 and frame_bits("205#0000000000000F00") == 135
    assert frame_bits("000#0205") == 75 and frame_bits("1ABCDEF0#0011223344556677") == 160
    r = compare(bus, m, d, n, master_bus_bits=sum(frame_bits(f) for f in order) + 1)
    assert r["errors"], "self-test: wrong bus bits not detected"
    r = compare(None, m, d, n, master_recv=d, device_recv=m,
                master_bus_bits=sum(frame_bits(f) for f in order))
    assert r["errors"] == [], r
    r = compare(None, m, d, n, master_recv=d[:1], device_recv=m)
    assert r["errors"], "self-test: loss without a logger not detected"
    r = compare(bus[:-2] + bus[-1:], m, d[:1], n)
    assert r["errors"], "self-test: a SYNC without its TPDO1 not detected"
    r = compare(bus, m, d, n, master_recv=d[:1])
    assert r["errors"], "self-test: master receive loss not detected"
    print("compare-candump.py: self-test passed (10 kinds of difference detected)")
    return 0


def main(argv):
    if "--help" in argv or "-h" in argv:
        print(__doc__)
        return 0
    if argv[1:2] == ["--self-test"]:
        return self_test()
    args = argv[1:]
    opts = {"--node": "5", "--min-cycles": "0", "--min-span-s": "0"}
    as_json = False
    no_candump = False
    pos = []
    i = 0
    while i < len(args):
        a = args[i]
        if a in opts and i + 1 < len(args):
            opts[a] = args[i + 1]
            i += 2
        elif a == "--json":
            as_json = True
            i += 1
        elif a == "--no-candump":
            no_candump = True
            i += 1
        elif a.startswith("-"):
            print(f"compare-candump.py: unknown option {a!r} (see --help)", file=sys.stderr)
            return 2
        else:
            pos.append(a)
            i += 1
    if len(pos) != 1:
        print("compare-candump.py: expected one OUTDIR (see --help)", file=sys.stderr)
        return 2
    try:
        node = int(opts["--node"])
        min_cycles = int(opts["--min-cycles"])
        min_span = float(opts["--min-span-s"])
        if not 1 <= node <= 127:
            raise ValueError(f"--node: {node} is not in 1..127")
        d = pos[0]

        def read(name):
            with open(os.path.join(d, name)) as f:
                return f.read()
        bus = None
        if not no_candump:
            bus = parse_candump(read("candump.log"), os.path.join(d, "candump.log"))
        ms = parse_log(read("master-sent.log"), "master-sent.log")
        ds = parse_log(read("device-sent.log"), "device-sent.log")
        mr = parse_log(read("master-received.log"), "master-received.log")
        dr = parse_log(read("device-received.log"), "device-received.log")
        mj = {}
        if os.path.exists(os.path.join(d, "master.json")):
            mj = json.loads(read("master.json"))
        master_bits = mj.get("bus_bits")
    except (OSError, ValueError) as e:  # json.JSONDecodeError is a ValueError
        print(f"compare-candump.py: {e}", file=sys.stderr)
        return 2
    r = compare(bus, ms, ds, node, min_cycles, min_span, mr, dr, master_bits)
    if as_json:
        print(json.dumps(r))
    else:
        if bus is None:
            print(f"no logger: {r['bus_bits']} bits, master sent {r['master_sent']}, "
                  f"device sent {r['device_sent']}, {r['syncs']} SYNCs")
        else:
            print(f"bus {r['bus_frames']} frames ({r['bus_bits']} bits), master sent "
                  f"{r['master_sent']}, device sent {r['device_sent']}, {r['syncs']} SYNCs "
                  f"over {r['span_s']} s ({r['rate_hz']} Hz)")
        for e in r["errors"]:
            print("DIFFERENCE: " + e)
    return 1 if r["errors"] else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
