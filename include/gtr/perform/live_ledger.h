// The live performance's ledger: what was asked (the keys, as notes) against what sounded, for
// `guitarist live --report` in the perform report's format (report.h). The counts are kept always;
// the notes and events only when a report is asked for (memory stays flat otherwise). One thread
// (the performer's).
#pragma once

#include <array>
#include <string>

#include "gtr/core/score.h"
#include "gtr/core/sound_event.h"
#include "gtr/fingering/plan.h"
#include "gtr/perform/live_hands.h"
#include "gtr/perform/performance.h"

namespace gtr::perform {

class LiveLedger {
 public:
  explicit LiveLedger(bool keep) : keep_(keep) {}

  void add(const LiveNote& n);           // a note-on, as the live hands played it
  void note_off(int pitch, double t_s);  // its key released (the asked note's length)
  void sounded(const SoundEvent& e) {    // an event handed to the stream
    if (keep_) performance_.events.push_back(e);
  }
  // Ends the notes still held at `end_s` and writes the report to `path` (atomically).
  void write(const std::string& path, double end_s);

  const Summary& counts() const { return counts_; }  // notes, hits, wrong, missed, late

 private:
  bool keep_;
  Score score_;
  fingering::Plan plan_;
  Performance performance_;
  std::array<int, 128> open_note_{};  // index+1 of the sounding note of each pitch, 0 none
  Summary counts_;
};

}  // namespace gtr::perform
