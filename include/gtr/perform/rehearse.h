// Rehearsal: the player tries the piece, sees where the hands failed, and fingers those notes
// another way, as a guitarist practising a passage does.
//
// Round 0 is the optimiser's plan played by the hands (ik::Motion) and judged (perform). Every
// note the fretting hand missed (out of reach, too fast, a joint limit, a collision) tells the
// optimiser that this way of playing it failed (fingering::HandrixOptions::avoid). Each round
// re-plans the passages around the misses it has something new to try for, not the piece: the
// events from a little before the misses to where the re-plan agrees with the previous take again,
// with every avoided way priced higher (and, when the hands were too slow for a shift anywhere,
// lack of time priced as these hands need it: HandModel::rehearsal_too_fast_cost), spliced in where
// the two plans differ. The hands play the passage both ways from the same warm-up before it; the
// way that misses fewer of its notes (and of the few after it) is kept, so a round costs what its
// misses need, whatever the piece's length. At the end the kept plan is played by the hands over
// the whole piece, and kept when it hits more than the first take. Nothing is corrected after the
// fact: what the kept plan's hands did is what sounds.
//
// Plain functions over plain data; any thread.
#pragma once

#include <memory>
#include <string_view>

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"
#include "gtr/fingering/handrix.h"
#include "gtr/fingering/plan.h"
#include "gtr/ik/motion.h"
#include "gtr/ik/motion_sequence.h"
#include "gtr/perform/performance.h"

namespace gtr::perform {

struct Rehearsal {
  fingering::Plan plan;                // the kept round's plan (warnings: the first plan's that are not
                                       // about its chords, then the kept notes' chord warnings)
  std::unique_ptr<ik::Motion> motion;  // ... its motion (perform::rehearse)
  std::unique_ptr<ik::MotionSequence>
      windows;                     // perform_streamed with StreamOptions::keep_motion: every window's hands
  Performance performance;         // ... and what it sounded
  int rounds_played = 1;           // rounds with something new to try, and the first (1 = the first plan only)
  int kept_round = 0;              // the last round a kept passage came from (0 = the first plan)
  std::size_t first_hits = 0;      // notes the first plan hit
  std::size_t passages_tried = 0;  // passages re-planned and played again, over all rounds
  std::size_t passages_kept = 0;   // ... of them kept
  std::size_t passage_notes = 0;   // notes those passages' takes played (warm-up included): what the
                                   // rounds cost, growing with the misses, not the piece's length
};

// Notes of `performance` that a re-fingering could save: the fretting hand missed them (and, for
// an open string a barre of its chord lay across, that barre's notes: onsets within
// `chord_tolerance_s` are one chord).
std::vector<fingering::AvoidedFingering> failed_fingerings(const Score& score, const fingering::Plan& plan,
                                                           const Performance& performance, double chord_tolerance_s);

// Whether a plan of this method takes rehearsal feedback (window and global do).
bool rehearsable(fingering::Method method);

// Plans with `method` (window or global: the modes that take rehearsal feedback), then up to
// `rounds` (0..16) rounds of re-planned passages; every take's motion is built with `motion_options`. rounds = 0 is
// the plain pipeline (plan, motion, perform).
Rehearsal rehearse(const Score& score, const Fretboard& board, fingering::Method method,
                   fingering::HandrixOptions options, int rounds, const ik::Anthropometry& body = {},
                   const PerformOptions& perform_options = {}, const ik::MotionOptions& motion_options = {});
// The same from a plan already made (its `method` is the one re-planned with); rounds = 0 plays it
// as it is, whatever its method.
Rehearsal rehearse(const Score& score, const Fretboard& board, fingering::Plan first, fingering::HandrixOptions options,
                   int rounds, const ik::Anthropometry& body = {}, const PerformOptions& perform_options = {},
                   const ik::MotionOptions& motion_options = {});

}  // namespace gtr::perform
