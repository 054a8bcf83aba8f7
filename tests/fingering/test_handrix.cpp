#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "cost_model.h"
#include "gtr/core/error.h"
#include "gtr/fingering/evaluate.h"
#include "gtr/fingering/fit.h"
#include "gtr/fingering/handrix.h"

using namespace gtr;
using namespace gtr::fingering;

namespace {

// A score from (onset, pitch) pairs; each note lasts `dur` seconds.
Score make_score(std::initializer_list<std::pair<double, int>> notes, double dur = 0.2) {
  Score s;
  for (auto [t, p] : notes) s.notes.push_back({t, dur, p});
  sort_notes(s);
  return s;
}

Score chord(std::initializer_list<int> pitches) {
  Score s;
  for (int p : pitches) s.notes.push_back({0.0, 1.0, p});
  sort_notes(s);
  return s;
}

const NoteFingering& note_with_pitch(const Score& s, const Plan& p, int pitch) {
  for (std::size_t i = 0; i < s.notes.size(); ++i)
    if (s.notes[i].pitch == pitch) return p.notes[i];
  throw std::runtime_error("no such pitch");
}

// The weights as set by hand before the fit (the defaults are fitted to human tabs): the rule
// tests below check the model's mechanisms on them, the fitted figures are pinned in test_evaluate.
HandModel hand_set() {
  HandModel h;
  set_hand_set_weights(h);
  return h;
}
HandrixOptions hand_set_options() {
  HandrixOptions o;
  o.hand = hand_set();
  return o;
}

}  // namespace

TEST(HandModel, HandSetFingerWeightsFollowTheHandsStrengths) {
  const HandModel h = hand_set();
  EXPECT_LT(h.finger[0].alpha, h.finger[0].beta);
  EXPECT_LT(h.finger[1].alpha, h.finger[1].beta);
  EXPECT_GT(h.finger[2].alpha, h.finger[2].beta);
  EXPECT_GT(h.finger[3].alpha, h.finger[3].beta);
}

TEST(CostModel, FingerCostUsesMillimetresSoTheSameFretStretchIsCheaperHighUp) {
  Fretboard board;
  detail::CostModel m(board, hand_set());
  // Finger 4 reaching one fret beyond its rest: at position 1 (fret 5) and position 12 (fret 16).
  const double low = m.finger_cost(4, 1, 3, 5), high = m.finger_cost(4, 12, 3, 16);
  EXPECT_GT(low, 0.0);
  EXPECT_GT(low, 2.0 * high) << "frets are about half as wide at the 12th fret";
  // At rest (finger i at fret c+i-1) the cost is only the small across-string term.
  EXPECT_LT(m.finger_cost(2, 5, 3, 6), 0.05);
  // Toward the body the index pays alpha, toward the nut beta: alpha1 < beta1.
  EXPECT_LT(m.finger_cost(1, 5, 3, 6), m.finger_cost(1, 5, 3, 4));
}

TEST(CostModel, AShiftOrAFingerShortOfTimeCostsAndOneWithTimeDoesNot) {
  Fretboard board;
  detail::CostModel m(board, HandModel{});
  // Position 1 -> 8: about 204 mm between the wires, 0.255 s at the motion's peak speed.
  const double need = m.shift_time_s(1, 8);
  EXPECT_GT(need, 0.2);
  EXPECT_LT(need, 0.3);
  EXPECT_GE(m.shift_time_s(1, 2), HandModel{}.limits.min_shift_s);
  EXPECT_EQ(m.too_fast(1, 0.5f, 8, 0.5f, 1.0), 0.0);
  EXPECT_GT(m.too_fast(1, 0.5f, 8, 0.5f, 0.2), 0.0);
  EXPECT_GT(m.too_fast(1, 0.5f, 8, 0.5f, 0.1), m.too_fast(1, 0.5f, 8, 0.5f, 0.2)) << "more lacking, more cost";
  EXPECT_EQ(m.too_fast(5, 0.5f, 5, 1.0f, 0.01), 0.0) << "no shift";
  // The same finger from string 1 fret 5 to string 6 fret 5: free after a second, not after 50 ms;
  // the same spot again is never too fast (the finger stays down).
  const auto a = detail::spot_code(1, 5), b = detail::spot_code(6, 5);
  EXPECT_EQ(m.finger_too_fast(a, b, 1.0), 0.0);
  EXPECT_GT(m.finger_too_fast(a, b, 0.05), 0.0);
  EXPECT_EQ(m.finger_too_fast(a, a, 0.01), 0.0);
}

