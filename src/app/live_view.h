// The picture for `guitarist live`'s window: the hands and arms posed by the IK motion (ik::Motion,
// the same as `play` and the video) for the notes played so far, rebuilt as notes arrive.
//
// The live notes come from the performer thread through a queue (LiveViewQueue); the view keeps the
// last few seconds of them as a Score and Plan whose onsets are the moments the strings were
// plucked, and builds an ik::Motion (and render::PerformanceFrames) over them whenever something
// new arrived. The motion schedules each hand shift to land when its note sounded, so the hand
// moves to every live note, late when the live hand was late. Only notes that sounded a string are
// drawn (a key no string plays has nothing to show).
//
// Threads: the performer thread pushes onto the queue (never blocks; a full queue drops and the
// picture misses a note); everything else on the main thread (GLFW's).
#pragma once

#include "gtr/core/spsc_queue.h"
#include "gtr/perform/live_hands.h"

namespace gtr::app {

// One item from the performer: a note's outcome, or a sound event handed to the stream.
struct LiveViewItem {
  bool is_note = false;
  perform::LiveNote note;  // is_note
  SoundEvent sound;        // !is_note
};
using LiveViewQueue = SpscQueue<LiveViewItem>;

}  // namespace gtr::app

#if defined(GTR_WITH_RENDER)

#include <memory>
#include <string>
#include <vector>

#include "gtr/render/frame_input.h"
#include "gtr/render/performance_frames.h"

namespace gtr::app {

class LiveView {
 public:
  // The board must outlive the view.
  LiveView(const Fretboard& board, std::string skill, double keep_s = 4.0);
  ~LiveView();

  // A scene that lives as long as the view, for render::Window (every motion the view builds has
  // the same scene: same board, body and placement).
  const ik::Scene& scene() const;

  // Main thread: takes what the performer sent, rebuilds the motion if anything arrived, and fills
  // `out` for time t (the stream clock).
  void frame(LiveViewQueue& queue, double t_s, render::FrameInput& out);

  std::size_t notes_drawn() const { return score_.notes.size(); }
  std::size_t rebuilds() const { return rebuilds_; }

 private:
  void add(const LiveViewItem& item);
  void rebuild(double t_s);

  const Fretboard* board_;
  std::string skill_;
  double keep_s_;
  std::unique_ptr<ik::Motion> base_;  // no notes: the window's scene
  Score score_;
  fingering::Plan plan_;
  std::vector<int> outcomes_;  // +1 hit, -1 not, per score note
  std::vector<bool> open_;     // per score note: still sounding (no damp seen yet)
  std::vector<SoundEvent> sounds_;
  std::unique_ptr<render::PerformanceFrames> frames_;
  bool dirty_ = true;
  std::size_t rebuilds_ = 0;
};

}  // namespace gtr::app

#endif
