// The hands over a piece as motions that take over from one another at given times:
// perform::PerformanceStream's windows, each planned from its own notes and taking over from the
// last window's pose at its seam (Motion::take_over_from, so nothing jumps there). pose(t) is the
// pose of the motion whose stretch holds t; a single motion from the start is the whole piece's.
// What the picture, the video and the BVH read, whichever way the hands were planned.
//
// Appending and dropping are not thread safe; const queries may run concurrently.
#pragma once

#include <limits>
#include <memory>
#include <vector>

#include "gtr/ik/motion.h"

namespace gtr::ik {

class MotionSequence {
 public:
  struct Segment {
    double from_s;  // it poses t in [from_s, the next segment's from_s)
    std::shared_ptr<const Motion> motion;
  };

  MotionSequence() = default;
  explicit MotionSequence(std::shared_ptr<const Motion> whole) {
    add(-std::numeric_limits<double>::infinity(), std::move(whole));
  }

  // Appends a motion taking over at from_s (after the last one's); the same motion as the last
  // again (a window without notes) extends it. Throws std::invalid_argument out of order or null.
  void add(double from_s, std::shared_ptr<const Motion> motion);
  // Forgets the motions that no t >= `t` needs (the one posing t stays): a stream's consumer
  // keeps the windows it may still draw, not the piece's.
  void drop_before(double t);

  bool empty() const { return segments_.empty(); }
  // The earliest time the sequence still poses as its motions did (-inf: from the start); not empty.
  double kept_from_s() const { return dropped_ ? segments_.front().from_s : -std::numeric_limits<double>::infinity(); }
  const std::vector<Segment>& segments() const { return segments_; }
  // The motion posing t (before the first segment: the first). Not empty.
  const Motion& at(double t) const;
  void pose(double t, MotionFrame& out) const { at(t).pose(t, out); }
  MotionFrame pose(double t) const { return at(t).pose(t); }
  // The first motion's (every window shares the body, the guitar and the options).
  const Skeleton& skeleton() const { return segments_.front().motion->skeleton(); }
  const Scene& scene() const { return segments_.front().motion->scene(); }
  const MotionOptions& options() const { return segments_.front().motion->options(); }
  double duration_s() const { return duration_s_; }  // the latest any segment's motion reaches (dropped ones too)

  // Each segment's planned fretted targets with onsets in its stretch (what it played), segment by segment:
  // the segment's motion and the target's index in its Motion::fret_targets().
  struct Target {
    const Motion* motion;
    std::size_t index;
  };
  std::vector<Target> fret_targets() const;
  // The same of segment k alone (in [its from_s, the next one's), or to +inf for the last).
  void fret_targets(std::size_t k, std::vector<Target>& out) const;

  // How fast the hands move where one motion takes over from the last: between frames `dt` apart
  // from the last frame before each seam through the next motion's lead-in (Motion::lead_in_end_s),
  // the fastest joint turn as a share of its speed limit (<= 1: no jump) and the fastest fingertip;
  // and how much faster the seam makes any joint turn than the motions themselves do there (the
  // last one's into the seam, the next one's own pose through its lead-in, Motion::own_pose).
  struct SeamSpeed {
    std::size_t seams = 0;
    double ratio = 0.0;  // the fastest joint's speed over its limit
    double time_s = 0.0;
    int joint = -1, dof = -1;
    double tip_mm_s = 0.0;     // the fastest fingertip (either hand)
    double added_ratio = 0.0;  // the most the seam adds to a joint's own speed, over its limit
  };
  SeamSpeed seam_speed(double dt = 1.0 / 240.0) const;

 private:
  std::vector<Segment> segments_;
  double duration_s_ = 0.0;
  bool dropped_ = false;
};

}  // namespace gtr::ik
