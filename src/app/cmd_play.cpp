// `guitarist play [FILE]`: the whole pipeline in real time. The hands play a window at a time
// ahead of the playhead (perform::PerformanceStream, on a thread of its own here), so the first
// sound comes as soon as the first short window is done; their events stream to the RtAudio
// output on the audio clock, and the window (a picture of the hands) draws each window's motion
// as it comes (ik::MotionSequence: each takes over from the pose the last left). With --report
// the windows are also recorded as they come and the report written once the stream is done (the
// rest of the piece is performed for it if playing stopped early): the sound still starts at once.
// Playing starts just before the first sound (the silence before it is skipped).
// Keys: space pauses, left/right seek 5 s, + and - change the tempo, q quits; Ctrl-C stops cleanly.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <exception>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "commands.h"
#include "gtr/core/error.h"
#include "gtr/perform/transport.h"
#include "options.h"
#include "pipeline.h"
#include "signals.h"
#include "terminal_keys.h"

#ifdef GTR_WITH_AUDIO
#include "gtr/synth/realtime_output.h"
#include "realtime_common.h"
#endif
#ifdef GTR_WITH_RENDER
#include "app_window.h"
#include "gtr/render/performance_frames.h"
#include "gtr/render/window.h"
#endif

namespace gtr::app {

namespace {

struct PlayOptions {
  PipelineOptions pipeline = [] {
    PipelineOptions p;
    p.performance.rehearse = kPlayRehearsalRounds;
    return p;
  }();
  std::string audio_api;  // empty: the first API that works
  unsigned buffer = 256;
  std::string device;
  double rate = 48000.0;
  bool no_window = false;
  bool quiet = false;
};

#ifdef GTR_WITH_AUDIO
// The picture keeps the streamed hands of this long behind the playhead (seeking back stops there).
constexpr double kKeepBehindS = 20.0;
// Playing starts this long before the first sound.
constexpr double kBeforeFirstSoundS = 0.05;

// The performance stream on a thread of its own, a few seconds ahead of the playhead; the play
// loop collects its events (main thread). Nothing here runs on the audio thread.
class Feed {
 public:
  static constexpr double kAheadS = 6.0;  // windows are computed while they start less than this ahead

  explicit Feed(perform::PerformanceStream& stream) : stream_(stream), thread_([this] { run(); }) {}
  ~Feed() {
    stop_.store(true);
    thread_.join();
  }
  Feed(const Feed&) = delete;
  Feed& operator=(const Feed&) = delete;

  void set_playhead(double piece_s) { playhead_.store(piece_s); }
  // Hands over the windows computed since the last call, in order; rethrows what the stream threw.
  void collect(std::vector<perform::StreamChunk>& chunks) {
    std::lock_guard lock(m_);
    if (error_) std::rethrow_exception(error_);
    for (auto& chunk : ready_) chunks.push_back(std::move(chunk));
    ready_.clear();
  }
  double computed_to_s() const { return computed_to_.load(); }  // the piece is performed up to here
  bool done() const { return done_.load(); }
  std::size_t hits() const { return hits_.load(); }

 private:
  void run() {
    try {
      perform::StreamChunk chunk;
      while (!stop_.load()) {
        if (computed_to_.load() > playhead_.load() + kAheadS) {
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
          continue;
        }
        if (!stream_.next(chunk)) break;
        std::size_t h = 0;
        for (const perform::NoteOutcome& n : chunk.outcomes) h += n.status == perform::NoteStatus::kHit;
        hits_ += h;
        const double to_s = chunk.to_s;
        {
          std::lock_guard lock(m_);
          ready_.push_back(std::move(chunk));
        }
        computed_to_.store(to_s);
      }
    } catch (...) {
      std::lock_guard lock(m_);
      error_ = std::current_exception();
    }
    computed_to_.store(1e300);
    done_.store(true);
  }

