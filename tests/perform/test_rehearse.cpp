// Rehearsal: where the posed hands miss, the notes are fingered another way and played again; the
// take that hits the most is kept, and what it sounds is what its hands did.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "gtr/core/builtin_piece.h"
#include "gtr/core/error.h"
#include "gtr/fingering/handrix.h"
#include "gtr/perform/rehearse.h"
#include "midi_piece.h"
#include "shared_data.h"
#include "trap_passage.h"

using namespace gtr;

namespace {

// B4, then B4 + G#4 + C#4 (C#4 has three places: strings 3, 4 and 5).
Score reverse_diagonal() {
  Score s;
  s.notes.push_back({0.0, 0.8, 71, 80});
  s.notes.push_back({0.857, 0.8, 71, 80});
  s.notes.push_back({0.857, 0.8, 68, 80});
  s.notes.push_back({0.857, 0.8, 61, 80});
  return s;
}

std::size_t misses(const perform::Performance& p) { return p.summary.notes - p.summary.hits; }

}  // namespace

TEST(Rehearse, AnAvoidedFingeringIsPricedSoTheOptimiserPlaysTheNoteAnotherWay) {
  const Fretboard board;
  const Score score = reverse_diagonal();
  fingering::HandrixOptions o;
  const fingering::Plan first = fingering::plan_window(score, board, o);
  const fingering::NoteFingering bad = first.notes[3];
  o.avoid.push_back({3, bad.string, bad.fret, bad.finger});
  for (const fingering::Plan& p : {fingering::plan_window(score, board, o), fingering::plan_global(score, board, o)}) {
    const fingering::NoteFingering& now = p.notes[3];
    EXPECT_FALSE(now.string == bad.string && now.fret == bad.fret && now.finger == bad.finger) << to_string(p.method);
    EXPECT_EQ(board.pitch(now.string, now.fret), 61) << to_string(p.method);
  }
  // Priced, not forbidden: with no other way to play it, the avoided way is still chosen.
  Score alone;
  alone.notes.push_back({0.0, 0.5, 40, 80});  // E2: only the open sixth string
  fingering::HandrixOptions only;
  only.avoid.push_back({0, 6, 0, 0});
  const fingering::Plan p = fingering::plan_window(alone, board, only);
  EXPECT_EQ(p.notes[0].string, 6);
  EXPECT_EQ(p.notes[0].fret, 0);
}

// ff_28_06.mid (ClassTab MIDI): the window plan's stretches the posed hand cannot make (index on
// string 1 fret 7 with the little finger on string 4 fret 11 at 13.7 s, and others): 44 misses
// when this was written, 8 after rehearsal (29 with the fitted weights, 24 once the window read
// ahead along its cheapest path, 2026-12-24).
TEST(Rehearse, StretchesTheHandCannotMakeAreFingeredAnotherWayAndThenHit) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  const Fretboard board;
  const Score score = test::midi_piece(dir / "ff_28_06.mid", board);
  const perform::Rehearsal plain = perform::rehearse(score, board, fingering::Method::kWindow, {}, 0);
  EXPECT_EQ(plain.rounds_played, 1);
  const std::size_t before = misses(plain.performance);
  ASSERT_GE(before, 20u) << "the first plan was expected to miss its stretched chords";
  std::size_t out_of_reach = 0;
  for (const perform::NoteOutcome& o : plain.performance.notes)
    out_of_reach += o.cause == perform::MissCause::kOutOfReach;
  EXPECT_GE(out_of_reach, 20u);
  const perform::Rehearsal r = perform::rehearse(score, board, fingering::Method::kWindow, {}, 4);
  EXPECT_EQ(r.first_hits, plain.performance.summary.hits);
  EXPECT_LE(misses(r.performance), before / 4)
      << "rehearsal mended too few: " << misses(r.performance) << " of " << before;
  EXPECT_GE(r.kept_round, 1);
  // What is reported is what the kept take's hands did: its plan and motion, judged again, agree.
  const perform::Performance again = perform::perform(score, r.plan, *r.motion, board);
  EXPECT_EQ(again.summary.hits, r.performance.summary.hits);
  ASSERT_EQ(again.events.size(), r.performance.events.size());
  for (std::size_t i = 0; i < again.events.size(); ++i) EXPECT_EQ(again.events[i].pitch, r.performance.events[i].pitch);
}

