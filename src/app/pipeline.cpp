#include "pipeline.h"

#include <cctype>
#include <iostream>
#include <span>

#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"
#include "gtr/perform/ideal_performance.h"
#include "gtr/perform/report.h"
#include "gtr/synth/wav_file.h"

namespace gtr::app {

PerformanceMode parse_performance_mode(std::string_view text) {
  if (text == "hands") return PerformanceMode::kHands;
  if (text == "ideal") return PerformanceMode::kIdeal;
  throw InputError("--performance: '" + std::string(text) + "' is not one of hands, ideal");
}

void add_rehearse_option(CLI::App& cmd, int& rounds) {
  cmd.add_option("--rehearse", rounds,
                 "Rehearsal rounds: where the posed hands miss, finger those notes another way and play again, "
                 "keeping the best take (0 = the optimiser's plan as it is; window and global fingerings)")
      ->check(CLI::Range(0, 16))
      ->capture_default_str();
}

void add_performance_options(CLI::App& cmd, PerformanceOptions& o) {
  add_rehearse_option(cmd, o.rehearse);
  add_choice(cmd, "--performance", o.mode, {"hands", "ideal"}, parse_performance_mode,
             "hands (default): a note sounds only if the posed fingertips reach it; ideal: every planned note sounds");
  cmd.add_option("--report", o.report, "Write the note-by-note report (planned vs sounded) as JSON");
  cmd.add_option("--strings", o.strings, "String set: nylon (default) or steel")
      ->check(CLI::IsMember({"nylon", "steel"}));
  cmd.add_option("--attack", o.attack, "Right hand: finger (default) or nail")
      ->check(CLI::IsMember({"finger", "nail"}));
}

std::unique_ptr<Pipeline> run_pipeline(const PipelineOptions& o, const ChunkSink& each, bool keep_events) {
  const InputOptions& in = o.input;
  const PerformanceOptions& perf = o.performance;
  if (!perf.report.empty()) check_output_path(perf.report);
  auto p = std::make_unique<Pipeline>(Pipeline{o.motion, make_fretboard(o.guitar), {}, {}, {}});
  const std::string source = in.file.empty() ? "built-in piece" : in.file;
  p->score = load_score(in, p->board, o.guitar.out_of_range);
  if (perf.mode == PerformanceMode::kIdeal) {
    p->plan = make_plan(p->score, p->board, o.fingering);
    print_warnings(source, p->plan.warnings);
    p->performance.events = perform::ideal_performance(p->score, p->plan, p->board);
    perform::NoteOutcome as_planned;
    as_planned.status = perform::NoteStatus::kHit;
    p->performance.notes.assign(p->score.notes.size(), as_planned);
    p->performance.summary = perform::score_events(p->score, p->performance.events, 0.05);
  } else {
    perform::Rehearsal r = plan_and_stream(p->score, p->board, o, make_body(o.fingering), source, each, keep_events);
    p->plan = std::move(r.plan);
    p->performance = std::move(r.performance);
    perform::print_summary(std::cerr, p->score, p->plan, p->performance);
  }
  if (!perf.report.empty()) write_file_atomically(perf.report, perform::report_json(p->score, p->plan, p->performance));
  return p;
}

namespace {

void print_rehearsal(const perform::Rehearsal& r, std::size_t notes) {
  if (r.rounds_played > 1)
    std::cerr << "guitarist: rehearsal: the first fingering hit " << r.first_hits << " of " << notes << " notes; "
              << r.rounds_played - 1 << " more round" << (r.rounds_played > 2 ? "s" : "") << " of passages ("
              << r.passages_kept << " of " << r.passages_tried << " kept), " << r.performance.summary.hits << " hit\n";
}

}  // namespace

ik::Anthropometry make_body(const FingeringOptions& fingering) {
  ik::Anthropometry body;
  if (fingering.hand_size_mm) body.hand_length_mm = *fingering.hand_size_mm;
  return body;
}

perform::Rehearsal plan_and_stream(const Score& score, const Fretboard& board, const PipelineOptions& o,
                                   const ik::Anthropometry& body, const std::string& source, const ChunkSink& each,
                                   bool keep_events) {
  fingering::Plan plan = make_plan(score, board, o.fingering);
  // A file's own fingering ("given") and the baselines are played as they are.
  const bool rehearsable = perform::rehearsable(plan.method);
  perform::StreamOptions stream;
  stream.run_takes = on_threads(2);  // a rehearsed passage's two takes side by side
  stream.keep_events = keep_events;
  perform::Rehearsal r =
      perform::perform_streamed(score, board, std::move(plan), make_handrix_options(o.fingering),
                                rehearsable ? o.performance.rehearse : 0, body, o.perform, o.motion, stream, each);
  print_rehearsal(r, score.notes.size());
  print_warnings(source, r.plan.warnings);
  return r;
}

std::unique_ptr<perform::PerformanceStream> make_stream(const Score& score, const Fretboard& board,
                                                        const PipelineOptions& o, fingering::Plan plan) {
  const int rounds = perform::rehearsable(plan.method) ? o.performance.rehearse : 0;
  perform::StreamOptions stream;
  stream.run_takes = on_threads(2);
  return std::make_unique<perform::PerformanceStream>(score, board, std::move(plan), make_handrix_options(o.fingering),
                                                      rounds, make_body(o.fingering), o.perform, o.motion, stream);
}

std::unique_ptr<StreamedPipeline> start_stream(const PipelineOptions& o) {
  const InputOptions& in = o.input;
  const FingeringOptions& fingering = o.fingering;
  const PerformanceOptions& perf = o.performance;
  if (!perf.report.empty()) check_output_path(perf.report);
  auto p = std::make_unique<StreamedPipeline>();
  p->motion_options = o.motion;
  p->board = make_fretboard(o.guitar);
  const std::string source = in.file.empty() ? "built-in piece" : in.file;
  p->score = load_score(in, p->board, o.guitar.out_of_range);
  fingering::Plan plan = make_plan(p->score, p->board, fingering);
  print_warnings(source, plan.warnings);
  p->plan = plan;
  if (!perf.report.empty())
    p->record =
        std::make_unique<perform::StreamRecord>(p->score, plan, make_handrix_options(fingering).chord_tolerance_s);
  p->stream = make_stream(p->score, p->board, o, std::move(plan));
  return p;
}

StreamedBvh::StreamedBvh(const std::string& path, double fps, WindowDone window_done)
    : bvh_(path, fps), done_(std::move(window_done)) {}

void StreamedBvh::add(const perform::StreamChunk& c) {
  if (!c.motion) return;
  const std::size_t before = hands_.segments().size();
  hands_.add(c.from_s, c.motion);  // the same motion again (a window without notes) extends the last
  if (done_ && before > 0 && hands_.segments().size() > before) done_(hands_, before - 1);
  bvh_.write_until(hands_, c.from_s);
  hands_.drop_before(bvh_.next_frame_s());
}

void StreamedBvh::commit() {
  if (done_ && !hands_.empty()) done_(hands_, hands_.segments().size() - 1);
  bvh_.commit(hands_);
}

void write_stream_report(StreamedPipeline& p, const std::string& path) {
  perform::Rehearsal r = p.record->finish(*p.stream);
  perform::print_summary(std::cerr, p.score, r.plan, r.performance);
  write_file_atomically(path, perform::report_json(p.score, r.plan, r.performance));
}

synth::SynthConfig make_synth_config(const Fretboard& board, double rate, const PerformanceOptions& perf) {
  synth::SynthConfig config;
  config.sample_rate = rate;
  config.strings = *synth::parse_string_set(perf.strings);
  config.attack = *synth::parse_attack(perf.attack);
  for (int s = 1; s <= kStrings; ++s)  // sounding open strings, capo included
    config.tuning.open_pitch[static_cast<std::size_t>(s - 1)] = board.open_pitch(s);
  config.scale_length_mm = board.spec().scale_length_mm;
  return config;
}

bool is_video(const std::string& path) {
  const auto dot = path.rfind('.');
  std::string e = dot == std::string::npos ? "" : path.substr(dot);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e == ".mp4" || e == ".mkv" || e == ".mov";
}

std::size_t stream_wav(const std::string& path, const Pipeline& p, const synth::SynthConfig& config, double rate) {
  synth::WavWriter wav(path, rate);
  const std::size_t frames = synth::render_offline_stream(p.performance.events, config,
                                                          [&](std::span<const float> chunk) { wav.write(chunk); });
  wav.commit();
  return frames;
}

}  // namespace gtr::app
