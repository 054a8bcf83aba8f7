// The whole offline pipeline shared by render, play and the video path: input -> Score ->
// fingering Plan -> Motion of the hands -> what sounds (Performance). Main thread only.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"
#include "gtr/fingering/plan.h"
#include "gtr/ik/bvh.h"
#include "gtr/ik/motion.h"
#include "gtr/ik/motion_sequence.h"
#include "gtr/perform/performance.h"
#include "gtr/perform/rehearse.h"
#include "gtr/perform/stream.h"
#include "gtr/synth/guitar_synth.h"
#include "options.h"

namespace gtr::app {

// Rehearsal rounds by default. ClassTab MIDI misses without avrv356p by rounds (ik_perform_sweep
// --rehearse N, 2026-12-19, before held planes followed the palm; CPU s over the 60 files): 3: 397 (80 s),
// 4: 373 (94 s), 5: 361 (106 s); since (7c81437): 3: 326, 5: 303 (99 s), 6: 297 (108 s; 99.00 % of
// all 29,706 notes, the fewest rounds that reach it). Rounds stop early once a take finds nothing new to avoid, so
// pieces the hands play cleanly cost no more. `play` waits for its rehearsal before the first
// sound, so it rehearsed fewer; since it streams (perform::PerformanceStream: the first window
// sounds at once), it rehearses as render does, and plays what render writes.
inline constexpr int kDefaultRehearsalRounds = 6;
inline constexpr int kPlayRehearsalRounds = kDefaultRehearsalRounds;

// hands: only what the fingertips reach sounds; ideal: every note as planned.
enum class PerformanceMode { kHands, kIdeal };
PerformanceMode parse_performance_mode(std::string_view text);  // --performance

struct PerformanceOptions {
  PerformanceMode mode = PerformanceMode::kHands;
  std::string report;  // --report FILE.json
  std::string strings = "nylon";
  std::string attack = "finger";
  int rehearse = kDefaultRehearsalRounds;  // --rehearse N (perform::rehearse)
};

// One run's configuration, given once at the CLI boundary and handed whole to the stages: the
// input, the guitar, the fingering, the performance (mode, report, strings, attack, rehearsal
// rounds), the hands' timing and limits (every Motion of the run, the video's too) and the contact
// check's tolerances.
struct PipelineOptions {
  InputOptions input;
  GuitarOptions guitar;
  FingeringOptions fingering;
  PerformanceOptions performance;
  ik::MotionOptions motion;
  perform::PerformOptions perform;
};
void add_rehearse_option(CLI::App& cmd, int& rounds);
void add_performance_options(CLI::App& cmd, PerformanceOptions& o);

// The player's body: the default one, with the fingering's --hand-size when given.
ik::Anthropometry make_body(const FingeringOptions& fingering);

// The plan, the hands and what they sounded: the file's own fingering when it states one (played
// as given, never rehearsed), else the optimiser's, rehearsed o.performance.rehearse times in the window and
// global modes; the hands play a window at a time (perform::perform_streamed), none kept (the
// picture, the video and the BVH take the windows as they come). Prints the plan's warnings and
// the rehearsal's line.
// With `each`, every chunk goes to it as it is done; without `keep_events` Performance::events
// stays empty (`each` took them).
using ChunkSink = std::function<void(const perform::StreamChunk&)>;
perform::Rehearsal plan_and_stream(const Score& score, const Fretboard& board, const PipelineOptions& o,
                                   const ik::Anthropometry& body, const std::string& source, const ChunkSink& each = {},
                                   bool keep_events = true);

struct Pipeline {
  ik::MotionOptions motion_options;  // the hands' timing and limits, for every Motion of the run (and the video's)
  Fretboard board;
  Score score;
  fingering::Plan plan;
  perform::Performance performance;  // events for the synth, and per-note outcomes
};

// Runs every stage up to the synth's input; prints warnings and, in hands mode, the one-screen
// summary on stderr; writes the JSON report when asked. Throws InputError. The hands play a
// window at a time (perform::perform_streamed, as `play` does), so the WAV, the video and the
// picture have the same events, and memory follows the window, not the piece (no window's hands
// are kept). `each` and `keep_events` (hands mode): as plan_and_stream's, so a WAV or a BVH is
// written as the stream goes.
std::unique_ptr<Pipeline> run_pipeline(const PipelineOptions& o, const ChunkSink& each = {}, bool keep_events = true);

// `pose` and `batch --bvh`: the BVH written as the stream's windows come (ik::BvhStreamWriter),
// keeping only the windows whose frames are still to be written. `window_done(hands, k)`: segment
// k of `hands` now has its whole stretch (called before the windows behind are dropped).
class StreamedBvh {
 public:
  using WindowDone = std::function<void(const ik::MotionSequence&, std::size_t)>;
  StreamedBvh(const std::string& path, double fps, WindowDone window_done = {});
  void add(const perform::StreamChunk& c);
  void commit();  // the last window's stretch ends; the file
  const ik::MotionSequence& hands() const { return hands_; }