TEST(Handrix, OpenStringsNeedNoFinger) {
  Fretboard board;
  Score s = chord({40, 47, 52, 56, 59, 64});  // E major, open position
  Plan p = plan_window(s, board);
  EXPECT_EQ(note_with_pitch(s, p, 40).finger, 0);
  EXPECT_EQ(note_with_pitch(s, p, 59).finger, 0);
  EXPECT_EQ(note_with_pitch(s, p, 64).finger, 0);
  EXPECT_EQ(note_with_pitch(s, p, 56).fret, 1);
  EXPECT_EQ(note_with_pitch(s, p, 56).finger, 1);
  EXPECT_EQ(note_with_pitch(s, p, 47).fret, 2);
  EXPECT_EQ(note_with_pitch(s, p, 52).fret, 2);
}

TEST(Handrix, AChordUsesDistinctFingersAndDistinctStrings) {
  Fretboard board;
  Score s = chord({48, 52, 55, 60, 64});  // C major, open position
  for (const Plan& p : {plan_window(s, board), plan_global(s, board), plan_live(s, board)}) {
    std::set<int> fingers, strings;
    int stopped = 0;
    for (const auto& n : p.notes) {
      strings.insert(n.string);
      if (n.fret > 0) ++stopped, fingers.insert(n.finger);
    }
    EXPECT_EQ(strings.size(), s.notes.size()) << to_string(p.method);
    EXPECT_EQ(static_cast<int>(fingers.size()), stopped) << to_string(p.method);
    EXPECT_EQ(note_with_pitch(s, p, 48).fret, 3) << to_string(p.method);
    EXPECT_EQ(note_with_pitch(s, p, 48).finger, 3) << to_string(p.method);
    EXPECT_EQ(note_with_pitch(s, p, 52).finger, 2) << to_string(p.method);
    EXPECT_EQ(note_with_pitch(s, p, 60).finger, 1) << to_string(p.method);
    EXPECT_TRUE(p.warnings.empty()) << to_string(p.method);
  }
}

TEST(Handrix, FingersAreAssignedToTheWholeChordNotStringByString) {
  Fretboard board;
  // A minor, open position: B1 index, G2 ring, D2 middle. Going from the high string down, each
  // taking its cheapest finger, G2 would take the middle finger and push D2 onto the ring.
  Score s = chord({45, 52, 57, 60, 64});
  for (const Plan& p : {plan_window(s, board), plan_global(s, board)}) {
    EXPECT_EQ(note_with_pitch(s, p, 60).finger, 1) << to_string(p.method);
    EXPECT_EQ(note_with_pitch(s, p, 57).finger, 3) << to_string(p.method);
    EXPECT_EQ(note_with_pitch(s, p, 52).finger, 2) << to_string(p.method);
  }
}

TEST(Handrix, ABarreChordIsPlayedWithABarre) {
  Fretboard board;
  Score s = chord({41, 48, 53, 57, 60, 65});  // F major, the first-position full barre
  Plan p = plan_window(s, board);
  EXPECT_TRUE(p.warnings.empty());
  for (int pitch : {41, 60, 65}) {
    const auto& n = note_with_pitch(s, p, pitch);
    EXPECT_EQ(n.fret, 1) << pitch;
    EXPECT_EQ(n.finger, 1) << pitch;
    EXPECT_TRUE(n.barre) << pitch;
  }
  EXPECT_EQ(note_with_pitch(s, p, 57).finger, 2);
  std::set<int> others{note_with_pitch(s, p, 48).finger, note_with_pitch(s, p, 53).finger};
  EXPECT_EQ(others, (std::set<int>{3, 4}));
}

