// perform::LivePerformer: MIDI bytes -> the live fingering -> the live hands -> sound events and the
// ledger, without a device or a thread (what `guitarist live`'s performer loop does per message).
#include "gtr/perform/live_performer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

namespace gtr::perform {
namespace {

int count_kind(const LiveEvents& ev, SoundKind kind) {
  int n = 0;
  for (int i = 0; i < ev.count; ++i) n += ev.items[static_cast<std::size_t>(i)].kind == kind;
  return n;
}

TEST(LivePerformer, ANoteOnIsFingeredPlayedAndCountedAndItsNoteOffDampsIt) {
  const Fretboard board;
  LivePerformer p(board, {}, {}, true, false);
  LivePerformer::Step step;
  p.on_message(0x90, 64, 100, 1.0, step);  // E4, channel 1
  ASSERT_EQ(step.note_count, 1);
  EXPECT_EQ(step.notes[0].pitch, 64);
  EXPECT_EQ(step.notes[0].status, NoteStatus::kHit);
  EXPECT_EQ(board.pitch(step.notes[0].fingering.string, step.notes[0].fingering.fret), 64);
  ASSERT_EQ(count_kind(step.events, SoundKind::kPluck), 1);
  EXPECT_EQ(p.ledger().counts().notes, 1u);
  EXPECT_EQ(p.ledger().counts().hits, 1u);
  // Velocity 0 is a note-off, on any channel.
  p.on_message(0x93, 64, 0, 1.5, step);
  EXPECT_EQ(step.note_count, 0);
  EXPECT_EQ(count_kind(step.events, SoundKind::kDamp), 1);
  // A second note-off of the same key does nothing.
  p.on_message(0x80, 64, 0, 1.6, step);
  EXPECT_EQ(step.events.count, 0);
}

TEST(LivePerformer, KeysOutOfRangeAreTransposedOnlyWhenAsked) {
  const Fretboard board;
  LivePerformer moved(board, {}, {}, true, false), kept(board, {}, {}, false, false);
  LivePerformer::Step step;
  moved.on_message(0x90, board.lowest_pitch() - 12, 90, 0.0, step);
  EXPECT_EQ(step.notes[0].pitch, board.lowest_pitch());
  EXPECT_EQ(step.notes[0].status, NoteStatus::kHit);
  EXPECT_EQ(moved.transposed(), 1u);
  kept.on_message(0x90, board.lowest_pitch() - 12, 90, 0.0, step);
  EXPECT_EQ(step.notes[0].status, NoteStatus::kMissed);
  EXPECT_EQ(count_kind(step.events, SoundKind::kPluck), 0);
  EXPECT_EQ(kept.transposed(), 0u);
}

TEST(LivePerformer, ThePedalHoldsReleasedNotesAndAllNotesOffDampsEveryString) {
  const Fretboard board;
  LivePerformer p(board, {}, {}, true, false);
  LivePerformer::Step step;
  p.on_message(0xB0, 64, 127, 0.0, step);  // pedal down
  p.on_message(0x90, 64, 90, 0.1, step);
  p.on_message(0x90, 59, 90, 0.1, step);
  p.on_message(0x80, 64, 0, 0.5, step);
  EXPECT_EQ(count_kind(step.events, SoundKind::kDamp), 0);  // held by the pedal
  p.on_message(0xB0, 64, 0, 0.8, step);  // pedal up: the released note stops
  EXPECT_EQ(count_kind(step.events, SoundKind::kDamp), 1);
  p.on_message(0xB0, 123, 0, 1.0, step);  // all notes off: the one still held
  EXPECT_EQ(count_kind(step.events, SoundKind::kDamp), 1);
  // Its key is free again: its note-off does nothing.
  p.on_message(0x80, 59, 0, 1.1, step);
  EXPECT_EQ(step.events.count, 0);
}

TEST(LivePerformer, TheLedgerWritesAskedAgainstSoundedAsThePerformReport) {
  const Fretboard board;
  LivePerformer p(board, {}, {}, true, true);
  LivePerformer::Step step;
  p.on_message(0x90, 64, 90, 0.0, step);
  for (int i = 0; i < step.events.count; ++i) p.ledger().sounded(step.events.items[static_cast<std::size_t>(i)]);
  p.on_message(0x80, 64, 0, 0.4, step);
  const auto path = std::filesystem::temp_directory_path() / "gtr_live_performer_report.json";
  p.ledger().write(path.string(), 1.0);
  std::ifstream in(path);
  const auto j = nlohmann::json::parse(std::string(std::istreambuf_iterator<char>(in), {}));
  std::filesystem::remove(path);
  EXPECT_EQ(j["fingering"], "live");
  ASSERT_EQ(j["notes"].size(), 1u);
  EXPECT_EQ(j["notes"][0]["pitch"], 64);
  EXPECT_EQ(j["notes"][0]["status"], "hit");
  EXPECT_FALSE(j["notes"][0]["sounded_onset_s"].is_null());
  EXPECT_EQ(j["summary"]["hit"], 1);
}

}  // namespace
}  // namespace gtr::perform
