#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# An MCAP reader written from the MCAP specification alone (foxglove/mcap website/docs/spec,
# major version 0), independent of the C writer, that checks a file of tb-recorder export
# against the SQLite database it came from: magic, every record's framing, chunk CRCs and
# zstd decompression (the zstd command), message indexes, data-end and summary CRCs, the
# summary (schemas, channels, statistics, chunk index, summary offsets) against the data,
# message counts per channel against the tables' row counts, and the values and times of
# samples, status, alarms and run control against their rows.
# Usage: mcap_check.py FILE.mcap RUN.db RUN_ID
import json
import sqlite3
import struct
import subprocess
import sys
import zlib

MAGIC = b"\x89MCAP0\r\n"
OP = dict(HEADER=1, FOOTER=2, SCHEMA=3, CHANNEL=4, MESSAGE=5, CHUNK=6, MESSAGE_INDEX=7,
          CHUNK_INDEX=8, ATTACHMENT=9, ATTACHMENT_INDEX=10, STATISTICS=11, METADATA=12,
          METADATA_INDEX=13, SUMMARY_OFFSET=14, DATA_END=15)
NAME = {v: k for k, v in OP.items()}

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)
    return cond


class Reader:
    """Little-endian fields of one record's content."""

    def __init__(self, data, pos=0, end=None):
        self.d, self.p, self.end = data, pos, len(data) if end is None else end

    def take(self, n):
        if self.p + n > self.end:
            raise ValueError(f"field runs past its record ({self.p}+{n} > {self.end})")
        b = self.d[self.p:self.p + n]
        self.p += n
        return b

    def u8(self): return self.take(1)[0]
    def u16(self): return struct.unpack("<H", self.take(2))[0]
    def u32(self): return struct.unpack("<I", self.take(4))[0]
    def u64(self): return struct.unpack("<Q", self.take(8))[0]
    def string(self): return self.take(self.u32()).decode("utf-8")
    def bytes32(self): return self.take(self.u32())
    def bytes64(self): return self.take(self.u64())

    def map_ss(self):
        r = Reader(self.d, self.p, self.p + 4 + struct.unpack("<I", self.d[self.p:self.p + 4])[0])
        r.u32()
        out = {}
        while r.p < r.end:
            k = r.string()
            out[k] = r.string()
        self.p = r.end
        return out

    def map_u16_u64(self):
        n = self.u32()
        r = Reader(self.d, self.p, self.p + n)
        out = {}
        while r.p < r.end:
            k = r.u16()
            out[k] = r.u64()
        self.p = r.end
        return out


def records(data, start, end):
    """(opcode, content start, content end, record start) of the records in data[start:end]."""
    p = start
    while p < end:
        if p + 9 > end:
            raise ValueError(f"record header past the end at {p}")
        op = data[p]
        n = struct.unpack("<Q", data[p + 1:p + 9])[0]
        if p + 9 + n > end:
            raise ValueError(f"record {NAME.get(op, op)} at {p} runs past its section")
        yield op, p + 9, p + 9 + n, p
        p += 9 + n


def parse_schema(r):
    return dict(id=r.u16(), name=r.string(), encoding=r.string(), data=r.bytes32())


def parse_channel(r):
    return dict(id=r.u16(), schema_id=r.u16(), topic=r.string(), encoding=r.string(),
                metadata=r.map_ss())


def parse_message(r):
    return dict(channel=r.u16(), sequence=r.u32(), log_time=r.u64(), publish_time=r.u64(),
                data=r.take(r.end - r.p))


def unzstd(blob):
    out = subprocess.run(["zstd", "-d", "-q", "-c"], input=blob, stdout=subprocess.PIPE,
                         check=True)
    return out.stdout


