// Reads MCAP files with the MCAP project's own TypeScript reader (@mcap/core) and checks what our writer
// (record/mcap_writer.hpp) promises a reader of the format, so that a file we write is one any MCAP tool reads:
//   - the stream reader (McapStreamReader) reads every record with CRC validation on: chunk CRCs, and the
//     data section CRC of DataEnd, which @mcap/core does not check itself and is recomputed here;
//   - the indexed reader (McapIndexedReader) reads the summary (its CRC checked) and every message through the
//     chunk indexes and message indexes, and finds the same messages as the stream reader;
//   - the summary is true to the data: Statistics (counts per channel, chunk count, time span), each chunk
//     index (offset, sizes, compression, time span of its messages), the summary offsets (each group holds only
//     records of its opcode), the metadata index (every metadata record, by name and offset);
//   - every message's data is JSON (message_encoding "json") valid against its channel's schema (encoding
//     "jsonschema", JSON Schema 2020-12: ajv), and every CRC is present (not 0).
// Usage: node check_mcap.mjs FILE...; prints one line per file, every problem found, and exits 1 if any.
import { open, readFile } from "node:fs/promises";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { crc32 } from "@foxglove/crc";
import * as zstd from "@foxglove/wasm-zstd";
import Ajv2020Module from "ajv/dist/2020.js";

const Ajv2020 = Ajv2020Module.default ?? Ajv2020Module;
const kMagicSize = 8;
const kOpcodes = { Header: 0x01, Footer: 0x02, DataEnd: 0x0f };
// Annotations our schemas carry to rebuild the C struct (tools/record/README.md): known keywords, not typos.
const kOurKeywords = ["x-version", "x-size", "x-layout-hash", "x-ctype", "x-offset"];
const kMaxErrorsPerCheck = 5;

class Problems {
  constructor(file) {
    this.file = file;
    this.list = [];
    this.counts = new Map();
  }
  // Records a problem; at most kMaxErrorsPerCheck of one kind are kept (the count says how many there were).
  add(kind, text) {
    const n = (this.counts.get(kind) ?? 0) + 1;
    this.counts.set(kind, n);
    if (n <= kMaxErrorsPerCheck) this.list.push(`${kind}: ${text}`);
  }
  summary() {
    const lines = [...this.list];
    for (const [kind, n] of this.counts)
      if (n > kMaxErrorsPerCheck) lines.push(`${kind}: ${n - kMaxErrorsPerCheck} more`);
    return lines;
  }
}

const decompressHandlers = {
  zstd: (data, size) => zstd.decompress(data, Number(size)),
};

// Top-level records (opcode, offset, content length) from the leading magic to the trailing one: where
// DataEnd is, for the data section CRC, and where each summary record starts.
function topLevelRecords(buf, problems) {
  const out = [];
  const view = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
  let at = kMagicSize;
  while (at + 9 <= buf.byteLength - kMagicSize) {
    const opcode = view.getUint8(at);
    const length = view.getBigUint64(at + 1, true);
    const end = at + 9 + Number(length);
    if (end > buf.byteLength - kMagicSize) {
      problems.add("structure", `record 0x${opcode.toString(16)} at byte ${at} runs past the end of the file`);
      break;
    }
    out.push({ opcode, offset: at, length: Number(length), end });
    at = end;
    if (opcode === kOpcodes.Footer) break;
  }
  if (at !== buf.byteLength - kMagicSize)
    problems.add("structure", `the records end at byte ${at}, the trailing magic is at ${buf.byteLength - kMagicSize}`);
  return out;
}

