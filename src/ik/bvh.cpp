#include "gtr/ik/bvh.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <utility>

#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"

namespace gtr::ik {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

void append_number(std::string& out, double v) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.6f", std::abs(v) < 5e-7 ? 0.0 : v);
  out.append(buf, static_cast<std::size_t>(n));
}

std::vector<std::vector<int>> children_of(const Skeleton& s) {
  std::vector<std::vector<int>> c(kJoints);
  for (int j = 1; j < kJoints; ++j) c[static_cast<std::size_t>(s.joint(j).parent)].push_back(j);
  return c;
}

void write_joint(const Skeleton& s, const std::vector<std::vector<int>>& children, int j, int depth, std::string& out) {
  const std::string pad(static_cast<std::size_t>(2 * depth), ' ');
  const JointDef& d = s.joint(j);
  // The root's OFFSET is 0 and its position channels hold where it is: importers that read root
  // positions as absolute (Blender, MotionBuilder, as CMU's files do) and those that add them to
  // the OFFSET (the format's text) then agree.
  glm::dvec3 offset = j == 0 ? glm::dvec3(0.0) : d.offset_mm;
  out += pad + (j == 0 ? "ROOT " : "JOINT ") + d.name + "\n" + pad + "{\n" + pad + "  OFFSET ";
  for (int k = 0; k < 3; ++k) {
    append_number(out, offset[k]);
    out += k < 2 ? " " : "\n";
  }
  out += pad + (j == 0 ? "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                       : "  CHANNELS 3 Zrotation Xrotation Yrotation\n");
  for (int c : children[static_cast<std::size_t>(j)]) write_joint(s, children, c, depth + 1, out);
  if (d.has_tip) {
    const glm::dvec3 tip = d.bone_dir * d.bone_length_mm;
    out += pad + "  End Site\n" + pad + "  {\n" + pad + "    OFFSET ";
    for (int k = 0; k < 3; ++k) {
      append_number(out, tip[k]);
      out += k < 2 ? " " : "\n";
    }
    out += pad + "  }\n";
  }
  out += pad + "}\n";
}

// Joints in HIERARCHY (depth-first) order.
void order(const std::vector<std::vector<int>>& children, int j, std::vector<int>& out) {
  out.push_back(j);
  for (int c : children[static_cast<std::size_t>(j)]) order(children, c, out);
}

// Channel (0 = Z, 1 = X, 2 = Y, in "Zrotation Xrotation Yrotation" order) and sign of a hinge
// whose axis is a BVH axis; -1 otherwise.
std::pair<int, double> hinge_channel(const JointDef& d) {
  if (d.kind != JointKind::kHinge && d.kind != JointKind::kCoupledHinge) return {-1, 0.0};
  const glm::dvec3 a = d.dof[0].axis;
  const std::array<glm::dvec3, 3> axes{glm::dvec3(0, 0, 1), glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0)};
  for (int k = 0; k < 3; ++k) {
    const double c = glm::dot(a, axes[static_cast<std::size_t>(k)]);
    if (std::abs(std::abs(c) - 1.0) < 1e-9) return {k, c > 0 ? 1.0 : -1.0};
  }
  return {-1, 0.0};
}

// `deg` plus the whole turns that bring it nearest `near`.
double unwrap(double deg, double near) { return deg + 360.0 * std::round((near - deg) / 360.0); }

// Of the two Euler triples of one rotation, unwrapped toward `prev`, the one nearest it.
std::array<double, 3> nearest_triple(const glm::dvec3& e_rad, const double* prev) {
  const std::array<double, 3> a{e_rad.x * kRadToDeg, e_rad.y * kRadToDeg, e_rad.z * kRadToDeg};
  if (!prev) return a;
  const std::array<double, 3> b{a[0] + 180.0, 180.0 - a[1], a[2] + 180.0};  // Rz Rx Ry of both is one matrix
  std::array<double, 3> best{};
  double best_d = 0.0;
  for (const auto* t : {&a, &b}) {
    std::array<double, 3> u{};
    double d = 0.0;
    for (std::size_t k = 0; k < 3; ++k) {
      u[k] = unwrap((*t)[k], prev[k]);
      d += (u[k] - prev[k]) * (u[k] - prev[k]);
    }
    if (t == &a || d < best_d) best = u, best_d = d;
  }
  return best;
}

}  // namespace

std::vector<double> bvh_channels(const Skeleton& s, const Pose& pose, const std::vector<double>* previous) {
  std::vector<int> seq;
  order(children_of(s), 0, seq);
  std::vector<double> v;
  v.reserve(3 + 3 * kJoints);
  if (previous && previous->size() != 3 + 3 * static_cast<std::size_t>(kJoints)) previous = nullptr;
  for (int j : seq) {
    if (j == 0) {
      const glm::dvec3 chest = s.chest_world_mm();  // the chest does not move
      v.insert(v.end(), {chest.x, chest.y, chest.z});
    }
    const double* prev = previous ? previous->data() + v.size() : nullptr;
    const auto& q = pose.q[static_cast<std::size_t>(j)];
    const auto [channel, sign] = hinge_channel(s.joint(j));
    if (channel >= 0) {
      std::array<double, 3> h{0.0, 0.0, 0.0};
      const double angle = sign * q[0] * kRadToDeg;
      h[static_cast<std::size_t>(channel)] = prev ? unwrap(angle, prev[channel]) : angle;
      v.insert(v.end(), h.begin(), h.end());
      continue;
    }
    const auto e = nearest_triple(to_euler_zxy(s.local_rotation(j, q)), prev);
    v.insert(v.end(), e.begin(), e.end());
  }
  return v;
}

