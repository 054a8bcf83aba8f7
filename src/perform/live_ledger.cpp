#include "gtr/perform/live_ledger.h"

#include <algorithm>
#include <vector>

#include "gtr/core/atomic_file.h"
#include "gtr/perform/report.h"

namespace gtr::perform {

void LiveLedger::add(const LiveNote& n) {
  ++counts_.notes;
  counts_.hits += n.status == NoteStatus::kHit;
  counts_.wrong += n.status == NoteStatus::kWrong;
  counts_.missed += n.status == NoteStatus::kMissed;
  counts_.late += n.status == NoteStatus::kLate;
  if (!keep_) return;
  score_.notes.push_back(score_note(n, n.asked_s));
  plan_.notes.push_back(n.fingering);
  NoteOutcome o;
  o.status = n.status;
  o.cause = n.cause;
  o.fingertip_error_mm = n.fingertip_error_mm;
  if (n.status != NoteStatus::kMissed) {
    o.sounded_pitch = n.sounded_pitch;
    o.sounded_onset_s = n.sounded_s;
  }
  performance_.notes.push_back(o);
  if (n.pitch >= 0 && n.pitch < 128)
    open_note_[static_cast<std::size_t>(n.pitch)] = static_cast<int>(score_.notes.size());
}

void LiveLedger::note_off(int pitch, double t_s) {
  if (!keep_ || pitch < 0 || pitch >= 128) return;
  int& k = open_note_[static_cast<std::size_t>(pitch)];
  if (k > 0)
    score_.notes[static_cast<std::size_t>(k - 1)].duration_s =
        std::max(0.0, t_s - score_.notes[static_cast<std::size_t>(k - 1)].onset_s);
  k = 0;
}

void LiveLedger::write(const std::string& path, double end_s) {
  for (std::size_t p = 0; p < open_note_.size(); ++p)
    if (open_note_[p] > 0) note_off(static_cast<int>(p), end_s);
  update_length(score_);
  score_.title = "live";
  plan_.method = fingering::Method::kLive;
  std::vector<SoundEvent> ev = performance_.events;
  std::stable_sort(ev.begin(), ev.end(), [](const SoundEvent& a, const SoundEvent& b) { return a.time_s < b.time_s; });
  performance_.summary = score_events(score_, ev, 0.05);
  performance_.summary.hits = counts_.hits;
  performance_.summary.wrong = counts_.wrong;
  performance_.summary.missed = counts_.missed;
  performance_.summary.late = counts_.late;
  write_file_atomically(path, report_json(score_, plan_, performance_));
}

}  // namespace gtr::perform