// Everything the stream reader returns, in file order, split into the data and the summary section.
function streamRead(buf, problems) {
  const reader = new McapStreamReader({ includeChunks: true, validateCrcs: true, decompressHandlers });
  reader.append(buf);
  const s = {
    header: undefined, schemas: new Map(), channels: new Map(), messages: [], chunks: [], metadata: [],
    dataEnd: undefined, footer: undefined, statistics: undefined, chunkIndexes: [], metadataIndexes: [],
    summaryOffsets: [], summaryChannels: new Map(), summarySchemas: new Map(), attachments: 0, messageIndexes: 0,
  };
  try {
    for (let r; (r = reader.nextRecord()); ) {
      const inSummary = s.dataEnd !== undefined;
      switch (r.type) {
        case "Header": s.header = r; break;
        case "Schema": (inSummary ? s.summarySchemas : s.schemas).set(r.id, r); break;
        case "Channel": (inSummary ? s.summaryChannels : s.channels).set(r.id, r); break;
        case "Message":
          s.messages.push({ ...r, chunk: s.chunks.length - 1 });
          break;
        case "Chunk": s.chunks.push(r); break;
        case "MessageIndex": ++s.messageIndexes; break;
        case "Metadata": s.metadata.push(r); break;
        case "Attachment": ++s.attachments; break;
        case "DataEnd": s.dataEnd = r; break;
        case "Statistics": s.statistics = r; break;
        case "ChunkIndex": s.chunkIndexes.push(r); break;
        case "MetadataIndex": s.metadataIndexes.push(r); break;
        case "SummaryOffset": s.summaryOffsets.push(r); break;
        case "Footer": s.footer = r; break;
        default: break;
      }
    }
    if (!reader.done()) problems.add("stream", "the stream reader did not reach the end of the file");
  } catch (e) {
    problems.add("stream", `McapStreamReader: ${e.message}`);
  }
  return s;
}

function checkCrcs(buf, records, s, problems) {
  const dataEnd = records.find((r) => r.opcode === kOpcodes.DataEnd);
  if (!dataEnd || !s.dataEnd) {
    problems.add("crc", "no DataEnd record");
  } else if (s.dataEnd.dataSectionCrc === 0) {
    problems.add("crc", "DataEnd has no data section CRC (0)");
  } else {
    const computed = crc32(buf.subarray(0, dataEnd.offset));
    if (computed !== s.dataEnd.dataSectionCrc)
      problems.add("crc", `data section CRC: stored 0x${s.dataEnd.dataSectionCrc.toString(16)}, ` +
                          `computed 0x${computed.toString(16)} over bytes 0..${dataEnd.offset}`);
  }
  s.chunks.forEach((c, i) => {
    if (c.uncompressedCrc === 0) problems.add("crc", `chunk ${i} has no CRC (0)`);
  });
  if (s.footer && s.footer.summaryStart !== 0n && s.footer.summaryCrc === 0)
    problems.add("crc", "the footer has no summary CRC (0)");
}