def main():
    path, db_path, run_id = sys.argv[1:4]
    data = open(path, "rb").read()
    check(data[:8] == MAGIC, "leading magic")
    check(data[-8:] == MAGIC, "trailing magic")

    # The footer: the last record before the trailing magic (opcode, length 20, 20 bytes).
    foot = len(data) - 8 - 29
    check(data[foot] == OP["FOOTER"] and struct.unpack("<Q", data[foot + 1:foot + 9])[0] == 20,
          "footer record before the trailing magic")
    summary_start, offsets_start, summary_crc = struct.unpack("<QQI", data[foot + 9:foot + 29])
    check(summary_start > 0 and offsets_start > summary_start, "footer offsets")
    check(summary_crc == zlib.crc32(data[summary_start:foot + 1 + 8 + 16]),
          "summary CRC (summary start .. summary_offset_start of the footer)")

    # ---- the data section, front to back ----
    schemas, channels, messages, chunks, meta = {}, {}, [], [], {}
    header = None
    data_end_at = None
    pending_index = None  # (chunk's record start, its decompressed records, its messages)
    for op, s, e, at in records(data, 8, summary_start):
        r = Reader(data, s, e)
        if header is None:
            check(op == OP["HEADER"], "the first record is the header")
            header = dict(profile=r.string(), library=r.string())
            continue
        if op == OP["SCHEMA"]:
            sc = parse_schema(r)
            schemas[sc["id"]] = sc
        elif op == OP["CHANNEL"]:
            ch = parse_channel(r)
            check(ch["schema_id"] in schemas, f"channel {ch['topic']}: schema defined before it")
            channels[ch["id"]] = ch
        elif op == OP["METADATA"]:
            name = r.string()
            meta[name] = (r.map_ss(), at, e - at)
        elif op == OP["CHUNK"]:
            start_t, end_t, usize, ucrc = r.u64(), r.u64(), r.u64(), r.u32()
            comp = r.string()
            blob = r.bytes64()
            check(comp == "zstd", f"chunk at {at}: compression {comp!r}")
            raw = unzstd(blob)
            check(len(raw) == usize, f"chunk at {at}: uncompressed size")
            check(ucrc == zlib.crc32(raw), f"chunk at {at}: uncompressed CRC")
            in_chunk = []
            for op2, s2, e2, at2 in records(raw, 0, len(raw)):
                check(op2 == OP["MESSAGE"], f"chunk at {at}: record {NAME.get(op2, op2)}")
                msg = parse_message(Reader(raw, s2, e2))
                msg["offset"] = at2
                check(msg["channel"] in channels, "message on a channel defined before it")
                in_chunk.append(msg)
            times = [m["log_time"] for m in in_chunk]
            check(start_t == min(times) and end_t == max(times), f"chunk at {at}: time span")
            chunks.append(dict(offset=at, length=e - at, start=start_t, end=end_t,
                               compressed=len(blob), uncompressed=usize, indexes={},
                               channels={m["channel"] for m in in_chunk}))
            messages += in_chunk
            pending_index = (raw, in_chunk)
        elif op == OP["MESSAGE_INDEX"]:
            check(pending_index is not None, "message index after a chunk")
            raw, in_chunk = pending_index
            ch = r.u16()
            n = r.u32()
            pairs = [struct.unpack("<QQ", r.take(16)) for _ in range(n // 16)]
            want = [(m["log_time"], m["offset"]) for m in in_chunk if m["channel"] == ch]
            check(sorted(pairs) == sorted(want), f"message index of channel {ch}")
            chunks[-1]["indexes"][ch] = at
        elif op == OP["DATA_END"]:
            crc = r.u32()
            check(crc == zlib.crc32(data[:at]), "data-end CRC of every byte before it")
            data_end_at = at
        else:
            check(False, f"unexpected record {NAME.get(op, op)} in the data section")
    check(data_end_at is not None, "a data-end record closes the data section")
    # Exactly one message index after each chunk for every channel with messages in it.
    for c in chunks:
        check(set(c["indexes"]) == c["channels"], f"chunk at {c['offset']}: message indexes")

    # ---- the summary, grouped by opcode, and the summary offsets ----
    groups, stats, chunk_index, meta_index = {}, None, [], {}
    sum_schemas, sum_channels = {}, {}
    last_op = None
    for op, s, e, at in records(data, summary_start, offsets_start):
        r = Reader(data, s, e)
        if op != last_op:
            check(op not in groups, f"summary records of {NAME.get(op, op)} are grouped")
            groups[op] = [at, 0]
            last_op = op
        groups[op][1] = e - groups[op][0]
        if op == OP["SCHEMA"]:
            sc = parse_schema(r)
            sum_schemas[sc["id"]] = sc
        elif op == OP["CHANNEL"]:
            ch = parse_channel(r)
            sum_channels[ch["id"]] = ch
        elif op == OP["STATISTICS"]:
            stats = dict(message_count=r.u64(), schema_count=r.u16(), channel_count=r.u32(),
                         attachment_count=r.u32(), metadata_count=r.u32(), chunk_count=r.u32(),
                         start=r.u64(), end=r.u64(), counts=r.map_u16_u64())
        elif op == OP["CHUNK_INDEX"]:
            chunk_index.append(dict(start=r.u64(), end=r.u64(), offset=r.u64(), length=r.u64(),
                                    indexes=r.map_u16_u64(), index_length=r.u64(),
                                    compression=r.string(), compressed=r.u64(),
                                    uncompressed=r.u64()))
        elif op == OP["METADATA_INDEX"]:
            off, length, name = r.u64(), r.u64(), r.string()
            meta_index[name] = (off, length)
        else:
            check(False, f"unexpected record {NAME.get(op, op)} in the summary")
    offsets = {}
    for op, s, e, at in records(data, offsets_start, foot):
        check(op == OP["SUMMARY_OFFSET"], "only summary offsets after the summary")
        r = Reader(data, s, e)
        g, start, length = r.u8(), r.u64(), r.u64()
        offsets[g] = [start, length]
    check(offsets == groups, f"summary offsets {offsets} match the groups {groups}")
    check(sum_schemas == schemas, "summary schemas = data schemas")
    check(sum_channels == channels, "summary channels = data channels")
    check(stats is not None, "a statistics record")
    counts = {}
    for m in messages:
        counts[m["channel"]] = counts.get(m["channel"], 0) + 1
    check(stats["message_count"] == len(messages), "statistics: message count")
    check(stats["counts"] == {c: counts.get(c, 0) for c in channels},
          "statistics: per-channel counts")
    check(stats["chunk_count"] == len(chunks) and stats["channel_count"] == len(channels)
          and stats["schema_count"] == len(schemas), "statistics: chunk, channel, schema counts")
    check(stats["start"] == min(m["log_time"] for m in messages)
          and stats["end"] == max(m["log_time"] for m in messages), "statistics: time span")
    check(len(chunk_index) == len(chunks), "one chunk index per chunk")
    for ci, c in zip(chunk_index, chunks):
        check((ci["offset"], ci["length"], ci["start"], ci["end"], ci["compressed"],
               ci["uncompressed"], ci["compression"]) ==
              (c["offset"], c["length"], c["start"], c["end"], c["compressed"],
               c["uncompressed"], "zstd"), f"chunk index of the chunk at {c['offset']}")
        check(ci["indexes"] == c["indexes"], f"chunk at {c['offset']}: message index offsets")
        check(ci["index_length"] > 0, "message index length")
    check(set(meta_index) == set(meta) and all(meta_index[k] == meta[k][1:] for k in meta),
          "metadata index")

    # ---- against the database ----
    db = sqlite3.connect(f"file:{db_path}?mode=ro", uri=True)
    q = lambda sql, *a: db.execute(sql, a).fetchall()
    topic = {ch["topic"]: cid for cid, ch in channels.items()}
    for cid, ch in channels.items():
        check(ch["encoding"] == "json" and schemas[ch["schema_id"]]["encoding"] == "jsonschema",
              f"{ch['topic']}: json with a jsonschema")
    want_counts = {
        "/left/samples": q("SELECT count(*) FROM samples WHERE run_id=? AND side=0", run_id),
        "/right/samples": q("SELECT count(*) FROM samples WHERE run_id=? AND side=1", run_id),
        "/left/status": q("SELECT count(*) FROM status WHERE run_id=? AND side=0", run_id),
        "/right/status": q("SELECT count(*) FROM status WHERE run_id=? AND side=1", run_id),
        "/alarms": q("SELECT count(*) FROM alarms WHERE run_id=?", run_id),
        "/run_control": q("SELECT count(*) FROM run_control WHERE run_id=?", run_id),
        "/gaps": q("SELECT count(*) FROM gaps WHERE run_id=?", run_id),
    }
    if q("SELECT 1 FROM sqlite_master WHERE name = 'simulator_truth'"):
        # Truth has no run id: the rows received while the run's samples were stamped.
        want_counts["/simulator_truth"] = q(
            "SELECT count(*) FROM simulator_truth WHERE rx_realtime_ns BETWEEN"
            " (SELECT min(t_real_ns) FROM samples WHERE run_id=?1) AND"
            " (SELECT max(t_real_ns) FROM samples WHERE run_id=?1)", run_id)
    for t, rows in want_counts.items():
        want = rows[0][0]
        got = counts.get(topic.get(t), 0)
        check(t in topic and got == want, f"{t}: {got} messages, {want} rows in the database")
        print(f"{t}: {got} messages = {want} rows")

    run_meta = meta["trackbench_run"][0]
    origin = int(run_meta["log_time_origin_ns"])
    rate = {0: float(run_meta["control_rate_hz_left"]), 1: float(run_meta["control_rate_hz_right"])}
    check(run_meta["run_id"] == run_id, "metadata: run id")
    started = q("SELECT started_realtime_ns FROM runs WHERE run_id=?", run_id)
    check(started and origin == started[0][0], "log-time origin = the run's START")
    by_topic = {}
    for m in messages:
        by_topic.setdefault(channels[m["channel"]]["topic"], []).append(m)
    # Every message is JSON whose keys the channel's JSON Schema lists.
    for cid, ch in channels.items():
        props = json.loads(schemas[ch["schema_id"]]["data"])["properties"]
        for m in by_topic.get(ch["topic"], []):
            obj = json.loads(m["data"])
            if not check(set(obj) <= set(props), f"{ch['topic']}: keys outside the schema"):
                break

    cols = [d[1] for d in q("PRAGMA table_info(samples)")]
    for side, t in ((0, "/left/samples"), (1, "/right/samples")):
        msgs = {json.loads(m["data"])["seq"]: m for m in by_topic[t]}
        n = len(msgs)
        for seq in sorted({0, 1, n // 3, n // 2, n - 1}):
            row = q("SELECT * FROM samples WHERE run_id=? AND side=? AND seq=?", run_id, side, seq)[0]
            m = msgs[seq]
            obj = json.loads(m["data"])
            for c, v in zip(cols, row):
                check(obj[c] == v, f"{t} seq {seq}: {c} {obj[c]!r} != {v!r}")
            check(m["log_time"] == origin + round(seq * 1e9 / rate[side]),
                  f"{t} seq {seq}: log_time {m['log_time']} is not station time")
            check(m["publish_time"] == row[cols.index("t_real_ns")],
                  f"{t} seq {seq}: publish_time is the wall clock")
            check(m["sequence"] == seq, f"{t} seq {seq}: MCAP sequence")
            check(obj["side_name"] == ("left", "right")[side], f"{t}: side name")
        print(f"{t}: samples 0, 1, n/3, n/2, n-1 equal their rows, log_time = START + seq/rate")

    # Status: its wall-clock receipt mapped to the station time of that side's last sample
    # stamped at or before it.
    for side, t in ((0, "/left/status"), (1, "/right/status")):
        for m in by_topic.get(t, [])[:5]:
            obj = json.loads(m["data"])
            last = q("SELECT max(seq) FROM samples WHERE run_id=? AND side=? AND t_real_ns <= ?",
                     run_id, side, obj["rx_realtime_ns"])[0][0] or 0
            check(m["log_time"] == origin + round(last * 1e9 / rate[side]),
                  f"{t}: log_time of rx {obj['rx_realtime_ns']}")
            check(obj["state_name"] == "running" and obj["side_name"] == ("left", "right")[side],
                  f"{t}: names")
    for m in by_topic.get("/alarms", []):
        obj = json.loads(m["data"])
        row = q("SELECT code, severity, text FROM alarms WHERE run_id=? AND t_real_ns=? AND side=?",
                run_id, obj["t_real_ns"], obj["side"])
        check(row and (obj["code"], obj["severity"], obj["text"]) == row[0], "alarm values")
        name = q("SELECT name FROM enum_alarm_code WHERE value = ?", obj["code"])
        check(name and obj["code_name"] == name[0][0], "alarm code name")
    truth = by_topic.get("/simulator_truth", [])
    if truth:
        tcols = [d[1] for d in q("PRAGMA table_info(simulator_truth)")]
        # Its time axis: steps + the offset, the smallest (seq of the last sample stamped at
        # or before the receipt) - steps over the run's rows.
        side = 0 if want_counts["/left/samples"][0][0] else 1
        offsets = [
            (q("SELECT max(seq) FROM samples WHERE run_id=? AND side=? AND t_real_ns <= ?",
               run_id, side, rx)[0][0] or 0) - steps
            for rx, steps in q("SELECT rx_realtime_ns, steps FROM simulator_truth WHERE"
                               " rx_realtime_ns BETWEEN (SELECT min(t_real_ns) FROM samples"
                               " WHERE run_id=?1) AND (SELECT max(t_real_ns) FROM samples"
                               " WHERE run_id=?1)", run_id)]
        check(int(run_meta["simulator_step_offset"]) == min(offsets),
              f"step offset {run_meta['simulator_step_offset']} != {min(offsets)}")
        for m in (truth[0], truth[len(truth) // 2], truth[-1]):
            obj = json.loads(m["data"])
            row = q("SELECT * FROM simulator_truth WHERE rx_realtime_ns = ? AND steps = ?",
                    obj["rx_realtime_ns"], obj["steps"])
            check(len(row) == 1 and all(obj[c] == v for c, v in zip(tcols, row[0])),
                  f"/simulator_truth at rx {obj['rx_realtime_ns']}: values equal the row")
            check(m["log_time"] == origin + round((obj["steps"] + min(offsets)) * 1e9 / rate[side]),
                  f"/simulator_truth step {obj['steps']}: log_time")
        print(f"/simulator_truth: first, middle, last equal their rows; step offset {min(offsets)}")
    cmds = [json.loads(m["data"])["command_name"] for m in by_topic.get("/run_control", [])]
    want = [r[0] for r in q("SELECT c.name FROM run_control r JOIN enum_run_command c ON"
                            " c.value = r.command WHERE run_id = ? ORDER BY rx_realtime_ns", run_id)]
    check(cmds == want, f"run control commands {cmds}, the database's {want}")
    times = [m["log_time"] for m in messages]
    check(times == sorted(times), "messages in log_time order")

    print(f"{path}: {len(data)} bytes, {len(chunks)} chunks, {len(messages)} messages,"
          f" {len(channels)} channels, {len(schemas)} schemas, library {header['library']!r}")
    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    print("MCAP file valid and equal to the database")
    return 0


if __name__ == "__main__":
    sys.exit(main())
