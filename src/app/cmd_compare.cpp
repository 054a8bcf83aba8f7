// `guitarist compare AUDIO REFERENCE [--json] [--report out.html]`: how well audio plays a
// reference, a MIDI file or another recording, note by note.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.h"
#include "gtr/compare/basic_pitch.h"
#include "gtr/compare/compare.h"
#include "gtr/compare/report.h"
#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"
#include "gtr/midi/smf_reader.h"

namespace gtr::app {

namespace {

struct CompareCommandOptions {
  std::string audio, reference, report;
  bool json = false;
  bool offsets = false;
  double onset_tolerance_s = 0.05;
  std::optional<int> track, channel;
  std::string transcriber = "basic-pitch";  // audio references: "basic-pitch" or "templates"
  std::string audio_notes;                  // MIDI of what the audio plays (skips transcribing it)
};

bool is_midi(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".mid" || ext == ".midi" || ext == ".smf" || ext == ".kar";
}

void run_compare(const CompareCommandOptions& o) {
  if (!o.report.empty()) check_output_path(o.report);  // refuse before the work, not after it
  compare::CompareOptions options;
  options.run_both_sides = gtr::on_threads(2);
  options.match.onset_tolerance_s = o.onset_tolerance_s;
  options.match.use_offsets = o.offsets;
  const compare::MonoAudio audio = compare::load_audio(o.audio);
  compare::Comparison c;
  if (is_midi(o.reference)) {
    midi::ReadOptions ro;
    ro.track = o.track;
    ro.channel = o.channel;
    const Score score = midi::read_smf_file(o.reference, ro);
    c = compare::compare_to_score(audio, score, options);
  } else if (o.transcriber == "templates") {
    c = compare::compare_to_audio(audio, compare::load_audio(o.reference), options);
  } else {
    const compare::BasicPitch model;  // throws naming the model file when it is missing or bad
    std::vector<compare::TimedPitch> played;
    if (!o.audio_notes.empty())
      for (const Note& n : midi::read_smf_file(o.audio_notes).notes)
        played.push_back({n.onset_s, n.onset_s + n.duration_s, static_cast<double>(n.pitch)});
    c = compare::compare_to_audio_learned(audio, compare::load_audio(o.reference), model,
                                          o.audio_notes.empty() ? nullptr : &played, options);
  }
  if (!o.report.empty()) write_file_atomically(o.report, compare::html_report(c, o.audio, o.reference));
  if (o.json) {
    std::cout << compare::to_json(c);
  } else {
    std::printf("precision %.3f  recall %.3f  f1 %.3f  (%zu of %zu reference notes matched, %zu heard)\n",
                c.scores.precision, c.scores.recall, c.scores.f1, c.scores.matched, c.scores.reference_notes,
                c.scores.estimated_notes);
    if (c.with_offsets)
      std::printf("with offsets: precision %.3f  recall %.3f  f1 %.3f\n", c.with_offsets->precision,
                  c.with_offsets->recall, c.with_offsets->f1);
    const std::size_t shown = std::min<std::size_t>(c.errors.size(), 40);
    for (std::size_t i = 0; i < shown; ++i) {
      const auto& e = c.errors[i];
      std::printf("%9.3f s  %-7s  expected %3s  found %3s\n", e.time_s, compare::to_string(e.kind),
                  e.expected_pitch >= 0 ? std::to_string(e.expected_pitch).c_str() : "-",
                  e.found_pitch >= 0 ? std::to_string(e.found_pitch).c_str() : "-");
    }
    if (c.errors.size() > shown) std::printf("... and %zu more errors\n", c.errors.size() - shown);
  }
  if (!o.report.empty()) std::cerr << "guitarist: wrote " << o.report << '\n';
}

}  // namespace

void register_compare_command(CLI::App& app) {
  auto o = std::make_shared<CompareCommandOptions>();
  CLI::App* cmd = app.add_subcommand("compare", "Compare audio with a reference (MIDI file or audio), note by note");
  cmd->add_option("audio", o->audio, "The audio to judge (WAV or anything libsndfile reads)")->required();
  cmd->add_option("reference", o->reference, "What it should sound like: a MIDI file (.mid) or audio")->required();
  cmd->add_flag("--json", o->json, "Print precision, recall, f1 and the errors as JSON");
  cmd->add_option("--report", o->report, "Write an HTML page with a piano roll and spectrograms");
  cmd->add_flag("--offsets", o->offsets, "Also score note offsets (mir_eval: 20% of the duration, at least 50 ms)");
  cmd->add_option("--onset-tolerance", o->onset_tolerance_s, "Onset tolerance in seconds (default 0.05)")
      ->check(CLI::Range(0.005, 1.0));
  cmd->add_option("--track", o->track, "MIDI reference: only this track (0-based chunk index)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--channel", o->channel, "MIDI reference: only this channel (1-16)")->check(CLI::Range(1, 16));
  cmd->add_option("--transcriber", o->transcriber,
                  "Audio reference: transcribe it with basic-pitch (Spotify's learned model, fetched at build time; "
                  "the default) or templates (the harmonic-template analysis)")
      ->check(CLI::IsMember({"basic-pitch", "templates"}));
  cmd->add_option("--audio-notes", o->audio_notes,
                  "Audio reference, basic-pitch: a MIDI file of what AUDIO plays (e.g. the score it was rendered "
                  "from), used instead of transcribing it");
  cmd->callback([o] { run_compare(*o); });
}

}  // namespace gtr::app
