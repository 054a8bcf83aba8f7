// Shared set-up of the render tests: a one-note (or few-note) performance posed by ik::Motion.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"
#include "gtr/fingering/plan.h"
#include "gtr/ik/motion.h"
#include "gtr/render/frame_builder.h"
#include "gtr/render/offscreen.h"

namespace gtr::render::test {

#define GTR_REQUIRE_DISPLAY()                                                                           \
  do {                                                                                                  \
    if (!::gtr::render::display_available())                                                            \
      GTEST_SKIP() << "no display: run under xvfb-run -a -s \"-screen 0 1920x1080x24\" to test pixels"; \
  } while (0)

// Notes (string, fret, finger, onset, duration) turned into a Score and a Plan the motion can pose.
struct Piece {
  Fretboard board;
  Score score;
  fingering::Plan plan;
  void add(int string, int fret, int finger, double onset_s, double duration_s,
           fingering::PluckFinger pluck = fingering::PluckFinger::kIndex) {
    Note n;
    n.onset_s = onset_s;
    n.duration_s = duration_s;
    n.pitch = board.pitch(string, fret);
    n.string = string;
    n.fret = fret;
    n.finger = finger;
    score.notes.push_back(n);
    fingering::NoteFingering f;
    f.string = string;
    f.fret = fret;
    f.finger = finger;
    f.hand_position = fret > 0 ? std::max(1, fret - finger + 1) : 1;
    f.pluck = pluck;
    plan.notes.push_back(f);
    score.length_s = std::max(score.length_s, onset_s + duration_s);
  }
};

inline std::filesystem::path out_dir() {
  const std::filesystem::path p = std::filesystem::path(GTR_BINARY_DIR) / "test_output" / "render";
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace gtr::render::test