// A later take keeps what the first plan was warned of beyond its chords (the caller's warnings,
// e.g. "the file's fingering is not used", went with the first plan), and warns of its own chords
// (one per chord marked unplayable, naming its onset), not of another take's.
static void expect_kept_warnings(const std::filesystem::path& file, std::size_t min_chord_warnings) {
  const Fretboard board;
  const Score score = test::midi_piece(file, board);
  const fingering::HandrixOptions o;
  fingering::Plan first = fingering::plan_window(score, board, o);
  EXPECT_GE(first.warnings.size(), min_chord_warnings) << file.filename();
  const std::string own = "the caller's own warning";  // (a named string: GCC 12 warns of a bound on the literal's)
  first.warnings.insert(first.warnings.begin(), own);
  const perform::Rehearsal r = perform::rehearse(score, board, std::move(first), o, 3);
  ASSERT_GE(r.kept_round, 1) << file.filename();
  ASSERT_FALSE(r.plan.warnings.empty()) << file.filename();
  EXPECT_EQ(r.plan.warnings.front(), own) << file.filename();
  std::size_t flagged_events = 0;
  for (const auto& ev : fingering::group_events(score, o.chord_tolerance_s)) {
    const fingering::Unplayable why = r.plan.notes[ev.front()].unplayable;
    if (why == fingering::Unplayable::kNone) continue;
    ++flagged_events;
    char at[32];
    std::snprintf(at, sizeof at, " at %.3f s: ", score.notes[ev.front()].onset_s);
    EXPECT_TRUE(std::any_of(r.plan.warnings.begin(), r.plan.warnings.end(),
                            [&](const std::string& w) {
                              return w.find(at) != std::string::npos &&
                                     w.find(fingering::to_string(why)) != std::string::npos;
                            }))
        << file.filename() << ": no warning for the chord" << at;
  }
  EXPECT_EQ(r.plan.warnings.size(), 1 + flagged_events) << file.filename();
}

// ClassTab MIDI: ff_28_06 keeps a re-planned take; durufle_requiem_pie_jesu has five chords no hand
// holds.
TEST(Rehearse, TheKeptTakeWarnsOfItsOwnChordsAndKeepsTheCallersWarnings) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  expect_kept_warnings(dir / "ff_28_06.mid", 0);
  expect_kept_warnings(dir / "durufle_requiem_pie_jesu.mid", 5);
}

TEST(Rehearse, NoTakeIsKeptThatHitsLessThanTheFirst) {
  const Fretboard board;
  for (const Score& score : {test::trap_passage(), builtin_romance()}) {
    const perform::Rehearsal plain = perform::rehearse(score, board, fingering::Method::kWindow, {}, 0);
    const perform::Rehearsal r = perform::rehearse(score, board, fingering::Method::kWindow, {}, 3);
    EXPECT_GE(r.performance.summary.hits, plain.performance.summary.hits);
    EXPECT_EQ(r.first_hits, plain.performance.summary.hits);
    // The trap (F2 with G#5) has no other way to be played: it stays wrong whatever is rehearsed.
  }
}

// With the finger pass on, a passage the hands missed is re-planned with the main search's fingers
// (the hands were tuned on those); what was hit keeps the pass's fingers. On these ClassTab pieces
// the pass's own re-plans leave notes missed that the fall-back mends.
TEST(Rehearse, WithTheFingerPassAMissedPassageFallsBackToTheMainSearchsFingers) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  const Fretboard board;
  fingering::HandrixOptions pass;
  pass.finger_pass.enabled = true;
  fingering::HandrixOptions pass_kept = pass;
  pass_kept.finger_pass.in_rehearsal = true;
  std::size_t fallback_hits = 0, kept_hits = 0, notes = 0, same = 0;
  for (const char* name : {"giuliani_op048_05.mid", "domeniconi_op020_24_praludien_24_il_mercato.mid"}) {
    const Score score = test::midi_piece(dir / name, board);
    const perform::Rehearsal fallback = perform::rehearse(score, board, fingering::Method::kWindow, pass, 6);
    const perform::Rehearsal kept = perform::rehearse(score, board, fingering::Method::kWindow, pass_kept, 6);
    const fingering::Plan first = fingering::plan_window(score, board, pass);
    std::printf("%s: first plan %zu hit, rehearsed %zu (the pass kept in its re-plans: %zu) of %zu\n", name,
                fallback.first_hits, fallback.performance.summary.hits, kept.performance.summary.hits,
                score.notes.size());
    EXPECT_EQ(fallback.first_hits, kept.first_hits) << name;
    fallback_hits += fallback.performance.summary.hits, kept_hits += kept.performance.summary.hits;
    notes += score.notes.size();
    for (std::size_t i = 0; i < score.notes.size(); ++i) same += fallback.plan.notes[i].finger == first.notes[i].finger;
  }
  EXPECT_GT(fallback_hits, kept_hits);
  EXPECT_GE(same * 10, notes * 8) << same << " of " << notes;  // 88 % (2026-12-25)
}