 private:
  ik::MotionSequence hands_;
  ik::BvhStreamWriter bvh_;
  WindowDone done_;
};

// `play`'s path: the score, and the stream of its performance (nothing performed yet; hands mode).
// With --report (checked writable here) the record to write it from once the stream is done
// (write_stream_report).
struct StreamedPipeline {
  ik::MotionOptions motion_options;
  Fretboard board;
  Score score;
  fingering::Plan plan;  // the first plan (a copy: the stream re-plans its own as it rehearses)
  std::unique_ptr<perform::PerformanceStream> stream;  // refers to score and board
  std::unique_ptr<perform::StreamRecord> record;       // with --report: the chunks, for the report at the end
};
std::unique_ptr<StreamedPipeline> start_stream(const PipelineOptions& o);
// The stream of the score's performance from `plan` (the optimiser's first; its method's rehearsal
// rounds), with o's options, a rehearsed passage's two takes side by side. Refers to score and board.
std::unique_ptr<perform::PerformanceStream> make_stream(const Score& score, const Fretboard& board,
                                                        const PipelineOptions& o, fingering::Plan plan);

// The report of a stream run to its end, every chunk added to p.record (the same JSON as
// `render --report`'s); prints the one-screen summary.
void write_stream_report(StreamedPipeline& p, const std::string& path);

synth::SynthConfig make_synth_config(const Fretboard& board, double rate, const PerformanceOptions& perf);

// The samples go to the WAV a chunk at a time as they are rendered (synth::render_offline_stream,
// synth::WavWriter: temporary, then renamed), so the memory a render needs does not grow with the
// piece's length beyond the performance itself. Returns the number of frames written.
std::size_t stream_wav(const std::string& path, const Pipeline& p, const synth::SynthConfig& config, double rate);

// A video file by its extension (.mp4, .mkv, .mov, any case).
bool is_video(const std::string& path);

struct VideoOutput {
  std::string output;  // .mp4/.mkv/.mov, or empty with frames_dir
  double rate = 48000.0;
  std::string resolution = "1280x720";  // WxH
  double fps = 60.0;
  std::string frames_dir;  // PNG frames
  std::string camera = "audience";
};
// The picture of the same performance the samples are rendered from (video_output.cpp, in builds
// with GTR_WITH_RENDER); for a video file the audio reaches ffmpeg through a temporary WAV beside
// the output. `run`: the options `p` was made with (its input names the piece on the HUD). In hands
// mode the hands are performed again as the frames reach them (the same stream,
// so the same hands) and each window is dropped once the frames are past it, as the BVH's are:
// memory follows the window, not the piece. Throws InputError.
void write_video(const VideoOutput& o, const PipelineOptions& run, const Pipeline& p, const synth::SynthConfig& config);

}  // namespace gtr::app
