#!/usr/bin/env node
// Compares what mcap_summary.mjs (@mcap/core) found in a file with what mcap_fixture_writer
// wrote into it: header, metadata, attachments, every channel's schema and message count, all
// decoded, in order, per-key counts and sequence gaps, and the first messages field by field
// (strings, lengths and numbers exact: a double survives CDR and JSON unchanged).
//
// usage: check_mcap.mjs <expected.json> <summary.json>
// exit 0 pass, 1 fail, 2 usage.
import fs from "node:fs";
import { Verdict } from "./jsonl.mjs";

const [expectedFile, summaryFile] = process.argv.slice(2);
if (!expectedFile || !summaryFile) {
  process.stderr.write("usage: check_mcap.mjs <expected.json> <summary.json>\n");
  process.exit(2);
}
const want = JSON.parse(fs.readFileSync(expectedFile, "utf8"));
const got = JSON.parse(fs.readFileSync(summaryFile, "utf8"));
const v = new Verdict("check_mcap");

/// Differences between a decoded value and the written one ("" when equal).
function diff(a, b, path) {
  if (typeof b === "number") {
    // mcap_summary prints integers beyond 2^53 as strings; JSON.parse rounds ours to a double.
    if (typeof a === "string" && /^-?[0-9]+$/.test(a)) a = Number(a);
    if (typeof a !== "number") return `${path}: ${JSON.stringify(a)} is not a number`;
    return a === b ? "" : `${path}: ${a} vs ${b}`;  // doubles round-trip JSON exactly
  }
  if (Array.isArray(b)) {
    if (!Array.isArray(a) || a.length !== b.length) return `${path}: length ${a?.length} vs ${b.length}`;
    for (let i = 0; i < b.length; ++i) {
      const d = diff(a[i], b[i], `${path}[${i}]`);
      if (d) return d;
    }
    return "";
  }
  if (b && typeof b === "object") {
    if (!a || typeof a !== "object") return `${path}: not an object`;
    const ka = Object.keys(a).sort().join(","), kb = Object.keys(b).sort().join(",");
    if (ka !== kb) return `${path}: fields {${ka}} vs {${kb}}`;
    for (const k of Object.keys(b)) {
      const d = diff(a[k], b[k], `${path}.${k}`);
      if (d) return d;
    }
    return "";
  }
  return a === b ? "" : `${path}: ${JSON.stringify(a)} vs ${JSON.stringify(b)}`;
}

for (const k of ["profile", "library", "complete"]) v.check(got[k] === want[k], `${k}: ${got[k]} vs ${want[k]}`);
v.check(got.reader === (want.complete ? "indexed" : "stream"), `reader ${got.reader}`);
v.check(!diff(got.metadata, want.metadata, "metadata"), diff(got.metadata, want.metadata, "metadata"));
v.check(!diff(got.attachments, want.attachments, "attachments"), diff(got.attachments, want.attachments, "attachments"));
v.check(got.errors.length === 0, `decode errors: ${got.errors.join("; ")}`);
v.check(diff(Object.keys(got.channels).sort(), Object.keys(want.channels).sort(), "topics") === "",
        `topics ${Object.keys(got.channels)} vs ${Object.keys(want.channels)}`);

let messages = 0;
for (const [topic, w] of Object.entries(want.channels)) {
  const g = got.channels[topic];
  if (!v.check(g, `${topic}: missing`)) continue;
  messages += g.messages;
  v.check(g.schema === w.schema, `${topic}: schema ${g.schema} vs ${w.schema}`);
  v.check(g.messages === w.messages, `${topic}: ${g.messages} messages, ${w.messages} written`);
  v.check(g.decoded === g.messages, `${topic}: ${g.decoded} of ${g.messages} decoded`);
  v.check(g.log_time_ordered, `${topic}: log times out of order`);
  v.check(g.sequence_increasing, `${topic}: MCAP sequence not increasing`);
  const d = diff(
    Object.fromEntries(Object.entries(g.per_key).map(([k, e]) => [k, { ...e, duplicates: undefined }])),
    Object.fromEntries(Object.entries(w.per_key).map(([k, e]) => [k, { ...e, duplicates: undefined }])), `${topic}.per_key`);
  v.check(!d, d);
  for (const [k, e] of Object.entries(g.per_key)) v.check(!e.duplicates, `${topic} ${k}: ${e.duplicates} duplicates`);
  const s = diff(g.samples ?? [], want.samples?.[topic] ?? [], `${topic}.samples`);
  v.check(!s, s);
}
v.finish(`${Object.keys(got.channels).length} channels, ${messages} messages, reader ${got.reader}`);
