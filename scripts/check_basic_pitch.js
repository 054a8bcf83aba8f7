#!/usr/bin/env node
// Optional cross-check of our Basic Pitch port against Spotify's own JS (not run by CI):
//   mkdir /tmp/bp && cd /tmp/bp && npm install @spotify/basic-pitch@1.0.1
//   NODE_PATH=/tmp/bp/node_modules node scripts/check_basic_pitch.js MODEL_DIR in.wav out_prefix
// in.wav: mono 22,050 Hz, 16-bit PCM or 32-bit float. Writes out_prefix.{note,onset,contour}.f32
// (frame-major float32 posteriorgrams) and out_prefix.notes.json (outputToNotesPoly with
// basic_pitch.inference.predict's defaults: onset 0.5, frame 0.3, minimum length 11 frames).
// `guitarist transcribe in.wav --dump out_prefix_cpp` writes ours in the same form; compare them
// with scripts/check_basic_pitch.py.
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

async function main() {
  const [modelDir, wav, prefix] = process.argv.slice(2);
  if (!prefix) throw new Error('usage: check_basic_pitch.js MODEL_DIR in.wav out_prefix');
  const json = JSON.parse(fs.readFileSync(path.join(modelDir, 'model.json')));
  const weightData = new Uint8Array(fs.readFileSync(path.join(modelDir, json.weightsManifest[0].paths[0]))).buffer;
  const model = tf.loadGraphModel(tf.io.fromMemory({ modelTopology: json.modelTopology, weightSpecs: json.weightsManifest[0].weights, weightData, format: json.format, generatedBy: json.generatedBy, convertedBy: json.convertedBy }));
  const bp = new BasicPitch(model);
  const frames = [], onsets = [], contours = [];
  await bp.evaluateModel(readWav(wav), (f, o, c) => { frames.push(...f); onsets.push(...o); contours.push(...c); }, () => {});
  const dump = (rows, name) => fs.writeFileSync(`${prefix}.${name}.f32`, Buffer.from(new Float32Array(rows.flat()).buffer));
  dump(frames, 'note'); dump(onsets, 'onset'); dump(contours, 'contour');
  const notes = noteFramesToTime(outputToNotesPoly(frames, onsets, 0.5, 0.3, 11, true, null, null, true, 11));
  fs.writeFileSync(`${prefix}.notes.json`, JSON.stringify(notes.map(n => ({ onset_s: n.startTimeSeconds, offset_s: n.startTimeSeconds + n.durationSeconds, pitch: n.pitchMidi }))));
  console.log(`${frames.length} frames, ${notes.length} notes`);
}
main().catch(e => { console.error(e.message); process.exit(1); });