TEST(Rehearse, RefusesWhatItCannotRehearse) {
  const Fretboard board;
  const Score score = reverse_diagonal();
  EXPECT_THROW(perform::rehearse(score, board, fingering::Method::kLowest, {}, 2), InputError);
  EXPECT_THROW(perform::rehearse(score, board, fingering::Method::kWindow, {}, -1), InputError);
  EXPECT_NO_THROW(perform::rehearse(score, board, fingering::Method::kLowest, {}, 0));
}

// dyens_tango_en_skai.mid (ClassTab MIDI): the plan's price for a shift short of time (fitted with
// human tabs, whose players shift quicker than these hands) leaves shifts the motion cannot make.
// Once the hands were seen too slow, the re-plans price lack of time as they need it: after 3
// rounds 48 notes too fast and 1,135 hits at the plan's own price, 38 and 1,163 at the rehearsal's (2026-12-24; over
// ClassTab MIDI, 6 rounds: 136 too fast and 98.66 % hit against 83 and 98.82 %, ik_perform_sweep
// --rehearse 6 with and without --param rehearsal_too_fast_cost=1 --param
// rehearsal_too_fast_cost_per_s=20). abreu_ticotico.mid, greco_ojos_negros.mid and ht8past.mid
// showed it before the window read its look-ahead along the cheapest path.
TEST(Rehearse, OnceTheHandsWereTooSlowTheReplansPriceLackOfTimeAsTheHandsNeedIt) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  const Fretboard board;
  const std::string name = "dyens_tango_en_skai.mid";
  const Score score = test::midi_piece(dir / name, board);
  auto too_fast = [](const perform::Rehearsal& r) {
    const perform::Performance& p = r.performance;
    std::size_t n = 0;
    for (const perform::NoteOutcome& o : p.notes) n += o.cause == perform::MissCause::kTooFast;
    return n;
  };
  // On the main search's first plan, whose shifts the price was measured on (13 too fast and
  // 1,171 hits at the plan's price, 6 and 1,190 at the rehearsal's, 2026-12-25).
  fingering::HandrixOptions priced;
  priced.finger_pass.enabled = false;
  fingering::HandrixOptions as_planned = priced;
  as_planned.hand.rehearsal_too_fast_cost = as_planned.hand.too_fast_cost;
  as_planned.hand.rehearsal_too_fast_cost_per_s = as_planned.hand.too_fast_cost_per_s;
  const perform::Rehearsal before = perform::rehearse(score, board, fingering::Method::kWindow, as_planned, 3);
  const perform::Rehearsal now = perform::rehearse(score, board, fingering::Method::kWindow, priced, 3);
  EXPECT_EQ(now.first_hits, before.first_hits) << "the first plan is the optimiser's, priced as before";
  EXPECT_GE(too_fast(before), 8u);
  EXPECT_LE(too_fast(now) + 5, too_fast(before)) << too_fast(now) << " too fast of " << too_fast(before);
  std::printf("%zu too fast and %zu hits at the plan's price, %zu and %zu at the rehearsal's\n", too_fast(before),
              before.performance.summary.hits, too_fast(now), now.performance.summary.hits);
  EXPECT_GE(now.performance.summary.hits, before.performance.summary.hits + 5)
      << "hits: " << now.performance.summary.hits << " now, " << before.performance.summary.hits
      << " at the plan's price";
}

