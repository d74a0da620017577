#!/usr/bin/env node
// The independent side of the MAVLink interoperability tests (tests/interop): node-mavlink
// (npm, installed by tools/interop/install.sh; found through NODE_PATH) encodes and decodes
// frames for the C++ tests to compare with vtolpilot's codec.
//
//   mavlink_interop.js encode SPEC.json OUT.bin     frames for the messages in SPEC
//   mavlink_interop.js decode IN.bin [--tlog]       one line per frame found in a stream or tlog
//   mavlink_interop.js check-dump IN.tlog DUMP.jsonl
//                                                   `vtolpilot mavlink dump --json` against
//                                                   node-mavlink's decoding of the same tlog
//
// Field values are exchanged as canonical text (tests/link/mavlink_test_support.hpp): integers in
// decimal, a float as 0x + the 8 hex digits of its IEEE-754 bits, arrays joined by ',', char[]
// text as the hex of its bytes. SPEC is [{"id","sys","comp","seq","version":1|2,"signed":bool,
// "fields":{"name":"value"}}], names as in common.xml. decode prints
//   frame id=.. sys=.. comp=.. seq=.. v=.. incompat=.. plen=.. signed=0|1 | name=value ...
//   summary valid=.. crc_errors=.. unknown=..
// Exit status: 0 done (check-dump: no mismatch), 1 a mismatch, 2 bad usage or input.
'use strict';

const fs = require('fs');
const {
  MavLinkPacketSplitter, MavLinkTLogPacketSplitter, MavLinkPacketParser, MavLinkProtocolV1,
  MavLinkProtocolV2, MavLinkPacketSignature, minimal, common,
} = require('node-mavlink');

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const SIGNING_KEY = MavLinkPacketSignature.key('vtolpilot interop');

// process.exit() would drop what is still queued for a pipe (node writes pipes asynchronously,
// and the tests read our output through one): set the exit code and let node end by itself.
function fail(message) {
  process.stderr.write(`mavlink_interop.js: ${message}\n`);
  process.exitCode = 2;
  throw new Error('failed');
}

function baseType(type) {
  return type.replace('[]', '').replace('uint8_t_mavlink_version', 'uint8_t');
}

function floatFromCanon(text) {
  if (!/^0x[0-9a-f]{8}$/.test(text)) fail(`not a canonical float: '${text}'`);
  const b = Buffer.alloc(4);
  b.writeUInt32LE(parseInt(text.slice(2), 16), 0);
  return b.readFloatLE(0);
}

function canonFloat(value) {
  const b = Buffer.alloc(4);
  b.writeFloatLE(value, 0);
  return '0x' + b.readUInt32LE(0).toString(16).padStart(8, '0');
}

function fromCanon(field, text) {
  const type = baseType(field.type);
  if (type === 'char') return Buffer.from(text, 'hex').toString('latin1');
  const one = (t) => {
    if (type === 'float') return floatFromCanon(t);
    if (type === 'int64_t' || type === 'uint64_t') return BigInt(t);
    if (!/^-?[0-9]+$/.test(t)) fail(`not an integer for ${field.source}: '${t}'`);
    return Number(t);
  };
  return field.type.endsWith('[]') ? text.split(',').map(one) : one(text);
}

function toCanon(field, value) {
  const type = baseType(field.type);
  if (type === 'char') return Buffer.from(value, 'latin1').toString('hex');
  const one = (v) => (type === 'float' ? canonFloat(v) : v.toString());
  return Array.isArray(value) ? value.map(one).join(',') : one(value);
}

// ---- encode ----------------------------------------------------------------------------------

function encode(specPath, outPath) {
  const spec = JSON.parse(fs.readFileSync(specPath, 'utf8'));
  const frames = [];
  for (const m of spec) {
    const clazz = REGISTRY[m.id];
    if (!clazz) fail(`node-mavlink has no message ${m.id}`);
    const message = new clazz();
    const given = new Set(Object.keys(m.fields));
    for (const field of clazz.FIELDS) {
      if (!given.has(field.source)) fail(`${clazz.MSG_NAME}: no value for ${field.source}`);
      message[field.name] = fromCanon(field, m.fields[field.source]);
      given.delete(field.source);
    }
    if (given.size > 0) fail(`${clazz.MSG_NAME}: node-mavlink has no field ${[...given]}`);
    let bytes;
    if (m.version === 1) {
      bytes = new MavLinkProtocolV1(m.sys, m.comp).serialize(message, m.seq);
    } else {
      const flags = m.signed ? MavLinkProtocolV2.IFLAG_SIGNED : 0;
      const protocol = new MavLinkProtocolV2(m.sys, m.comp, flags);
      bytes = protocol.serialize(message, m.seq);
      if (m.signed) bytes = protocol.sign(bytes, 1, SIGNING_KEY, Date.UTC(2025, 0, 1));
    }
    frames.push(bytes);
  }
  fs.writeFileSync(outPath, Buffer.concat(frames));
}

// ---- decode ----------------------------------------------------------------------------------

async function split(buffer, tlog) {
  const splitter = tlog ? new MavLinkTLogPacketSplitter() : new MavLinkPacketSplitter();
  const parser = new MavLinkPacketParser();
  const packets = [];
  parser.on('data', (packet) => packets.push(packet));
  const done = new Promise((resolve, reject) => {
    parser.on('end', resolve);
    parser.on('error', reject);
    splitter.on('error', reject);
  });
  splitter.pipe(parser);
  splitter.end(buffer);
  await done;
  return { packets, splitter };
}

