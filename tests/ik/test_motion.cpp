// Motion over time: targets hit at their onsets, limits and coupling kept in every frame, no joint
// faster than a hand, contact() and crossings() measured on the posed fingertips.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "gtr/core/builtin_piece.h"
#include "gtr/fingering/evaluate.h"
#include "gtr/fingering/handrix.h"
#include "gtr/fingering/lowest_fret.h"
#include "gtr/ik/motion.h"
#include "repeated_piece.h"

namespace gtr::ik {
namespace {

// A one-finger-per-fret G major scale in the 2nd... position `hp` (frets hp..hp+3), up and down,
// with the plan written by hand: quarter notes at `bpm`.
void scale(int hp, double bpm, Score& score, fingering::Plan& plan) {
  const Fretboard board;
  // (string, fret offset from hp) of a major scale pattern starting on string 6 with finger 2.
  const int pattern[][2] = {{6, 1}, {6, 3}, {5, 0}, {5, 1}, {5, 3}, {4, 0}, {4, 2}, {4, 3},
                            {3, 0}, {3, 2}, {3, 3}, {2, 1}, {2, 3}, {1, 0}, {1, 1}, {1, 3}};
  const double beat = 60.0 / bpm;
  std::vector<std::array<int, 2>> seq;
  for (const auto& p : pattern) seq.push_back({p[0], p[1]});
  for (int i = 14; i >= 0; --i) seq.push_back({pattern[i][0], pattern[i][1]});
  double t = 0;
  for (const auto& [s, off] : seq) {
    Note n;
    n.onset_s = t;
    n.duration_s = beat;
    n.pitch = board.pitch(s, hp + off);
    score.notes.push_back(n);
    fingering::NoteFingering f;
    f.string = s;
    f.fret = hp + off;
    f.finger = off + 1;
    f.hand_position = hp;
    f.pluck = s >= 4 ? fingering::PluckFinger::kThumb
                     : (score.notes.size() % 2 ? fingering::PluckFinger::kIndex : fingering::PluckFinger::kMiddle);
    plan.notes.push_back(f);
    t += beat;
  }
  score.length_s = t;
}

struct Figures {
  int targets = 0, statically_reachable = 0, hit_at_onset = 0, pressing_at_onset = 0;
  double worst_reachable_mm = 0;
};

// Static reachability of each target (the whole event's fingers, the hand where the plan puts it,
// no time limit) separates geometry from timing: every statically reachable target must be hit at
// its onset by the motion.
Figures check_onsets(const Motion& m, bool strict, bool only_on_time = false) {
  Figures fig;
  const auto& targets = m.fret_targets();
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const auto& t = targets[i];
    ++fig.targets;
    Pose pose;
    ArmSolve res;
    ArmIkJob job;
    job.skeleton = &m.skeleton();
    job.side = Side::kLeft;
    const HandFrame h = m.scene().fretting_hand(t.hand_fret, t.blend);
    job.hand_rotation_world = h.rotation;
    job.wrist_world = h.wrist;
    job.elbow_hint_world = m.scene().elbow_hint(Side::kLeft);
    // Every fretted note sounding at this onset holds the hand too (a held bass, a chord).
    for (std::size_t k = 0; k < targets.size(); ++k)
      if (targets[k].onset_s == t.onset_s ||
          (targets[k].onset_s < t.onset_s && t.onset_s < targets[k].end_s && targets[k].finger != t.finger)) {
        auto& ft = job.fingers[static_cast<std::size_t>(targets[k].finger)];
        ft.goal = FingerGoal::kPress;
        ft.flat = targets[k].barre;
        ft.tip_world = m.scene().to_world(m.press_point(k));
      }
    job.pose = &pose;
    job.result = &res;
    EXPECT_TRUE(job.Run());
    const bool reachable = res.fingers[static_cast<std::size_t>(t.finger)].distance_mm <= 1.0;
    if (std::getenv("GTR_IK_VERBOSE"))
      std::printf("target %zu s%d f%d finger %d: static %.2f mm (palm %d it, shift %.1f mm)\n", i, t.string, t.fret,
                  t.finger, res.fingers[static_cast<std::size_t>(t.finger)].distance_mm, res.palm_iterations,
                  res.palm_shift_mm);
    const MotionFrame f = m.pose(t.onset_s);
    const double d = glm::length(f.state.tip_world_mm[0][static_cast<std::size_t>(t.finger)] -
                                 m.scene().to_world(m.press_point(i)).mm);
    const Contact c = m.contact(f);
    const StringContact& sc = c.strings[static_cast<std::size_t>(t.string - 1)];
    if (sc.state == PressState::kPressing && sc.finger == t.finger && sc.fret == t.fret) ++fig.pressing_at_onset;
    if (d <= 1.0) ++fig.hit_at_onset;
    // Reachable in time: the schedule has the finger down, the hand and the palm arrived by the onset.
    const bool on_time = t.pressed_at_s <= t.onset_s + 1e-9 && t.hand_arrival_s <= t.onset_s + 1e-9;
    if (reachable && (!only_on_time || on_time)) {
      ++fig.statically_reachable;
      fig.worst_reachable_mm = std::max(fig.worst_reachable_mm, d);
      if (strict) {
        EXPECT_LE(d, 1.0) << "target " << i << " finger " << t.finger << " string " << t.string << " fret " << t.fret
                          << " at " << t.onset_s;
      }
    }
  }
  return fig;
}

struct FrameFigures {
  double worst_limit = 0, worst_coupling = 0;
  std::array<int, 2> violations{};            // [side]: joint DoFs turning faster than their limit between two frames
  std::array<double, 2> worst_speed_ratio{};  // [side]: fastest joint change per frame / its limit
  std::array<std::string, 2> worst_joint;
};

FrameFigures check_frames(const Motion& m, double fps, double t_end) {
  const Skeleton& s = m.skeleton();
  MotionFrame prev, cur;
  m.pose(0.0, prev);
  FrameFigures fig;
  for (int k = 1; k / fps <= t_end; ++k) {
    m.pose(k / fps, cur);
    fig.worst_limit = std::max(fig.worst_limit, s.max_limit_violation(cur.pose));
    fig.worst_coupling = std::max(fig.worst_coupling, s.max_coupling_error(cur.pose));
    for (int j = 1; j < kJoints; ++j)
      for (int q = 0; q < s.joint(j).dof_count; ++q) {
        const double dq = std::abs(cur.pose.q[static_cast<std::size_t>(j)][static_cast<std::size_t>(q)] -
                                   prev.pose.q[static_cast<std::size_t>(j)][static_cast<std::size_t>(q)]);
        const double ratio = dq * fps / s.joint(j).max_speed_rad_s;
        const std::size_t side = j > kArmJoints ? 1 : 0;
        if (ratio > 1.0) {
          ++fig.violations[side];
          if (std::getenv("GTR_IK_VERBOSE"))
            std::printf("  over: %s %s at %.4f s: %.1f deg/frame, %.0f%% of its limit\n", s.joint(j).name.c_str(),
                        s.joint(j).dof[static_cast<std::size_t>(q)].name, k / fps, dq * 180.0 / 3.14159265358979,
                        100 * ratio);
        }
        if (ratio > fig.worst_speed_ratio[side])
          fig.worst_speed_ratio[side] = ratio,
          fig.worst_joint[side] = s.joint(j).name + " at " + std::to_string(k / fps);
      }
    std::swap(prev, cur);
  }
  std::printf(
      "frames: worst limit violation %.3g rad, coupling error %.3g rad; fastest joint per frame: fretting arm %.0f%% "
      "of its limit (%s, %d over), plucking arm %.0f%% (%s, %d over)\n",
      fig.worst_limit, fig.worst_coupling, 100 * fig.worst_speed_ratio[0], fig.worst_joint[0].c_str(),
      fig.violations[0], 100 * fig.worst_speed_ratio[1], fig.worst_joint[1].c_str(), fig.violations[1]);
  EXPECT_LE(fig.worst_limit, 1e-9);
  EXPECT_LE(fig.worst_coupling, 1e-12);
  return fig;
}

TEST(Motion, ScaleInFifthPositionHitsEveryTargetOnTime) {
  Score score;
  fingering::Plan plan;
  scale(5, 100.0, score, plan);
  const Fretboard board;
  const Motion m(score, plan, board);
  const Figures f = check_onsets(m, true);
  std::printf(
      "scale, 5th position: %d targets, %d statically reachable, %d hit within 1 mm at onset (worst reachable %.3f "
      "mm), %d pressing\n",
      f.targets, f.statically_reachable, f.hit_at_onset, f.worst_reachable_mm, f.pressing_at_onset);
  EXPECT_EQ(f.statically_reachable, f.targets);
  EXPECT_EQ(f.hit_at_onset, f.targets);
  const FrameFigures fr = check_frames(m, 60.0, m.duration_s());
  EXPECT_EQ(fr.violations[1], 0);
  EXPECT_EQ(fr.violations[0], 0);  // 2 DoF-frames over (134 %) before the joint moves (2026-12-18)
  EXPECT_LE(fr.worst_speed_ratio[0], 1.0);
}

// Open strings do not hold the fretting hand: C4 (string 2, fret 1), three open E4s, then C5 on
// string 1 at fret 8, 0.1 s after the last open string. The hand may leave fret 1 once the C4 is
// plucked and arrive at fret 8 on time; it used to wait for the last open string and came late.
// The open strings still sound open (no finger on string 1 while they are plucked).
// A note and its given fingering appended to a hand-written passage.
void add_fingered(Score& score, fingering::Plan& plan, const Fretboard& board, double t, double duration_s, int string,
                  int fret, int finger, int hp, fingering::PluckFinger pluck) {
  Note n;
  n.onset_s = t;
  n.duration_s = duration_s;
  n.pitch = board.pitch(string, fret);
  score.notes.push_back(n);
  fingering::NoteFingering f;
  f.string = string;
  f.fret = fret;
  f.finger = finger;
  f.hand_position = hp;
  f.pluck = pluck;
  plan.notes.push_back(f);
}

TEST(Motion, TheHandShiftsDuringOpenStringsNotAfterThem) {
  const Fretboard board;
  Score score;
  fingering::Plan plan;
  auto add = [&](double t, int string, int fret, int finger, int hp) {
    add_fingered(score, plan, board, t, 0.2, string, fret, finger, hp,
                 score.notes.size() % 2 ? fingering::PluckFinger::kMiddle : fingering::PluckFinger::kIndex);
  };
  add(0.0, 2, 1, 1, 1);
  for (double t : {0.25, 0.5, 0.75}) add(t, 1, 0, 0, 0);
  add(0.85, 1, 8, 1, 8);
  score.length_s = 1.2;
  const Motion m(score, plan, board);
  const auto& targets = m.fret_targets();
  ASSERT_EQ(targets.size(), 2u);
  const auto& high = targets[1];
  ASSERT_EQ(high.fret, 8);
  EXPECT_LT(high.hand_arrival_s, high.onset_s) << "the hand arrived late at fret 8";
  EXPECT_LE(high.pressed_at_s, high.onset_s + 1e-9) << "the C5 was pressed late";
  const Figures f = check_onsets(m, true);
  EXPECT_EQ(f.hit_at_onset, f.targets);
  for (double t : {0.25, 0.5, 0.75})
    EXPECT_EQ(m.contact(t).strings[0].state, PressState::kNone) << "string 1 touched at " << t;
}

// A note pressed 33 ms after a chord (horetzky op. 18 no. 12: D4 + C3 with fingers 3 and 2 at fret 3,
// then C4 on string 3 fret 5 by the little finger, over and over). The little finger needs the palm
// placed differently, and no palm move fits in 33 ms: the palm is placed for both at the chord
// (MotionOptions::palm_group_s), so the C4 is down on time and within 1 mm. Without the grouping
// the palm's correction arrived ~100 ms late and the C4 sounded as G3 (12 notes of that piece).
TEST(Motion, ANoteJustAfterAChordIsPlacedForWithTheChord) {
  const Fretboard board;
  Score score;
  fingering::Plan plan;
  auto add = [&](double t, int string, int fret, int finger) {
    add_fingered(score, plan, board, t, 0.25, string, fret, finger, fret == 0 ? 0 : 2,
                 string >= 4 ? fingering::PluckFinger::kThumb : fingering::PluckFinger::kIndex);
  };
  for (int k = 0; k < 4; ++k) {
    const double t = 0.5 + 1.07 * k;
    add(t, 2, 3, 3);
    add(t, 5, 3, 2);
    add(t + 0.0335, 3, 5, 4);
    add(t + 0.27, 2, 0, 0);
    add(t + 0.27, 3, 0, 0);
  }
  score.length_s = 5.0;
  auto late_c4 = [&](const MotionOptions& o) {
    const Motion m(score, plan, board, {}, o);
    int late = 0, far = 0;
    for (const auto& t : m.fret_targets()) {
      if (t.finger != 4) continue;
      late += t.palm_arrival_s > t.onset_s - o.press_lead_s + 1e-6;
      const std::size_t i = static_cast<std::size_t>(&t - m.fret_targets().data());
      const MotionFrame f = m.pose(t.onset_s);
      far += glm::length(f.state.tip_world_mm[0][4] - m.scene().to_world(m.press_point(i)).mm) > 1.0;
    }
    return std::pair(late, far);
  };
  const MotionOptions grouped;
  const auto [late, far] = late_c4(grouped);
  EXPECT_EQ(late, 0) << "the palm arrived late for the little finger's note";
  EXPECT_EQ(far, 0) << "the little finger was not on its target at the onset";
  MotionOptions apart = grouped;
  apart.palm_group_s = 0.0;  // the old behaviour: a palm move per onset
  EXPECT_GT(late_c4(apart).first, 0) << "the passage no longer tests the grouping";
  const Motion m(score, plan, board);
  const FrameFigures fr = check_frames(m, 60.0, m.duration_s());
  EXPECT_EQ(fr.violations[0], 0);
  EXPECT_EQ(fr.violations[1], 0);
}

TEST(Motion, RomanceWithLowestFretPlan) {
  const Score score = builtin_romance();
  const Fretboard board;
  const fingering::Plan plan = fingering::plan_lowest_fret(score, board);
  const Motion m(score, plan, board);
  const Figures f = check_onsets(m, false);
  std::printf(
      "romance (lowest-fret plan): %d targets, %d statically reachable, %d hit within 1 mm at onset (worst reachable "
      "%.3f mm), %d pressing\n",
      f.targets, f.statically_reachable, f.hit_at_onset, f.worst_reachable_mm, f.pressing_at_onset);
  EXPECT_GT(f.statically_reachable, f.targets * 9 / 10);
  check_frames(m, 60.0, std::min(m.duration_s(), 12.0));
}

fingering::Plan window_plan(const Score& score, const Fretboard& board) {
  return fingering::plan_with(fingering::Method::kWindow, score, board,
                              fingering::HandrixOptions::preset(fingering::Skill::kIntermediate));
}

// A strummed passage: four-string chords every half beat at 120 bpm, alternating two shapes, p i m a.
Score strummed_passage() {
  const Fretboard board;
  Score score;
  const int shapes[2][4][2] = {{{5, 3}, {4, 2}, {3, 0}, {2, 1}}, {{6, 3}, {5, 2}, {4, 0}, {1, 3}}};
  for (int k = 0; k < 16; ++k)
    for (const auto& sf : shapes[k % 2]) {
      Note n;
      n.onset_s = 0.5 + 0.25 * k;
      n.duration_s = 0.25;
      n.pitch = board.pitch(sf[0], sf[1]);
      score.notes.push_back(n);
    }
  score.length_s = 5.0;
  return score;
}

// No joint turns faster than a hand can between two frames at 60 fps (skeleton.h gives the limits
// per joint class), over the built-in piece and generated passages, with the planner's fingering.
TEST(Motion, NoJointFasterThanAHandBetweenFrames) {
  const Fretboard board;
  struct Case {
    const char* name;
    Score score;
  };
  std::vector<Case> cases;
  cases.push_back({"romance", builtin_romance()});
  cases.push_back({"strummed", strummed_passage()});
  for (auto& c : cases) {
    const Motion m(c.score, window_plan(c.score, board), board);
    std::printf("%s: ", c.name);
    const FrameFigures fr = check_frames(m, 60.0, m.duration_s());
    EXPECT_EQ(fr.violations[1], 0) << c.name;
    // Zero: the fretting fingers too. Before the joint moves (Motion::plan_joint_moves) the built-in
    // piece had 7 DoF-frames over, worst 137 % (2026-12-18), all finger flexion off the string:
    // fingertips stretched toward hover points at the edge of their reach, transits timed by
    // fingertip distance, lifts of a held finger the palm had dragged out of reach.
    EXPECT_EQ(fr.violations[0], 0) << c.name;
    EXPECT_LE(fr.worst_speed_ratio[0], 1.0) << c.name;
  }
}

// Every fingertip target the plan asks for that is reachable (statically, the hand where the plan
// puts it) and in time (the schedule has the finger down and the hand there by the onset)
// is within 1 mm at its onset, over the built-in piece with the default (window) fingering.
TEST(Motion, BuiltInPieceEveryReachableTargetWithinAMillimetre) {
  const Score score = builtin_romance();
  const Fretboard board;
  const Motion m(score, window_plan(score, board), board);
  const Figures f = check_onsets(m, true, true);
  std::printf(
      "romance (window plan): %d targets, %d reachable in time, %d hit within 1 mm at onset (worst reachable %.3f mm), "
      "%d pressing\n",
      f.targets, f.statically_reachable, f.hit_at_onset, f.worst_reachable_mm, f.pressing_at_onset);
  EXPECT_LE(f.worst_reachable_mm, 1.0);
  // And nearly all targets, reachable or not by that static test, are hit (80 of 80 on 2026-12-13).
  EXPECT_GE(f.hit_at_onset, f.targets * 95 / 100);
}

TEST(Motion, EveryPluckCrossesItsStringAtTheOnset) {
  Score score;
  fingering::Plan plan;
  scale(5, 100.0, score, plan);
  const Fretboard board;
  const Motion m(score, plan, board);
  int crossed = 0;
  for (std::size_t i = 0; i < score.notes.size(); ++i) {
    const double t = score.notes[i].onset_s;
    const Crossings c = m.crossings(t - 0.005, t + 0.005);
    bool found = false;
    for (int k = 0; k < c.count; ++k)
      if (c.items[static_cast<std::size_t>(k)].string == plan.notes[i].string) {
        found = true;
        EXPECT_NEAR(c.items[static_cast<std::size_t>(k)].time_s, t, 0.002);
      }
    crossed += found;
  }
  std::printf("plucks crossing their string within 5 ms of the onset: %d / %zu\n", crossed, score.notes.size());
  EXPECT_EQ(crossed, static_cast<int>(score.notes.size()));
}

TEST(Motion, SameTimeGivesTheSamePose) {
  const Score score = builtin_romance();
  const Fretboard board;
  const Motion m(score, fingering::plan_lowest_fret(score, board), board);
  const MotionFrame a = m.pose(3.3), b = m.pose(1.0), c = m.pose(3.3);
  for (int j = 0; j < kJoints; ++j)
    for (int q = 0; q < 3; ++q)
      EXPECT_EQ(a.pose.q[static_cast<std::size_t>(j)][static_cast<std::size_t>(q)],
                c.pose.q[static_cast<std::size_t>(j)][static_cast<std::size_t>(q)]);
  (void)b;
}

// Two bass notes 4 ms apart (aguado, Nuevo método, lección 39 at 10.0 s: A2 on string 6 by the
// thumb, then C3 on string 5 by the index). No palm move fits in 4 ms, so the plucking palm is
// placed for both strokes at the first onset (palm_group_s) and both strings are crossed on time.
// With a palm move per onset, the index never crossed string 5 (4 notes of that piece not plucked).
TEST(Motion, PlucksAFewMillisecondsApartArePlacedForTogether) {
  const Fretboard board;
  Score score;
  fingering::Plan plan;
  for (int k = 0; k < 3; ++k) {
    const double t = 0.5 + 0.7 * k;
    add_fingered(score, plan, board, t, 0.5, 6, 5, 4, 2, fingering::PluckFinger::kThumb);
    add_fingered(score, plan, board, t + 0.004, 0.5, 5, 3, 2, 2, fingering::PluckFinger::kIndex);
    add_fingered(score, plan, board, t + 0.35, 0.3, 3, 0, 0, 0, fingering::PluckFinger::kMiddle);
  }
  score.length_s = 2.6;
  auto crossed = [&](const MotionOptions& o) {
    const Motion m(score, plan, board, {}, o);
    int n = 0;
    for (std::size_t i = 0; i < score.notes.size(); ++i) {
      const double t = score.notes[i].onset_s;
      const Crossings c = m.crossings(t - 0.01, t + 0.01);
      for (int k = 0; k < c.count; ++k)
        if (c.items[static_cast<std::size_t>(k)].string == plan.notes[i].string) {
          ++n;
          break;
        }
    }
    return n;
  };
  const MotionOptions grouped;
  EXPECT_EQ(crossed(grouped), static_cast<int>(score.notes.size()));
  MotionOptions apart = grouped;
  apart.palm_group_s = 0.0;
  EXPECT_LT(crossed(apart), static_cast<int>(score.notes.size())) << "the passage no longer tests the grouping";
  const Motion m(score, plan, board);
  const FrameFigures fr = check_frames(m, 60.0, m.duration_s());
  EXPECT_EQ(fr.violations[0], 0);
  EXPECT_EQ(fr.violations[1], 0);
}

// Stray presses: frames (every 10 ms) in which a fretting fingertip presses a string it has no
// target on (no planned press of that finger on that string from its press's start to its
// release; a barre's flat index plans the strings above its tip's too). Such a finger stops or mutes a string that
// should ring: a held finger dragged across the next string by the palm moving on for a later note, an idle finger left
// lying on the strings.
struct StrayFigures {
  int frames = 0, stray_frames = 0;
};

StrayFigures stray_presses(const Motion& m, double until_s = 1e9) {
  StrayFigures fig;
  const auto& targets = m.fret_targets();
  for (int k = 0; k * 0.01 < std::min(m.duration_s(), until_s); ++k) {
    const double t = k * 0.01;
    const Contact c = m.contact(t);
    bool stray = false;
    for (int s = 1; s <= kStrings; ++s) {
      const StringContact& sc = c.strings[static_cast<std::size_t>(s - 1)];
      if (sc.finger == 0 || sc.state != PressState::kPressing) continue;
      bool planned = false;
      for (const auto& ft : targets)
        planned |= ft.finger == sc.finger && (ft.string == s || (ft.barre && s < ft.string)) &&
                   t >= ft.pressed_at_s - m.options().press_s - 1e-9 && t < ft.released_s + 1e-9;
      if (!planned && std::getenv("GTR_IK_VERBOSE"))
        std::printf("  stray: finger %d presses string %d at fret %d at %.2f s\n", sc.finger, s, sc.fret, t);
      stray |= !planned;
    }
    ++fig.frames;
    fig.stray_frames += stray;
  }
  return fig;
}

// The built-in piece, with the main search's fingers and with the finger pass's: no fingertip
// presses a string it has no target on. Before the motion lifted held fingers as the palm moves
// off them and kept idle fingers above the strings: 55 of 3,500 frames with the main search's
// fingers, 206 with the pass's (2026-12-25; main's binary).
TEST(Motion, NoFingertipPressesAStringItHasNoTargetOn) {
  const Score score = builtin_romance();
  const Fretboard board;
  for (const bool pass : {false, true}) {
    fingering::HandrixOptions o = fingering::HandrixOptions::preset(fingering::Skill::kIntermediate);
    o.finger_pass.enabled = pass;
    const Motion m(score, fingering::plan_with(fingering::Method::kWindow, score, board, o), board);
    const StrayFigures f = stray_presses(m);
    std::printf("romance (%s): %d of %d frames with a stray press\n", pass ? "finger pass" : "main search",
                f.stray_frames, f.frames);
    EXPECT_EQ(f.stray_frames, 0) << (pass ? "finger pass" : "main search");
  }
}

// A chord built up note by note high on the neck (dyens, Tango en skai at 25.0 s: D3, then B3 and
// G#3 added, then F5, each 86 ms apart, the earlier notes repeated, so held down through the later
// onsets). Each new finger moves the palm; the held fingers must stay on their strings. They used to
// keep the plane they came down in, and the moving palm dragged their fingertips 13-18 mm off.
TEST(Motion, HeldFingersStayOnTheirStringsWhileThePalmMovesForANewOne) {
  const Fretboard board;
  Score score;
  fingering::Plan plan;
  struct N {
    int string, fret, finger;
  };
  const std::vector<std::vector<N>> onsets = {{{5, 17, 2}},
                                              {{3, 16, 1}, {4, 18, 3}, {5, 17, 2}},
                                              {{2, 18, 4}, {3, 16, 1}, {4, 18, 3}, {5, 17, 2}},
                                              {{2, 18, 4}, {3, 16, 1}, {4, 18, 3}, {5, 17, 2}}};
  for (std::size_t k = 0; k < onsets.size(); ++k)
    for (const N& n : onsets[k])
      add_fingered(score, plan, board, 1.0 + 0.0862 * static_cast<double>(k), 0.09, n.string, n.fret, n.finger, 16,
                   n.string >= 4   ? fingering::PluckFinger::kThumb
                   : n.string == 3 ? fingering::PluckFinger::kIndex
                                   : fingering::PluckFinger::kMiddle);
  score.length_s = 2.0;
  const Motion m(score, plan, board);
  const auto& targets = m.fret_targets();
  double worst = 0.0;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const MotionFrame f = m.pose(targets[i].onset_s);
    const double d = glm::length(f.state.tip_world_mm[0][static_cast<std::size_t>(targets[i].finger)] -
                                 m.scene().to_world(m.press_point(i)).mm);
    worst = std::max(worst, d);
    EXPECT_LE(d, 1.0) << "finger " << targets[i].finger << " on string " << targets[i].string << " at "
                      << targets[i].onset_s << " s";
  }
  std::printf("built-up chord: %zu targets, worst fingertip %.2f mm from its press point at an onset\n", targets.size(),
              worst);
  const FrameFigures fr = check_frames(m, 60.0, m.duration_s());
  EXPECT_EQ(fr.violations[0], 0);
  EXPECT_EQ(fr.violations[1], 0);
}

}  // namespace
}  // namespace gtr::ik