namespace {

void check_fps(double fps) {
  if (!(fps > 0.0) || !std::isfinite(fps)) throw InputError("write_bvh: fps must be a positive number");
}

int frame_count(double duration_s, double fps) { return static_cast<int>(std::ceil(duration_s * fps)) + 1; }

// HIERARCHY and MOTION's counts.
std::string bvh_header(const Skeleton& s, int frames, double fps) {
  std::string out = "HIERARCHY\n";
  write_joint(s, children_of(s), 0, 0, out);
  out += "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: ";
  append_number(out, 1.0 / fps);
  out += "\n";
  return out;
}

// Frame k's line; `ch` holds frame k - 1's channels (unless k == 0) and then k's.
template <class Hands>
void append_frame(const Hands& motion, int k, double fps, std::vector<double>& ch, std::string& out) {
  MotionFrame f;
  motion.pose(k / fps, f);
  const std::vector<double> before = std::move(ch);
  ch = bvh_channels(motion.skeleton(), f.pose, k > 0 ? &before : nullptr);
  for (std::size_t i = 0; i < ch.size(); ++i) {
    if (i) out += ' ';
    append_number(out, ch[i]);
  }
  out += '\n';
}

template <class Hands>
std::string bvh_text_of(const Hands& motion, double fps) {
  check_fps(fps);
  const int frames = frame_count(motion.duration_s(), fps);
  std::string out = bvh_header(motion.skeleton(), frames, fps);
  std::vector<double> ch;
  for (int k = 0; k < frames; ++k) append_frame(motion, k, fps, ch, out);
  return out;
}

}  // namespace

std::string bvh_text(const Motion& motion, double fps) { return bvh_text_of(motion, fps); }
std::string bvh_text(const MotionSequence& hands, double fps) { return bvh_text_of(hands, fps); }
void write_bvh(const std::string& path, const Motion& motion, double fps) {
  write_file_atomically(path, bvh_text(motion, fps));
}
void write_bvh(const std::string& path, const MotionSequence& hands, double fps) {
  write_file_atomically(path, bvh_text(hands, fps));
}

BvhStreamWriter::BvhStreamWriter(std::string path, double fps) : path_(std::move(path)), fps_(fps) {
  check_fps(fps);
  check_output_path(path_);
  body_path_ = temporary_name_for(path_) + ".frames";
  register_temporary(body_path_);
  body_ = std::fopen(body_path_.c_str(), "w+b");
  if (!body_) {
    const int err = errno;
    unregister_temporary(body_path_);
    throw InputError(path_ + ": cannot write: " + std::strerror(err));
  }
}

BvhStreamWriter::~BvhStreamWriter() {
  if (body_) std::fclose(body_);
  std::remove(body_path_.c_str());
  unregister_temporary(body_path_);
}

void BvhStreamWriter::write_frames(const MotionSequence& hands, int end) {
  if (!body_) throw InputError(path_ + ": write after commit");
  std::string lines;
  for (; next_ < end; ++next_) {
    append_frame(hands, next_, fps_, channels_, lines);
    if (lines.size() >= (1u << 16) || next_ + 1 == end) {
      if (std::fwrite(lines.data(), 1, lines.size(), body_) != lines.size())
        throw InputError(path_ + ": write failed: " + std::strerror(errno ? errno : EIO));
      lines.clear();
    }
  }
}

void BvhStreamWriter::write_until(const MotionSequence& hands, double t) {
  if (hands.empty()) return;
  // Frame k is at k / fps, as bvh_text computes it.
  int end = next_;
  while (end / fps_ < t) ++end;
  write_frames(hands, end);
}

void BvhStreamWriter::commit(const MotionSequence& hands) {
  if (hands.empty()) throw InputError(path_ + ": no motion to write (the piece has no notes)");
  const int frames = frame_count(hands.duration_s(), fps_);
  write_frames(hands, frames);
  AtomicFileWriter out(path_);
  out.write(bvh_header(hands.skeleton(), frames, fps_));
  std::rewind(body_);
  std::string buf(1u << 16, '\0');
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), body_)) > 0;)
    out.write(std::string_view(buf.data(), n));
  if (std::ferror(body_))
    throw InputError(path_ + ": cannot read back its frames: " + std::strerror(errno ? errno : EIO));
  out.commit();
  std::fclose(body_);
  body_ = nullptr;
}

