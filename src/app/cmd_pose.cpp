// `guitarist pose [FILE] --bvh out.bvh`: both arms and hands posed by FABRIK over the whole piece (a
// window at a time, as render and play perform it: perform::PerformanceStream),
// written as a BVH animation (Blender: File > Import > Motion Capture, scale 0.001 for metres).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <vector>

#include "commands.h"
#include "gtr/core/atomic_file.h"
#include "gtr/ik/bvh.h"
#include "gtr/ik/motion.h"
#include "options.h"
#include "pipeline.h"
#include "signals.h"

namespace gtr::app {

namespace {

struct PoseOptions {
  PipelineOptions pipeline;  // its performance: the rehearsal rounds
  std::string bvh;
  double fps = 60.0;
  double hand_length_mm = 190.0;
};

void run_pose(const PoseOptions& o) {
  check_output_path(o.bvh);  // refuse before the work, not after it
  set_interrupted_output(o.bvh);
  const Fretboard board = make_fretboard(o.pipeline.guitar);
  const Score score = load_score(o.pipeline.input, board, o.pipeline.guitar.out_of_range);
  ik::Anthropometry body;
  body.hand_length_mm = o.hand_length_mm;
  // The hands as render and play perform them: a window at a time, each taking over from the last.
  // Each window's frames go to the file once the next window takes over, and the windows behind
  // the frames written are dropped (StreamedBvh): memory follows the window, not the piece.
  // What the hands actually did: fretted targets within 1 mm of their press point at the onset,
  // counted per window once its stretch is complete.
  int hit = 0;
  std::size_t targets = 0;
  std::vector<ik::MotionSequence::Target> done;
  StreamedBvh bvh(o.bvh, o.fps, [&](const ik::MotionSequence& hands, std::size_t k) {
    done.clear();
    hands.fret_targets(k, done);
    targets += done.size();
    for (const ik::MotionSequence::Target& t : done) {
      const ik::Motion::FretTarget& target = t.motion->fret_targets()[t.index];
      const ik::MotionFrame f = hands.pose(target.onset_s);
      const glm::dvec3 want = t.motion->scene().to_world(t.motion->press_point(t.index)).mm;
      if (glm::length(f.state.tip_world_mm[0][static_cast<std::size_t>(target.finger)] - want) <= 1.0) ++hit;
    }
  });
  plan_and_stream(
      score, board, o.pipeline, body, o.pipeline.input.file.empty() ? "built-in piece" : o.pipeline.input.file,
      [&](const perform::StreamChunk& c) { bvh.add(c); }, false);
  bvh.commit();
  const ik::MotionSequence& hands = bvh.hands();
  std::cerr << "guitarist: wrote " << o.bvh << " (" << static_cast<int>(std::ceil(hands.duration_s() * o.fps)) + 1
            << " frames at " << o.fps << " fps; fretted targets reached at their onset: " << hit << " / " << targets
            << ")\n";
}

}  // namespace

void register_pose_command(CLI::App& app) {
  auto o = std::make_shared<PoseOptions>();
  CLI::App* cmd = app.add_subcommand("pose", "Pose both arms and hands over the piece and write a BVH animation");
  add_input_options(*cmd, o->pipeline.input);
  add_guitar_options(*cmd, o->pipeline.guitar);
  add_fingering_options(*cmd, o->pipeline.fingering);
  add_rehearse_option(*cmd, o->pipeline.performance.rehearse);
  cmd->add_option("--bvh", o->bvh, "Output animation (.bvh), one frame per 1/fps")->required();
  cmd->add_option("--fps", o->fps, "Frames per second (default 60)")->check(CLI::Range(1.0, 1000.0));
  cmd->add_option("--hand-length", o->hand_length_mm,
                  "Hand length in mm, wrist crease to middle fingertip (default 190)")
      ->check(CLI::Range(120.0, 260.0));
  cmd->callback([o] { run_pose(*o); });
}

}  // namespace gtr::app