TEST(Handrix, SpanNeverExceedsTheHandUnlessWarned) {
  Fretboard board;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pitch(40, 84), size(1, 4);
  Score s;
  for (int e = 0; e < 300; ++e)
    for (int k = size(rng); k > 0; --k) s.notes.push_back({0.3 * e, 0.3, pitch(rng)});
  sort_notes(s);
  // Drop duplicate pitches within an event (a tab would not write them).
  s.notes.erase(std::unique(s.notes.begin(), s.notes.end(),
                            [](const Note& a, const Note& b) { return a.onset_s == b.onset_s && a.pitch == b.pitch; }),
                s.notes.end());
  for (Skill skill : {Skill::kNovice, Skill::kIntermediate, Skill::kExpert}) {
    const HandrixOptions o = HandrixOptions::preset(skill);
    const double span = o.hand.span_mm();
    for (const Plan& p : {plan_window(s, board, o), plan_global(s, board, o), plan_live(s, board, o)}) {
      for (const auto& ev : group_events(s)) {
        double lo = 1e9, hi = -1e9;
        for (std::size_t i : ev)
          if (p.notes[i].fret > 0) {
            const double y = board.press_point(p.notes[i].string, p.notes[i].fret).y;
            lo = std::min(lo, y), hi = std::max(hi, y);
          }
        if (hi - lo <= span) continue;
        char when[32];
        std::snprintf(when, sizeof when, "%.3f s", s.notes[ev.front()].onset_s);
        const bool warned = std::any_of(p.warnings.begin(), p.warnings.end(),
                                        [&](const std::string& w) { return w.find(when) != std::string::npos; });
        EXPECT_TRUE(warned) << to_string(p.method) << " " << to_string(skill) << ": span " << hi - lo << " mm > "
                            << span << " at " << when;
      }
    }
  }
}

TEST(Handrix, AChordNoHandCanHoldGetsAWarningNamingItsNotesAndTime) {
  Fretboard board;
  Score s;
  s.notes = {{1.5, 1.0, 76}, {1.5, 1.0, 75}, {1.5, 1.0, 41}};  // E5 + D#5 + F2: fret 1 to fret 11+
  for (const Plan& p : {plan_window(s, board), plan_global(s, board)}) {
    ASSERT_EQ(p.warnings.size(), 1u) << to_string(p.method);
    EXPECT_NE(p.warnings[0].find("E5"), std::string::npos) << p.warnings[0];
    EXPECT_NE(p.warnings[0].find("F2"), std::string::npos) << p.warnings[0];
    EXPECT_NE(p.warnings[0].find("1.500 s"), std::string::npos) << p.warnings[0];
    for (const auto& n : p.notes) EXPECT_EQ(board.pitch(n.string, n.fret), s.notes[&n - p.notes.data()].pitch);
  }
}

TEST(Handrix, AMelodyUpTheFirstStringShiftsPosition) {
  Fretboard board;
  Score s;
  // E4 .. E5 by scale steps, then it must be high up on string 1 (E5 = fret 12).
  const int steps[] = {64, 66, 68, 69, 71, 73, 75, 76, 78, 80, 81};
  for (std::size_t i = 0; i < std::size(steps); ++i) s.notes.push_back({0.25 * static_cast<double>(i), 0.25, steps[i]});
  for (const Plan& p : {plan_window(s, board), plan_global(s, board), plan_live(s, board)}) {
    std::set<int> positions;
    for (const auto& n : p.notes) positions.insert(n.hand_position);
    EXPECT_GE(positions.size(), 2u) << to_string(p.method);
    EXPECT_GE(p.notes.back().hand_position, 10) << to_string(p.method);
    EXPECT_LE(p.notes.front().hand_position, p.notes.back().hand_position) << to_string(p.method);
    // Positions never go down on a rising line.
    for (std::size_t i = 1; i < p.notes.size(); ++i)
      EXPECT_GE(p.notes[i].hand_position, p.notes[i - 1].hand_position) << to_string(p.method) << " note " << i;
  }
}

