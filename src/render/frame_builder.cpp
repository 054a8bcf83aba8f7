#include "gtr/render/frame_builder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "geometry.h"

namespace gtr::render {

namespace {
glm::vec3 f3(const glm::dvec3& v) { return glm::vec3(v); }
}  // namespace

glm::dvec3 keep_above_board(const ik::Scene& scene, const glm::dvec3& p, double r) {
  const detail::GuitarDims d = detail::guitar_dims(scene.board());
  ik::FretboardPoint q = scene.to_fretboard(ik::WorldPoint(p));
  const double y = q.mm.y;
  // Fingerboard footprint (and a little beyond its edges, where a pad still touches the wood).
  const bool over_board =
      y > -8.0 && y < d.board_end_y + r && std::abs(q.mm.x) < d.half_width(scene.board(), std::max(0.0, y)) + 0.5 * r;
  const bool over_body = detail::body_half_width(d, y) > std::abs(q.mm.x);
  // Behind the neck (the thumb) is below z = -12: it is the neck's back that stops it, not the board.
  if (over_board && q.mm.z > -12.0 && q.mm.z < r)
    q.mm.z = r;
  else if (!over_board && over_body && q.mm.z > d.top_z - 30.0 && q.mm.z < d.top_z + r)
    q.mm.z = d.top_z + r;
  return scene.to_world(q).mm;
}

void add_guitarist(const ik::Scene& scene, const ik::PoseState& st, double tip_r, FrameInput& out) {
  const ik::Skeleton& sk = scene.skeleton();
  const double sc = sk.body().hand_length_mm / 190.0;
  const glm::vec3 chest = f3(sk.chest_world_mm());
  const auto P = [&](int j) { return st.world_position_mm[static_cast<std::size_t>(j)]; };
  auto cap = [&](const glm::vec3& a, const glm::vec3& b, float r, Material m) { out.capsules.push_back({a, b, r, m}); };
  auto sph = [&](const glm::vec3& c, float r, Material m, glm::vec3 s = glm::vec3(1.0f)) {
    out.spheres.push_back({c, r, m, s});
  };
  const float seat = static_cast<float>(sk.body().seat_height_mm);
  const float H = static_cast<float>(sk.body().stature_mm()) / 1759.0f;  // 1 for the default body

  // Torso, shoulders, neck, head (the face turned toward the fretboard), hair.
  const glm::vec3 hips(0.0f, seat + 95.0f * H, -45.0f);
  sph({0.0f, 0.5f * (chest.y + hips.y) - 15.0f * H, -48.0f}, 1.0f, Material::kShirt,
      glm::vec3(150.0f, 250.0f, 100.0f) * H);
  sph(hips, 1.0f, Material::kTrousers, glm::vec3(165.0f, 95.0f, 120.0f) * H);
  const glm::vec3 ls = f3(sk.shoulder_world(ik::Side::kLeft).mm), rs = f3(sk.shoulder_world(ik::Side::kRight).mm);
  cap(ls + glm::vec3(-20, -10, -30), rs + glm::vec3(20, -10, -30), 58.0f * H, Material::kShirt);
  const glm::vec3 head = chest + glm::vec3(0.0f, 225.0f, 0.0f) * H;
  cap(chest + glm::vec3(0, 20, -35) * H, head + glm::vec3(0, -80, -15) * H, 44.0f * H, Material::kSkin);
  sph(head, 1.0f, Material::kSkin, glm::vec3(80.0f, 108.0f, 95.0f) * H);
  sph(head + glm::vec3(0, 34, -30) * H, 1.0f, Material::kHair, glm::vec3(82.0f, 92.0f, 86.0f) * H);
  const glm::vec3 look_at(scene.to_world(ik::FretboardPoint(0, scene.board().fret_y_mm(6), 0)).mm);
  const glm::vec3 gaze = glm::normalize(look_at - head);
  // Eyes and ears, placed around the gaze so the face looks where the hands are.
  const glm::vec3 right_of_face = glm::normalize(glm::cross(gaze, glm::vec3(0, 1, 0)));
  const glm::vec3 head_radii = glm::vec3(80.0f, 108.0f, 95.0f) * H;
  auto on_head = [&](const glm::vec3& dir) {  // the head ellipsoid's surface along dir
    const glm::vec3 d = glm::normalize(dir), q = d / head_radii;
    return head + d / std::sqrt(glm::dot(q, q));
  };
  // The face turns down toward the board only partly (the neck bends too, which is not modelled).
  const glm::vec3 face = glm::normalize(glm::vec3(gaze.x, 0.4f * gaze.y, std::max(gaze.z, 0.5f)));
  sph(on_head(face) - glm::vec3(0, 4, 0) * H, 15.0f * H, Material::kSkin, glm::vec3(0.8f, 1.2f, 1.0f));
  for (float side : {-1.0f, 1.0f}) {
    sph(on_head(face + right_of_face * (side * 0.38f) + glm::vec3(0, 0.22f, 0)), 8.0f * H, Material::kHair);
    sph(head - right_of_face * (side * 80.0f * H) + glm::vec3(0, 5, -8) * H, 14.0f * H, Material::kSkin,
        glm::vec3(0.7f, 1.3f, 0.9f));
  }

  // Legs: the left foot on a footstool (the classical posture), the right one on the floor.
  const glm::vec3 lhip(95.0f * H, seat + 70.0f * H, -10.0f), rhip(-95.0f * H, seat + 70.0f * H, -10.0f);
  const glm::vec3 lknee(125.0f * H, seat + 150.0f * H, 420.0f * H), rknee(-150.0f * H, seat + 75.0f * H, 420.0f * H);
  const glm::vec3 lankle(135.0f * H, 175.0f, 470.0f * H), rankle(-175.0f * H, 85.0f, 470.0f * H);
  cap(lhip, lknee, 72.0f * H, Material::kTrousers);
  cap(rhip, rknee, 72.0f * H, Material::kTrousers);
  cap(lknee, lankle, 52.0f * H, Material::kTrousers);
  cap(rknee, rankle, 52.0f * H, Material::kTrousers);
  cap(lankle, lankle + glm::vec3(0, -35, 170) * H, 38.0f * H, Material::kShoe);
  cap(rankle, rankle + glm::vec3(-20, -40, 170) * H, 38.0f * H, Material::kShoe);
  // Chair (seat and legs) and footstool.
  sph({0.0f, seat - 25.0f, -80.0f}, 1.0f, Material::kWood, {210.0f, 28.0f, 200.0f});
  for (float x : {-170.0f, 170.0f})
    for (float z : {-240.0f, 80.0f}) cap({x, seat - 40.0f, z}, {x * 1.05f, 10.0f, z * 1.05f}, 16.0f, Material::kWood);
  for (float z : {410.0f, 560.0f}) cap({65.0f, 120.0f, z}, {215.0f, 120.0f, z}, 20.0f, Material::kWood);
  cap({80.0f, 120.0f, 480.0f}, {80.0f, 10.0f, 480.0f}, 14.0f, Material::kWood);
  cap({200.0f, 120.0f, 480.0f}, {200.0f, 10.0f, 480.0f}, 14.0f, Material::kWood);

  // Arms and hands, from the pose. Radii: Buchholz-size hand, sleeves to the wrist.
  constexpr std::array<std::array<float, 3>, ik::kFingers> kFingerRadius{{
      {12.0f, 10.0f, 9.0f},  // thumb: metacarpal (in the palm), proximal, distal
      {9.0f, 8.0f, 7.0f},
      {9.3f, 8.3f, 7.1f},
      {8.7f, 7.8f, 6.8f},
      {7.6f, 6.8f, 6.2f},
  }};
  for (ik::Side side : {ik::Side::kLeft, ik::Side::kRight}) {
    const glm::vec3 sh = f3(P(ik::joint_index(side, ik::kShoulder)));
    const glm::vec3 el = f3(P(ik::joint_index(side, ik::kElbow)));
    const glm::vec3 wr = f3(P(ik::joint_index(side, ik::kWrist)));
    sph(sh, 52.0f * H, Material::kShirt);
    cap(sh, el, 46.0f * H, Material::kShirt);
    const glm::vec3 cuff = wr + (el - wr) * (30.0f / std::max(1.0f, glm::length(el - wr)));
    cap(el, cuff, 38.0f * H, Material::kShirt);
    cap(cuff, wr, 26.0f * static_cast<float>(sc), Material::kSkin);

    const auto s = static_cast<std::size_t>(side);
    // Palm: the wrist to the knuckles, and the knuckle line itself.
    const float palm_r = 12.5f * static_cast<float>(sc);
    auto fj = [&](int f, int k) {
      const glm::dvec3 p = P(ik::finger_joint(side, f, k));
      // A knuckle (k = 0) also ends a palm capsule: it keeps the palm's radius off the board.
      // Joint k ends the segment before it (radius r[k-1], thicker than the one after).
      const double r = k == 0 ? std::max<double>(palm_r, kFingerRadius[static_cast<std::size_t>(f)][0] * sc)
                              : kFingerRadius[static_cast<std::size_t>(f)][static_cast<std::size_t>(k - 1)] * sc;
      return f3(keep_above_board(scene, p, r));
    };
    for (int f = 1; f < ik::kFingers; ++f) cap(wr, fj(f, 0), palm_r, Material::kSkin);
    cap(fj(1, 0), fj(4, 0), palm_r * 0.85f, Material::kSkin);
    cap(wr, fj(0, 0), kFingerRadius[0][0] * static_cast<float>(sc), Material::kSkin);
    for (int f = 0; f < ik::kFingers; ++f) {
      const auto& r = kFingerRadius[static_cast<std::size_t>(f)];
      const double rt = f == 0 ? tip_r * 1.15 : tip_r * (r[2] / 7.0);
      const glm::vec3 tip = f3(keep_above_board(scene, st.tip_world_mm[s][static_cast<std::size_t>(f)], rt));
      const glm::vec3 j0 = fj(f, 0), j1 = fj(f, 1), j2 = fj(f, 2);
      if (f == 0) cap(j0, j1, r[0] * static_cast<float>(sc), Material::kSkin);
      cap(f == 0 ? j1 : j0, f == 0 ? j2 : j1, (f == 0 ? r[1] : r[0]) * static_cast<float>(sc), Material::kSkin);
      if (f != 0) cap(j1, j2, r[1] * static_cast<float>(sc), Material::kSkin);
      cap(j2, tip, static_cast<float>(rt), Material::kSkin);
    }
    if (side == ik::Side::kLeft) out.fretting_hand_world_mm = 0.5f * (wr + fj(2, 0));
  }
}

PerformanceView::PerformanceView(const Score& score, const fingering::Plan& plan, const Fretboard& board,
                                 std::vector<SoundEvent> sounded, HudInfo hud, double hit_window_s)
    : score_(&score), plan_(&plan), board_(&board), sounded_(std::move(sounded)), hud_(std::move(hud)) {
  std::stable_sort(sounded_.begin(), sounded_.end(),
                   [](const SoundEvent& a, const SoundEvent& b) { return a.time_s < b.time_s; });
  for (std::size_t i = 0; i < sounded_.size(); ++i) {
    const int s = sounded_[i].string;
    if (s >= 1 && s <= kStrings) by_string_[static_cast<std::size_t>(s - 1)].push_back(i);
  }
  outcome_.assign(score.notes.size(), -1);
  for (std::size_t n = 0; n < score.notes.size() && n < plan.notes.size(); ++n) {
    const Note& note = score.notes[n];
    const int s = plan.notes[n].string;
    if (s < 1 || s > kStrings) continue;
    for (std::size_t i : by_string_[static_cast<std::size_t>(s - 1)]) {
      const SoundEvent& e = sounded_[i];
      if (e.kind == SoundKind::kPluck && e.pitch == note.pitch && std::abs(e.time_s - note.onset_s) <= hit_window_s) {
        outcome_[n] = 1;
        break;
      }
    }
  }
}

void PerformanceView::add_sounded(const std::vector<SoundEvent>& events) {
  const bool in_order = events.empty() || sounded_.empty() || sounded_.back().time_s <= events.front().time_s;
  for (const SoundEvent& e : events) {
    if (e.string >= 1 && e.string <= kStrings)
      by_string_[static_cast<std::size_t>(e.string - 1)].push_back(sounded_.size());
    sounded_.push_back(e);
  }
  if (in_order && std::is_sorted(events.begin(), events.end(),
                                 [](const SoundEvent& a, const SoundEvent& b) { return a.time_s < b.time_s; }))
    return;
  // Out of order (never from the stream): sort and index again.
  std::stable_sort(sounded_.begin(), sounded_.end(),
                   [](const SoundEvent& a, const SoundEvent& b) { return a.time_s < b.time_s; });
  for (auto& list : by_string_) list.clear();
  for (std::size_t i = 0; i < sounded_.size(); ++i)
    if (sounded_[i].string >= 1 && sounded_[i].string <= kStrings)
      by_string_[static_cast<std::size_t>(sounded_[i].string - 1)].push_back(i);
}

void PerformanceView::set_outcomes(std::size_t first_note, const std::vector<int>& outcomes) {
  for (std::size_t i = 0; i < outcomes.size() && first_note + i < outcome_.size(); ++i)
    outcome_[first_note + i] = outcomes[i];
}

int PerformanceView::hits_until(double t) const {
  int n = 0;
  for (std::size_t i = 0; i < outcome_.size(); ++i) n += (score_->notes[i].onset_s <= t && outcome_[i] > 0);
  return n;
}
int PerformanceView::misses_until(double t) const {
  int n = 0;
  for (std::size_t i = 0; i < outcome_.size(); ++i) n += (score_->notes[i].onset_s <= t && outcome_[i] < 0);
  return n;
}

StringVibration PerformanceView::string_at(int string, double t) const {
  StringVibration v;
  const auto& list = by_string_[static_cast<std::size_t>(string - 1)];
  // The last pluck (or mute) at or before t, and a damp after it.
  const SoundEvent* pluck = nullptr;
  double damp_at = -1.0;
  for (std::size_t i : list) {
    const SoundEvent& e = sounded_[i];
    if (e.time_s > t) break;
    if (e.kind == SoundKind::kDamp) {
      if (pluck != nullptr && damp_at < 0.0) damp_at = e.time_s;
    } else {
      pluck = &e;
      damp_at = -1.0;
    }
  }
  if (pluck == nullptr) return v;
  const double age = t - pluck->time_s;
  // Bass strings swing wider and ring longer; a mute dies at once. Displayed amplitudes are
  // exaggerated (real ones are a fraction of a millimetre) so the swing reads on screen.
  const double a0 = (0.9 + 0.28 * string) * std::clamp<double>(pluck->velocity, 0.05, 1.0);
  const double tau = pluck->kind == SoundKind::kMute ? 0.06 : 0.9 + 0.3 * string;
  double a = a0 * std::exp(-age / tau);
  if (damp_at >= 0.0) a *= std::exp(-(t - damp_at) / 0.035);
  v.amplitude_mm = static_cast<float>(a);
  const double f0 = 440.0 * std::pow(2.0, (pluck->pitch - 69) / 12.0);
  // The true frequency: sampled at the frame rate it aliases, as a strobe would show it.
  v.phase_rad = static_cast<float>(std::fmod(2.0 * std::numbers::pi * f0 * age, 2.0 * std::numbers::pi));
  v.stopped_fret = std::max(0, board_->spec().capo + pluck->pitch - board_->open_pitch(string));
  if (v.stopped_fret > board_->spec().frets) v.stopped_fret = 0;
  return v;
}

void PerformanceView::build(double t, FrameInput& out, double lead_s) const {
  out.time_s = t;
  for (int s = 1; s <= kStrings; ++s) out.strings[static_cast<std::size_t>(s - 1)] = string_at(s, t);
  out.targets.clear();
  out.marks.clear();
  out.tab.clear();
  const auto& notes = score_->notes;
  for (std::size_t i = 0; i < notes.size() && i < plan_->notes.size(); ++i) {
    const double on = notes[i].onset_s;
    const fingering::NoteFingering& nf = plan_->notes[i];
    if (on > t && on <= t + lead_s) out.targets.push_back({nf.string, nf.fret, static_cast<float>(on - t), nf.finger});
    if (on <= t && on > t - 0.8) out.marks.push_back({nf.string, nf.fret, static_cast<float>(t - on), outcome_[i] > 0});
    if (on >= t - out.tab_past_s - 0.5 && on <= t + out.tab_future_s + 0.5)
      out.tab.push_back({on, nf.string, nf.fret, on <= t ? outcome_[i] : 0});
  }
  out.hud.clear();
  out.hud.push_back(hud_.piece.empty() ? std::string("guitarist") : hud_.piece);
  char line[160];
  double bpm = 0.0;
  for (const TempoChange& c : score_->tempo)
    if (c.time_s <= t + 1e-9) bpm = c.bpm;
  if (bpm <= 0.0 && !score_->tempo.empty()) bpm = score_->tempo.front().bpm;
  if (bpm > 0.0)
    std::snprintf(line, sizeof line, "Tempo %.0f BPM", bpm);
  else
    std::snprintf(line, sizeof line, "Tempo -");
  out.hud.emplace_back(line);
  std::snprintf(line, sizeof line, "Notes hit %d  missed %d  of %zu", hits_until(t), misses_until(t), notes.size());
  out.hud.emplace_back(line);
  if (!hud_.skill.empty()) {
    if (hud_.lookahead > 0)
      std::snprintf(line, sizeof line, "Skill %s  lookahead %d", hud_.skill.c_str(), hud_.lookahead);
    else
      std::snprintf(line, sizeof line, "Skill %s", hud_.skill.c_str());
    out.hud.emplace_back(line);
  }
  // Without the video's length (a live window), past the last note the total is the clock itself.
  const double len = hud_.length_s > 0.0 ? hud_.length_s : std::max(score_->length_s, t);
  std::snprintf(line, sizeof line, "%d:%04.1f / %d:%04.1f", static_cast<int>(t / 60), std::fmod(std::max(0.0, t), 60.0),
                static_cast<int>(len / 60), std::fmod(len, 60.0));
  out.hud.emplace_back(line);
  out.progress = len > 0 ? static_cast<float>(std::clamp(t / len, 0.0, 1.0)) : -1.0f;
}

}  // namespace gtr::render
