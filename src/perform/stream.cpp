#include "gtr/perform/stream.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "gtr/core/error.h"
#include "passages.h"
#include "voices.h"

namespace gtr::perform {

using namespace detail;

namespace {
constexpr double kSeamMarginS = 0.010;  // events this close before a window's end wait for the next
}  // namespace

struct PerformanceStream::State {
  State(const Score& sc, const Fretboard& b, fingering::Plan first, const fingering::HandrixOptions& o, int r,
        const ik::Anthropometry& bd, const PerformOptions& po, const ik::MotionOptions& mo, const StreamOptions& so)
      : score(sc),
        board(b),
        body(bd),
        perform_options(po),
        motion_options(with_solve_memo(mo)),
        stream(so),
        rounds(r),
        plan(std::move(first)),
        passages(sc, b, plan.method, o, body, perform_options, motion_options) {
    passages.run_takes_with(stream.run_takes);
    judged.notes.resize(score.notes.size());
  }
  const Score& score;
  const Fretboard& board;
  // Copies: the caller's may be temporaries (PassageRehearsal refers to these).
  const ik::Anthropometry body;
  const PerformOptions perform_options;
  const ik::MotionOptions motion_options;
  StreamOptions stream;
  int rounds;
  fingering::Plan plan;
  PassageRehearsal passages;
  Performance judged;  // outcomes, parallel to the score's notes (what the passages are judged against)
  Rehearsal account;
  VoiceStream voices;
  // The last chunk's events_until_s: no event is handed out before it again.
  double released_s = -std::numeric_limits<double>::infinity();
  std::shared_ptr<const ik::Motion> hands;  // the last window's motion (what posed the hands at from_s)
  bool time_priced = false;
  std::size_t next_note = 0;
  double from_s = 0.0;
  double last_length_s = 0.0;  // the last window's length (the next grows from it)
  int window = 0;
  bool finished = false;