  perform::PerformanceStream& stream_;
  std::mutex m_;
  std::deque<perform::StreamChunk> ready_;
  std::exception_ptr error_;
  std::atomic<double> playhead_{0.0}, computed_to_{0.0};
  std::atomic<bool> stop_{false}, done_{false};
  std::atomic<std::size_t> hits_{0};
  std::thread thread_;  // last: started once the rest is in place
};

// What `play` plays: the stream's windows as they come (the hands' performance), or a performance
// computed whole first (the ideal one). Main thread; the stream itself runs on Feed's thread.
class PlaySource {
 public:
  PlaySource(const PlayOptions& o, bool want_window) : want_window_(want_window) {
    if (o.pipeline.performance.mode == PerformanceMode::kHands) {
      sp_ = start_stream(o.pipeline);
      feed_ = std::make_unique<Feed>(*sp_->stream);  // planning while the device opens
    } else {
      p_ = run_pipeline(o.pipeline);
    }
  }
  bool streamed() const { return feed_ != nullptr; }
  Feed* feed() { return feed_.get(); }
  StreamedPipeline* stream() { return sp_.get(); }
  const Pipeline* whole() const { return p_.get(); }
  const Fretboard& board() const { return sp_ ? sp_->board : p_->board; }
  const Score& score() const { return sp_ ? sp_->score : p_->score; }
  const std::vector<SoundEvent>& events() const { return sp_ ? events_ : p_->performance.events; }
  // Streamed: the windows' hands as they come (what the picture draws).
  ik::MotionSequence& hands() { return hands_; }

