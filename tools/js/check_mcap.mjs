// Reads a results directory's run.mcap with the MCAP project's TypeScript readers and
// checks it against the directory's trajectory.csv (docs/how-to/foxglove.md):
//
//   node tools/js/check_mcap.mjs RESULTS_DIR
//
// - the indexed reader opens it from its summary: chunk indexes, statistics, the
//   channels /scene, /reference, /tf, /robot_<i>/control (i = 1..n), their schemas
//   (foxglove.SceneUpdate, foxglove.FrameTransform, cefc.RobotControl; encoding
//   jsonschema) and message encoding json;
// - the stream reader reads every record in file order with its CRCs checked;
// - every foxglove.* message validates against Foxglove's published JSON schema
//   (@foxglove/schemas), every message parses;
// - message counts: /tf one per row of trajectory.csv, /scene and each control channel
//   one per recorded step, /reference one; the statistics record agrees;
// - log times: each message's is its step's t in ns (robot 0's row's), publish time =
//   log time, and they
//   never decrease (in file order and in the indexed reader's order);
// - the first step's /tf translations and /robot_i/control errors are trajectory.csv's
//   first rows exactly.
// Prints one line per check; exit 0 when all pass, 1 otherwise.
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import * as foxglove from "@foxglove/schemas/jsonschema.js";
import Ajv from "ajv";

const dir = process.argv[2];
if (!dir) {
  console.error("usage: node check_mcap.mjs RESULTS_DIR");
  process.exit(2);
}
let failed = 0;
const check = (ok, what) => {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failed += 1;
};

// trajectory.csv: t, robot, x, y, theta, vx, vy, ex, ey, Ex, Ey, q, V
const lines = readFileSync(join(dir, "trajectory.csv"), "utf8").trim().split("\n");
const rows = lines.slice(1).map((l) => l.split(",").map(Number));
const n = Math.max(...rows.map((r) => r[1]));
const steps = rows.length / (n + 1);
check(Number.isInteger(steps) && steps > 0, `trajectory.csv: ${rows.length} rows, n = ${n}, ${steps} steps`);
const ns = (t) => BigInt(Math.round(t * 1e9));

const bytes = new Uint8Array(readFileSync(join(dir, "run.mcap")));
const decompressHandlers = await loadDecompressHandlers();
const readable = {
  size: async () => BigInt(bytes.length),
  read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
};
const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
check(reader.chunkIndexes.length > 0, `indexed: ${reader.chunkIndexes.length} chunk indexes`);
check(reader.statistics !== undefined, "a statistics record");
const topics = [...reader.channelsById.values()].map((c) => c.topic).sort();
const want = ["/reference", "/scene", "/tf"];
for (let i = 1; i <= n; ++i) want.push(`/robot_${i}/control`);
check(JSON.stringify(topics) === JSON.stringify(want.sort()), `channels ${topics.join(" ")}`);
const schemaOf = {};
for (const c of reader.channelsById.values()) {
  const s = reader.schemasById.get(c.schemaId);
  schemaOf[c.topic] = s;
  const expected = c.topic === "/tf" ? "foxglove.FrameTransform"
    : c.topic.endsWith("/control") ? "cefc.RobotControl" : "foxglove.SceneUpdate";
  check(s && s.name === expected && s.encoding === "jsonschema" && c.messageEncoding === "json",
    `${c.topic}: schema ${s && s.name} (${s && s.encoding}), messages ${c.messageEncoding}`);
}

// Foxglove's published schemas: every foxglove.* message must validate.
const ajv = new Ajv({ strict: false, allErrors: false });
const validators = {};
for (const [name, schema] of Object.entries(foxglove)) {
  if (schema && typeof schema === "object" && typeof schema.title === "string") validators[schema.title] = ajv.compile(schema);
}
check(validators["foxglove.SceneUpdate"] && validators["foxglove.FrameTransform"], "@foxglove/schemas loaded");