  struct Take {
    std::shared_ptr<ik::Motion> motion;
    Performance performance;
    std::vector<Sound> sounds;
    std::size_t base = 0;  // the score index of its first note
  };
  Take play(std::size_t e0, std::size_t e1) const {
    const Events& ev = passages.events();
    Take t;
    const Score passage = passage_score(score, ev, e0, e1);
    const fingering::Plan p = passage_plan(plan, ev, e0, e1);
    t.motion = std::make_shared<ik::Motion>(passage, p, board, body, motion_options);
    // The hands come into the window as the last window's left them (no joint jumps at the seam).
    if (hands) t.motion->take_over_from(hands->pose(from_s).pose, from_s);
    t.performance = perform_sounds(passage, p, *t.motion, board, perform_options, t.sounds);
    t.base = ev.first[e0];
    return t;
  }
};

PerformanceStream::PerformanceStream(const Score& score, const Fretboard& board, fingering::Plan first,
                                     fingering::HandrixOptions options, int rounds, const ik::Anthropometry& body,
                                     const PerformOptions& perform_options, const ik::MotionOptions& motion_options,
                                     const StreamOptions& stream) {
  if (rounds < 0 || rounds > 16) throw InputError("rehearse: rounds " + std::to_string(rounds) + " (0..16)");
  if (rounds > 0 && !rehearsable(first.method))
    throw InputError(std::string("rehearse: the ") + fingering::to_string(first.method) +
                     " fingering takes no rehearsal (window or global do)");
  if (!(stream.first_window_s > 0.0) || !(stream.window_s > 0.0) || stream.context_s < 0.0 || stream.ahead_s < 0.0)
    throw InputError("stream: windows must be longer than 0 s, context and look-ahead at least 0 s");
  if (!(stream.growth == 0.0 || stream.growth >= 1.0))
    throw InputError("stream: windows grow by a factor of at least 1 (or 0: window_s at once)");
  s_ = std::make_unique<State>(score, board, std::move(first), options, rounds, body, perform_options, motion_options,
                               stream);
  s_->account.plan.method = s_->plan.method;
}

PerformanceStream::~PerformanceStream() = default;

bool PerformanceStream::done() const { return s_->finished; }
const fingering::Plan& PerformanceStream::plan() const { return s_->plan; }
const Rehearsal& PerformanceStream::account() const { return s_->account; }
fingering::Plan PerformanceStream::take_plan() {
  if (!s_->finished) throw std::logic_error("PerformanceStream::take_plan: the stream is not done");
  return std::move(s_->plan);
}
std::vector<NoteOutcome> PerformanceStream::take_outcomes() {
  if (!s_->finished) throw std::logic_error("PerformanceStream::take_outcomes: the stream is not done");
  return std::move(s_->judged.notes);
}

bool PerformanceStream::next(StreamChunk& out) {
  State& s = *s_;
  if (s.finished) return false;
  const Score& score = s.score;
  const Events& ev = s.passages.events();
  const std::size_t n = score.notes.size(), E = ev.size();
  const std::size_t lo = s.next_note;
  const StreamOptions& so = s.stream;
  // The first window is timed from the first note (a piece may open with a rest).
  const double start_s = s.window == 0 && lo < n ? std::max(s.from_s, score.notes[lo].onset_s) : s.from_s;
  double to_s = start_s + (s.window == 0     ? so.first_window_s
                           : so.growth > 0.0 ? std::min(so.window_s, so.growth * s.last_length_s)
                                             : so.window_s);
  // The window's notes: those whose event begins before to_s.
  std::size_t hi = static_cast<std::size_t>(std::lower_bound(score.notes.begin() + static_cast<std::ptrdiff_t>(lo),
                                                             score.notes.end(), to_s,
                                                             [](const Note& a, double t) { return a.onset_s < t; }) -
                                            score.notes.begin());
  if (hi > lo) hi = ev.first[ev.of_note[hi - 1] + 1];
  // The first window ends early where its events are many: at the onset of the first past the cap
  // (every note before it begins earlier: a chord's notes are one event).
  if (s.window == 0 && so.first_window_events > 0 && hi > lo &&
      ev.of_note[hi - 1] + 1 > ev.of_note[lo] + so.first_window_events) {
    hi = ev.first[ev.of_note[lo] + so.first_window_events];
    to_s = score.notes[hi].onset_s;
  }
  s.last_length_s = to_s - start_s;
  const bool last = hi == n;
  out = StreamChunk{};
  out.from_s = s.from_s;
  out.to_s = last ? std::numeric_limits<double>::infinity() : to_s;
  out.first_note = lo;
  out.end_note = hi;
  if (hi > lo) {
    const std::size_t e_lo = ev.of_note[lo], e_hi = ev.of_note[hi - 1] + 1;
    std::size_t q0 = e_lo, q1 = e_hi;
    const double first_onset = score.notes[lo].onset_s;
    // At least a few events either side, however far apart: the hands' state at the seam comes from
    // the notes they last played (after a rest too), and they prepare for the next ones.
    constexpr std::size_t kMinEvents = 3;
    while (q0 > 0 &&
           (e_lo - q0 < kMinEvents || score.notes[ev.first[q0 - 1]].onset_s >= first_onset - s.stream.context_s))
      --q0;
    while (q1 < E && (q1 - e_hi < kMinEvents || score.notes[ev.first[q1]].onset_s < to_s + s.stream.ahead_s)) ++q1;
    State::Take take = s.play(q0, q1);
    std::size_t first_hits = 0;
    bool too_fast = false;
    for (std::size_t i = lo; i < hi; ++i) {
      const NoteOutcome& o = take.performance.notes[i - take.base];
      s.judged.notes[i] = o;
      first_hits += o.status == NoteStatus::kHit;
      too_fast = too_fast || o.cause == MissCause::kTooFast;
    }
    s.account.first_hits += first_hits;
    if (s.rounds > 0 && first_hits < hi - lo) {
      if (too_fast && !s.time_priced) s.passages.price_time_as_the_hands_need_it(), s.time_priced = true;
      // What the passages may change (from the window's start to past its last passage's end), to
      // go back to when the window's take does not hit more than its first.
      const std::size_t keep_end = ev.first[std::min(E, e_hi + kPlanBefore + kPlanAfterMax + kJudgeAfter + 2)];
      const std::vector<fingering::NoteFingering> saved(s.plan.notes.begin() + static_cast<std::ptrdiff_t>(lo),
                                                        s.plan.notes.begin() + static_cast<std::ptrdiff_t>(keep_end));
      const std::vector<NoteOutcome> saved_outcomes(s.judged.notes.begin() + static_cast<std::ptrdiff_t>(lo),
                                                    s.judged.notes.begin() + static_cast<std::ptrdiff_t>(keep_end));
      const PassageRehearsal::Rounds r = s.passages.run_rounds(s.rounds, lo, hi, e_lo, s.plan, s.judged, s.account);
      s.account.rounds_played = std::max(s.account.rounds_played, r.played + 1);
      if (r.last_kept > 0) {
        State::Take again = s.play(q0, q1);
        std::size_t hits = 0;
        for (std::size_t i = lo; i < hi; ++i)
          hits += again.performance.notes[i - again.base].status == NoteStatus::kHit;
        if (hits > first_hits) {
          take = std::move(again);
          s.account.kept_round = std::max(s.account.kept_round, r.last_kept);
        } else {
          std::copy(saved.begin(), saved.end(), s.plan.notes.begin() + static_cast<std::ptrdiff_t>(lo));
          std::copy(saved_outcomes.begin(), saved_outcomes.end(),
                    s.judged.notes.begin() + static_cast<std::ptrdiff_t>(lo));
        }
      }
    }
    for (std::size_t i = lo; i < hi; ++i) s.judged.notes[i] = take.performance.notes[i - take.base];
    // The window's sounds: its notes' strokes, and those of no note that fall in its stretch.
    for (Sound snd : take.sounds) {
      if (snd.note != SIZE_MAX) snd.note += take.base;
      const bool mine = snd.note != SIZE_MAX ? snd.note >= lo && snd.note < hi
                                             : snd.start.time_s >= out.from_s && snd.start.time_s < out.to_s;
      if (!mine) continue;
      // A stroke may cross its string a little before its note's onset (sooner than the seam's
      // margin, which an earlier chunk's events were handed out up to): it sounds at the seam.
      snd.start.time_s = std::max(snd.start.time_s, s.released_s);
      s.voices.add(snd);
    }
    out.fingering.assign(s.plan.notes.begin() + static_cast<std::ptrdiff_t>(lo),
                         s.plan.notes.begin() + static_cast<std::ptrdiff_t>(hi));
    out.outcomes.assign(s.judged.notes.begin() + static_cast<std::ptrdiff_t>(lo),
                        s.judged.notes.begin() + static_cast<std::ptrdiff_t>(hi));
    s.hands = take.motion;
  }
  out.motion = s.hands;  // a window without notes: the hands as the last one left them
  // Every stroke before to_s is known now, but for a hair: later windows' notes begin at to_s or
  // after, and a stroke crosses its string at about its onset (a later window's stroke sooner than
  // the margin sounds at released_s, above).
  out.events_until_s = last ? out.to_s : out.to_s - kSeamMarginS;
  s.voices.take_before(out.events_until_s, out.events);
  s.released_s = out.events_until_s;
  s.next_note = hi;
  s.from_s = to_s;
  ++s.window;
  s.finished = last;
  return true;
}

StreamRecord::StreamRecord(const Score& score, const fingering::Plan& first, double chord_tolerance_s,
                           const PerformOptions& perform_options, const StreamOptions& stream)
    : score_(score),
      tolerance_(chord_tolerance_s),
      keep_events_(stream.keep_events),
      scorer_(score, perform_options.onset_tolerance_s) {
  // The first plan's warnings that are not about its chords stand; the chord warnings are the
  // played plan's.
  general_ = first.warnings;
  for (const std::string& w : fingering::unplayable_warnings(score, first, chord_tolerance_s))
    if (auto it = std::find(general_.begin(), general_.end(), w); it != general_.end()) general_.erase(it);
  if (stream.keep_motion) r_.windows = std::make_unique<ik::MotionSequence>();
}

void StreamRecord::add(const StreamChunk& chunk) {
  if (r_.windows && chunk.motion) r_.windows->add(chunk.from_s, chunk.motion);
  scorer_.add(chunk.events, chunk.events_until_s);
  if (keep_events_) r_.performance.events.insert(r_.performance.events.end(), chunk.events.begin(), chunk.events.end());
}

Rehearsal StreamRecord::finish(PerformanceStream& st) {
  Rehearsal r = std::move(r_);
  const Rehearsal& a = st.account();
  r.plan = st.take_plan();
  r.performance.notes = st.take_outcomes();  // the chunks' outcomes (no window changes one before its start)
  std::vector<std::string> w = std::move(general_);
  for (std::string& c : fingering::unplayable_warnings(score_, r.plan, tolerance_)) w.push_back(std::move(c));
  r.plan.warnings = std::move(w);
  r.rounds_played = a.rounds_played;
  r.kept_round = a.kept_round;
  r.first_hits = a.first_hits;
  r.passages_tried = a.passages_tried;
  r.passages_kept = a.passages_kept;
  r.passage_notes = a.passage_notes;
  Summary& sum = r.performance.summary;
  sum = scorer_.finish();
  sum.hits = 0;
  for (const NoteOutcome& o : r.performance.notes) {
    sum.hits += o.status == NoteStatus::kHit;
    sum.wrong += o.status == NoteStatus::kWrong;
    sum.missed += o.status == NoteStatus::kMissed;
    sum.late += o.status == NoteStatus::kLate;
  }
  return r;
}

Rehearsal perform_streamed(const Score& score, const Fretboard& board, fingering::Plan first,
                           fingering::HandrixOptions options, int rounds, const ik::Anthropometry& body,
                           const PerformOptions& perform_options, const ik::MotionOptions& motion_options,
                           const StreamOptions& stream, const std::function<void(const StreamChunk&)>& each) {
  StreamRecord record(score, first, options.chord_tolerance_s, perform_options, stream);
  PerformanceStream st(score, board, std::move(first), std::move(options), rounds, body, perform_options,
                       motion_options, stream);
  StreamChunk chunk;
  while (st.next(chunk)) {
    if (each) each(chunk);
    record.add(chunk);
  }
  return record.finish(st);
}

}  // namespace gtr::perform