// Dowland's Lachrimae at 6.67 s: E minor with the index as a barre on strings 4-5 at fret 2 under
// open strings 1-3. The index lies across every string from 1 to 5 (ik::Motion), so the open strings
// sounded at fret 2 (collisions). The barre failed with them: the re-plan is told to avoid it too,
// not only the open strings (which alone leaves playing E4, B3 and G3 higher up the neck).
TEST(Rehearse, AnOpenStringABarreLayAcrossAvoidsTheBarreToo) {
  Score score;
  fingering::Plan plan;
  perform::Performance perf;
  const int strings[] = {1, 2, 3, 4, 5, 6}, frets[] = {0, 0, 0, 2, 2, 0};
  for (int k = 0; k < 6; ++k) {
    score.notes.push_back({1.0, 0.5, Fretboard().pitch(strings[k], frets[k]), 80});
    fingering::NoteFingering f;
    f.string = strings[k];
    f.fret = frets[k];
    f.finger = frets[k] ? 1 : 0;
    f.barre = frets[k] > 0;
    plan.notes.push_back(f);
    perform::NoteOutcome o;
    o.status = k < 3 ? perform::NoteStatus::kWrong : perform::NoteStatus::kHit;
    o.cause = k < 3 ? perform::MissCause::kCollision : perform::MissCause::kNone;
    perf.notes.push_back(o);
  }
  score.notes.push_back({2.0, 0.5, 64, 80});  // a later open E4 with its own miss: no barre in its chord
  plan.notes.push_back({});
  plan.notes.back().string = 1;
  plan.notes.back().fret = 0;
  plan.notes.back().finger = 0;
  perform::NoteOutcome later;
  later.status = perform::NoteStatus::kWrong;
  later.cause = perform::MissCause::kCollision;
  perf.notes.push_back(later);
  const auto failed = perform::failed_fingerings(score, plan, perf, 0.025);
  auto avoided = [&](std::size_t note) {
    return std::count_if(failed.begin(), failed.end(),
                         [&](const fingering::AvoidedFingering& a) { return a.note == note; });
  };
  for (std::size_t k : {0u, 1u, 2u, 6u}) EXPECT_EQ(avoided(k), 1) << "the missed note " << k;
  // The barre's two notes, once for each open string it lay across.
  EXPECT_EQ(avoided(3), 3);
  EXPECT_EQ(avoided(4), 3);
  EXPECT_EQ(avoided(5), 0) << "the open low E is below the barre's strings";
  EXPECT_EQ(failed.size(), 10u);
}

// And on the piece itself (shared data): the chord's open strings sound open after rehearsal.
TEST(Rehearse, DowlandsOpenStringsUnderABarreSoundOpenOnceRehearsed) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  const Fretboard board;
  const std::string name = "dowland_john_lachrimae_pavan.mid";
  const Score score = test::midi_piece(dir / name, board);
  const perform::Rehearsal r = perform::rehearse(score, board, fingering::Method::kWindow, {}, 3);
  std::size_t collisions = 0;
  for (const perform::NoteOutcome& o : r.performance.notes) collisions += o.cause == perform::MissCause::kCollision;
  std::printf("dowland: %zu of %zu hit, %zu collisions\n", r.performance.summary.hits, score.notes.size(), collisions);
  EXPECT_LE(collisions, 2u) << "7 when the barre was not avoided";
  // 842 with the main search's fingers (1 collision, 5 too fast), 841 with the finger pass's (the
  // default: no collision, 7 too fast: F#3 at 126.7 s and C#4 at 159.9 s are shifts its fingers leave
  // short of time that 3 rounds do not mend; 6 rounds hit 842), 2026-12-25.
  EXPECT_GE(r.performance.summary.hits, score.notes.size() - 7);
}

// The built-in piece at 1.72 times its tempo (every time x 0.58), read 3 events ahead: the plan's
// shift to the F#4 at 16.157 s comes too soon after the note the hand leaves from (at the written
// tempo the fitted plan misses none). The re-plans also try the note the hand shifted from another
// way, so every note sounds.
Score fast_romance() {
  Score s = builtin_romance();
  for (Note& n : s.notes) n.onset_s *= 0.58, n.duration_s *= 0.58;
  update_length(s);
  return s;
}

TEST(Rehearse, ATooFastShiftIsMendedAtTheNoteTheHandLeftFrom) {
  const Fretboard board;
  const Score score = fast_romance();
  fingering::HandrixOptions o;
  o.lookahead = 3;
  const perform::Rehearsal plain = perform::rehearse(score, board, fingering::Method::kWindow, o, 0);
  std::size_t too_fast = 0;
  for (std::size_t i = 0; i < plain.performance.notes.size(); ++i)
    if (plain.performance.notes[i].cause == perform::MissCause::kTooFast) {
      ++too_fast;
      std::printf("too fast: pitch %d at %.3f s\n", score.notes[i].pitch, score.notes[i].onset_s);
    }
  ASSERT_GE(too_fast, 1u) << "the plan was expected to miss a shift";
  const perform::Rehearsal r = perform::rehearse(score, board, fingering::Method::kWindow, o, 6);
  EXPECT_EQ(r.performance.summary.hits, r.performance.summary.notes);
}