TEST(Handrix, FingersFollowOneFingerPerFretInAPosition) {
  Fretboard board;
  // A, B, C, D on string 3 from fret 2 in second position: fingers 1, 3, 4 (or the first-position
  // A, open B, C, D); on the middle and bass strings a finger per fret.
  Score s = make_score({{0.0, 57}, {0.2, 59}, {0.4, 60}, {0.6, 62}});
  Plan p = plan_window(s, board);
  for (const auto& n : p.notes)
    if (n.fret > 0 && n.string >= 3) {
      EXPECT_EQ(n.finger, n.fret - n.hand_position + 1) << n.string << "/" << n.fret;
    }
}

TEST(Handrix, OnTheTrebleStringsTheCurledFingersSitCloserToTheNut) {
  Fretboard board;
  // First position: G and D at the 3rd fret of strings 1 and 2 take the little finger, G and C at
  // the 3rd fret of strings 6 and 5 the ring finger (as the tabs finger them).
  Score s = make_score({{0.0, 67}, {0.3, 43}, {0.6, 62}, {0.9, 48}}, 0.3);
  // The main search's fingers (the finger pass, on by default, chooses them again from the tabs' habits).
  HandrixOptions curl = hand_set_options();
  curl.finger_pass.enabled = false;
  for (const Plan& p : {plan_window(s, board, curl), plan_global(s, board, curl)}) {
    for (const auto& n : p.notes) {
      EXPECT_EQ(n.fret, 3) << to_string(p.method);
      EXPECT_EQ(n.hand_position, 1) << to_string(p.method);
      EXPECT_EQ(n.finger, n.string <= 2 ? 4 : 3) << to_string(p.method) << " string " << n.string;
    }
  }
  // Without the curl the one-finger-per-fret rule gives the ring finger everywhere.
  HandrixOptions flat = curl;
  flat.hand.finger_curl_frets = 0.0;
  for (const auto& n : plan_window(s, board, flat).notes) EXPECT_EQ(n.finger, 3) << n.string;
}

TEST(Handrix, GlobalIsNeverWorseThanTheWindowOnTheSameCosts) {
  Fretboard board;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pitch(45, 79);
  Score s;
  for (int e = 0; e < 200; ++e) s.notes.push_back({0.2 * e, 0.2, pitch(rng)});
  HandrixOptions o;
  // Context costs that only look one event back are exactly what both modes see.
  o.hand.cut_sustain_cost = 0.0;
  o.hand.finger_move_cost = 0.0;
  auto total = [](const Plan& p) {
    double t = 0;
    for (const auto& n : p.notes) t += n.cost;
    return t;
  };
  const double g = total(plan_global(s, board, o)), w = total(plan_window(s, board, o));
  EXPECT_LE(g, w + 1e-6);
  o.lookahead = 1;
  EXPECT_LE(g, total(plan_window(s, board, o)) + 1e-6);
}

TEST(Handrix, ALongerWindowCanOnlyHelpAPhraseStayInPosition) {
  Fretboard board;
  // A phrase up string 1 from 7th position to 15th and back, whose first note also exists on
  // string 2: two positions up (7th, 12th) and one on the way down, at most.
  Score s = make_score({{0.0, 71}, {0.2, 73}, {0.4, 74}, {0.6, 76}, {0.8, 78}, {1.0, 79}, {1.2, 76}, {1.4, 74}});
  HandrixOptions o;
  o.lookahead = 8;
  Plan p = plan_window(s, board, o);
  int shifts = 0;
  for (std::size_t i = 1; i < p.notes.size(); ++i) shifts += p.notes[i].hand_position != p.notes[i - 1].hand_position;
  EXPECT_LE(shifts, 2);
}

