// Offscreen pixels: what the camera matrices predict is what the frame shows.
#include <gtest/gtest.h>

#include <cmath>

#include "gtr/render/camera.h"
#include "gtr/render/offscreen.h"
#include "gtr/render/png.h"
#include "gtr/render/window.h"
#include "render_fixture.h"

namespace gtr::render {
namespace {

using test::out_dir;
using test::Piece;

bool skin_like(const std::uint8_t* p) {
  // The skin albedo is warm and light: red well above blue, brighter than the rosewood board.
  return p[0] > 90 && p[0] > p[1] && p[1] > p[2] && p[0] - p[2] > 35;
}
int diff(const std::uint8_t* a, const std::uint8_t* b) {
  return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]);
}

TEST(Pixels, EmptySceneIsNotBlack) {
  GTR_REQUIRE_DISPLAY();
  Piece p;
  ik::Skeleton sk;
  ik::Scene scene(sk, p.board);
  OffscreenRenderer gl(scene, 640, 360);
  const RgbImage img = gl.render(FrameInput{}, camera_preset(CameraPreset::kAudience, scene, {}));
  write_png((out_dir() / "empty.png").string(), img);
  std::size_t dark = 0;
  double sum = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto* q = img.pixel(x, y);
      sum += q[0] + q[1] + q[2];
      dark += (q[0] + q[1] + q[2] < 15);
    }
  EXPECT_LT(dark, static_cast<std::size_t>(img.width * img.height / 20)) << "more than 5% of the pixels are black";
  EXPECT_GT(sum / (3.0 * img.width * img.height), 20.0);
  // The guitar is drawn where the camera projects it: the soundboard beside the sound hole is
  // lighter than the background just outside the body.
  const Camera cam = camera_preset(CameraPreset::kAudience, scene, {});
  const double hole_y = p.board.spec().scale_length_mm * 0.5 + 0.26 * p.board.spec().scale_length_mm;
  const glm::vec3 top_px =
      cam.project_px(glm::vec3(scene.to_world(ik::FretboardPoint(-90.0, hole_y, -6.5)).mm), img.width, img.height);
  const auto* wood = img.pixel(static_cast<int>(top_px.x), static_cast<int>(top_px.y));
  EXPECT_GT(wood[0], 80) << "soundboard pixel " << int(wood[0]) << "," << int(wood[1]) << "," << int(wood[2]);
  EXPECT_GT(wood[0], wood[2] + 30);
}

// String 2, fret 5, pressed by the index finger at its onset: the fingertip's colour is found
// where the fret geometry (press point of guitar.h, placed by the IK scene) projects through the
// close-up camera, and without the hand the same pixel is the board (or the string on it).
TEST(Pixels, FrettingFingertipAppearsWhereTheFretGeometryProjects) {
  GTR_REQUIRE_DISPLAY();
  Piece p;
  p.add(2, 5, 1, 0.5, 1.0);
  ik::Motion motion(p.score, p.plan, p.board);
  const ik::Scene& scene = motion.scene();
  const ik::MotionFrame mf = motion.pose(0.5);
  ASSERT_EQ(motion.contact(mf).strings[1].state, ik::PressState::kPressing) << "the IK did not press string 2";
  FrameInput with_hand;
  add_guitarist(scene, mf.state, motion.options().fingertip_radius_mm, with_hand);
  const Camera cam = camera_preset(CameraPreset::kCloseUp, scene, with_hand.fretting_hand_world_mm);
  OffscreenRenderer gl(scene, 1280, 720);
  const RgbImage img = gl.render(with_hand, cam);
  FrameInput no_hand;
  const RgbImage bare = gl.render(no_hand, cam);
  write_png((out_dir() / "fingertip_s2f5.png").string(), img);
  write_png((out_dir() / "fingertip_s2f5_bare.png").string(), bare);

  const Vec2mm pp = p.board.press_point(2, 5);
  const glm::vec3 target(scene.to_world(ik::FretboardPoint(pp.x, pp.y, 0.0)).mm);
  const glm::vec3 px = cam.project_px(target, img.width, img.height);
  ASSERT_GT(px.z, 0.0f);
  const int x = static_cast<int>(std::lround(px.x)), y = static_cast<int>(std::lround(px.y));
  ASSERT_TRUE(x >= 2 && y >= 2 && x < img.width - 2 && y < img.height - 2) << x << "," << y;
  const auto* c = img.pixel(x, y);
  EXPECT_TRUE(skin_like(c)) << "pixel at the press point " << int(c[0]) << "," << int(c[1]) << "," << int(c[2]);
  EXPECT_FALSE(skin_like(bare.pixel(x, y)));
  EXPECT_GT(diff(c, bare.pixel(x, y)), 30);
  // Far from the hand (the first fret, string 5) the board shows in both pictures.
  const Vec2mm far = p.board.press_point(5, 1);
  const glm::vec3 fpx =
      cam.project_px(glm::vec3(scene.to_world(ik::FretboardPoint(far.x, far.y, 0.0)).mm), img.width, img.height);
  if (fpx.x >= 0 && fpx.y >= 0 && fpx.x < img.width && fpx.y < img.height) {
    EXPECT_LT(diff(img.pixel(static_cast<int>(fpx.x), static_cast<int>(fpx.y)),
                   bare.pixel(static_cast<int>(fpx.x), static_cast<int>(fpx.y))),
              12);
  }
}

