// Rehearsal: the player tries the piece, sees where the hands failed, and fingers those notes
// another way, as a guitarist practising a passage does.
//
// Round 0 is the optimiser's plan played by the hands (ik::Motion) and judged (perform). Every
// note the fretting hand missed (out of reach, too fast, a joint limit, a collision) tells the
// optimiser that this way of playing it failed (fingering::HandrixOptions::avoid); it plans again
// with every avoided way priced higher (and, when the hands were too slow for a shift anywhere,
// lack of time priced as these hands need it: HandModel::rehearsal_too_fast_cost), and the hands
// play the new plan. The plan whose
// performance hits the most notes is kept (the earlier one on a tie). Nothing is corrected after
// the fact: every round is played by the hands, and what the kept round's hands did is what sounds.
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
#include "gtr/perform/performance.h"

namespace gtr::perform {

struct Rehearsal {
  fingering::Plan plan;                // the kept round's plan (warnings: the first plan's that are not
                                       // about its chords, then the kept notes' chord warnings)
  std::unique_ptr<ik::Motion> motion;  // ... its motion
  Performance performance;             // ... and what it sounded
  int rounds_played = 1;               // performances made (1 = the first plan only)
  int kept_round = 0;                  // which of them was kept (0 = the first plan)
  std::size_t first_hits = 0;          // notes the first plan hit
};

// Notes of `performance` that a re-fingering could save: the fretting hand missed them (and, for
// an open string a barre of its chord lay across, that barre's notes: onsets within
// `chord_tolerance_s` are one chord).
std::vector<fingering::AvoidedFingering> failed_fingerings(const Score& score, const fingering::Plan& plan,
                                                           const Performance& performance, double chord_tolerance_s);

// Whether a plan of this method takes rehearsal feedback (window and global do).
bool rehearsable(fingering::Method method);

// Plans with `method` (window or global: the modes that take rehearsal feedback), then up to
// `rounds` (0..16) re-plannings; every take's motion is built with `motion_options`. rounds = 0 is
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
