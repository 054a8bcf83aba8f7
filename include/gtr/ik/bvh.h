// BVH export of the animation (the Biovision Hierarchy format animators and Blender's importer
// read): HIERARCHY with every joint of both arms and hands (OFFSETs from the rest pose, CHANNELS),
// then MOTION with one frame per 1/fps.
//
// Units are millimetres (in Blender's BVH import set Scale to 0.001 for metres); the world frame is
// Y up, as BVH expects (frames.h: +x the player's left, +z forward). The root (Chest) has six
// channels (position then Zrotation Xrotation Yrotation; OFFSET 0, so the position is absolute, as
// Blender reads it, and additive, as the format's text says), every other joint three rotations in the
// order "Zrotation Xrotation Yrotation": R_local = Rz Rx Ry, in degrees, exactly the skeleton's local
// rotation (skeleton.h), so Blender shows the pose the solver computed.
//
// Channels are continuous over time: a rotation has two Euler triples, (z, x, y) and
// (z + 180, 180 - x, y + 180), each also up to whole turns; every frame takes the one nearest the
// frame before, so tools that interpolate, resample or blend keys never spin a joint through half
// a turn where the pose barely moved. A hinge about one of the BVH axes (finger PIP and DIP, the
// elbow) writes its angle on that channel alone; its other two stay 0.
#pragma once

#include <cstdio>
#include <glm/glm.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "gtr/ik/motion.h"
#include "gtr/ik/motion_sequence.h"
#include "gtr/ik/skeleton.h"

namespace gtr::ik {

// The whole animation as BVH text: frames at t = k / fps for k = 0 .. ceil(duration * fps), of one
// motion or of a stream's windows (MotionSequence).
std::string bvh_text(const Motion& motion, double fps = 60.0);
std::string bvh_text(const MotionSequence& hands, double fps = 60.0);
// The same, written through gtr::write_file_atomically (throws InputError naming the path).
void write_bvh(const std::string& path, const Motion& motion, double fps = 60.0);
void write_bvh(const std::string& path, const MotionSequence& hands, double fps = 60.0);
// write_bvh of a stream's windows as they come (`pose`): the frames go to a temporary as soon as
// the windows that pose them are known, so the windows behind them can be dropped
// (MotionSequence::drop_before) and neither the motion nor the text grows with the piece; commit()
// writes the header (it counts the frames) and the frames to `path` (temporary, then renamed).
// The same bytes as write_bvh of all the windows. Throws InputError naming the path.
class BvhStreamWriter {
 public:
  BvhStreamWriter(std::string path, double fps = 60.0);
  ~BvhStreamWriter();
  BvhStreamWriter(const BvhStreamWriter&) = delete;
  BvhStreamWriter& operator=(const BvhStreamWriter&) = delete;
  // Writes the frames before t; `hands` must still hold the windows that pose them.
  void write_until(const MotionSequence& hands, double t);
  // The first frame not yet written (the windows before it may go).
  double next_frame_s() const { return next_ / fps_; }
  // The rest, to ceil(hands.duration_s() * fps), and the file.
  void commit(const MotionSequence& hands);

 private:
  void write_frames(const MotionSequence& hands, int end);
  std::string path_, body_path_;
  double fps_;
  std::FILE* body_ = nullptr;
  int next_ = 0;
  std::vector<double> channels_;
};

// One frame's channel values (the MOTION line) of a pose, in HIERARCHY order, in degrees.
// `previous`: the frame before (same layout), whose values the Euler triples are chosen nearest
// to; without it, each triple has its middle (X) angle within +-90 and the others within +-180.
std::vector<double> bvh_channels(const Skeleton& skeleton, const Pose& pose,
                                 const std::vector<double>* previous = nullptr);

// A parsed BVH file (enough of the format to check what we write and to read others' files).
struct BvhJoint {
  std::string name;
  int parent = -1;
  glm::dvec3 offset{0.0};
  std::vector<std::string> channels;  // e.g. "Xposition", "Zrotation"
  bool end_site = false;              // an End Site (no channels)
};
struct BvhDocument {
  std::vector<BvhJoint> joints;  // in file order; End Sites included with end_site = true
  int frame_count = 0;
  double frame_time_s = 0.0;
  std::vector<std::vector<double>> frames;  // frame_count rows of all channels
  int channel_count() const;
};
// Throws gtr::InputError naming `source` and the line of the first problem.
BvhDocument parse_bvh(std::string_view text, const std::string& source);
// World positions of every joint (End Sites included) in one frame of a parsed document.
std::vector<glm::dvec3> bvh_forward_kinematics(const BvhDocument& doc, int frame);

}  // namespace gtr::ik