function decoded(packet) {
  const clazz = REGISTRY[packet.header.msgid];
  if (!clazz) return null;
  return { clazz, data: packet.protocol.data(packet.payload, clazz) };
}

async function decode(inPath, tlog) {
  const { packets, splitter } = await split(fs.readFileSync(inPath), tlog);
  const lines = [];
  for (const packet of packets) {
    const h = packet.header;
    let line = `frame id=${h.msgid} sys=${h.sysid} comp=${h.compid} seq=${h.seq} ` +
        `v=${packet.protocol instanceof MavLinkProtocolV2 ? 2 : 1} ` +
        `incompat=${h.incompatibilityFlags} plen=${h.payloadLength} ` +
        `signed=${packet.signature ? 1 : 0} |`;
    const d = decoded(packet);
    if (d) {
      for (const field of d.clazz.FIELDS) line += ` ${field.source}=${toCanon(field, d.data[field.name])}`;
    }
    lines.push(line);
  }
  lines.push(`summary valid=${splitter.validPackages} crc_errors=${splitter.invalidPackages} ` +
             `unknown=${splitter.unknownPackagesCount}`);
  process.stdout.write(lines.join('\n') + '\n');
}

// ---- check-dump ------------------------------------------------------------------------------

function sameValue(field, dumped, value) {
  const type = baseType(field.type);
  if (type === 'char') return dumped === value;
  const one = (d, v) => {
    if (type === 'float') return Number.isFinite(v) ? Object.is(Math.fround(Number(d)), v) : d === null;
    return BigInt(d) === BigInt(v);
  };
  if (Array.isArray(value)) {
    return Array.isArray(dumped) && dumped.length === value.length && value.every((v, i) => one(dumped[i], v));
  }
  return one(dumped, value);
}

async function checkDump(tlogPath, dumpPath) {
  const { packets, splitter } = await split(fs.readFileSync(tlogPath), true);
  // Integers of 16 digits or more become strings before JSON.parse, which would round them.
  const dump = fs.readFileSync(dumpPath, 'utf8').split('\n').filter((l) => l.length > 0)
      .map((l) => JSON.parse(l.replace(/:(-?[0-9]{16,})(?=[,}\]])/g, ':"$1"')));
  const problems = [];
  if (dump.length !== packets.length) {
    problems.push(`${dump.length} dump lines, ${packets.length} frames from node-mavlink`);
  }
  const n = Math.min(dump.length, packets.length);
  for (let i = 0; i < n; ++i) {
    const p = packets[i];
    const d = dump[i];
    const where = `record ${i} (${d.name || d.id})`;
    if (d.id !== p.header.msgid || d.sys !== p.header.sysid || d.comp !== p.header.compid ||
        d.seq !== p.header.seq) {
      problems.push(`${where}: header differs`);
      continue;
    }
    if (p.timestamp !== null && p.timestamp !== undefined && BigInt(d.t_us) / 1000n !== p.timestamp) {
      problems.push(`${where}: time ${d.t_us} us, node-mavlink ${p.timestamp} ms`);
    }
    const dec = decoded(p);
    if (!dec) {
      if (d.status !== 'unknown-id') problems.push(`${where}: node-mavlink does not know id ${d.id}`);
      continue;
    }
    if (d.status !== 'ok') {
      problems.push(`${where}: dump says ${d.status}`);
      continue;
    }
    for (const field of dec.clazz.FIELDS) {
      if (!(field.source in d.fields)) {
        problems.push(`${where}: no field ${field.source}`);
      } else if (!sameValue(field, d.fields[field.source], dec.data[field.name])) {
        problems.push(`${where}: ${field.source} = ${JSON.stringify(d.fields[field.source])}, ` +
                      `node-mavlink ${dec.data[field.name]}`);
      }
    }
    if (Object.keys(d.fields).length !== dec.clazz.FIELDS.length) problems.push(`${where}: field count`);
  }
  for (const p of problems.slice(0, 20)) process.stdout.write(`mismatch ${p}\n`);
  process.stdout.write(`check-dump records=${n} mismatches=${problems.length} ` +
                       `crc_errors=${splitter.invalidPackages} unknown=${splitter.unknownPackagesCount}\n`);
  return problems.length === 0 && splitter.invalidPackages === 0 ? 0 : 1;
}

// ---- main ------------------------------------------------------------------------------------

async function main(argv) {
  const [command, ...rest] = argv;
  if (command === 'encode' && rest.length === 2) return encode(rest[0], rest[1]) || 0;
  if (command === 'decode' && (rest.length === 1 || (rest.length === 2 && rest[1] === '--tlog'))) {
    await decode(rest[0], rest.length === 2);
    return 0;
  }
  if (command === 'check-dump' && rest.length === 2) return checkDump(rest[0], rest[1]);
  fail('usage: encode SPEC.json OUT.bin | decode IN.bin [--tlog] | check-dump IN.tlog DUMP.jsonl');
  return 2;
}

main(process.argv.slice(2)).then(
  (code) => {
    process.exitCode = code;
  },
  (e) => {
    if (process.exitCode !== 2) {
      process.stderr.write(`mavlink_interop.js: ${e.stack || String(e)}\n`);
      process.exitCode = 2;
    }
  });
