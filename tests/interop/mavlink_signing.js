#!/usr/bin/env node
// The independent side of the signing interop tests (tests/interop/signing_interop_test.cpp):
// node-mavlink signs frames for vtolpilot to verify, and verifies the frames vtolpilot signed.
// node-mavlink hashes with Node's crypto (OpenSSL), not with vtolpilot's SHA-256.
//
//   mavlink_signing.js sign KEY LINK_ID TIME_MS OUT.bin
//       a HEARTBEAT from system 1 component 1 and a NAV_LAND COMMAND_LONG from the ground
//       station (255, 190) to the companion (1, 191), both signed on LINK_ID at TIME_MS (Unix
//       milliseconds; the second frame 1 ms later)
//   mavlink_signing.js verify KEY IN.bin
//       IN.bin a stream of signed frames; one line per frame:
//       frame id=.. sys=.. comp=.. signed=1 link=.. timestamp=.. matches=0|1
//
// KEY is hex:<64 hex digits> (the 32 bytes) or pass:<text> (SHA-256 of the text, the key
// Mission Planner and node-mavlink's MavLinkPacketSignature.key() make of a passphrase).
// Exit status: 0 done, 2 bad usage or input.
'use strict';

const fs = require('fs');
const { MavLinkProtocolV2, MavLinkPacketSignature, minimal, common } = require('node-mavlink');

function fail(message) {
  process.stderr.write(`mavlink_signing.js: ${message}\n`);
  process.exitCode = 2;
  throw new Error('failed');
}

function keyOf(text) {
  if (text.startsWith('pass:')) return MavLinkPacketSignature.key(text.slice(5));
  if (/^hex:[0-9a-f]{64}$/.test(text)) return Buffer.from(text.slice(4), 'hex');
  fail(`not a key: '${text}' (hex:<64 hex digits> or pass:<text>)`);
}

function signed(sys, comp, message, seq, linkId, key, timeMs) {
  const protocol = new MavLinkProtocolV2(sys, comp, MavLinkProtocolV2.IFLAG_SIGNED);
  return protocol.sign(protocol.serialize(message, seq), linkId, key, timeMs);
}

function sign(keyText, linkId, timeMs, outPath) {
  const key = keyOf(keyText);
  const heartbeat = new minimal.Heartbeat();
  heartbeat.type = 2;       // MAV_TYPE_QUADROTOR
  heartbeat.autopilot = 12; // MAV_AUTOPILOT_PX4
  heartbeat.mavlinkVersion = 3;
  const land = new common.CommandLong();
  land.targetSystem = 1;
  land.targetComponent = 191;
  land.command = 21;  // MAV_CMD_NAV_LAND
  land._param7 = 0;
  fs.writeFileSync(outPath, Buffer.concat([
    signed(1, 1, heartbeat, 0, linkId, key, timeMs),
    signed(255, 190, land, 0, linkId, key, timeMs + 1),
  ]));
}

// The frames of a stream of signed MAVLink 2 frames (what vtolpilot sends when signing),
// split by their length byte; anything else is bad input.
function signedFrames(buffer) {
  const frames = [];
  for (let at = 0; at < buffer.length;) {
    if (buffer[at] !== MavLinkProtocolV2.START_BYTE) fail(`no frame at byte ${at}`);
    if ((buffer[at + 2] & MavLinkProtocolV2.IFLAG_SIGNED) === 0) fail(`unsigned frame at ${at}`);
    const length = MavLinkProtocolV2.PAYLOAD_OFFSET + buffer[at + 1] + 2 +
        MavLinkPacketSignature.SIGNATURE_LENGTH;
    if (at + length > buffer.length) fail(`frame at ${at} cut off`);
    frames.push(buffer.subarray(at, at + length));
    at += length;
  }
  return frames;
}

function verify(keyText, inPath) {
  const key = keyOf(keyText);
  const lines = signedFrames(fs.readFileSync(inPath)).map((frame) => {
    const s = new MavLinkPacketSignature(frame);
    const msgid = frame.readUIntLE(7, 3);
    return `frame id=${msgid} sys=${frame[5]} comp=${frame[6]} signed=1 link=${s.linkId} ` +
        `timestamp=${s.timestamp} matches=${s.matches(key) ? 1 : 0}`;
  });
  process.stdout.write(lines.join('\n') + (lines.length ? '\n' : ''));
}

async function main(args) {
  if (args[0] === 'sign' && args.length === 5) {
    const linkId = Number(args[2]);
    const timeMs = Number(args[3]);
    if (!Number.isInteger(linkId) || linkId < 0 || linkId > 255) fail(`bad link id ${args[2]}`);
    if (!Number.isInteger(timeMs)) fail(`bad time ${args[3]}`);
    sign(args[1], linkId, timeMs, args[4]);
  } else if (args[0] === 'verify' && args.length === 3) {
    verify(args[1], args[2]);
  } else {
    fail('usage: mavlink_signing.js sign KEY LINK_ID TIME_MS OUT.bin | verify KEY IN.bin');
  }
}

main(process.argv.slice(2)).catch((e) => {
  if (e.message !== 'failed') {
    process.stderr.write(`mavlink_signing.js: ${e.stack}\n`);
    process.exitCode = 2;
  }
});