TEST(Handrix, PresetsDifferAsTheirPlayersDo) {
  const auto novice = HandrixOptions::preset(Skill::kNovice), expert = HandrixOptions::preset(Skill::kExpert);
  EXPECT_LT(novice.lookahead, expert.lookahead);
  EXPECT_LT(novice.hand.span_mm(), expert.hand.span_mm());
  EXPECT_GT(novice.hand.height_cost_per_cm, expert.hand.height_cost_per_cm);
  EXPECT_EQ(HandrixOptions::preset(Skill::kExpert, 170.0).hand.hand_size_mm, 170.0);
  EXPECT_THROW(HandrixOptions::preset(Skill::kNovice, 50.0), InputError);
  EXPECT_THROW(parse_skill("guru"), InputError);
  // A novice plays a melody that fits both places in the open position; an expert may go higher.
  Fretboard board;
  Score s = make_score({{0.0, 64}, {0.2, 66}, {0.4, 67}, {0.6, 64}, {0.8, 62}, {1.0, 60}, {1.2, 59}});
  auto mean_pos = [](const Plan& p) {
    double m = 0;
    for (const auto& n : p.notes) m += n.hand_position;
    return m / static_cast<double>(p.notes.size());
  };
  EXPECT_LE(mean_pos(plan_window(s, board, novice)), mean_pos(plan_window(s, board, expert)));
  EXPECT_LE(mean_pos(plan_window(s, board, novice)), 2.0);
}

TEST(Handrix, ASmallHandIsWarnedOfAStretchALargeOneCanMake) {
  Fretboard board;
  // G2 (only 6/3) with B4 (1/7 at best): frets 3..7, about 114 mm near the nut.
  Score s = chord({43, 71});
  HandrixOptions small = HandrixOptions::preset(Skill::kIntermediate, 150.0);
  HandrixOptions large = HandrixOptions::preset(Skill::kIntermediate, 240.0);
  auto span = [&](const Plan& p) {
    double lo = 1e9, hi = -1e9;
    for (const auto& n : p.notes)
      if (n.fret > 0)
        lo = std::min(lo, board.press_point(n.string, n.fret).y),
        hi = std::max(hi, board.press_point(n.string, n.fret).y);
    return hi > lo ? hi - lo : 0.0;
  };
  const Plan ps = plan_window(s, board, small), pl = plan_window(s, board, large);
  EXPECT_GT(span(ps), small.hand.span_mm());
  EXPECT_EQ(ps.warnings.size(), 1u);
  EXPECT_LE(span(pl), large.hand.span_mm());
  EXPECT_TRUE(pl.warnings.empty());
}

TEST(Live, NeverLooksAhead) {
  Fretboard board;
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> pitch(40, 81);
  Score full;
  for (int e = 0; e < 120; ++e) full.notes.push_back({0.15 * e, 0.3, pitch(rng)});
  const Plan whole = plan_live(full, board);
  for (std::size_t cut : {10u, 40u, 77u}) {
    Score prefix = full;
    prefix.notes.resize(cut);
    const Plan part = plan_live(prefix, board);
    for (std::size_t i = 0; i < cut; ++i) {
      EXPECT_EQ(part.notes[i].string, whole.notes[i].string) << i;
      EXPECT_EQ(part.notes[i].finger, whole.notes[i].finger) << i;
      EXPECT_EQ(part.notes[i].hand_position, whole.notes[i].hand_position) << i;
    }
  }
  // And the window mode does look ahead: some prefix decision differs from the full piece's.
  bool differs = false;
  for (std::size_t cut = 2; cut < full.notes.size() && !differs; ++cut) {
    Score prefix = full;
    prefix.notes.resize(cut);
    const Plan a = plan_window(prefix, board), b = plan_window(full, board);
    for (std::size_t i = 0; i < cut; ++i) differs = differs || a.notes[i].string != b.notes[i].string;
  }
  EXPECT_TRUE(differs);
}