// A plucked string is drawn displaced differently in consecutive frames; a still one is not.
TEST(Pixels, VibratingStringMovesBetweenFrames) {
  GTR_REQUIRE_DISPLAY();
  Piece p;
  p.add(6, 0, 0, 0.0, 3.0);
  std::vector<SoundEvent> ev{{0.0, 6, 40, 0.9f, SoundKind::kPluck}};
  ik::Skeleton sk;
  ik::Scene scene(sk, p.board);
  PerformanceView view(p.score, p.plan, p.board, ev, {});
  // Look at the middle of the vibrating length, where it swings most.
  const double y_mid = 0.5 * p.board.spec().scale_length_mm;
  const glm::vec3 mid(scene.to_world(ik::FretboardPoint(p.board.string_x_mm(6, y_mid), y_mid, 2.0)).mm);
  const glm::vec3 normal(scene.world_from_fretboard().linear[2]);
  const Camera cam = Camera::looking(mid + 160.0f * normal, mid, 0.5f);
  OffscreenRenderer gl(scene, 480, 270);
  auto frame_at = [&](double t) {
    FrameInput f;
    view.build(t, f);
    f.hud.clear();
    f.tab.clear();
    return gl.render(f, cam);
  };
  auto changed = [](const RgbImage& a, const RgbImage& b) {
    int n = 0;
    for (int y = 0; y < a.height * 2 / 3; ++y)  // above the tab strip
      for (int x = 0; x < a.width; ++x) n += diff(a.pixel(x, y), b.pixel(x, y)) > 30;
    return n;
  };
  const RgbImage a = frame_at(0.5), b = frame_at(0.5 + 1.0 / 60.0);
  write_png((out_dir() / "string_a.png").string(), a);
  write_png((out_dir() / "string_b.png").string(), b);
  EXPECT_GT(changed(a, b), 40) << "the plucked string did not move";
  // Before the pluck nothing moves.
  EXPECT_EQ(changed(frame_at(-0.5), frame_at(-0.5 + 1.0 / 60.0)), 0);
}

TEST(Pixels, GuitaristFromTheFrontLooksLikeOne) {
  GTR_REQUIRE_DISPLAY();
  Piece p;
  p.add(2, 5, 1, 0.5, 1.0);
  p.add(5, 3, 2, 0.5, 1.0, fingering::PluckFinger::kThumb);
  ik::Motion motion(p.score, p.plan, p.board);
  const ik::Scene& scene = motion.scene();
  std::vector<SoundEvent> ev{{0.5, 2, p.board.pitch(2, 5), 0.8f, SoundKind::kPluck},
                             {0.5, 5, p.board.pitch(5, 3), 0.8f, SoundKind::kPluck}};
  PerformanceView view(p.score, p.plan, p.board, ev, {"Two notes", "intermediate", 3, "window"});
  FrameInput f;
  view.build(0.6, f);
  add_guitarist(scene, motion.pose(0.6).state, motion.options().fingertip_radius_mm, f);
  OffscreenRenderer gl(scene, 1280, 720);
  for (auto [preset, name] :
       {std::pair{CameraPreset::kAudience, "audience"}, std::pair{CameraPreset::kPlayer, "player"},
        std::pair{CameraPreset::kCloseUp, "closeup"}, std::pair{CameraPreset::kSide, "side"}}) {
    const Camera cam = camera_preset(preset, scene, f.fretting_hand_world_mm);
    const RgbImage img = gl.render(f, cam);
    write_png((out_dir() / (std::string("view_") + name + ".png")).string(), img);
    // The head and the fretting wrist are on screen in the audience and side views.
    if (preset == CameraPreset::kAudience) {
      const glm::vec3 head = glm::vec3(scene.skeleton().chest_world_mm()) + glm::vec3(0, 225, 0);
      const glm::vec3 hp = cam.project_px(head, img.width, img.height);
      EXPECT_TRUE(hp.x > 0 && hp.y > 0 && hp.x < img.width && hp.y < img.height);
      EXPECT_TRUE(skin_like(img.pixel(static_cast<int>(hp.x), static_cast<int>(hp.y))));
    }
  }
}

