// SPDX-License-Identifier: Apache-2.0
// The MCAP file of tb-recorder export read by @mcap/core, the MCAP project's own TypeScript
// reader (what Foxglove builds on), with fzstd for the zstd chunks: the stream reader walks
// every record with CRC checks to a complete file, the indexed reader reads the summary and
// every message through the chunk and message indexes. Prints one JSON line: per-topic
// message counts from both readers and the statistics, schema encodings, metadata names.
// Usage: node mcap_core_check.mjs FILE.mcap   (NODE_PATH: where @mcap/core and fzstd are)
import { readFile, open } from "node:fs/promises";
import { createRequire } from "node:module";
import path from "node:path";

const require = createRequire(path.join(process.env.NODE_PATH || process.cwd(), "x.js"));
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const fzstd = require("fzstd");
const decompressHandlers = {
  zstd: (buf, size) => fzstd.decompress(buf, new Uint8Array(Number(size))),
};

const file = process.argv[2];
const out = { stream: {}, indexed: {}, statistics: {}, schemas: {}, metadata: [] };

// 1. Every record front to back, chunk CRCs checked; the file must end complete.
const data = await readFile(file);
const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(data);
const topics = new Map();
let rec;
let records = 0;
while ((rec = stream.nextRecord())) {
  records++;
  if (rec.type === "Channel") topics.set(rec.id, rec.topic);
  if (rec.type === "Message") {
    const t = topics.get(rec.channelId);
    out.stream[t] = (out.stream[t] || 0) + 1;
  }
}
if (!stream.done()) throw new Error("the stream reader did not reach a complete file");
out.records = records;

// 2. The summary and the indexes, as Foxglove opens a file.
const fh = await open(file, "r");
const size = (await fh.stat()).size;
const readable = {
  size: async () => BigInt(size),
  read: async (offset, length) => {
    const buf = Buffer.alloc(Number(length));
    await fh.read(buf, 0, Number(length), Number(offset));
    return new Uint8Array(buf.buffer, buf.byteOffset, buf.length);
  },
};
const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
for (const [id, ch] of reader.channelsById) {
  out.statistics[ch.topic] = Number(reader.statistics.channelMessageCounts.get(id) ?? 0n);
  out.schemas[ch.topic] = `${reader.schemasById.get(ch.schemaId).encoding}/${ch.messageEncoding}`;
}
let last = -1n;
let ordered = true;
for await (const m of reader.readMessages({ validateCrcs: true })) {
  const t = reader.channelsById.get(m.channelId).topic;
  out.indexed[t] = (out.indexed[t] || 0) + 1;
  if (m.logTime < last) ordered = false;
  last = m.logTime;
  JSON.parse(new TextDecoder().decode(m.data)); // every message is JSON
}
out.indexed_in_time_order = ordered;
for await (const md of reader.readMetadata()) out.metadata.push(md.name);
await fh.close();
console.log(JSON.stringify(out));