// Rehearsal by passage: a round re-plans and plays again the passages around its misses, not the
// piece. The fast built-in piece read 3 events ahead (one shift too fast, mended as above), then an
// open-position phrase the hands play cleanly for 1 or for 8 minutes: the same passages are tried,
// with the same notes, whatever follows; and every note is hit in both.
TEST(Rehearse, APassageIsReplannedAroundItsMissesNotThePiece) {
  const Fretboard board;
  fingering::HandrixOptions o;
  o.lookahead = 3;
  auto piece = [](double minutes) {
    Score s = fast_romance();
    const int phrase[] = {48, 52, 55, 60, 62, 64, 65, 67, 64, 60};
    double t = s.length_s + 1.0;
    for (int k = 0; t < minutes * 60.0; ++k, t += 0.5) s.notes.push_back({t, 0.45, phrase[k % 10], 80});
    sort_notes(s);
    update_length(s);
    return s;
  };
  const Score short_piece = piece(1.0), long_piece = piece(8.0);
  const perform::Rehearsal a = perform::rehearse(short_piece, board, fingering::Method::kWindow, o, 6);
  const perform::Rehearsal b = perform::rehearse(long_piece, board, fingering::Method::kWindow, o, 6);
  ASSERT_LT(a.first_hits, short_piece.notes.size()) << "the shift at 16.2 s was expected to be too fast";
  EXPECT_EQ(a.performance.summary.hits, short_piece.notes.size());
  EXPECT_EQ(b.performance.summary.hits, long_piece.notes.size());
  EXPECT_GE(a.passages_kept, 1u);
  EXPECT_EQ(a.passages_tried, b.passages_tried);
  EXPECT_EQ(a.passage_notes, b.passage_notes);
  EXPECT_LT(b.passage_notes, 200u) << "the passages played " << b.passage_notes << " notes of "
                                   << long_piece.notes.size();
  // Away from the passage the plan is the first plan's (the right hand's fingers aside).
  const fingering::Plan first = fingering::plan_window(long_piece, board, o);
  std::size_t changed = 0;
  for (std::size_t i = 0; i < first.notes.size(); ++i)
    changed += first.notes[i].string != b.plan.notes[i].string || first.notes[i].fret != b.plan.notes[i].fret ||
               first.notes[i].finger != b.plan.notes[i].finger;
  EXPECT_GE(changed, 1u);
  EXPECT_LE(changed, 40u);
}

// Dyens, Tango en Skai at 23.7 s (re-timed from 0): D minor at fret 10, A4 + F4 twice, then D4 and
// a chord built up on it (B4 G#4 D4, then with F5) 86 ms apart, which only frets 12-13 and up play.
// The plan's fingers change between those chords faster than fingers move (5 notes missed), and a
// way the hands make differs from it events before the misses, where the window's beam of the
// four cheapest ways had dropped it: the re-plans read every way (with the beam: still 5 missed).
TEST(Rehearse, TheWayAroundATooFastChangeIsFoundWhereItStartsEventsBefore) {
  const Fretboard board;
  Score s;
  auto chord = [&](double t, double d, std::initializer_list<int> pitches) {
    for (const int p : pitches) s.notes.push_back({t, d, p, 90});
  };
  chord(0.0, 0.5, {74, 69, 65});
  chord(0.517, 0.25, {69, 65});
  chord(1.034, 0.25, {69, 65});
  chord(1.293, 0.078, {62});
  chord(1.379, 0.078, {71, 68, 62});
  chord(1.465, 0.078, {77, 71, 68, 62});
  chord(1.551, 0.25, {77, 71, 68, 62});
  const fingering::HandrixOptions o;
  const perform::Rehearsal plain = perform::rehearse(s, board, fingering::Method::kWindow, o, 0);
  ASSERT_GE(misses(plain.performance), 4u) << "the plan was expected to change fingers too fast";
  const perform::Rehearsal r = perform::rehearse(s, board, fingering::Method::kWindow, o, 6);
  EXPECT_EQ(r.performance.summary.hits, r.performance.summary.notes) << misses(r.performance) << " missed";
}
