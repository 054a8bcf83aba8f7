// `guitarist transcribe AUDIO [-o notes.mid] [--json] [--posteriorgrams PREFIX]`: the notes of a
// recording, blind, by the learned transcriber compare uses for audio references (Basic Pitch).
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "gtr/compare/basic_pitch.h"
#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"
#include "gtr/midi/smf_writer.h"

namespace gtr::app {

namespace {

struct TranscribeCommandOptions {
  std::string audio, midi_out, posteriorgrams;
  bool json = false;
};

void run_transcribe(const TranscribeCommandOptions& o) {
  if (!o.midi_out.empty()) check_output_path(o.midi_out);
  const compare::BasicPitch model;
  const compare::MonoAudio audio = compare::load_audio(o.audio);
  const auto p = model.posteriorgrams(compare::resample(audio, compare::kBasicPitchRate));
  const auto notes = compare::notes_from_posteriorgrams(p);
  if (!o.posteriorgrams.empty()) {
    // Frame-major float32, as scripts/check_basic_pitch.js writes Spotify's.
    auto dump = [&](const std::vector<float>& v, const char* name) {
      const std::string path = o.posteriorgrams + "." + name + ".f32";
      write_file_atomically(path, std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float)));
    };
    dump(p.note, "note");
    dump(p.onset, "onset");
    dump(p.contour, "contour");
  }
  Score score;
  score.title = "transcribed";
  nlohmann::json j = nlohmann::json::array();
  for (const auto& n : notes) {
    const double on = compare::model_frame_time(n.start_frame), off = compare::model_frame_time(n.end_frame);
    score.notes.push_back(
        {on, off - on, n.pitch, std::clamp(static_cast<int>(n.amplitude * 127.0f + 0.5f), 1, 127), 0, 0});
    j.push_back({{"onset_s", on}, {"offset_s", off}, {"pitch", n.pitch}, {"amplitude", n.amplitude}});
  }
  sort_notes(score);
  update_length(score);
  if (!o.midi_out.empty()) {
    const auto bytes = midi::write_smf(score);
    write_file_atomically(o.midi_out, std::string(bytes.begin(), bytes.end()));
    std::cerr << "guitarist: wrote " << o.midi_out << " (" << notes.size() << " notes)\n";
  }
  if (o.json) {
    std::cout << j.dump() << '\n';
  } else if (o.midi_out.empty()) {
    for (const auto& n : score.notes) std::printf("%9.3f s  %6.3f s  %3d\n", n.onset_s, n.duration_s, n.pitch);
  }
}

}  // namespace

void register_transcribe_command(CLI::App& app) {
  auto o = std::make_shared<TranscribeCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "transcribe",
      "The notes of a recording, blind (Basic Pitch, the learned transcriber compare uses for audio references)");
  cmd->add_option("audio", o->audio, "The recording (WAV or anything libsndfile reads)")->required();
  cmd->add_option("-o,--output", o->midi_out, "Write the notes as a MIDI file");
  cmd->add_flag("--json", o->json, "Print the notes as JSON: onset_s, offset_s, pitch, amplitude");
  cmd->add_option("--posteriorgrams", o->posteriorgrams,
                  "Write the model's note, onset and contour posteriorgrams to PREFIX.{note,onset,contour}.f32 "
                  "(frame-major float32; for scripts/check_basic_pitch.js)");
  cmd->callback([o] { run_transcribe(*o); });
}

}  // namespace gtr::app
