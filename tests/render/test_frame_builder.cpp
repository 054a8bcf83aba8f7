// The adapter from pose and performance to FrameInput (no GL).
#include <gtest/gtest.h>

#include <cmath>

#include "gtr/render/frame_builder.h"
#include "render_fixture.h"

namespace gtr::render {
namespace {

using test::Piece;

TEST(FrameBuilder, KeepAboveBoardLiftsPointsInsideTheBoardOnly) {
  Piece p;
  ik::Skeleton sk;
  ik::Scene scene(sk, p.board);
  const double y = p.board.fret_y_mm(5) - 5.0;
  const glm::dvec3 inside = scene.to_world(ik::FretboardPoint(0.0, y, -3.0)).mm;
  const glm::dvec3 lifted = scene.to_fretboard(ik::WorldPoint(keep_above_board(scene, inside, 6.0))).mm;
  EXPECT_NEAR(lifted.z, 6.0, 1e-9);
  EXPECT_NEAR(lifted.x, 0.0, 1e-9);
  EXPECT_NEAR(lifted.y, y, 1e-9);
  // Above the surface already: untouched. Behind the neck (the thumb): untouched.
  for (double z : {8.0, -30.0}) {
    const glm::dvec3 w = scene.to_world(ik::FretboardPoint(3.0, y, z)).mm;
    EXPECT_LT(glm::length(keep_above_board(scene, w, 6.0) - w), 1e-9) << z;
  }
  // Beside the board (off its edge by a hand's width) nothing is lifted.
  const glm::dvec3 off = scene.to_world(ik::FretboardPoint(80.0, y, -3.0)).mm;
  EXPECT_LT(glm::length(keep_above_board(scene, off, 6.0) - off), 1e-9);
}

// The drawn hand is the IK pose: the index fingertip capsule ends at the motion's fingertip, and
// no finger sphere of either hand dips under the fretboard surface.
TEST(FrameBuilder, HandCapsulesComeFromThePoseAndStayAboveTheBoard) {
  Piece p;
  p.add(2, 5, 1, 0.5, 1.0);
  p.add(3, 7, 3, 1.0, 0.5);
  ik::Motion motion(p.score, p.plan, p.board);
  const ik::Scene& scene = motion.scene();
  for (double t : {0.2, 0.5, 0.75, 1.0, 1.3}) {
    const ik::MotionFrame mf = motion.pose(t);
    FrameInput in;
    add_guitarist(scene, mf.state, motion.options().fingertip_radius_mm, in);
    ASSERT_GT(in.capsules.size(), 40u);
    const glm::vec3 tip(mf.state.tip_world_mm[0][1]);
    double best = 1e9;
    for (const Capsule& c : in.capsules) best = std::min(best, static_cast<double>(glm::length(c.b_world_mm - tip)));
    EXPECT_LT(best, 0.05) << "index tip capsule at t=" << t;
    for (const Capsule& c : in.capsules) {
      if (c.material != Material::kSkin) continue;
      for (const glm::vec3& e : {c.a_world_mm, c.b_world_mm}) {
        const glm::dvec3 q = scene.to_fretboard(ik::WorldPoint(glm::dvec3(e))).mm;
        const bool over_board = q.y > 0 && q.y < p.board.fret_y_mm(19) && std::abs(q.x) < 25.0;
        if (over_board && q.z > -12.0) {
          EXPECT_GE(q.z, c.radius_mm - 1e-3) << "t=" << t << " y=" << q.y;
        }
      }
    }
  }
}

TEST(FrameBuilder, StringsVibrateAfterAPluckAndStopWhenDamped) {
  Piece p;
  p.add(6, 0, 0, 0.0, 2.0);
  p.add(1, 3, 3, 0.0, 0.2);
  std::vector<SoundEvent> ev;
  ev.push_back({0.0, 6, 40, 0.8f, SoundKind::kPluck});
  ev.push_back({0.0, 1, 67, 0.8f, SoundKind::kPluck});
  ev.push_back({0.2, 1, 67, 0.8f, SoundKind::kDamp});
  PerformanceView view(p.score, p.plan, p.board, ev, {});
  EXPECT_EQ(view.string_at(6, -0.1).amplitude_mm, 0.0f);
  const float a1 = view.string_at(6, 0.1).amplitude_mm, a2 = view.string_at(6, 1.5).amplitude_mm;
  EXPECT_GT(a1, 1.0f);
  EXPECT_LT(a2, a1);
  EXPECT_GT(a2, 0.2f * a1);
  EXPECT_EQ(view.string_at(6, 0.1).stopped_fret, 0);
  EXPECT_EQ(view.string_at(1, 0.1).stopped_fret, 3);
  EXPECT_LT(view.string_at(1, 0.4).amplitude_mm, 0.01f * view.string_at(1, 0.19).amplitude_mm);
  // Consecutive frames at 60 fps show different displacements (the phase moves).
  const StringVibration f0 = view.string_at(6, 0.5), f1 = view.string_at(6, 0.5 + 1.0 / 60);
  EXPECT_GT(std::abs(f0.amplitude_mm * std::cos(f0.phase_rad) - f1.amplitude_mm * std::cos(f1.phase_rad)), 0.05f);
  EXPECT_EQ(view.string_at(3, 0.5).amplitude_mm, 0.0f);  // never plucked
}

// `play` with its window streams: each window's sounds and verdicts join the view as they come,
// and the view then draws what it would have drawn from the whole performance.
TEST(FrameBuilder, WindowsAddedOneByOneShowWhatTheWholePerformanceShows) {
  Piece p;
  p.add(6, 0, 0, 0.0, 2.0);
  p.add(1, 3, 3, 0.0, 0.2);
  p.add(2, 5, 1, 1.0, 0.5);
  std::vector<SoundEvent> first, second;
  first.push_back({0.0, 6, 40, 0.8f, SoundKind::kPluck});
  first.push_back({0.0, 1, 67, 0.8f, SoundKind::kPluck});
  first.push_back({0.2, 1, 67, 0.8f, SoundKind::kDamp});
  second.push_back({1.0, 2, p.board.pitch(2, 5), 0.7f, SoundKind::kPluck});
  std::vector<SoundEvent> all = first;
  all.insert(all.end(), second.begin(), second.end());
  const PerformanceView whole(p.score, p.plan, p.board, all, {});
  PerformanceView streamed(p.score, p.plan, p.board, {}, {});
  EXPECT_EQ(streamed.string_at(6, 0.1).amplitude_mm, 0.0f);  // nothing performed yet
  streamed.add_sounded(first);
  streamed.set_outcomes(0, {1, 1});
  streamed.add_sounded(second);
  streamed.set_outcomes(2, {-1});  // the perform stage's verdict, not matched from the events
  EXPECT_EQ(streamed.outcomes(), (std::vector<int>{1, 1, -1}));
  for (int s = 1; s <= kStrings; ++s)
    for (double t : {0.1, 0.3, 1.2, 1.9}) {
      EXPECT_EQ(streamed.string_at(s, t).amplitude_mm, whole.string_at(s, t).amplitude_mm) << s << " " << t;
      EXPECT_EQ(streamed.string_at(s, t).stopped_fret, whole.string_at(s, t).stopped_fret) << s << " " << t;
    }
  // Out of order (not what the stream does): sorted in again.
  PerformanceView backwards(p.score, p.plan, p.board, {}, {});
  backwards.add_sounded(second);
  backwards.add_sounded(first);
  for (int s = 1; s <= kStrings; ++s)
    EXPECT_EQ(backwards.string_at(s, 1.2).amplitude_mm, whole.string_at(s, 1.2).amplitude_mm) << s;
}

TEST(FrameBuilder, HitsMissesTargetsAndTab) {
  Piece p;
  p.add(2, 5, 1, 0.5, 0.5);
  p.add(3, 7, 3, 1.0, 0.5);
  std::vector<SoundEvent> ev;
  ev.push_back({0.5, 2, p.board.pitch(2, 5), 0.7f, SoundKind::kPluck});
  ev.push_back({1.0, 3, p.board.pitch(3, 6), 0.7f, SoundKind::kPluck});  // the wrong fret sounded
  PerformanceView view(p.score, p.plan, p.board, ev, {"Test piece", "novice", 2, "window"});
  EXPECT_EQ(view.outcomes(), (std::vector<int>{1, -1}));
  FrameInput in;
  view.build(0.2, in);
  ASSERT_EQ(in.targets.size(), 2u);
  EXPECT_EQ(in.targets[0].string, 2);
  EXPECT_EQ(in.targets[0].fret, 5);
  EXPECT_NEAR(in.targets[0].lead_s, 0.3f, 1e-6);
  EXPECT_TRUE(in.marks.empty());
  view.build(1.1, in);
  ASSERT_EQ(in.marks.size(), 2u);
  EXPECT_TRUE(in.marks[0].hit);
  EXPECT_FALSE(in.marks[1].hit);
  EXPECT_EQ(in.tab.size(), 2u);
  EXPECT_EQ(in.tab[1].state, -1);
  EXPECT_EQ(in.hud[0], "Test piece");
  EXPECT_NE(in.hud[2].find("hit 1  missed 1"), std::string::npos) << in.hud[2];
  // The clock counts against the score's length, or the video's when given (its ring-out after the
  // last note): a video used to show 0:06.2 / 0:04.3 in its last two seconds.
  EXPECT_EQ(in.hud.back(), "0:01.1 / 0:01.5");
  PerformanceView video(p.score, p.plan, p.board, ev, {"Test piece", "novice", 2, "window", 3.5});
  video.build(3.2, in);
  EXPECT_EQ(in.hud.back(), "0:03.2 / 0:03.5");
  EXPECT_NEAR(in.progress, 3.2 / 3.5, 1e-6);
  view.build(2.0, in);
  EXPECT_EQ(in.hud.back(), "0:02.0 / 0:02.0");
}

}  // namespace
}  // namespace gtr::render