namespace gtr::ik {
namespace {

// The notes of `score` (and their fingering) with onsets in [from_s, to_s): one window's motion.
void notes_between(const Score& score, const fingering::Plan& plan, double from_s, double to_s, Score& out,
                   fingering::Plan& out_plan) {
  out = Score{};
  out_plan = fingering::Plan{};
  out_plan.method = plan.method;
  for (std::size_t i = 0; i < score.notes.size(); ++i)
    if (score.notes[i].onset_s >= from_s && score.notes[i].onset_s < to_s)
      out.notes.push_back(score.notes[i]), out_plan.notes.push_back(plan.notes[i]);
  update_length(out);
}

// A seam as perform::PerformanceStream makes one: the built-in piece twice (a second's rest between)
// cut every 2 s, each window's motion planned from its notes and 1.5 s either side. A fretting fingertip planned afresh
// lands somewhere else than the last window left it (an idle finger hovers over a next target the last window never
// saw); taking over from the last window's pose (Motion::take_over_from), it starts exactly where that left it, moves
// no faster than a hand and a finger together may through the lead-in, and is this window's own motion after it.
TEST(Motion, AFingertipIsContinuousWhereTheNextWindowTakesOver) {
  const Fretboard board;
  const Score score = test::repeated_romance(2);
  const fingering::Plan plan = window_plan(score, board);
  const HandLimits limits;
  constexpr double kDt = 1.0 / 240.0, kSide = 1.5;
  double worst_fresh_mm = 0.0, worst_taken_mm = 0.0, worst_speed = 0.0;
  int seams = 0;
  for (double seam = 1.0; seam < score.length_s - 1.0; seam += 2.0) {
    Score a_score, b_score;
    fingering::Plan a_plan, b_plan;
    notes_between(score, plan, seam - 2.0 - kSide, seam + kSide, a_score, a_plan);
    notes_between(score, plan, seam - kSide, seam + 2.0 + kSide, b_score, b_plan);
    if (a_score.notes.empty() || b_score.notes.empty()) continue;
    ++seams;
    const Motion a(a_score, a_plan, board), fresh(b_score, b_plan, board);
    Motion b(b_score, b_plan, board);
    const MotionFrame last = a.pose(seam);
    b.take_over_from(last.pose, seam);
    EXPECT_GT(b.lead_in_end_s(), seam);
    EXPECT_LE(b.lead_in_end_s(), seam + Motion::kMaxLeadInS);
    const MotionFrame own = fresh.pose(seam);
    MotionFrame before = last;
    for (std::size_t f = 1; f < kFingers; ++f) {
      worst_fresh_mm =
          std::max(worst_fresh_mm, glm::length(own.state.tip_world_mm[0][f] - last.state.tip_world_mm[0][f]));
    }
    for (double t = seam; t < b.lead_in_end_s() + kDt; t += kDt) {
      const MotionFrame now = b.pose(t);
      for (std::size_t f = 1; f < kFingers; ++f) {
        const double step = glm::length(now.state.tip_world_mm[0][f] - before.state.tip_world_mm[0][f]);
        if (t == seam)
          worst_taken_mm = std::max(worst_taken_mm, step);
        else
          worst_speed = std::max(worst_speed, step / kDt);
      }
      before = now;
    }
    // After the lead-in, the window's own motion, exactly.
    const double after = b.lead_in_end_s() + 0.01;
    const MotionFrame mine = b.pose(after), theirs = fresh.pose(after);
    for (std::size_t f = 1; f < kFingers; ++f)
      EXPECT_EQ(mine.state.tip_world_mm[0][f], theirs.state.tip_world_mm[0][f]) << seam;
  }
  std::printf(
      "%d seams: a fretting fingertip planned afresh lands up to %.1f mm from where the last window left it; taken "
      "over %.4f mm, "
      "then at most %.0f mm/s through the lead-in\n",
      seams, worst_fresh_mm, worst_taken_mm, worst_speed);
  EXPECT_GE(seams, 5);
  EXPECT_GT(worst_fresh_mm, 5.0) << "the seams should jump without the take-over (else this test shows nothing)";
  EXPECT_LT(worst_taken_mm, 1e-6);
  EXPECT_LE(worst_speed, limits.hand_speed_mm_s + limits.finger_speed_mm_s);
}

}  // namespace
// Two notes of one chord at one fret on neighbouring strings, under one finger: its pad, between
// the strings, presses both (as players take a two-string partial barre), and the fingers beyond
// them reach theirs. Giuliani, Op. 48 No. 21 at 62 s: A3, E3 under the index at fret 2 (the plan's
// barre), C#3 s5f4 with the ring, A2 s6f5 with the little finger, four times. The index used to
// lie flat from string 1 to string 4, and from that palm the ring and little fingers missed by
// 13.6 and 49.3 mm in all four. The second chord is the finger pass's (the ring on s4-s5 at
// fret 7, the barre not set): one fingertip for two strings used to press only one of them.
TEST(Motion, TwoNotesUnderOneFingertipAtOneFretArePressedTogether) {
  const Fretboard board;
  struct Spot {
    int string, fret, finger;
  };
  const std::vector<std::pair<std::vector<Spot>, bool>> chords = {
      {{{3, 2, 1}, {4, 2, 1}, {5, 4, 3}, {6, 5, 4}}, true}, {{{2, 5, 1}, {3, 6, 2}, {4, 7, 3}, {5, 7, 3}}, false}};
  for (const auto& [chord, barre] : chords) {
    Score score;
    fingering::Plan plan;
    for (int k = 0; k < 4; ++k)
      for (const Spot& sp : chord) {
        Note n;
        n.onset_s = 1.0 + 0.667 * k;
        n.duration_s = 0.667;
        n.pitch = board.pitch(sp.string, sp.fret);
        score.notes.push_back(n);
        fingering::NoteFingering f;
        f.string = sp.string, f.fret = sp.fret, f.finger = sp.finger, f.hand_position = chord[0].fret;
        f.barre = barre && sp.finger == 1;
        f.pluck = sp.string >= 4 ? fingering::PluckFinger::kThumb : fingering::PluckFinger::kIndex;
        plan.notes.push_back(f);
      }
    score.length_s = 4.0;
    const Motion m(score, plan, board);
    int pressing = 0;
    for (std::size_t i = 0; i < score.notes.size(); ++i) {
      const Contact c = m.contact(score.notes[i].onset_s);
      const StringContact& sc = c.strings[static_cast<std::size_t>(plan.notes[i].string - 1)];
      const bool ok =
          sc.state == PressState::kPressing && sc.finger == plan.notes[i].finger && sc.fret == plan.notes[i].fret;
      pressing += ok;
      EXPECT_TRUE(ok) << "string " << plan.notes[i].string << " fret " << plan.notes[i].fret << " at "
                      << score.notes[i].onset_s << ": finger " << sc.finger << " fret " << sc.fret;
    }
    std::printf("%s: %d of %zu notes pressed at their onsets\n", barre ? "partial barre" : "ring on two strings",
                pressing, score.notes.size());
    // Until the last chord has been let go (after it, the fingers drifting home can lie on the
    // strings: noticed, not part of this test).
    EXPECT_EQ(stray_presses(m, 3.7).stray_frames, 0);
  }
}

// A Motion keeps its own copy of the board it was planned on: a stream hands its windows' motions on
// (the picture, the BVH writer) past the life of the board they were made with. Here the caller's
// board is replaced after the motion was made (a capo put on): the motion still plays the board it
// was planned on.
TEST(Motion, AMotionDoesNotReadTheCallersBoardAfterItIsMade) {
  const Score score = builtin_romance();
  const Fretboard kept;
  const fingering::Plan plan = fingering::plan_window(score, kept);
  const Motion reference(score, plan, kept);
  Fretboard board;
  const Motion m(score, plan, board);
  GuitarSpec capo = GuitarSpec::classical();
  capo.capo = 5;
  board = Fretboard(capo);
  int compared = 0;
  for (double t = 0.5; t < 30.0; t += 0.25) {
    const Contact a = m.contact(t), b = reference.contact(t);
    for (std::size_t s = 0; s < a.strings.size(); ++s) {
      EXPECT_EQ(a.strings[s].finger, b.strings[s].finger) << t;
      EXPECT_EQ(a.strings[s].fret, b.strings[s].fret) << t;
      compared += b.strings[s].finger != 0;
    }
  }
  EXPECT_GT(compared, 50);
}

}  // namespace gtr::ik