  // Streamed: waits for the first window (before the clock starts), unless stopped.
  void wait_for_first_window() {
    if (!feed_) return;
    while (!feed_->done() && feed_->computed_to_s() <= 0.0 && !stop_requested())
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  // Streamed: the windows performed since the last call; their events join the transport's list,
  // their fingering the plan, their hands the picture's (with a window); each goes to `seen`.
  template <typename Seen>
  void take_windows(const Seen& seen) {
    if (!feed_) return;
    chunks_.clear();
    feed_->collect(chunks_);
    for (perform::StreamChunk& c : chunks_) {
      if (sp_->record) sp_->record->add(c);
      events_.insert(events_.end(), c.events.begin(), c.events.end());
      std::copy(c.fingering.begin(), c.fingering.end(),
                sp_->plan.notes.begin() + static_cast<std::ptrdiff_t>(c.first_note));
      if (c.motion && want_window_) hands_.add(c.from_s, c.motion);
      seen(c);
    }
  }
  // Streamed with --report: the rest of the piece performed (it stopped early) and the report written.
  void finish_report(const std::string& path) {
    if (!sp_ || !sp_->record) return;
    if (feed_->computed_to_s() < std::numeric_limits<double>::infinity())  // stopped before the stream's end
      std::cerr << "guitarist: performing the rest of the piece for the report\n";
    feed_->set_playhead(std::numeric_limits<double>::infinity());
    while (!feed_->done()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    take_windows([](const perform::StreamChunk&) {});
    feed_.reset();
    write_stream_report(*sp_, path);
  }

 private:
  bool want_window_;
  std::unique_ptr<Pipeline> p_;
  std::unique_ptr<StreamedPipeline> sp_;
  std::unique_ptr<Feed> feed_;
  std::vector<SoundEvent> events_;
  ik::MotionSequence hands_;
  std::vector<perform::StreamChunk> chunks_;
};

#ifdef GTR_WITH_RENDER
// The window, when there is a display: drawn on the main thread from the same poses. Streamed, it
// opens with the first window's hands, and each window's verdicts and strings join it as they come.
class PlayPicture {
 public:
  PlayPicture(const PlayOptions& o, PlaySource& source, bool want_window)
      : o_(o), source_(source), want_(want_window) {}
  render::Window* window() { return window_.get(); }
  void add(perform::StreamChunk& c) {
    if (frames_)
      show(c);
    else if (want_)
      unseen_.push_back(std::move(c));
  }
  // Opens the window once there is something to draw (streamed: the first window's hands).
  void open_when_ready() {
    if (!want_ || frames_ || (source_.streamed() && source_.hands().empty())) return;
    const Score& score = source_.score();
    const FingeringOptions& f = o_.pipeline.fingering;
    const fingering::HandrixOptions h = make_handrix_options(f);
    render::HudInfo hud{score.title.empty() ? "built-in piece" : score.title, f.skill,
                        f.method == fingering::Method::kWindow ? h.lookahead : 0, fingering::to_string(f.method)};
    if (source_.streamed()) {
      StreamedPipeline& sp = *source_.stream();
      frames_ = std::make_unique<render::PerformanceFrames>(score, sp.plan, source_.board(), &source_.hands(),
                                                            std::vector<SoundEvent>{}, hud, std::vector<int>{},
                                                            sp.motion_options);
    } else {
      const Pipeline& p = *source_.whole();
      std::vector<int> outcomes;
      for (const auto& n : p.performance.notes) outcomes.push_back(n.status == perform::NoteStatus::kHit ? 1 : -1);
      frames_ = std::make_unique<render::PerformanceFrames>(score, p.plan, source_.board(), nullptr,
                                                            p.performance.events, hud, outcomes, p.motion_options);
    }
    for (const perform::StreamChunk& c : unseen_) show(c);
    unseen_.clear();
    window_ = open_window(frames_->scene(), "guitarist: " + hud.piece);
  }
  void draw(double piece_s) {
    frames_->frame(piece_s, frame_in_);
    window_->draw(frame_in_);
  }

 private:
  void show(const perform::StreamChunk& c) {
    std::vector<int> verdicts;
    for (const auto& n : c.outcomes) verdicts.push_back(n.status == perform::NoteStatus::kHit ? 1 : -1);
    frames_->view().add_sounded(c.events);
    frames_->view().set_outcomes(c.first_note, verdicts);
  }
  const PlayOptions& o_;
  PlaySource& source_;
  bool want_;
  std::unique_ptr<render::PerformanceFrames> frames_;
  std::unique_ptr<render::Window> window_;
  render::FrameInput frame_in_;
  std::vector<perform::StreamChunk> unseen_;  // windows performed before the picture opened
};
#endif

// The piece time the clock starts from: just before the first sound (the silence before it, a
// piece's opening rest or hands that miss its first chord, is not played; from 0, a chord at 0
// whose strokes cross their strings a hair early, at -0.00005 s, was never played).
double first_sound_s(const std::vector<SoundEvent>& events) {
  for (const SoundEvent& e : events)
    if (e.kind != SoundKind::kDamp) return e.time_s - kBeforeFirstSoundS;
  return 0.0;
}

void run_play(const PlayOptions& o) {
#ifdef GTR_WITH_RENDER
  const bool want_window = !o.no_window && has_display();
#else
  const bool want_window = false;
  if (!o.no_window) std::cerr << "guitarist: no window in this build; playing without one (--no-window)\n";
#endif
  // The hands' performance streams (the report too, written at the end); the ideal one is computed first.
  PlaySource source(o, want_window);
  const Score& score = source.score();
  const synth::SynthConfig config = make_synth_config(source.board(), o.rate, o.pipeline.performance);
  const std::unique_ptr<synth::RealtimeOutput> out = open_output(
      config, o.audio_api, o.buffer, o.device, true, "; use `guitarist render FILE -o out.wav` to get a file");
  set_soft_stop(true);
  TerminalKeys keys;
  // Streamed, the last events are not known yet: a stroke sounds at most late_limit_s after its note.
  const std::vector<SoundEvent>& events = source.events();
  const double end_s = source.streamed() ? score.length_s + o.pipeline.perform.late_limit_s + 1.5
                                         : std::max(score.length_s, events.empty() ? 0.0 : events.back().time_s) + 1.5;
  perform::Transport transport(events, end_s);
#ifdef GTR_WITH_RENDER
  PlayPicture picture(o, source, want_window);
  auto take_windows = [&] { source.take_windows([&](perform::StreamChunk& c) { picture.add(c); }); };
#else
  auto take_windows = [&] { source.take_windows([](const perform::StreamChunk&) {}); };
#endif
  source.wait_for_first_window();
  take_windows();
#ifdef GTR_WITH_RENDER
  picture.open_when_ready();
#endif
  const double lead_s = out->latency_s() + 0.010;  // schedule this far ahead of the audio clock
  transport.start(out->time_s() + lead_s, first_sound_s(events));
  std::vector<SoundEvent> due;
  std::size_t dropped = 0;
  auto last_status = std::chrono::steady_clock::now();
  StreamWatch watch(*out);
  bool lost = false;
  Feed* feed = source.feed();
  while (!stop_requested() && !transport.finished(out->time_s())) {
    const double now = out->time_s();
    if ((lost = watch.lost())) break;
    if (feed) {
      take_windows();
      feed->set_playhead(transport.piece_time(now));
#ifdef GTR_WITH_RENDER
      picture.open_when_ready();
#endif
    }
    // Seeking ahead goes no further than the stream has performed; back, no further than the
    // picture keeps the hands (kKeepBehindS behind the playhead: memory follows the window, not
    // the piece).
    ik::MotionSequence& hands = source.hands();
    auto seek_to = [&](double piece_s) { return feed ? std::min(piece_s, feed->computed_to_s()) : piece_s; };
    auto seek_back_to = [&](double piece_s) {
      return hands.empty() ? piece_s : std::max(piece_s, hands.kept_from_s());
    };
    if (feed) hands.drop_before(transport.piece_time(now) - kKeepBehindS);
    switch (keys.poll()) {
      case Key::kSpace:
        transport.toggle_pause(now + lead_s, due);
        break;
      case Key::kLeft:
        transport.seek(now + lead_s, seek_back_to(transport.piece_time(now) - 5.0), due);
        break;
      case Key::kRight:
        transport.seek(now + lead_s, seek_to(transport.piece_time(now) + 5.0), due);
        break;
      case Key::kPlus:
        transport.set_tempo(now, transport.tempo() * 1.1);
        break;
      case Key::kMinus:
        transport.set_tempo(now, transport.tempo() / 1.1);
        break;
      case Key::kQuit:
        set_soft_stop(false), ::raise(SIGINT);
        break;
      case Key::kNone:
        break;
    }
#ifdef GTR_WITH_RENDER
    render::Window* window = picture.window();
    if (window) {
      if (window->paused() != transport.paused()) transport.toggle_pause(now + lead_s, due);
      if (window->should_close()) break;
      picture.draw(transport.piece_time(now));
    }
    // A software-rendered frame can take longer than the audio lead: schedule further ahead then.
    const double horizon_s = window ? 0.500 : 0.030;
#else
    const double horizon_s = 0.030;
#endif
    transport.take_due(now + lead_s + horizon_s, due);
    for (const SoundEvent& e : due) dropped += !out->push(e);
    due.clear();
    if (!o.quiet && ::isatty(STDERR_FILENO) &&
        std::chrono::steady_clock::now() - last_status > std::chrono::milliseconds(250)) {
      last_status = std::chrono::steady_clock::now();
      std::fprintf(stderr, "\r%7.2f / %.2f s  tempo x%.2f %s   ", transport.piece_time(now), end_s, transport.tempo(),
                   transport.paused() ? "(paused)" : "        ");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (!lost) finish_stream(*out, out->time_s() + lead_s, 0.05);
  set_soft_stop(false);
  if (!o.quiet && ::isatty(STDERR_FILENO)) std::fputc('\n', stderr);
  if (lost) {
    char at[64];
    std::snprintf(at, sizeof at, " at %.2f s of the piece", transport.piece_time(out->time_s()));
    throw std::runtime_error(StreamWatch::message(*out) + at);
  }
  if (feed)
    std::cerr << "guitarist: the hands hit " << feed->hits() << " of the notes performed (" << score.notes.size()
              << " in the piece)\n";
  source.finish_report(o.pipeline.performance.report);
  std::cerr << "guitarist: played " << score.notes.size() << " notes through " << out->api_name() << " ("
            << out->buffer_frames() << "-frame buffer); " << out->late_events() << " late events, " << dropped
            << " dropped" << (stop_requested() ? "; stopped" : "") << '\n';
}
#else
void run_play(const PlayOptions&) {
  throw InputError("this build has no audio output (GTR_WITH_AUDIO=OFF); use `guitarist render FILE -o out.wav`");
}
#endif

}  // namespace

void register_play_command(CLI::App& app) {
  auto o = std::make_shared<PlayOptions>();
  CLI::App* cmd = app.add_subcommand("play", "Play the piece in real time through the audio device");
  add_input_options(*cmd, o->pipeline.input);
  add_guitar_options(*cmd, o->pipeline.guitar);
  add_fingering_options(*cmd, o->pipeline.fingering);
  add_performance_options(*cmd, o->pipeline.performance);
  cmd->add_option("--audio-api", o->audio_api, "jack, pulse, alsa or dummy (default: the first that works)");
  cmd->add_option("--buffer", o->buffer, "Frames per audio buffer (default 256)")->check(CLI::Range(16u, 8192u));
  cmd->add_option("--device", o->device, "Output device: RtAudio id or a part of its name");
  cmd->add_option("--rate", o->rate, "Sample rate in Hz (default 48000)")->check(CLI::Range(8000.0, 192000.0));
  cmd->add_flag("--no-window", o->no_window, "Sound only, no window");
  cmd->add_flag("--quiet", o->quiet, "No progress line");
  cmd->callback([o] { run_play(*o); });
}

}  // namespace gtr::app
