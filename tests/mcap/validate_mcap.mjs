// Reads ratsim's MCAP files with the reference TypeScript reader (@mcap/core): once through the
// summary (McapIndexedReader, seeking from the footer) and once front to back (McapStreamReader),
// and checks them against the folder's own files:
//   node validate_mcap.mjs --run RUN_DIR ...      run.mcap of `ratsim run --mcap`
//   node validate_mcap.mjs --export DIR ...       data.mcap of `ratsim export --format mcap`
//   node validate_mcap.mjs --self-test RUN_DIR    broken copies of RUN_DIR's run.mcap must fail
// Exits 1 naming the file and the first problem.
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { decompress } from "fzstd";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";

const decompressHandlers = { zstd: (buffer) => decompress(buffer) };

function fail(msg) {
  throw new Error(msg);
}

// CRC-32 (IEEE, zlib's), for the data section CRC the readers do not check.
const crcTable = Array.from({ length: 256 }, (_, n) => {
  let c = n;
  for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  return c >>> 0;
});
function crc32(bytes) {
  let c = 0xffffffff;
  for (let i = 0; i < bytes.length; i++) c = crcTable[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

const MAGIC = Buffer.from([0x89, 0x4d, 0x43, 0x41, 0x50, 0x30, 0x0d, 0x0a]);

// Magic at both ends; Data End just before the summary, with the CRC of every byte before it.
function checkBytes(buf) {
  if (buf.length < 2 * MAGIC.length + 29) fail(`${buf.length} bytes: too short for an MCAP file`);
  if (!buf.subarray(0, 8).equals(MAGIC)) fail("does not start with the MCAP magic");
  if (!buf.subarray(buf.length - 8).equals(MAGIC)) fail("does not end with the MCAP magic");
  const footer = buf.length - 8 - 29;
  if (buf[footer] !== 0x02) fail("no Footer record before the trailing magic");
  const summaryStart = Number(buf.readBigUInt64LE(footer + 9));
  const dataEnd = summaryStart - 13;
  if (summaryStart === 0 || buf[dataEnd] !== 0x0f) fail("the footer's summary_start does not follow a Data End record");
  const want = buf.readUInt32LE(dataEnd + 9);
  const got = crc32(buf.subarray(0, dataEnd));
  if (want !== got) fail(`data section CRC ${got} but Data End says ${want}`);
}

async function readIndexed(buf) {
  const readable = {
    size: async () => BigInt(buf.length),
    read: async (offset, size) => buf.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  if (reader.chunkIndexes.length === 0) fail("indexed: no Chunk Index records in the summary");
  if (!reader.statistics) fail("indexed: no Statistics record");
  const messages = [];
  for await (const m of reader.readMessages()) messages.push(m);
  return { channels: reader.channelsById, schemas: reader.schemasById, stats: reader.statistics, messages,
           chunkIndexes: reader.chunkIndexes };
}

// Streaming, in 64 KB pieces as from a socket; every CRC checked; must reach the final magic.
function readStream(buf) {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  const channels = new Map(), schemas = new Map(), messages = [];
  let dataEnd = false;
  for (let at = 0; at < buf.length; at += 65536) {
    reader.append(buf.subarray(at, Math.min(buf.length, at + 65536)));
    for (let r; (r = reader.nextRecord()); ) {
      if (r.type === "DataEnd") dataEnd = true;
      if (dataEnd) continue;  // the summary repeats schemas and channels
      if (r.type === "Schema") schemas.set(r.id, r);
      if (r.type === "Channel") channels.set(r.id, r);
      if (r.type === "Message") messages.push(r);
    }
  }
  if (!reader.done()) fail("streaming: the file ends before its footer and magic");
  if (!dataEnd) fail("streaming: no Data End record");
  return { channels, schemas, messages };
}

// Per topic: count and log times non-decreasing in the order read; both readers agree.
function perTopic(read, what) {
  const out = new Map();
  for (const m of read.messages) {
    const ch = read.channels.get(m.channelId) ?? fail(`${what}: message on unknown channel ${m.channelId}`);
    const t = out.get(ch.topic) ?? { count: 0, last: -1n, channel: ch, messages: [] };
    if (m.logTime < t.last) fail(`${what}: ${ch.topic}: log time ${m.logTime} after ${t.last}`);
    t.last = m.logTime;
    t.count++;
    t.messages.push(m);
    out.set(ch.topic, t);
  }
  return out;
}

function csv(file) {
  const lines = fs.readFileSync(file, "utf8").trim().split("\n");
  const head = lines[0].split(",");
  return lines.slice(1).map((l) => Object.fromEntries(l.split(",").map((v, i) => [head[i], v])));
}

const decoder = new TextDecoder();
function parseJson(m, topic) {
  try {
    return JSON.parse(decoder.decode(m.data));
  } catch (e) {
    fail(`${topic}: message ${m.sequence} is not JSON: ${e.message}`);
  }
}

// PNG: the signature and IHDR's size; JPEG: SOI and the first SOF's size.
function imageSize(bytes, format, topic) {
  if (format === "png") {
    const sig = [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a];
    if (!sig.every((b, i) => bytes[i] === b)) fail(`${topic}: data is not a PNG`);
    return [bytes.readUInt32BE(16), bytes.readUInt32BE(20)];
  }
  if (format !== "jpeg") fail(`${topic}: format '${format}' is neither png nor jpeg`);
  if (bytes[0] !== 0xff || bytes[1] !== 0xd8 || bytes[2] !== 0xff) fail(`${topic}: data is not a JPEG`);
  for (let at = 2; at + 9 < bytes.length; ) {
    if (bytes[at] !== 0xff) fail(`${topic}: JPEG marker expected at byte ${at}`);
    const marker = bytes[at + 1];
    if (marker >= 0xc0 && marker <= 0xc3) return [bytes.readUInt16BE(at + 7), bytes.readUInt16BE(at + 5)];
    at += 2 + bytes.readUInt16BE(at + 2);
  }
  fail(`${topic}: JPEG without a frame header`);
}

// The camera's size over the channel's metadata "step" (a run sends half resolution).
function scaled(cameras, cam, channel, topic, round) {
  const size = cameras[cam] ?? fail(`${topic}: camera ${cam} not in the folder's files`);
  const step = Number(channel.metadata.get("step") ?? "1");
  if (!(step >= 1)) fail(`${topic}: channel metadata step '${channel.metadata.get("step")}'`);
  return size.map((v) => round(v / step));
}

function checkMessages(topics, cameras) {
  for (const [topic, t] of topics) {
    const schema = t.channel.schemaName ?? t.schema;
    for (const m of t.messages) {
      const j = parseJson(m, topic);
      if (topic.endsWith("/image")) {
        const cam = topic.split("/")[1];
        const [w, h] = imageSize(Buffer.from(j.data, "base64"), j.format, topic);
        const want = scaled(cameras, cam, t.channel, topic, Math.round);
        if (w !== want[0] || h !== want[1]) fail(`${topic}: image ${w}x${h}, the camera gives ${want[0]}x${want[1]}`);
      } else if (topic.endsWith("/depth")) {
        const bytes = Buffer.from(j.data, "base64");
        const want = scaled(cameras, topic.split("/")[1], t.channel, topic, Math.ceil);
        if (j.width !== want[0] || j.height !== want[1]) fail(`${topic}: depth ${j.width}x${j.height}, want ${want}`);
        if (j.encoding !== "16UC1" || bytes.length !== j.step * j.height || j.step !== 2 * j.width) {
          fail(`${topic}: depth ${j.encoding} ${j.width}x${j.height} step ${j.step} with ${bytes.length} bytes`);
        }
      } else if (topic === "/tf") {
        if (!j.transforms.some((x) => x.parent_frame_id === "world" && x.child_frame_id === "base_link")) {
          fail("/tf: no world -> base_link transform");
        }
      } else if (schema === "foxglove.LaserScan" && j.ranges.length !== j.intensities.length) {
        fail(`${topic}: ${j.ranges.length} ranges but ${j.intensities.length} intensities`);
      } else if (schema === "foxglove.Log" && !(j.level >= 0 && j.level <= 5 && typeof j.message === "string")) {
        fail(`${topic}: log message without a level 0..5 and a text`);
      }
    }
  }
}

function expectCount(topics, topic, want, source) {
  const got = topics.get(topic)?.count ?? 0;
  if (got !== want) fail(`${topic}: ${got} messages, ${source} says ${want}`);
}

// Camera sizes from the effective scenario (run) or the README's camera table (export).
function cameraSizes(dir, kind) {
  const out = {};
  if (kind === "run") {
    const yaml = fs.readFileSync(path.join(dir, "scenario.yaml"), "utf8");
    for (const m of yaml.matchAll(/- name: "?([\w-]+)"?\s+width_px: (\d+)\s+height_px: (\d+)/g)) out[m[1]] = [+m[2], +m[3]];
  } else {
    const readme = fs.readFileSync(path.join(dir, "README.md"), "utf8");
    for (const m of readme.matchAll(/^\| ([\w-]+) \| \w+ \| (\d+)x(\d+) \|/gm)) out[m[1]] = [+m[2], +m[3]];
  }
  return out;
}

function checkRun(dir, topics) {
  const summary = JSON.parse(fs.readFileSync(path.join(dir, "summary.json"), "utf8"));
  const frames = csv(path.join(dir, "frames.csv"));
  const n = summary.frames_simulated;
  for (const t of ["/tf", "/truth/pose"]) expectCount(topics, t, n, "summary.json's frames_simulated");
  for (const t of ["/ratslam/decision", "/ratslam/pose"]) expectCount(topics, t, frames.length, "frames.csv");
  // Camera frames lost: those not taken and those taken without the image (fusion).
  const lost = summary.frames_dropped + frames.filter((r) => r.camera_fault === "dropped").length;
  expectCount(topics, `/${summary.camera}/image`, n - lost, "summary.json (frames less those dropped)");
  topics.get("/ratslam/decision").messages.forEach((m, i) => {
    const d = JSON.parse(decoder.decode(m.data));
    const row = frames[i];
    if (d.frame !== +row.frame || (row.template_id !== undefined && d.template_id !== +row.template_id)) {
      fail(`/ratslam/decision ${i}: frame ${d.frame} template ${d.template_id}, frames.csv: ${row.frame} ${row.template_id}`);
    }
  });
  const mapFile = path.join(dir, "experience_map.json");
  if (fs.existsSync(mapFile)) {
    const map = JSON.parse(fs.readFileSync(mapFile, "utf8"));
    const updates = topics.get("/ratslam/experience_map") ?? fail("/ratslam/experience_map: no messages");
    const last = JSON.parse(decoder.decode(updates.messages.at(-1).data));
    const spheres = last.entities.find((e) => e.id === "experiences").spheres.length;
    const points = last.entities.find((e) => e.id === "links").lines.reduce((s, l) => s + l.points.length, 0);
    if (spheres !== map.experiences.length || points !== 2 * map.links.length) {
      fail(`/ratslam/experience_map: last update has ${spheres} experiences and ${points / 2} links, ` +
           `experience_map.json ${map.experiences.length} and ${map.links.length}`);
    }
  }
}

function checkExport(dir, topics) {
  const timeline = csv(path.join(dir, "timeline.csv"));
  for (const t of ["/tf", "/truth/pose"]) expectCount(topics, t, timeline.length, "timeline.csv");
  for (const key of Object.keys(timeline[0] ?? {}).filter((k) => k.endsWith("_image"))) {
    const cam = key.slice(0, -"_image".length);
    expectCount(topics, `/${cam}/image`, timeline.filter((r) => r[key] !== "").length, `timeline.csv's ${key}`);
    const faults = timeline.filter((r) => r[`${cam}_fault`] !== "none").length;
    const logged = (topics.get("/events")?.messages ?? []).filter((m) =>
      parseJson(m, "/events").message.startsWith(`${cam}: frame fault`)).length;
    if (logged !== faults) fail(`/events: ${logged} frame faults of ${cam}, timeline.csv has ${faults}`);
  }
  for (const sensor of ["laser", "sonar"]) {
    if (!fs.existsSync(path.join(dir, `${sensor}.csv`))) continue;
    const scans = timeline.filter((r) => !(r.silent_sensors ?? "").split(";").includes(sensor)).length;
    expectCount(topics, `/${sensor}`, scans, `timeline.csv (frames with a ${sensor} scan)`);
  }
  const imu = path.join(dir, "imu.csv");
  if (fs.existsSync(imu)) expectCount(topics, "/imu", csv(imu).length, "imu.csv");
  expectCount(topics, "/odometry", timeline.filter((r) => r.odometry_translation_m !== "").length, "timeline.csv");
}

const WANTED = {
  run: ["/tf", "/truth/pose", "/events", "/ratslam/decision", "/ratslam/pose", "/ratslam/experience_map"],
  export: ["/tf", "/truth/pose", "/events"],
};

// byteChecks false: the readers alone (the self-test shows they refuse broken files too).
async function validate(file, dir, kind, byteChecks = true) {
  const buf = fs.readFileSync(file);
  if (byteChecks) checkBytes(buf);
  const indexed = await readIndexed(buf);
  const stream = readStream(buf);
  const a = perTopic(indexed, "indexed"), b = perTopic(stream, "streaming");
  const total = indexed.messages.length;
  if (BigInt(total) !== indexed.stats.messageCount) fail(`Statistics says ${indexed.stats.messageCount} messages, ${total} read`);
  if (stream.messages.length !== total) fail(`streaming read ${stream.messages.length} messages, indexed ${total}`);
  for (const [topic, t] of a) {
    if (b.get(topic)?.count !== t.count) fail(`${topic}: ${t.count} messages indexed, ${b.get(topic)?.count} streaming`);
    const schema = indexed.schemas.get(t.channel.schemaId) ?? fail(`${topic}: schema ${t.channel.schemaId} not in the summary`);
    if (schema.encoding !== "jsonschema" || t.channel.messageEncoding !== "json") fail(`${topic}: not json / jsonschema`);
    JSON.parse(decoder.decode(schema.data));
    t.schema = schema.name;
  }
  for (const topic of WANTED[kind]) if (!a.has(topic)) fail(`no channel ${topic}`);
  checkMessages(a, cameraSizes(dir, kind));
  (kind === "run" ? checkRun : checkExport)(dir, a);
  const counts = [...a].map(([topic, t]) => `${topic} ${t.count}`).join(", ");
  console.log(`${file}: ok, ${total} messages in ${indexed.chunkIndexes.length} chunks (${counts})`);
}

// Broken copies of a good file: each must be refused, or the checks prove nothing.
async function selfTest(dir) {
  const good = fs.readFileSync(path.join(dir, "run.mcap"));
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "ratsim-mcap-"));
  const footer = good.length - 8 - 29;
  const summaryStart = Number(good.readBigUInt64LE(footer + 9));
  const flip = (at) => { const b = Buffer.from(good); b[at] ^= 0x5a; return b; };
  // [bytes, refused by the readers alone too]: the readers do not check the data section CRC.
  const cases = {
    truncated: [good.subarray(0, good.length - 100), true],
    "cut in half": [good.subarray(0, good.length >> 1), true],
    "chunk byte flipped": [flip(200), true],
    "summary byte flipped": [flip(summaryStart + 20), true],
    "data byte flipped before Data End": [flip(summaryStart - 20), false],
  };
  let missed = 0;
  for (const [name, [bytes, readers]] of Object.entries(cases)) {
    const copy = path.join(tmp, "run.mcap");
    fs.writeFileSync(copy, bytes);
    for (const f of ["summary.json", "frames.csv", "scenario.yaml", "experience_map.json"]) {
      if (fs.existsSync(path.join(dir, f))) fs.copyFileSync(path.join(dir, f), path.join(tmp, f));
    }
    for (const byteChecks of readers ? [true, false] : [true]) {
      const how = byteChecks ? "" : ", readers alone";
      try {
        await validate(copy, tmp, "run", byteChecks);
        console.error(`self-test: ${name}${how}: accepted, the checks missed it`);
        missed++;
      } catch (e) {
        console.log(`self-test: ${name}${how}: refused (${e.message.split("\n")[0]})`);
      }
    }
  }
  // A good file against a folder that disagrees: one frame fewer in frames.csv.
  fs.writeFileSync(path.join(tmp, "run.mcap"), good);
  const rows = fs.readFileSync(path.join(dir, "frames.csv"), "utf8").trim().split("\n");
  fs.writeFileSync(path.join(tmp, "frames.csv"), rows.slice(0, -1).join("\n") + "\n");
  try {
    await validate(path.join(tmp, "run.mcap"), tmp, "run");
    console.error("self-test: frames.csv one row short: accepted, the checks missed it");
    missed++;
  } catch (e) {
    console.log(`self-test: frames.csv one row short: refused (${e.message})`);
  }
  fs.rmSync(tmp, { recursive: true, force: true });
  if (missed) fail(`self-test: ${missed} broken copies passed`);
}

async function main(args) {
  if (args.length < 2) fail("usage: validate_mcap.mjs (--run RUN_DIR | --export DIR | --self-test RUN_DIR) ...");
  let kind = null, failures = 0;
  for (const a of args) {
    if (a.startsWith("--")) {
      kind = a.slice(2);
      if (!["run", "export", "self-test"].includes(kind)) fail(`unknown option ${a}`);
      continue;
    }
    try {
      if (kind === "self-test") await selfTest(a);
      else await validate(path.join(a, kind === "run" ? "run.mcap" : "data.mcap"), a, kind);
    } catch (e) {
      console.error(`${a}: ${e.message}`);
      if (process.env.RATSIM_MCAP_DEBUG) console.error(e.stack);
      failures++;
    }
  }
  process.exit(failures ? 1 : 0);
}

main(process.argv.slice(2)).catch((e) => {
  console.error(e.message);
  process.exit(1);
});
