// BVH export: the file parses back with every joint, frame and channel, and forward kinematics of
// its angles reproduces the solver's fingertips.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>

#include "gtr/core/builtin_piece.h"
#include "gtr/core/error.h"
#include "gtr/core/guitar.h"
#include "gtr/fingering/evaluate.h"
#include "gtr/fingering/handrix.h"
#include "gtr/fingering/planner.h"
#include "gtr/ik/bvh.h"
#include "gtr/ik/motion_sequence.h"
#include "scratch.h"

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
        EXPECT_LT(glm::length(pos[k] -
                              f.state.tip_world_mm[static_cast<std::size_t>(side)][static_cast<std::size_t>(finger)]),
                  1e-3)
            << name << " frame " << frame;
      }
  }
}

// Three motions of the built-in piece (two fingerings) taking over at 4 s and 9 s, as a stream's
// windows do.
MotionSequence three_windows() {
  const Score score = builtin_romance();
  static const Fretboard board;  // the motions point at it
  const fingering::HandrixOptions o;
  auto window = std::make_shared<const Motion>(score, fingering::plan_window(score, board, o), board);
  auto lowest =
      std::make_shared<const Motion>(score, fingering::plan_with(fingering::Method::kLowest, score, board, o), board);
  MotionSequence hands(window);
  hands.add(4.0, lowest);
  hands.add(9.0, window);
  return hands;
}

// The BVH written as the windows come, dropping the windows behind the frames written, is the
// file written from all the windows at the end, byte for byte; and no more than two windows are
// ever held.
TEST(Bvh, WrittenAsTheWindowsComeItIsTheWholeFile) {
  const MotionSequence all = three_windows();
  const std::string whole = bvh_text(all, 30.0);
  const std::filesystem::path dir = test::removed_after_a_clean_run(std::filesystem::temp_directory_path() /
                                                                    ("gtr_bvh_stream_" + std::to_string(::getpid())));
  const std::string path = (dir / "streamed.bvh").string();
  {
    BvhStreamWriter out(path, 30.0);
    MotionSequence held;
    std::size_t most = 0;
    for (const MotionSequence::Segment& seg : all.segments()) {
      held.add(seg.from_s, seg.motion);
      out.write_until(held, seg.from_s);
      held.drop_before(out.next_frame_s());
      most = std::max(most, held.segments().size());
      EXPECT_FALSE(std::filesystem::exists(path)) << "nothing at the final name before commit";
    }
    EXPECT_LE(most, 2u);
    EXPECT_EQ(held.duration_s(), all.duration_s()) << "the dropped windows still count in the piece's length";
    EXPECT_GE(held.kept_from_s(), 9.0);
    out.commit(held);
  }
  std::ifstream in(path, std::ios::binary);
  const std::string streamed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(streamed, whole);
  // Nothing else left beside it (the frames' temporary is gone).
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);
}