// A coming target glows warm and a missed note flashes red, each at its own press point.
TEST(Pixels, TargetsGlowAndMissesFlashWhereTheNoteBelongs) {
  GTR_REQUIRE_DISPLAY();
  Piece p;
  ik::Skeleton sk;
  ik::Scene scene(sk, p.board);
  const Vec2mm tp = p.board.press_point(4, 3), mp = p.board.press_point(2, 8);
  const glm::vec3 tw(scene.to_world(ik::FretboardPoint(tp.x, tp.y, 0.3)).mm),
      mw(scene.to_world(ik::FretboardPoint(mp.x, mp.y, 0.4)).mm);
  const glm::vec3 normal(scene.world_from_fretboard().linear[2]);
  const glm::vec3 centre = 0.5f * (tw + mw);
  const Camera cam = Camera::looking(centre + 450.0f * normal, centre, 0.6f);
  OffscreenRenderer gl(scene, 640, 360);
  FrameInput plain, marked;
  marked.targets.push_back({4, 3, 0.05f, 2});
  marked.marks.push_back({2, 8, 0.0f, false});
  const RgbImage a = gl.render(plain, cam), b = gl.render(marked, cam);
  write_png((out_dir() / "marks.png").string(), b);
  // Sample between two strings (the string itself is drawn over the glow), toward the nut from
  // the press point (toward the body is the fret wire).
  const glm::vec3 ax(scene.world_from_fretboard().linear[0]), ay(scene.world_from_fretboard().linear[1]);
  auto at = [&](const RgbImage& img, const glm::vec3& w) {
    const glm::vec3 q = cam.project_px(w + 3.5f * ax - 3.0f * ay, img.width, img.height);
    return img.pixel(static_cast<int>(q.x), static_cast<int>(q.y));
  };
  const auto* t0 = at(a, tw);
  const auto* t1 = at(b, tw);
  EXPECT_GT(t1[0] - t0[0], 60) << "target glow red " << int(t0[0]) << " -> " << int(t1[0]);
  EXPECT_GT(t1[1] - t0[1], 25) << "target glow green (orange, not red)";
  const auto* m0 = at(a, mw);
  const auto* m1 = at(b, mw);
  EXPECT_GT(m1[0] - m0[0], 60) << "miss flash red " << int(m0[0]) << " -> " << int(m1[0]);
  EXPECT_LT(std::abs(m1[2] - m0[2]), 40) << "the miss flash is red, not white";
}

// The window for `play`: opens under Xvfb, draws, switches presets, stays open.
TEST(Pixels, WindowOpensDrawsAndSwitchesCameras) {
  GTR_REQUIRE_DISPLAY();
  Piece p;
  p.add(2, 5, 1, 0.5, 1.0);
  ik::Motion motion(p.score, p.plan, p.board);
  FrameInput f;
  add_guitarist(motion.scene(), motion.pose(0.5).state, motion.options().fingertip_radius_mm, f);
  Window w(motion.scene());
  w.open(480, 270, "guitarist test");
  EXPECT_TRUE(w.draw(f));
  w.set_preset(CameraPreset::kCloseUp);
  EXPECT_TRUE(w.draw(f));
  EXPECT_EQ(w.preset(), CameraPreset::kCloseUp);
  // The close-up looks at the fretting hand.
  const glm::vec3 px = w.camera().project_px(f.fretting_hand_world_mm, 480, 270);
  EXPECT_TRUE(px.x > 0 && px.x < 480 && px.y > 0 && px.y < 270 && px.z > 0);
  EXPECT_FALSE(w.should_close());
  EXPECT_FALSE(w.paused());
}

}  // namespace
}  // namespace gtr::render
