#include "live_view.h"

#if defined(GTR_WITH_RENDER)

#include <algorithm>

namespace gtr::app {

namespace {

// A note still sounding is drawn as held this long past now (its note-off is not known yet); the
// next rebuild after its damp shortens it.
constexpr double kHeld_s = 10.0;

}  // namespace

LiveView::LiveView(const Fretboard& board, std::string skill, double keep_s)
    : board_(&board), skill_(std::move(skill)), keep_s_(keep_s) {
  base_ = std::make_unique<ik::Motion>(Score{}, fingering::Plan{}, board);
}

LiveView::~LiveView() = default;

const ik::Scene& LiveView::scene() const { return base_->scene(); }

void LiveView::add(const LiveViewItem& item) {
  if (item.is_note) {
    const perform::LiveNote& n = item.note;
    if (n.status == perform::NoteStatus::kMissed || n.fingering.fret < 0) return;
    score_.notes.push_back(perform::score_note(n, n.sounded_s, kHeld_s));
    plan_.notes.push_back(n.fingering);
    outcomes_.push_back(n.status == perform::NoteStatus::kHit ? 1 : -1);
    open_.push_back(true);
  } else {
    const SoundEvent& e = item.sound;
    sounds_.push_back(e);
    if (e.kind == SoundKind::kDamp)  // ends the latest note still sounding on that string
      for (std::size_t i = score_.notes.size(); i-- > 0;)
        if (open_[i] && score_.notes[i].string == e.string && score_.notes[i].onset_s <= e.time_s) {
          score_.notes[i].duration_s = std::max(0.0, e.time_s - score_.notes[i].onset_s);
          open_[i] = false;
          break;
        }
  }
  dirty_ = true;
}

void LiveView::rebuild(double t_s) {
  frames_.reset();  // it points into score_ and plan_
  // Forget what ended more than keep_s ago: the motion stays small, whatever the length of the set.
  const double forget_before = t_s - keep_s_;
  std::size_t keep_from = 0;
  while (keep_from < score_.notes.size() && !open_[keep_from] &&
         score_.notes[keep_from].onset_s + score_.notes[keep_from].duration_s < forget_before)
    ++keep_from;
  if (keep_from > 0) {
    const auto k = static_cast<std::ptrdiff_t>(keep_from);
    score_.notes.erase(score_.notes.begin(), score_.notes.begin() + k);
    plan_.notes.erase(plan_.notes.begin(), plan_.notes.begin() + k);
    outcomes_.erase(outcomes_.begin(), outcomes_.begin() + k);
    open_.erase(open_.begin(), open_.begin() + k);
  }
  sounds_.erase(sounds_.begin(), std::find_if(sounds_.begin(), sounds_.end(),
                                              [&](const SoundEvent& e) { return e.time_s >= forget_before; }));
  // Notes in onset order (a delayed pluck may come after a later key's): Motion and the view want it.
  std::vector<std::size_t> order(score_.notes.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return score_.notes[a].onset_s < score_.notes[b].onset_s; });
  Score s;
  fingering::Plan p;
  std::vector<int> outcomes;
  std::vector<bool> open;
  for (std::size_t i : order) {
    s.notes.push_back(score_.notes[i]);
    p.notes.push_back(plan_.notes[i]);
    outcomes.push_back(outcomes_[i]);
    open.push_back(open_[i]);
  }
  score_.notes = std::move(s.notes);
  plan_.notes = std::move(p.notes);
  outcomes_ = std::move(outcomes);
  open_ = std::move(open);
  score_.title = "live";
  plan_.method = fingering::Method::kLive;
  update_length(score_);
  std::vector<SoundEvent> sounds = sounds_;
  std::stable_sort(sounds.begin(), sounds.end(),
                   [](const SoundEvent& a, const SoundEvent& b) { return a.time_s < b.time_s; });
  frames_ = std::make_unique<render::PerformanceFrames>(score_, plan_, *board_, nullptr, std::move(sounds),
                                                        render::HudInfo{"live", skill_, 0, "live"}, outcomes_);
  dirty_ = false;
  ++rebuilds_;
}

void LiveView::frame(LiveViewQueue& queue, double t_s, render::FrameInput& out) {
  LiveViewItem item;
  while (queue.pop(item)) add(item);
  if (dirty_ || !frames_) rebuild(t_s);
  frames_->frame(t_s, out);
}

}  // namespace gtr::app

#endif