TEST(Live, ChordNotesArrivingOneByOneTakeFreeStringsAndFingers) {
  Fretboard board;
  LiveFingerer live(board);
  std::set<int> strings, fingers;
  for (int pitch : {64, 60, 55, 52, 48}) {  // C major, top down, within 5 ms
    NoteFingering n = live.on_note(pitch, 1.0 + 0.001 * strings.size());
    EXPECT_EQ(board.pitch(n.string, n.fret), pitch);
    EXPECT_TRUE(strings.insert(n.string).second) << pitch;
    if (n.fret > 0) {
      EXPECT_TRUE(fingers.insert(n.finger).second) << pitch;
    }
  }
  NoteFingering out = live.on_note(20, 3.0);  // below the guitar
  EXPECT_EQ(out.fret, -1);
}

TEST(Live, RevisingTheChordAsItsNotesArriveEndsOnTheWholeChordsShape) {
  Fretboard board;
  HandrixOptions o;
  o.live_revise_chord = true;
  LiveFingerer live(board, o);
  const int pitches[] = {64, 60, 55, 52, 48};  // C major, top down, within 5 ms
  for (int k = 0; k < 5; ++k) {
    const NoteFingering n = live.on_note(pitches[k], 1.0 + 0.001 * k);
    ASSERT_EQ(live.chord_size(), k + 1);
    EXPECT_EQ(live.chord_note(k).string, n.string);
    std::set<int> strings;
    for (int j = 0; j <= k; ++j) {
      const NoteFingering f = live.chord_note(j);
      EXPECT_EQ(board.pitch(f.string, f.fret), pitches[j]);
      EXPECT_TRUE(strings.insert(f.string).second) << "chord of " << k + 1 << " notes, note " << j;
    }
  }
  // The open C shape: C3 ring on string 5, E3 middle on 4, C4 index on 2, G3 and E4 open.
  EXPECT_EQ(live.chord_note(4).string, 5);
  EXPECT_EQ(live.chord_note(4).finger, 3);
  EXPECT_EQ(live.chord_note(3).finger, 2);
  EXPECT_EQ(live.chord_note(1).finger, 1);
  EXPECT_EQ(live.chord_note(2).fret, 0);
  EXPECT_EQ(live.chord_note(0).fret, 0);
  // Without revision nothing is revised.
  LiveFingerer plain(board);
  plain.on_note(64, 0.0);
  EXPECT_EQ(plain.chord_size(), 0);
}

TEST(Live, ANoteStillSoundingIsNotCutWhenAnotherStringCanPlay) {
  Fretboard board;
  LiveFingerer live(board);
  NoteFingering a = live.on_note(59, 0.0);  // B3: open string 2
  ASSERT_EQ(a.string, 2);
  NoteFingering b = live.on_note(64, 0.5);  // E4: string 1 open rather than string 2 fret 5
  EXPECT_NE(b.string, 2);
  live.on_note_off(59, 0.6);
  live.on_note_off(64, 0.6);
}

TEST(RightHand, ThumbOnTheBassAlternationOnTheTrebleOneFingerPerStringInChords) {
  Fretboard board;
  Score s;
  for (int i = 0; i < 6; ++i) s.notes.push_back({0.2 * i, 0.2, 76});        // E5 repeated on string 1
  for (int i = 0; i < 3; ++i) s.notes.push_back({1.2 + 0.2 * i, 0.2, 43});  // G2 bass
  for (int p : {43, 59, 62, 67}) s.notes.push_back({2.0, 1.0, p});          // a chord
  sort_notes(s);
  Plan p = plan_window(s, board);
  for (std::size_t i = 1; i < 6; ++i) EXPECT_NE(p.notes[i].pluck, p.notes[i - 1].pluck) << i;
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NE(p.notes[i].pluck, PluckFinger::kThumb);
  for (std::size_t i = 6; i < 9; ++i) EXPECT_EQ(p.notes[i].pluck, PluckFinger::kThumb);
  std::set<char> chord_fingers;
  for (std::size_t i = 9; i < 13; ++i) chord_fingers.insert(static_cast<char>(p.notes[i].pluck));
  EXPECT_EQ(chord_fingers, (std::set<char>{'p', 'i', 'm', 'a'}));
  EXPECT_EQ(p.notes[12].pluck, PluckFinger::kThumb);  // the lowest note of the chord
  EXPECT_EQ(p.notes[9].pluck, PluckFinger::kRing);    // the highest
}

