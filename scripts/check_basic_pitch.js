#!/usr/bin/env node
// Optional cross-check of our Basic Pitch port against Spotify's own JS (not run by CI; needs node):
//   mkdir /tmp/bp && (cd /tmp/bp && npm install @spotify/basic-pitch@1.0.1)
//   guitarist transcribe in.wav --posteriorgrams /tmp/ours --json > /tmp/ours.notes.json
//   NODE_PATH=/tmp/bp/node_modules node scripts/check_basic_pitch.js build/models/basic-pitch in.wav /tmp/ours
// in.wav: mono 22,050 Hz, 16-bit PCM or 32-bit float (so both sides see the same samples). Runs
// Spotify's model and note creation (outputToNotesPoly with basic_pitch.inference.predict's
// defaults: onset 0.5, frame 0.3, 11 frames, inferred onsets, melodia trick) and compares them
// with ours: the largest difference of each posteriorgram, and the notes (onset and offset
// within 1 ms, same pitch; a note the JS starts in the first frame may start one frame later in
// ours, as in Python). Exits 1 when a posteriorgram differs by more than 1e-3 or a note differs.
const fs = require('fs');
const path = require('path');
const tf = require('@tensorflow/tfjs');
const { BasicPitch, outputToNotesPoly, noteFramesToTime } = require('@spotify/basic-pitch');

function readWav(file) {
  const b = fs.readFileSync(file);
  if (b.toString('ascii', 0, 4) !== 'RIFF' || b.toString('ascii', 8, 12) !== 'WAVE') throw new Error(`${file}: not a WAV file`);
  let off = 12, fmt = null;
  while (off + 8 <= b.length) {
    const id = b.toString('ascii', off, off + 4), size = b.readUInt32LE(off + 4);
    if (id === 'fmt ') fmt = { format: b.readUInt16LE(off + 8), channels: b.readUInt16LE(off + 10), rate: b.readUInt32LE(off + 12), bits: b.readUInt16LE(off + 22) };
    if (id === 'data') {
      if (!fmt || fmt.channels !== 1 || fmt.rate !== 22050) throw new Error(`${file}: need mono 22050 Hz`);
      const n = size / (fmt.bits / 8), out = new Float32Array(n);
      for (let i = 0; i < n; i++) out[i] = fmt.bits === 16 ? b.readInt16LE(off + 8 + 2 * i) / 32768 : b.readFloatLE(off + 8 + 4 * i);
      return out;
    }
    off += 8 + size + (size & 1);
  }
  throw new Error(`${file}: no data chunk`);
}

function readF32(file) {
  const b = fs.readFileSync(file);
  return new Float32Array(b.buffer, b.byteOffset, b.length / 4);
}

async function main() {
  const [modelDir, wav, ours] = process.argv.slice(2);
  if (!ours) throw new Error('usage: check_basic_pitch.js MODEL_DIR in.wav OURS_PREFIX');
  const json = JSON.parse(fs.readFileSync(path.join(modelDir, 'model.json')));
  const weightData = new Uint8Array(fs.readFileSync(path.join(modelDir, json.weightsManifest[0].paths[0]))).buffer;
  const model = tf.loadGraphModel(tf.io.fromMemory({ modelTopology: json.modelTopology, weightSpecs: json.weightsManifest[0].weights, weightData, format: json.format, generatedBy: json.generatedBy, convertedBy: json.convertedBy }));
  const bp = new BasicPitch(model);
  const frames = [], onsets = [], contours = [];
  await bp.evaluateModel(readWav(wav), (f, o, c) => { frames.push(...f); onsets.push(...o); contours.push(...c); }, () => {});
  let ok = true;
  for (const [name, rows] of [['note', frames], ['onset', onsets], ['contour', contours]]) {
    const theirs = rows.flat(), mine = readF32(`${ours}.${name}.f32`);
    let worst = 0;
    for (let i = 0; i < Math.min(theirs.length, mine.length); i++) worst = Math.max(worst, Math.abs(theirs[i] - mine[i]));
    const same = theirs.length === mine.length;
    console.log(`${name}: ${rows.length} frames (ours ${mine.length / rows[0].length}), largest difference ${worst.toExponential(2)}`);
    ok = ok && same && worst <= 1e-3;
  }
  const theirNotes = noteFramesToTime(outputToNotesPoly(frames, onsets, 0.5, 0.3, 11, true, null, null, true, 11))
    .map(n => ({ onset_s: n.startTimeSeconds, offset_s: n.startTimeSeconds + n.durationSeconds, pitch: n.pitchMidi }));
  const key = n => [n.onset_s, n.pitch];
  const byTime = (a, b) => (key(a)[0] - key(b)[0]) || (a.pitch - b.pitch);
  const myNotes = JSON.parse(fs.readFileSync(`${ours}.notes.json`)).sort(byTime);
  theirNotes.sort(byTime);
  let differ = theirNotes.length !== myNotes.length ? Math.abs(theirNotes.length - myNotes.length) : 0;
  for (let i = 0; i < Math.min(theirNotes.length, myNotes.length); i++) {
    const a = theirNotes[i], b = myNotes[i];
    // The JS takes an onset peak in the very first frame, scipy's argrelmax (Python's, which we
    // follow) never does: the note then starts a frame later (and its offset may move a frame).
    const firstFrame = a.onset_s === 0 && b.onset_s < 0.012 && a.pitch === b.pitch && Math.abs(a.offset_s - b.offset_s) < 0.012;
    if (!firstFrame && (a.pitch !== b.pitch || Math.abs(a.onset_s - b.onset_s) > 1e-3 || Math.abs(a.offset_s - b.offset_s) > 1e-3)) {
      if (differ++ < 10) console.log(`  theirs ${JSON.stringify(a)}\n  ours   ${JSON.stringify(b)}`);
    }
  }
  console.log(`notes: ${theirNotes.length} (ours ${myNotes.length}), ${differ} differ`);
  ok = ok && differ === 0;
  process.exit(ok ? 0 : 1);
}
main().catch(e => { console.error(e.message); process.exit(1); });