int BvhDocument::channel_count() const {
  int n = 0;
  for (const auto& j : joints) n += static_cast<int>(j.channels.size());
  return n;
}

BvhDocument parse_bvh(std::string_view text, const std::string& source) {
  BvhDocument doc;
  std::size_t pos = 0, line = 1;
  auto skip_space = [&] {
    while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) {
      if (text[pos] == '\n') ++line;
      ++pos;
    }
  };
  auto token = [&]() -> std::string_view {
    skip_space();
    const std::size_t b = pos;
    while (pos < text.size() && !std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
    return text.substr(b, pos - b);
  };
  auto fail = [&](const std::string& what) { return InputError::at_line(source, line, what); };
  auto expect = [&](std::string_view want) {
    const auto t = token();
    if (t != want) throw fail("expected '" + std::string(want) + "', found '" + std::string(t) + "'");
  };
  auto number = [&]() {
    const auto t = token();
    double v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
      throw fail("expected a number, found '" + std::string(t) + "'");
    return v;
  };
  expect("HIERARCHY");
  std::vector<int> stack;
  auto t = token();
  if (t != "ROOT") throw fail("expected 'ROOT', found '" + std::string(t) + "'");
  for (;;) {
    // At a ROOT/JOINT/End keyword.
    BvhJoint j;
    j.parent = stack.empty() ? -1 : stack.back();
    if (t == "End") {
      expect("Site");
      j.end_site = true;
      j.name = doc.joints[static_cast<std::size_t>(j.parent)].name + "_End";
    } else {
      j.name = std::string(token());
      if (j.name.empty()) throw fail("joint without a name");
    }
    expect("{");
    expect("OFFSET");
    for (int k = 0; k < 3; ++k) j.offset[k] = number();
    if (!j.end_site) {
      expect("CHANNELS");
      const double n = number();
      if (n < 0 || n > 6 || n != std::floor(n)) throw fail("bad channel count");
      for (int k = 0; k < static_cast<int>(n); ++k) {
        const std::string c(token());
        static const char* kKnown[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
        if (std::none_of(std::begin(kKnown), std::end(kKnown), [&](const char* k2) { return c == k2; }))
          throw fail("unknown channel '" + c + "'");
        j.channels.push_back(c);
      }
    }
    doc.joints.push_back(j);
    stack.push_back(static_cast<int>(doc.joints.size()) - 1);
    // Children or closing braces.
    for (;;) {
      t = token();
      if (t == "}") {
        stack.pop_back();
        if (stack.empty()) break;
        continue;
      }
      if (t == "JOINT" || t == "End") break;
      throw fail("expected JOINT, End Site or '}', found '" + std::string(t) + "'");
    }
    if (stack.empty()) break;
  }
  expect("MOTION");
  expect("Frames:");
  const double frames = number();
  if (frames < 0 || frames != std::floor(frames)) throw fail("bad frame count");
  doc.frame_count = static_cast<int>(frames);
  expect("Frame");
  expect("Time:");
  doc.frame_time_s = number();
  if (!(doc.frame_time_s > 0)) throw fail("frame time must be positive");
  const int channels = doc.channel_count();
  doc.frames.reserve(static_cast<std::size_t>(doc.frame_count));
  for (int f = 0; f < doc.frame_count; ++f) {
    std::vector<double> row(static_cast<std::size_t>(channels));
    for (double& v : row) v = number();
    doc.frames.push_back(std::move(row));
  }
  skip_space();
  if (pos != text.size()) throw fail("unexpected text after the last frame");
  return doc;
}

std::vector<glm::dvec3> bvh_forward_kinematics(const BvhDocument& doc, int frame) {
  const auto& row = doc.frames.at(static_cast<std::size_t>(frame));
  std::vector<glm::dvec3> pos(doc.joints.size());
  std::vector<glm::dmat3> rot(doc.joints.size(), glm::dmat3(1.0));
  std::size_t c = 0;
  for (std::size_t j = 0; j < doc.joints.size(); ++j) {
    const BvhJoint& J = doc.joints[j];
    glm::dvec3 translate(0.0);
    glm::dmat3 local(1.0);
    for (const auto& name : J.channels) {
      const double v = row[c++];
      if (name == "Xposition")
        translate.x = v;
      else if (name == "Yposition")
        translate.y = v;
      else if (name == "Zposition")
        translate.z = v;
      else {
        const glm::dvec3 axis = name == "Xrotation"   ? glm::dvec3(1, 0, 0)
                                : name == "Yrotation" ? glm::dvec3(0, 1, 0)
                                                      : glm::dvec3(0, 0, 1);
        local = local * axis_angle(axis, v / kRadToDeg);
      }
    }
    if (J.parent < 0) {
      pos[j] = J.offset + translate;
      rot[j] = local;
    } else {
      const auto p = static_cast<std::size_t>(J.parent);
      pos[j] = pos[p] + rot[p] * (J.offset + translate);
      rot[j] = rot[p] * local;
    }
  }
  return pos;
}

}  // namespace gtr::ik