// The summary's Statistics, chunk indexes, summary offsets and metadata index against the data section.
function checkSummary(records, s, problems) {
  if (!s.footer || s.footer.summaryStart === 0n) {
    problems.add("summary", "the file has no summary section");
    return;
  }
  const st = s.statistics;
  if (!st) {
    problems.add("summary", "no Statistics record");
  } else {
    const times = s.messages.map((m) => m.logTime);
    const min = times.length ? times.reduce((a, b) => (b < a ? b : a)) : 0n;
    const max = times.length ? times.reduce((a, b) => (b > a ? b : a)) : 0n;
    const expect = (what, got, want) => {
      if (got !== want) problems.add("statistics", `${what}: ${got}, the data section has ${want}`);
    };
    expect("messageCount", st.messageCount, BigInt(s.messages.length));
    expect("schemaCount", st.schemaCount, s.schemas.size);
    expect("channelCount", st.channelCount, s.channels.size);
    expect("chunkCount", st.chunkCount, s.chunks.length);
    expect("metadataCount", st.metadataCount, s.metadata.length);
    expect("attachmentCount", st.attachmentCount, s.attachments);
    expect("messageStartTime", st.messageStartTime, min);
    expect("messageEndTime", st.messageEndTime, max);
    const perChannel = new Map();
    for (const m of s.messages) perChannel.set(m.channelId, (perChannel.get(m.channelId) ?? 0n) + 1n);
    for (const [id, n] of perChannel)
      expect(`channelMessageCounts[${id}]`, st.channelMessageCounts.get(id) ?? 0n, n);
    for (const [id, n] of st.channelMessageCounts)
      if (!perChannel.has(id) && n !== 0n) expect(`channelMessageCounts[${id}]`, n, 0n);
  }
  // Every schema and channel of the data section is repeated in the summary, identically.
  for (const [id, c] of s.channels) {
    const sc = s.summaryChannels.get(id);
    if (!sc || sc.topic !== c.topic || sc.schemaId !== c.schemaId || sc.messageEncoding !== c.messageEncoding)
      problems.add("summary", `channel ${id} (${c.topic}) is not in the summary as in the data section`);
  }
  for (const [id, sch] of s.schemas) {
    const ss = s.summarySchemas.get(id);
    if (!ss || ss.name !== sch.name || Buffer.compare(Buffer.from(ss.data), Buffer.from(sch.data)) !== 0)
      problems.add("summary", `schema ${id} (${sch.name}) is not in the summary as in the data section`);
  }
  // Chunk indexes: one per chunk, in file order, each describing its chunk.
  const chunkOffsets = records.filter((r) => r.opcode === 0x06).map((r) => BigInt(r.offset));
  if (s.chunkIndexes.length !== s.chunks.length)
    problems.add("chunk index", `${s.chunkIndexes.length} chunk indexes for ${s.chunks.length} chunks`);
  s.chunkIndexes.forEach((ci, i) => {
    const c = s.chunks[i];
    if (!c) return;
    if (ci.chunkStartOffset !== chunkOffsets[i])
      problems.add("chunk index", `chunk ${i}: chunkStartOffset ${ci.chunkStartOffset}, the chunk is at ${chunkOffsets[i]}`);
    if (ci.compression !== c.compression || ci.uncompressedSize !== c.uncompressedSize ||
        ci.compressedSize !== BigInt(c.records.byteLength))
      problems.add("chunk index", `chunk ${i}: compression or sizes differ from the chunk's`);
    const mine = s.messages.filter((m) => m.chunk === i).map((m) => m.logTime);
    const lo = mine.length ? mine.reduce((a, b) => (b < a ? b : a)) : 0n;
    const hi = mine.length ? mine.reduce((a, b) => (b > a ? b : a)) : 0n;
    if (ci.messageStartTime !== lo || ci.messageEndTime !== hi || c.messageStartTime !== lo || c.messageEndTime !== hi)
      problems.add("chunk index", `chunk ${i}: time span ${ci.messageStartTime}..${ci.messageEndTime} ` +
                                  `(chunk record ${c.messageStartTime}..${c.messageEndTime}), its messages span ${lo}..${hi}`);
    const channels = new Set(s.messages.filter((m) => m.chunk === i).map((m) => m.channelId));
    for (const id of channels)
      if (!ci.messageIndexOffsets.has(id)) problems.add("chunk index", `chunk ${i}: no message index for channel ${id}`);
  });
  // Summary offsets: each group spans records of its opcode only, inside the summary section.
  const summaryStart = Number(s.footer.summaryStart);
  for (const so of s.summaryOffsets) {
    const start = Number(so.groupStart), end = start + Number(so.groupLength);
    const group = records.filter((r) => r.offset >= start && r.offset < end);
    if (start < summaryStart || group.length === 0 || group[group.length - 1].end !== end ||
        group.some((r) => r.opcode !== so.groupOpcode))
      problems.add("summary offset", `group of opcode 0x${so.groupOpcode.toString(16)} at ${start}+${so.groupLength} ` +
                                     `does not hold exactly records of that opcode`);
  }
  // The metadata index: one per metadata record, pointing at it.
  const metadataOffsets = records.filter((r) => r.opcode === 0x0c);
  if (s.metadataIndexes.length !== s.metadata.length)
    problems.add("metadata index", `${s.metadataIndexes.length} metadata indexes for ${s.metadata.length} metadata records`);
  s.metadataIndexes.forEach((mi, i) => {
    const r = metadataOffsets[i];
    if (!r || BigInt(r.offset) !== mi.offset || BigInt(r.length + 9) !== mi.length || s.metadata[i]?.name !== mi.name)
      problems.add("metadata index", `index ${i} (${mi.name}) does not point at metadata record ${i}`);
  });
}