// A writer destroyed before its commit (an error on the way) leaves nothing behind.
TEST(Bvh, AStreamedBvhNotCommittedLeavesNoFile) {
  const std::filesystem::path dir = test::removed_after_a_clean_run(std::filesystem::temp_directory_path() /
                                                                    ("gtr_bvh_abort_" + std::to_string(::getpid())));
  const MotionSequence all = three_windows();
  {
    BvhStreamWriter out((dir / "x.bvh").string(), 30.0);
    out.write_until(all, 5.0);
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  EXPECT_THROW(BvhStreamWriter((dir / "no_such_folder" / "x.bvh").string()), InputError);
}

// Dropping the windows behind a time keeps every pose from that time on, and says where it starts.
TEST(Bvh, AMotionSequenceDroppingWhatIsBehindPosesTheSameAfter) {
  const MotionSequence all = three_windows();
  MotionSequence kept = three_windows();
  EXPECT_EQ(kept.kept_from_s(), -std::numeric_limits<double>::infinity());
  kept.drop_before(6.5);
  EXPECT_EQ(kept.segments().size(), 2u);
  EXPECT_EQ(kept.kept_from_s(), 4.0);
  for (double t = 4.0; t < all.duration_s(); t += 0.37) {
    const MotionFrame a = all.pose(t), b = kept.pose(t);
    for (int j = 0; j < kJoints; ++j)
      EXPECT_EQ(a.pose.q[static_cast<std::size_t>(j)], b.pose.q[static_cast<std::size_t>(j)]) << t;
  }
  EXPECT_EQ(kept.duration_s(), all.duration_s());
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

std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The largest step of any rotation channel between two frames (degrees), and where.
struct Step {
  double deg = 0.0;
  std::string channel;
  int frame = 0;
};
Step biggest_rotation_step(const BvhDocument& doc) {
  std::vector<std::string> names;
  for (const auto& j : doc.joints)
    for (const auto& c : j.channels) names.push_back(j.name + " " + c);
  Step worst;
  for (std::size_t f = 1; f < doc.frames.size(); ++f)
    for (std::size_t c = 0; c < names.size(); ++c) {
      if (names[c].find("rotation") == std::string::npos) continue;
      const double d = std::abs(doc.frames[f][c] - doc.frames[f - 1][c]);
      if (d > worst.deg) worst = {d, names[c], static_cast<int>(f)};
    }
  return worst;
}

// The optimiser's own plan (window mode, intermediate player).
Motion motion_of(const Score& score, const Fretboard& board) {
  return Motion(score,
                fingering::plan_with(fingering::Method::kWindow, score, board,
                                     fingering::HandrixOptions::preset(fingering::Skill::kIntermediate)),
                board);
}

// The built-in piece: no channel steps more than 30 degrees from one frame to the next (540
// steps did, up to 180: PIP flexion past 90 degrees and the elbow flipped to the other Euler
// triple); hinges write their one angle (the other channels exactly 0); the pose is unchanged.
TEST(Bvh, ChannelsAreContinuousAndHingesStayOnTheirAxis) {
  const Score score = builtin_romance();
  const Fretboard board;
  const Motion m = motion_of(score, board);
  const BvhDocument doc = parse_bvh(bvh_text(m, 60.0), "romance.bvh");
  const Step worst = biggest_rotation_step(doc);
  std::printf("romance: largest channel step %.2f deg (%s, frame %d)\n", worst.deg, worst.channel.c_str(), worst.frame);
  EXPECT_LE(worst.deg, 30.0) << worst.channel << " at frame " << worst.frame;
  std::size_t c = 0;
  int hinge_channels_checked = 0;
  for (const auto& j : doc.joints) {
    const bool hinge =
        !j.end_site && (j.name.find("PIP") != std::string::npos || j.name.find("DIP") != std::string::npos ||
                        j.name.find("Elbow") != std::string::npos);
    if (hinge) {
      ASSERT_EQ(j.channels.size(), 3u);
      for (std::size_t k = 0; k < 3; ++k) {
        if (j.channels[k] == "Xrotation") continue;  // the flexion axis (radial, the world x at rest)
        for (const auto& row : doc.frames) ASSERT_EQ(row[c + k], 0.0) << j.name << " " << j.channels[k];
        ++hinge_channels_checked;
      }
    }
    c += j.channels.size();
  }
  EXPECT_EQ(hinge_channels_checked, 2 * 2 * (1 + 2 * 4));  // 2 channels x 2 arms x (elbow + PIP, DIP of 4 fingers)
  const Skeleton& s = m.skeleton();
  for (int frame = 0; frame < doc.frame_count; frame += 97) {
    const auto pos = bvh_forward_kinematics(doc, frame);
    const MotionFrame f = m.pose(frame / 60.0);
    for (std::size_t k = 0; k < doc.joints.size(); ++k)
      for (int side = 0; side < 2; ++side)
        for (int finger = 0; finger < kFingers; ++finger)
          if (doc.joints[k].name == s.joint(finger_joint(static_cast<Side>(side), finger, 2)).name + "_End") {
            EXPECT_LT(
                glm::length(pos[k] -
                            f.state.tip_world_mm[static_cast<std::size_t>(side)][static_cast<std::size_t>(finger)]),
                1e-3)
                << doc.joints[k].name << " frame " << frame;
          }
  }
}

// Of the two Euler triples, the one nearest the frame before: a shoulder raised through 90
// degrees about one axis (where Rz Rx Ry's X angle turns back) keeps every channel moving by
// the step it was given, and whole turns are unwrapped.
TEST(Bvh, TheTripleNearestThePreviousFrameAcrossTheFlipAndWholeTurns) {
  const Skeleton s;
  const int shoulder = joint_index(Side::kLeft, kShoulder);
  Pose pose;
  std::vector<double> prev, now;
  double biggest = 0.0;
  for (int deg = 60; deg <= 170; ++deg) {
    pose.q[static_cast<std::size_t>(shoulder)][0] = deg * std::numbers::pi / 180.0;
    pose.q[static_cast<std::size_t>(shoulder)][1] = 0.3;
    now = bvh_channels(s, pose, prev.empty() ? nullptr : &prev);
    if (!prev.empty())
      for (std::size_t c = 3; c < now.size(); ++c) biggest = std::max(biggest, std::abs(now[c] - prev[c]));
    prev = now;
  }
  EXPECT_LT(biggest, 5.0) << "a 1-degree step made a channel jump (the other triple is 180 degrees away)";
  // Without a previous frame the middle angle is within +-90.
  const auto alone = bvh_channels(s, pose);
  for (std::size_t c = 4; c < alone.size(); c += 3) EXPECT_LE(std::abs(alone[c]), 90.0 + 1e-9);
  // A previous frame a whole turn away: the same rotation, written next to it.
  std::vector<double> turned = alone;
  for (std::size_t c = 3; c < turned.size(); ++c) turned[c] += 720.0;
  const auto near = bvh_channels(s, pose, &turned);
  for (std::size_t c = 3; c < near.size(); ++c)
    if (alone[c] != 0.0) {  // not a hinge's off-axis zeros
      EXPECT_NEAR(near[c], turned[c], 1e-6) << c;
    }
}

// A real piece through `guitarist pose`: tests/app/test_cli.cpp (Cli.PoseBvhChannelsAreContinuousOnARealPiece).

// Blender (Debian's `blender`, headless) imports the file, and its armature's fingertips are where
// the program's own forward kinematics puts them (within 1 mm) at sampled frames.
TEST(Bvh, BlenderImportsItWithTheFingertipsWhereOurForwardKinematicsPutsThem) {
  if (std::system("command -v blender >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "blender not installed (Debian: blender); skipping the Blender import check";
  const Score score = builtin_romance();
  const Fretboard board;
  const Motion m = motion_of(score, board);
  namespace fs = std::filesystem;
  const fs::path dir =
      test::removed_after_a_clean_run(fs::temp_directory_path() / ("gtr_blender_" + std::to_string(::getpid())));
  fs::create_directories(dir);
  const fs::path bvh = dir / "romance.bvh", out = dir / "tips.txt";
  write_bvh(bvh.string(), m, 60.0);
  const int frames = static_cast<int>(std::ceil(m.duration_s() * 60.0)) + 1;
  const std::vector<int> sampled{0, 1, 250, 700, 1025, 1500, frames - 1};
  std::string cmd = "blender -b --factory-startup --python-exit-code 1 -P '" + std::string(GTR_SOURCE_DIR) +
                    "/tests/ik/blender_fingertips.py' -- '" + bvh.string() + "'";
  for (int f : sampled) cmd += " " + std::to_string(f);
  cmd += " >'" + out.string() + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << read_text(out);
  std::map<std::pair<std::string, int>, glm::dvec3> blender;
  std::istringstream lines(read_text(out));
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("TIP ", 0) != 0) continue;
    std::istringstream in(line.substr(4));
    std::string bone;
    int frame = 0;
    glm::dvec3 p;
    in >> bone >> frame >> p.x >> p.y >> p.z;
    blender[{bone, frame}] = p;
  }
  const Skeleton& s = m.skeleton();
  int checked = 0;
  double worst = 0.0;
  for (int frame : sampled) {
    const MotionFrame f = m.pose(frame / 60.0);
    for (int side = 0; side < 2; ++side)
      for (int finger = 0; finger < kFingers; ++finger) {
        const std::string bone = s.joint(finger_joint(static_cast<Side>(side), finger, 2)).name;
        const auto it = blender.find({bone, frame});
        ASSERT_NE(it, blender.end()) << bone << " frame " << frame << " missing from Blender's output:\n"
                                     << read_text(out);
        const double d = glm::length(
            it->second - f.state.tip_world_mm[static_cast<std::size_t>(side)][static_cast<std::size_t>(finger)]);
        worst = std::max(worst, d);
        EXPECT_LE(d, 1.0) << bone << " frame " << frame;
        ++checked;
      }
  }
  std::printf("blender: %d fingertips at %zu frames, largest distance %.4f mm\n", checked, sampled.size(), worst);
  EXPECT_EQ(checked, 2 * kFingers * static_cast<int>(sampled.size()));
}

}  // namespace
}  // namespace gtr::ik
