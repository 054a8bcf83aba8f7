// BVH export: the file parses back with every joint, frame and channel, and forward kinematics of
// its angles reproduces the solver's fingertips.
#include <gtest/gtest.h>

#include <cmath>

#include "gtr/core/error.h"
#include "gtr/ik/bvh.h"

namespace gtr::ik {
namespace {

Score two_notes() {
  Score s;
  s.notes.push_back({0.2, 0.4, 67, 80, 0, 0});  // G4: string 1 fret 3
  s.notes.push_back({0.7, 0.4, 50, 80, 0, 0});  // D3: open string 4
  s.length_s = 1.1;
  return s;
}

fingering::Plan plan_for(const Score&) {
  fingering::Plan p;
  fingering::NoteFingering a;
  a.string = 1, a.fret = 3, a.finger = 3, a.hand_position = 1, a.pluck = fingering::PluckFinger::kIndex;
  fingering::NoteFingering b;
  b.string = 4, b.fret = 0, b.finger = 0, b.hand_position = 1, b.pluck = fingering::PluckFinger::kThumb;
  p.notes = {a, b};
  return p;
}

TEST(Bvh, ParsesBackAndItsAnglesGiveTheFingertips) {
  const Score score = two_notes();
  const Fretboard board;
  const Motion m(score, plan_for(score), board);
  const std::string text = bvh_text(m, 60.0);
  const BvhDocument doc = parse_bvh(text, "test.bvh");
  int joints = 0, ends = 0;
  for (const auto& j : doc.joints) (j.end_site ? ends : joints) += 1;
  EXPECT_EQ(joints, kJoints);
  EXPECT_EQ(ends, 2 * kFingers);
  EXPECT_EQ(doc.frame_count, static_cast<int>(std::ceil(m.duration_s() * 60.0)) + 1);
  EXPECT_NEAR(doc.frame_time_s, 1.0 / 60.0, 1e-6);
  EXPECT_EQ(doc.channel_count(), 6 + 3 * (kJoints - 1));
  for (const auto& row : doc.frames) ASSERT_EQ(static_cast<int>(row.size()), doc.channel_count());
  const Skeleton& s = m.skeleton();
  for (int frame : {0, 15, 30, 45, doc.frame_count - 1}) {
    const auto pos = bvh_forward_kinematics(doc, frame);
    const MotionFrame f = m.pose(frame / 60.0);
    for (int side = 0; side < 2; ++side)
      for (int finger = 0; finger < kFingers; ++finger) {
        const std::string name = s.joint(finger_joint(static_cast<Side>(side), finger, 2)).name + "_End";
        std::size_t k = 0;
        while (k < doc.joints.size() && doc.joints[k].name != name) ++k;
        ASSERT_LT(k, doc.joints.size()) << name;
        EXPECT_LT(glm::length(pos[k] - f.state.tip_world_mm[static_cast<std::size_t>(side)][static_cast<std::size_t>(finger)]), 1e-3)
            << name << " frame " << frame;
      }
  }
}

TEST(Bvh, BadInputNamesTheLine) {
  try {
    parse_bvh("HIERARCHY\nROOT Chest\n{\n  OFFSET 0 x 0\n", "bad.bvh");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.bvh: line 4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_bvh("", "empty.bvh"), InputError);
}

}  // namespace
}  // namespace gtr::ik