const counts = {};
let lastLog = -1n, ordered = true, publishSame = true, invalid = 0, onGrid = true;
const firstTf = [], firstControl = {};
let msgIndex = 0;
const tfTimes = [];
for await (const m of reader.readMessages()) {
  const topic = reader.channelsById.get(m.channelId).topic;
  counts[topic] = (counts[topic] || 0) + 1;
  if (m.logTime < lastLog) ordered = false;
  lastLog = m.logTime;
  if (m.publishTime !== m.logTime) publishSame = false;
  const msg = JSON.parse(new TextDecoder().decode(m.data));
  const v = validators[schemaOf[topic].name];
  if (v && !v(msg)) {
    if (invalid++ < 3) console.log(`     ${topic}: ${ajv.errorsText(v.errors)}`);
  }
  if (topic === "/tf") {
    tfTimes.push(m.logTime);
    if (firstTf.length <= n) firstTf.push(msg);
  }
  if (topic.endsWith("/control") && !(topic in firstControl)) firstControl[topic] = msg;
  ++msgIndex;
}
check(ordered, "log times never decrease (indexed reader)");
check(publishSame, "publish time = log time");
check(invalid === 0, `every foxglove.* message validates against @foxglove/schemas (${invalid} do not)`);
check(counts["/tf"] === rows.length, `/tf: ${counts["/tf"]} messages, ${rows.length} rows`);
check(counts["/scene"] === steps, `/scene: ${counts["/scene"]} messages, ${steps} steps`);
check(counts["/reference"] === 1, `/reference: ${counts["/reference"]} message`);
for (let i = 1; i <= n; ++i) {
  const t = `/robot_${i}/control`;
  check(counts[t] === steps, `${t}: ${counts[t]} messages, ${steps} steps`);
}
// A step's messages share robot 0's t (realtime rows carry each robot's own clock).
for (let k = 0; k < rows.length; ++k) if (tfTimes[k] !== ns(rows[k - (k % (n + 1))][0])) onGrid = false;
check(onGrid, "each /tf message's log time is its step's t (robot 0's row) in ns");
const stats = reader.statistics;
let statsOk = stats && stats.messageCount === BigInt(msgIndex);
for (const [id, c] of reader.channelsById) statsOk = statsOk && stats.channelMessageCounts.get(id) === BigInt(counts[c.topic] || 0);
check(statsOk, `statistics: ${stats && stats.messageCount} messages, per channel counts agree`);
let firstOk = firstTf.length === n + 1;
for (let i = 0; i <= n && firstOk; ++i) {
  const r = rows[i], tf = firstTf.find((f) => f.child_frame_id === `robot_${r[1]}`);
  firstOk = tf && tf.parent_frame_id === "world" && tf.translation.x === r[2] && tf.translation.y === r[3];
}
check(firstOk, "the first /tf translations are trajectory.csv's first positions");
let ctlOk = true;
for (let i = 1; i <= n; ++i) {
  const c = firstControl[`/robot_${i}/control`], r = rows[i];
  ctlOk = ctlOk && c && c.e.x === r[7] && c.e.y === r[8] && c.q === r[11] && c.V === r[12] && c.command.x === r[5];
}
check(ctlOk, "the first control messages carry trajectory.csv's e, q, V and command");

// The stream reader: every record in file order, CRCs checked.
const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(bytes);
let rec, streamed = 0, dataEnd = false, footer = false, streamOrdered = true, last = -1n;
try {
  while ((rec = stream.nextRecord())) {
    if (rec.type === "Message") {
      ++streamed;
      if (rec.logTime < last) streamOrdered = false;
      last = rec.logTime;
    }
    if (rec.type === "DataEnd") dataEnd = rec.dataSectionCrc !== 0;
    if (rec.type === "Footer") footer = true;
  }
  check(stream.done(), "stream reader reached the end");
} catch (e) {
  check(false, `stream reader: ${e.message}`);
}
check(streamed === msgIndex && streamOrdered, `stream reader: ${streamed} messages in non-decreasing log time`);
check(dataEnd && footer, "a data section CRC and a footer");
console.log(failed ? `${failed} check(s) failed` : `run.mcap OK: ${msgIndex} messages, ${reader.chunkIndexes.length} chunks`);
process.exit(failed ? 1 : 0);