// The indexed reader over the file: summary CRC, every message through the chunk and message indexes, the
// metadata through the metadata index; the same messages as the stream reader.
async function indexedRead(path, s, problems) {
  const handle = await open(path, "r");
  try {
    const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle), decompressHandlers });
    const indexed = [];
    for await (const m of reader.readMessages({ validateCrcs: true })) indexed.push(m);
    const key = (m) => `${m.channelId}/${m.sequence}/${m.logTime}/${m.publishTime}/${Buffer.from(m.data).toString("base64")}`;
    const a = s.messages.map(key).sort(), b = indexed.map(key).sort();
    if (a.length !== b.length) {
      problems.add("indexed", `the indexed reader read ${b.length} messages, the stream reader ${a.length}`);
    } else {
      const i = a.findIndex((k, j) => k !== b[j]);
      if (i >= 0) problems.add("indexed", "the indexed reader's messages differ from the stream reader's");
    }
    for (let i = 1; i < indexed.length; ++i)
      if (indexed[i].logTime < indexed[i - 1].logTime) {
        problems.add("indexed", `messages out of log-time order at ${i}`);
        break;
      }
    let metadata = 0;
    for await (const md of reader.readMetadata()) {
      const mine = s.metadata[metadata++];
      if (!mine || mine.name !== md.name || JSON.stringify([...mine.metadata]) !== JSON.stringify([...md.metadata]))
        problems.add("indexed", `metadata ${metadata - 1} (${md.name}) differs from the stream reader's`);
    }
    if (metadata !== s.metadata.length)
      problems.add("indexed", `the indexed reader read ${metadata} metadata records, the stream reader ${s.metadata.length}`);
    return indexed.length;
  } catch (e) {
    problems.add("indexed", `McapIndexedReader: ${e.message}`);
    return 0;
  } finally {
    await handle.close();
  }
}

// Every message's JSON against its channel's JSON Schema.
function checkMessages(s, problems) {
  const ajv = new Ajv2020({ allErrors: false, allowUnionTypes: true, strict: true });
  ajv.addVocabulary(kOurKeywords);
  const validators = new Map();
  for (const [id, sch] of s.schemas) {
    if (sch.encoding !== "jsonschema") {
      problems.add("schema", `schema ${id} (${sch.name}) has encoding "${sch.encoding}", not jsonschema`);
      continue;
    }
    try {
      validators.set(id, ajv.compile(JSON.parse(new TextDecoder("utf-8", { fatal: true }).decode(sch.data))));
    } catch (e) {
      problems.add("schema", `schema ${id} (${sch.name}) is not a valid JSON Schema: ${e.message}`);
    }
  }
  for (const [id, c] of s.channels) {
    if (c.messageEncoding !== "json") problems.add("schema", `channel ${id} (${c.topic}): encoding "${c.messageEncoding}"`);
    if (!s.schemas.has(c.schemaId)) problems.add("schema", `channel ${id} (${c.topic}): no schema ${c.schemaId}`);
  }
  const text = new TextDecoder("utf-8", { fatal: true });
  let valid = 0;
  for (const m of s.messages) {
    const c = s.channels.get(m.channelId);
    const validate = c && validators.get(c.schemaId);
    if (!validate) continue;
    let value;
    try {
      value = JSON.parse(text.decode(m.data));
    } catch (e) {
      problems.add("json", `${c.topic} seq ${m.sequence}: not UTF-8 JSON: ${e.message}`);
      continue;
    }
    if (validate(value)) {
      ++valid;
    } else {
      const e = validate.errors[0];
      problems.add("json schema", `${c.topic} seq ${m.sequence}: ${e.instancePath || "/"} ${e.message}`);
    }
  }
  return valid;
}

async function checkFile(path) {
  const problems = new Problems(path);
  const buf = await readFile(path);
  const records = topLevelRecords(buf, problems);
  const s = streamRead(buf, problems);
  checkCrcs(buf, records, s, problems);
  checkSummary(records, s, problems);
  const indexed = await indexedRead(path, s, problems);
  const valid = checkMessages(s, problems);
  const lines = problems.summary();
  const what = `${s.messages.length} messages on ${s.channels.size} channels, ${s.chunks.length} chunks, ` +
               `${s.metadata.length} metadata records; indexed reader ${indexed} messages; ${valid} valid JSON`;
  if (lines.length === 0) {
    console.log(`OK ${path}: ${what}`);
    return true;
  }
  console.log(`FAILED ${path}: ${what}`);
  for (const l of lines) console.log(`  ${l}`);
  return false;
}

async function main() {
  const files = process.argv.slice(2);
  if (files.length === 0) {
    console.error("usage: node check_mcap.mjs FILE...");
    process.exit(2);
  }
  await zstd.isLoaded;
  let ok = true;
  for (const f of files) ok = (await checkFile(f)) && ok;
  process.exit(ok ? 0 : 1);
}

await main();