TEST(RightHand, ArpeggioFingersFollowTheirHomeStrings) {
  Fretboard board;
  // p i m a i m on an open-position arpeggio (E2, G3, B3, E4, B3, G3... as in many studies)
  Score s = make_score({{0.0, 40}, {0.2, 55}, {0.4, 59}, {0.6, 64}, {0.8, 59}, {1.0, 55}});
  Plan p = plan_window(s, board);
  const std::string got = [&] {
    std::string r;
    for (const auto& n : p.notes) r += static_cast<char>(n.pluck);
    return r;
  }();
  EXPECT_EQ(got, "pimami");
}

// Two voices of an arrangement meeting on one pitch. C3 lies only on string 5 fret 3 and string 6
// fret 8: a string each spans five frets, beyond the hand. The unison is played once, on one
// string and fret by one finger, without a warning; before, the plan stretched over both strings
// (an impossible chord, priced L) and the hands missed both notes and the phrase around them.
TEST(Handrix, AUnisonNoHandCanSpreadOverTwoStringsIsPlayedOnceOnOneString) {
  Fretboard board;
  const Score s = make_score({{0.0, 48}, {0.0, 48}, {0.0, 64}, {0.5, 52}, {1.0, 55}});
  for (const Method method : {Method::kWindow, Method::kGlobal, Method::kLive}) {
    const Plan p = plan_with(method, s, board, HandrixOptions{});
    EXPECT_TRUE(p.warnings.empty()) << to_string(method) << ": " << (p.warnings.empty() ? "" : p.warnings.front());
    std::vector<const NoteFingering*> c3;
    for (std::size_t i = 0; i < s.notes.size(); ++i)
      if (s.notes[i].pitch == 48) c3.push_back(&p.notes[i]);
    ASSERT_EQ(c3.size(), 2u);
    EXPECT_EQ(c3[0]->string, c3[1]->string) << to_string(method);
    EXPECT_EQ(c3[0]->fret, c3[1]->fret) << to_string(method);
    EXPECT_EQ(c3[0]->finger, c3[1]->finger) << to_string(method);
    EXPECT_LT(c3[0]->cost + c3[1]->cost, HandModel{}.large_cost) << to_string(method);
  }
}

// A unison the hand holds on two strings (G3: string 3 open and string 4 fret 5) keeps a string
// each: both written notes sound.
TEST(Handrix, AUnisonTheHandHoldsOnTwoStringsKeepsAStringEach) {
  Fretboard board;
  const Score s = make_score({{0.0, 55}, {0.0, 55}, {0.5, 59}, {1.0, 62}});
  for (const Method method : {Method::kWindow, Method::kGlobal, Method::kLive}) {
    const Plan p = plan_with(method, s, board, HandrixOptions{});
    ASSERT_EQ(s.notes[0].pitch, 55);
    ASSERT_EQ(s.notes[1].pitch, 55);
    EXPECT_NE(p.notes[0].string, p.notes[1].string) << to_string(method);
  }
}

// Resolving a unison voicing gives its copy the finger of the note it copies and counts one
// stopped note; the copy costs HandModel::unison_cost.
TEST(CostModel, AUnisonCopyTakesItsNotesFingerAndCostsUnisonCost) {
  Fretboard board;
  const HandModel hand = hand_set();  // no per-string or span terms beside the unison's
  detail::CostModel m(board, hand);
  const int pitches[3] = {48, 48, 60};  // C3 twice, C4
  std::vector<detail::Voicing> vs;
  m.voicings(pitches, 3, vs);
  const detail::Voicing* shared = nullptr;
  for (const detail::Voicing& v : vs)
    if (v.unison_copies == 0b010 && v.string[0] == 5 && v.string[2] == 2) shared = &v;
  ASSERT_NE(shared, nullptr) << "a voicing playing C3 once on string 5";
  EXPECT_EQ(shared->string[1], 5);
  EXPECT_EQ(shared->fret[1], 3);
  EXPECT_EQ(shared->fretted, 2);  // C3 and C4 (string 2 fret 1), the copy not counted
  EXPECT_TRUE(shared->holdable);
  const detail::Fingered f = m.resolve(1, *shared);
  EXPECT_GT(f.finger[0], 0);
  EXPECT_EQ(f.finger[1], f.finger[0]);
  EXPECT_NE(f.finger[2], f.finger[0]);
  EXPECT_DOUBLE_EQ(m.voicing_extra(*shared), hand.unison_cost);
}

// The plucking hand alternates i and m on quick notes of one string, and gives a note that comes
// after a pause to its string's home finger (m on string 2): a finger off its home string has to
// reach for it, and the posed hand missed such strokes (ht8past.mid: 21 notes not plucked, 6 now).
TEST(RightHand, AlternatesOnQuickNotesAndGoesHomeAfterAPause) {
  Score s;
  for (double t : {0.0, 0.1, 0.2, 1.0, 2.0}) s.notes.push_back({t, 0.1, 59});  // B3: string 2 open
  Plan p;
  p.notes.resize(s.notes.size());
  for (NoteFingering& f : p.notes) f.string = 2, f.fret = 0;
  assign_right_hand(s, p);
  EXPECT_EQ(p.notes[0].pluck, PluckFinger::kMiddle);
  EXPECT_EQ(p.notes[1].pluck, PluckFinger::kIndex);
  EXPECT_EQ(p.notes[2].pluck, PluckFinger::kMiddle);
  EXPECT_EQ(p.notes[3].pluck, PluckFinger::kMiddle) << "after 0.8 s the home finger";
  EXPECT_EQ(p.notes[4].pluck, PluckFinger::kMiddle);
}

// The searches' tables price the phrase's reach a few events at a time (flat in the piece's
// length); the prices are the ones the fit's whole table holds, bit for bit, read in order (as the
// searches read them), out of order, and far back.
TEST(Handrix, PhraseReachPricedAFewEventsAtATimeIsTheWholeTablesPrice) {
  const Fretboard board;
  // Long enough that the rings wrap many times; chords and single notes, open strings and high frets.
  Score score;
  const int pitches[] = {40, 52, 64, 45, 59, 71, 62, 76, 50, 57, 43, 67, 69, 81, 47};
  for (int k = 0; k < 900; ++k) {
    const double t = 0.15 * k;
    score.notes.push_back({t, 0.3, pitches[k % 15]});
    if (k % 4 == 0) score.notes.push_back({t, 0.3, pitches[(k + 5) % 15] - 12 > 40 ? pitches[(k + 5) % 15] - 12 : 40});
  }
  sort_notes(score);
  const HandrixOptions o;
  const detail::CostModel model(board, o.hand);
  const detail::EventTable whole = detail::build_event_table(score, model, o.chord_tolerance_s, {}, true);
  const detail::EventTable lazy = detail::build_event_table(score, model, o.chord_tolerance_s);
  ASSERT_TRUE(lazy.lazy_reach);
  ASSERT_TRUE(lazy.reach_price.empty()) << "nothing per event and key held whole";
  ASSERT_FALSE(whole.reach_price.empty());
  const std::size_t E = whole.events.size();
  ASSERT_EQ(lazy.events.size(), E);
  std::vector<std::size_t> order(E);
  for (std::size_t e = 0; e < E; ++e) order[e] = e;
  std::vector<std::size_t> shuffled = order;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(7));
  std::size_t compared = 0, nonzero = 0;
  for (const auto* seq : {&order, &shuffled})
    for (std::size_t e : *seq)
      for (const detail::Option& opt : whole.options(e)) {
        const double a = whole.reach_cost(e, opt), b = lazy.reach_cost(e, opt);
        ASSERT_EQ(a, b) << "event " << e;
        ++compared;
        nonzero += a != 0.0;
      }
  EXPECT_GT(compared, 2 * E);
  EXPECT_GT(nonzero, compared / 4) << "the prices are not all zero (the phrase terms are on)";
}
