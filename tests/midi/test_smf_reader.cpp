// Byte-level tests of the SMF reader: one rule of the format (or one defect of real files) each.
// Unless a test says otherwise: 96 ticks per quarter at the default 120 bpm, so 96 ticks = 0.5 s
// and 192 ticks (VLQ 81 40) = 1 s.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "band_midi.h"
#include "gtr/core/error.h"
#include "gtr/midi/smf_reader.h"
#include "smf_bytes.h"

namespace gtr::midi {
namespace {

using test::Bytes;
using test::concat;
using test::mthd;
using test::mtrk;
using test::with_eot;

constexpr double kEps = 1e-9;

Score read(const Bytes& b, const ReadOptions& o = {}) { return read_smf(b, "test.mid", o); }

bool has_warning(const Score& s, const std::string& part) {
  for (const auto& w : s.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

std::string error_of(const Bytes& b, const std::string& source = "bad.mid") {
  try {
    read_smf(b, source);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SmfReader, Format0SingleNote) {
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0x90, 60, 100, 0x60, 0x80, 60, 64}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_NEAR(s.notes[0].onset_s, 0.0, kEps);
  EXPECT_NEAR(s.notes[0].duration_s, 0.5, kEps);
  EXPECT_EQ(s.notes[0].pitch, 60);
  EXPECT_EQ(s.notes[0].velocity, 100);
  EXPECT_EQ(s.notes[0].channel, 0);
  EXPECT_EQ(s.notes[0].track, 0);
  EXPECT_EQ(s.title, "test");  // file name stem when no track name
  ASSERT_EQ(s.tempo.size(), 1u);
  EXPECT_NEAR(s.tempo[0].bpm, 120.0, kEps);
  EXPECT_NEAR(s.length_s, 0.5, kEps);
  EXPECT_TRUE(s.warnings.empty());
}

TEST(SmfReader, NoteOnVelocityZeroIsNoteOff) {
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0x91, 64, 90, 0x81, 0x40, 0x91, 64, 0}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_EQ(s.notes[0].channel, 1);
  EXPECT_NEAR(s.notes[0].duration_s, 1.0, kEps);
}

TEST(SmfReader, RunningStatus) {
  // One 0x90 status, then note pairs in running status.
  const Bytes f =
      concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 60, 0, 0x00, 62, 80, 0x60, 62, 0}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 2u);
  EXPECT_NEAR(s.notes[1].onset_s, 0.5, kEps);
  EXPECT_EQ(s.notes[1].pitch, 62);
}

TEST(SmfReader, RunningStatusKeptAcrossMetaEvent) {
  // A Text meta event between two notes; the second note goes on in running status.
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 60, 0,   //
                                                         0x00, 0xFF, 0x01, 0x02, 'h', 'i',  //
                                                         0x00, 62, 80, 0x60, 62, 0}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 2u);
  EXPECT_EQ(s.notes[1].pitch, 62);
  EXPECT_TRUE(has_warning(s, "running status after a meta"));
}

TEST(SmfReader, RunningStatusKeptAcrossSysexAndEscape) {
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0x90, 60,   80,   0x60, 60,   0,           //
                                                         0x00, 0xF0, 0x05, 0x7E, 0x7F, 0x06, 0x01, 0xF7,  //
                                                         0x00, 62,   80,   0x60, 62,   0,                 //
                                                         0x00, 0xF7, 0x02, 0xF8, 0xFA,                    //
                                                         0x00, 64,   80,   0x60, 64,   0}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 3u);
  EXPECT_EQ(s.notes[2].pitch, 64);
}

TEST(SmfReader, SysexAndEscapeDataAreNotEvents) {
  // Sysex data that looks like note-ons must be skipped by its length, F0 and F7 alike.
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0xF0, 0x04, 0x90, 0x40, 0x7F, 0xF7,  //
                                                         0x00, 0xF7, 0x03, 0x90, 0x41, 0x7F,        //
                                                         0x00, 0x90, 60,   80,   0x60, 0x80, 60,   0}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_EQ(s.notes[0].pitch, 60);
}

TEST(SmfReader, SysexSplitIntoPacketsWithF7Continuation) {
  // F0 without its closing F7, then the rest in an F7 packet 48 ticks later.
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0xF0, 0x03, 0x43, 0x12, 0x00,  //
                                                         0x30, 0xF7, 0x02, 0x07, 0xF7,        //
                                                         0x30, 0x90, 60, 80, 0x60, 0x80, 60, 0}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_NEAR(s.notes[0].onset_s, 0.5, kEps);  // the deltas of both packets count
  EXPECT_TRUE(s.warnings.empty());
}

TEST(SmfReader, ProgramChangeAndChannelPressureTakeOneDataByte) {
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0xC0, 24, 0x00, 0xD0, 50, 0x00, 0xE0, 0x00, 0x40, 0x00,
                                                         0x90, 60, 80, 0x60, 0x80, 60, 0}))});
  ASSERT_EQ(read(f).notes.size(), 1u);
}

TEST(SmfReader, TempoChangeMidTrack) {
  // 120 bpm, then 60 bpm (1,000,000 us/quarter) from tick 96: a note at tick 192 starts at 0.5 + 1.0 s.
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x60, 0xFF, 0x51, 0x03, 0x0F, 0x42, 0x40,  //
                                                         0x60, 0x90, 60, 80, 0x60, 0x80, 60, 0}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_NEAR(s.notes[0].onset_s, 1.5, kEps);
  EXPECT_NEAR(s.notes[0].duration_s, 1.0, kEps);
  ASSERT_EQ(s.tempo.size(), 2u);
  EXPECT_NEAR(s.tempo[1].time_s, 0.5, kEps);
  EXPECT_NEAR(s.tempo[1].bpm, 60.0, kEps);
}

TEST(SmfReader, SeveralTempoEventsAtOneTickLastWins) {
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0xFF, 0x51, 0x03, 0x0F, 0x42, 0x40,  // 60 bpm
                                                         0x00, 0xFF, 0x51, 0x03, 0x03, 0xD0, 0x90,  // 240 bpm
                                                         0x00, 0x90, 60,   80,   0x60, 0x80, 60,   0}))});
  const Score s = read(f);
  EXPECT_NEAR(s.notes.at(0).duration_s, 0.25, kEps);
  ASSERT_EQ(s.tempo.size(), 1u);
  EXPECT_NEAR(s.tempo[0].bpm, 240.0, 1e-6);
}

TEST(SmfReader, Format1TempoFromAnyTrackAppliesToAll) {
  // Track 0 holds notes; track 1 (not the first!) sets 60 bpm at tick 96.
  const Bytes f = concat({mthd(1, 2, 96),                                              //
                          mtrk(with_eot({0x00, 0x90, 60, 80, 0x81, 0x40, 0x80, 60, 0,  //
                                         0x00, 0x90, 62, 80, 0x60, 0x80, 62, 0})),     //
                          mtrk(with_eot({0x60, 0xFF, 0x51, 0x03, 0x0F, 0x42, 0x40}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 2u);
  EXPECT_NEAR(s.notes[0].duration_s, 0.5 + 1.0, kEps);  // 96 ticks at 120, 96 at 60
  EXPECT_NEAR(s.notes[1].onset_s, 1.5, kEps);
  EXPECT_NEAR(s.notes[1].duration_s, 1.0, kEps);
}

TEST(SmfReader, Format1TracksMergedByTime) {
  const Bytes f = concat({mthd(1, 2, 96), mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0})),
                          mtrk(with_eot({0x00, 0x91, 67, 80, 0x60, 0x81, 67, 0}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 2u);
  // Same onset: sorted by pitch from high to low.
  EXPECT_EQ(s.notes[0].pitch, 67);
  EXPECT_EQ(s.notes[0].track, 1);
  EXPECT_EQ(s.notes[1].track, 0);
  EXPECT_NEAR(s.notes[0].onset_s, s.notes[1].onset_s, kEps);
}

TEST(SmfReader, Format2SequencesPlayOneAfterAnother) {
  // Track 0: note 0..96, End of Track at 192 (1 s). Track 1 starts at 1 s.
  const Bytes f = concat({mthd(2, 2, 96), mtrk({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0, 0x60, 0xFF, 0x2F, 0x00}),
                          mtrk(with_eot({0x00, 0x90, 62, 80, 0x60, 0x80, 62, 0}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 2u);
  EXPECT_NEAR(s.notes[0].onset_s, 0.0, kEps);
  EXPECT_NEAR(s.notes[1].onset_s, 1.0, kEps);
  EXPECT_EQ(s.notes[1].track, 1);
  EXPECT_NEAR(s.length_s, 1.5, kEps);

  // A selected sequence plays alone, from 0.
  ReadOptions o;
  o.track = 1;
  const Score one = read(f, o);
  ASSERT_EQ(one.notes.size(), 1u);
  EXPECT_NEAR(one.notes[0].onset_s, 0.0, kEps);
  EXPECT_NEAR(one.length_s, 0.5, kEps);
}

TEST(SmfReader, Format2TempoIsPerSequenceAndCarriesOn) {
  // Sequence 0 sets 60 bpm; sequence 1 has no tempo of its own and goes on at 60 bpm; its own
  // tempo events do not reach back into sequence 0.
  const Bytes f =
      concat({mthd(2, 2, 96),
              mtrk(with_eot({0x00, 0xFF, 0x51, 0x03, 0x0F, 0x42, 0x40, 0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0})),
              mtrk(with_eot({0x00, 0x90, 62, 80, 0x60, 0x80, 62, 0, 0x00, 0xFF, 0x51, 0x03, 0x03, 0xD0, 0x90}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 2u);
  EXPECT_NEAR(s.notes[0].duration_s, 1.0, kEps);
  EXPECT_NEAR(s.notes[1].onset_s, 1.0, kEps);
  EXPECT_NEAR(s.notes[1].duration_s, 1.0, kEps);
}

TEST(SmfReader, SmpteTimeDivision) {
  // Division E7 28: -25 frames/s x 40 ticks/frame = 1000 ticks/s. Set Tempo does not change it.
  const Bytes f = concat({mthd(0, 1, 0xE728), mtrk(with_eot({0x00, 0xFF, 0x51, 0x03, 0x0F, 0x42, 0x40,  //
                                                             0x83, 0x74, 0x90, 60, 80,                  // 500 ticks
                                                             0x87, 0x68, 0x80, 60, 0}))});              // +1000
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_NEAR(s.notes[0].onset_s, 0.5, kEps);
  EXPECT_NEAR(s.notes[0].duration_s, 1.0, kEps);
}

TEST(SmfReader, SmpteTempoListStillFilled) {
  const Bytes f = concat({mthd(0, 1, 0xE728), mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0}))});
  const Score s = read(f);
  ASSERT_EQ(s.tempo.size(), 1u);
  EXPECT_NEAR(s.tempo[0].bpm, 120.0, kEps);
}

TEST(SmfReader, SmpteDropFrameIs2997FramesPerSecond) {
  // E3 01: -29 (30 drop-frame = 29.97 frames/s), 1 tick per frame.
  const Bytes f = concat({mthd(0, 1, 0xE301), mtrk(with_eot({0x00, 0x90, 60, 80, 0x81, 0x6B, 0x80, 60, 0}))});  // 235
  const Score s = read(f);
  EXPECT_NEAR(s.notes.at(0).duration_s, 235 / 29.97, 1e-9);
}

TEST(SmfReader, BadSmpteDivisionRejected) {
  const std::string e = error_of(concat({mthd(0, 1, 0xEC10), mtrk(with_eot({}))}));  // -20 frames/s
  EXPECT_NE(e.find("bad.mid: byte 12"), std::string::npos) << e;
  EXPECT_NE(error_of(concat({mthd(0, 1, 0xE700), mtrk(with_eot({}))})), "");  // 0 ticks per frame
}

TEST(SmfReader, OverlappingNotesOfOnePitchPairFifo) {
  // on@0, on@48, off@96, off@192: the first off ends the oldest note.
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0x90, 60, 100, 0x30, 0x90, 60, 50,  //
                                                         0x30, 0x80, 60, 0, 0x60, 0x80, 60, 0}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 2u);
  EXPECT_NEAR(s.notes[0].onset_s, 0.0, kEps);
  EXPECT_NEAR(s.notes[0].duration_s, 0.5, kEps);
  EXPECT_EQ(s.notes[0].velocity, 100);
  EXPECT_NEAR(s.notes[1].onset_s, 0.25, kEps);
  EXPECT_NEAR(s.notes[1].duration_s, 0.75, kEps);
  EXPECT_EQ(s.notes[1].velocity, 50);
}

TEST(SmfReader, SamePitchOnOtherChannelIsAnotherNote) {
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0x90, 60, 80, 0x00, 0x91, 60, 80,  //
                                                         0x60, 0x81, 60, 0, 0x60, 0x80, 60, 0}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 2u);
  for (const Note& n : s.notes) EXPECT_NEAR(n.duration_s, n.channel == 1 ? 0.5 : 1.0, kEps);
}

TEST(SmfReader, NotesOpenAtEndOfTrackEndThere) {
  const Bytes f =
      concat({mthd(0, 1, 96), mtrk({0x00, 0x90, 60, 80, 0x30, 0x90, 64, 80, 0x81, 0x10, 0xFF, 0x2F, 0x00})});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 2u);
  for (const Note& n : s.notes) EXPECT_NEAR(n.onset_s + n.duration_s, 1.0, kEps);
  EXPECT_TRUE(has_warning(s, "still on"));
}

TEST(SmfReader, StrayNoteOffIgnored) {
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0x80, 61, 0, 0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0}))});
  const Score s = read(f);
  EXPECT_EQ(s.notes.size(), 1u);
  EXPECT_TRUE(has_warning(s, "note-off without"));
}

TEST(SmfReader, MissingEndOfTrack) {
  // Two tracks, the first without End of Track: the second must still be found.
  const Bytes f = concat({mthd(1, 2, 96), mtrk({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0}),
                          mtrk(with_eot({0x00, 0x90, 62, 80, 0x60, 0x80, 62, 0}))});
  const Score s = read(f);
  EXPECT_EQ(s.notes.size(), 2u);
  EXPECT_TRUE(has_warning(s, "no End of Track"));
}

TEST(SmfReader, UnknownChunksSkipped) {
  const Bytes f = concat({mthd(0, 1, 96), test::chunk("Junk", {0x90, 60, 80, 0x00, 0xFF}),
                          mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0})), test::chunk("XYZW", {1, 2, 3})});
  const Score s = read(f);
  EXPECT_EQ(s.notes.size(), 1u);
  EXPECT_TRUE(s.warnings.empty());  // the spec says to skip them quietly
  const Bytes g = concat({mthd(0, 1, 96), test::chunk("\x01\x02\x03\x04", {9, 9}),
                          mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0}))});
  const Score t = read(g);
  EXPECT_EQ(t.notes.size(), 1u);
  EXPECT_TRUE(has_warning(t, "not a chunk name"));
}

TEST(SmfReader, ChunkLengthPastEndReadAsFarAsDataGoes) {
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0}), 100000)});
  const Score s = read(f);
  EXPECT_EQ(s.notes.size(), 1u);
  EXPECT_TRUE(has_warning(s, "runs past the end of the file"));
}

TEST(SmfReader, HugeChunkLengthDoesNotAllocate) {
  // 0xFFFFFFFF declared: must be clamped to the buffer, not trusted.
  const Bytes f = concat({mthd(0, 1, 96), mtrk({0x00, 0x90, 60, 80}, 0xFFFFFFFFLL)});
  const Score s = read(f);
  EXPECT_EQ(s.notes.size(), 1u);
}

TEST(SmfReader, StrayBytesAfterLastChunk) {
  Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0}))});
  f.push_back(0x00);
  const Score s = read(f);
  EXPECT_EQ(s.notes.size(), 1u);
  EXPECT_TRUE(has_warning(s, "stray"));
}

TEST(SmfReader, IllegalSystemMessagesSkippedByTheirLength) {
  // F1 xx, F2 xx xx, F3 xx, F6, F8, FE in a track; running status goes on after them.
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0x90, 60,   80,   0x60, 60,   0,  //
                                                         0x00, 0xF1, 0x7F, 0x00, 0xF2, 0x7F, 0x7F, 0x00, 0xF3, 0x05,
                                                         0x00, 0xF6, 0x00, 0xF8, 0x00, 0xFE, 0x00, 0xF4, 0x00, 0xFD,  //
                                                         0x00, 62,   80,   0x60, 62,   0}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 2u);
  EXPECT_NEAR(s.notes[1].onset_s, 0.5, kEps);
  EXPECT_TRUE(has_warning(s, "0xF2 is not allowed"));
  EXPECT_TRUE(has_warning(s, "0xFE is not allowed"));
}

TEST(SmfReader, Format0DeclaringSeveralTracksReadsAll) {
  const Bytes f = concat({mthd(0, 2, 96), mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0})),
                          mtrk(with_eot({0x00, 0x91, 61, 80, 0x60, 0x81, 61, 0}))});
  const Score s = read(f);
  ASSERT_EQ(s.notes.size(), 2u);
  EXPECT_NEAR(s.notes[0].onset_s, s.notes[1].onset_s, kEps);
}

TEST(SmfReader, MoreTrackChunksThanDeclaredAllRead) {
  const Bytes f = concat({mthd(1, 1, 96), mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0})),
                          mtrk(with_eot({0x00, 0x91, 61, 80, 0x60, 0x81, 61, 0}))});
  const Score s = read(f);
  EXPECT_EQ(s.notes.size(), 2u);
  EXPECT_TRUE(has_warning(s, "declares 1"));
}

TEST(SmfReader, SmpteOffsetNotAppliedButWarned) {
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0xFF, 0x54, 0x05, 0x61, 0x01, 0x00, 0x00, 0x00,  //
                                                         0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0}))});
  const Score s = read(f);
  EXPECT_NEAR(s.notes.at(0).onset_s, 0.0, kEps);
  EXPECT_TRUE(has_warning(s, "SMPTE Offset"));
}

Bytes drums_and_guitar() {
  return concat({mthd(1, 2, 96), mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0})),
                 mtrk(with_eot({0x00, 0x99, 36, 80, 0x60, 0x89, 36, 0, 0x00, 0x92, 50, 80, 0x60, 0x82, 50, 0}))});
}

TEST(SmfReader, DrumsLeftOutUnlessAsked) {
  const Score s = read(drums_and_guitar());
  ASSERT_EQ(s.notes.size(), 2u);
  for (const Note& n : s.notes) EXPECT_NE(n.channel, 9);
  EXPECT_TRUE(has_warning(s, "channel 10"));

  ReadOptions o;
  o.include_drums = true;
  EXPECT_EQ(read(drums_and_guitar(), o).notes.size(), 3u);
}

TEST(SmfReader, ChannelSelectionCountsFromOne) {
  ReadOptions o;
  o.channel = 10;  // selecting the drum channel keeps it
  Score s = read(drums_and_guitar(), o);
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_EQ(s.notes[0].pitch, 36);
  EXPECT_EQ(s.notes[0].channel, 9);
  o.channel = 3;
  s = read(drums_and_guitar(), o);
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_EQ(s.notes[0].pitch, 50);
}

TEST(SmfReader, TrackSelectionIsZeroBasedChunkIndex) {
  ReadOptions o;
  o.track = 1;
  o.include_drums = true;
  const Score s = read(drums_and_guitar(), o);
  ASSERT_EQ(s.notes.size(), 2u);
  for (const Note& n : s.notes) EXPECT_EQ(n.track, 1);
}

TEST(SmfReader, TrackSelectionKeepsTempoOfOtherTracks) {
  const Bytes f = concat({mthd(1, 2, 96), mtrk(with_eot({0x00, 0xFF, 0x51, 0x03, 0x0F, 0x42, 0x40})),
                          mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0}))});
  ReadOptions o;
  o.track = 1;
  EXPECT_NEAR(read(f, o).notes.at(0).duration_s, 1.0, kEps);
}

TEST(SmfReader, TrackSelectionLengthIsThatTracksEnd) {
  const Bytes f = concat({mthd(1, 2, 96), mtrk({0x83, 0x00, 0xFF, 0x2F, 0x00}),  // ends at 2 s
                          mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0}))});
  ReadOptions o;
  o.track = 1;
  EXPECT_NEAR(read(f, o).length_s, 0.5, kEps);
  EXPECT_NEAR(read(f).length_s, 2.0, kEps);
}

TEST(SmfReader, BadOptionsRejected) {
  const Bytes f = drums_and_guitar();
  for (int c : {0, 17, -1}) {
    ReadOptions o;
    o.channel = c;
    EXPECT_THROW(read(f, o), InputError) << c;
  }
  for (int t : {-1, 2, 1000}) {
    ReadOptions o;
    o.track = t;
    EXPECT_THROW(read(f, o), InputError) << t;
  }
}

TEST(SmfReader, TitleFromFirstTrackName) {
  const Bytes f = concat({mthd(1, 2, 96), mtrk(with_eot({0x00, 0xFF, 0x03, 0x06, 'R', 'o', 'm', 'a', 'n', 0x00})),
                          mtrk(with_eot({0x00, 0xFF, 0x03, 0x03, 'G', 't', 'r'}))});
  EXPECT_EQ(read_smf(f, "dir/piece.mid").title, "Roman");  // trailing NUL trimmed
  const Bytes unnamed = concat({mthd(0, 1, 96), mtrk(with_eot({}))});
  EXPECT_EQ(read_smf(unnamed, "dir/piece.mid").title, "piece");
}

// Meta text is decoded once, here: the SMF leaves its encoding open (issue 21).
TEST(SmfReader, Latin1TrackNameBecomesAUtf8Title) {
  const Bytes f =
      concat({mthd(0, 1, 96),
              mtrk(with_eot({0x00, 0xFF, 0x03, 0x0C, 'N', 'u', 'e', 'v', 'o', ' ', 'M', 0xE9, 't', 'o', 'd', 'o'}))});
  EXPECT_EQ(read(f).title, "Nuevo M\xC3\xA9todo");
}

TEST(SmfReader, ShiftJisTrackNameBecomesAUtf8Title) {
  // "ギター" in Shift-JIS, with a trailing CR as some sequencers write it.
  const Bytes f =
      concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0xFF, 0x03, 0x07, 0x83, 0x4D, 0x83, 0x5E, 0x81, 0x5B, '\r'}))});
  EXPECT_EQ(read(f).title, "\xE3\x82\xAE\xE3\x82\xBF\xE3\x83\xBC");
}

TEST(SmfReader, PartsListTrackChannelProgramNameCountAndRange) {
  const Score s = read(test::band_midi());
  ASSERT_EQ(s.parts.size(), 4u);
  EXPECT_EQ(s.parts[0].name, "Piano");
  EXPECT_EQ(s.parts[0].program, 0);
  EXPECT_EQ(s.parts[1].program, 33);
  EXPECT_EQ(s.parts[1].lowest, 33);
  EXPECT_EQ(s.parts[1].highest, 40);
  EXPECT_EQ(s.parts[2].track, 3);
  EXPECT_EQ(s.parts[2].channel, 2);
  EXPECT_EQ(s.parts[2].program, 27);
  EXPECT_EQ(s.parts[2].notes, 3);
  EXPECT_EQ(s.parts[3].channel, 9);
  EXPECT_EQ(s.parts[3].program, -1);
  EXPECT_FALSE(s.parts[3].played);  // drums
  EXPECT_EQ(s.part_selection, PartSelection::kAll);
  EXPECT_EQ(s.notes.size(), 8u);  // piano, bass and guitar: the library reads every part by default
  EXPECT_EQ(gm_program_name(27), "Electric Guitar (clean)");
  EXPECT_EQ(gm_program_name(-1), "(no program)");
}

TEST(SmfReader, GuitarPartsOnlyWhenAsked) {
  ReadOptions o;
  o.guitar_parts = true;
  const Score s = read(test::band_midi(), o);
  EXPECT_EQ(s.part_selection, PartSelection::kGuitarParts);
  ASSERT_EQ(s.notes.size(), 3u);
  for (const Note& n : s.notes) EXPECT_EQ(n.channel, 2);
  EXPECT_TRUE(s.parts[2].played);
  EXPECT_FALSE(s.parts[0].played);
  EXPECT_FALSE(has_warning(s, "drums")) << "the guitar part was chosen; the drums are not news";
  // An explicit track or channel overrides the default.
  o.channel = 1;
  EXPECT_EQ(read(test::band_midi(), o).notes.size(), 3u);  // the piano's chord
}

TEST(SmfReader, PartsChosenByNumberOrName) {
  ReadOptions o;
  o.guitar_parts = true;
  o.parts = {"piano", "2"};  // by track name, and the bass by its number
  const Score s = read(test::band_midi(), o);
  EXPECT_EQ(s.part_selection, PartSelection::kChosen);
  EXPECT_EQ(s.notes.size(), 5u);
  o.parts = {"electric bass"};  // the GM program name
  EXPECT_EQ(read(test::band_midi(), o).notes.size(), 2u);
  o.parts = {"kit"};  // drums, when asked for by name
  EXPECT_EQ(read(test::band_midi(), o).notes.size(), 2u);
  o.parts = {"5"};
  EXPECT_THROW(read(test::band_midi(), o), InputError);
  o.parts = {"banjo"};
  try {
    read(test::band_midi(), o);
    ADD_FAILURE() << "no error for a part the file lacks";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("test.mid: no part named 'banjo' (the file has 4: 1 'Piano'"),
              std::string::npos)
        << e.what();
  }
}

TEST(SmfReader, ProgramFromAnotherTrackAndAfterTheFirstNote) {
  // Format 1: the conductor track sets channel 1 to program 24; track 2 sets channel 2 only after its
  // first note. Both count.
  const Bytes f =
      concat({mthd(1, 3, 96), mtrk(with_eot({0x00, 0xC0, 24})), mtrk(with_eot({0x00, 0x90, 60, 90, 0x60, 0x80, 60, 0})),
              mtrk(with_eot({0x00, 0x91, 50, 90, 0x10, 0xC1, 30, 0x50, 0x81, 50, 0}))});
  const Score s = read(f);
  ASSERT_EQ(s.parts.size(), 2u);
  EXPECT_EQ(s.parts[0].program, 24);
  EXPECT_EQ(s.parts[1].program, 30);
}

TEST(SmfReader, AGuitarPartByItsTrackNameAlone) {
  Part p;
  p.program = 0;
  p.name = "Acoustic Guitar";
  EXPECT_TRUE(is_guitar_part(p));
  p.name = "Bass Guitar";
  EXPECT_FALSE(is_guitar_part(p));
  p.name = "Piano";
  EXPECT_FALSE(is_guitar_part(p));
  p.program = 25;
  EXPECT_TRUE(is_guitar_part(p));
  p.channel = 9;
  EXPECT_FALSE(is_guitar_part(p));
}

TEST(SmfReader, LengthIsLaterOfLastNoteEndAndLastEndOfTrack) {
  // End of Track at 384 ticks (2 s) after a 0.5 s note.
  const Bytes f = concat({mthd(0, 1, 96), mtrk({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0, 0x82, 0x20, 0xFF, 0x2F, 0x00})});
  EXPECT_NEAR(read(f).length_s, 2.0, kEps);
  // Track 1 ends at 0.5 s, the note of track 2 ends at 1 s.
  const Bytes g = concat(
      {mthd(1, 2, 96), mtrk({0x60, 0xFF, 0x2F, 0x00}), mtrk(with_eot({0x00, 0x90, 60, 80, 0x81, 0x40, 0x80, 60, 0}))});
  EXPECT_NEAR(read(g).length_s, 1.0, kEps);
  // A drum track left out still counts for the length in format 1: the piece lasts as long.
  const Bytes h = concat({mthd(1, 1, 96), mtrk(with_eot({0x00, 0x99, 36, 80, 0x83, 0x00, 0x89, 36, 0}))});
  EXPECT_NEAR(read(h).length_s, 2.0, kEps);
}

TEST(SmfReader, HugeTickCountTimesSlowTempoStaysFinite) {
  // Slowest tempo (0xFFFFFF us/quarter), 1 tick per quarter, many maximal deltas (0x0FFFFFFF).
  Bytes body{0x00, 0xFF, 0x51, 0x03, 0xFF, 0xFF, 0xFF, 0x00, 0x90, 60, 80};
  for (int i = 0; i < 1000; ++i) test::append(body, {0xFF, 0xFF, 0xFF, 0x7F, 0xFF, 0x01, 0x00});  // delta + empty text
  test::append(body, {0x00, 0x80, 60, 0});
  const Score s = read(concat({mthd(0, 1, 1), mtrk(with_eot(body))}));
  ASSERT_EQ(s.notes.size(), 1u);
  const double expected = 1000.0 * 0x0FFFFFFF * (0xFFFFFF / 1e6);
  EXPECT_TRUE(std::isfinite(s.notes[0].duration_s));
  EXPECT_NEAR(s.notes[0].duration_s / expected, 1.0, 1e-12);
}

TEST(SmfReader, OverlongVlqEndsTrackWithWarning) {
  const Bytes f =
      concat({mthd(0, 1, 96), mtrk({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0, 0x81, 0x81, 0x81, 0x81, 0x01, 0x90})});
  const Score s = read(f);
  EXPECT_EQ(s.notes.size(), 1u);
  EXPECT_TRUE(has_warning(s, "longer than 4 bytes"));
}

TEST(SmfReader, DataByteWithoutStatusEndsTrack) {
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 60, 80}))});
  const Score s = read(f);
  EXPECT_TRUE(s.notes.empty());
  EXPECT_TRUE(has_warning(s, "without a status"));
}

TEST(SmfReader, RiffRmidWrapper) {
  const Bytes smf = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0}))});
  auto le = [](std::uint32_t v) {
    return Bytes{static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v >> 16),
                 static_cast<std::uint8_t>(v >> 24)};
  };
  const Bytes f = concat({{'R', 'I', 'F', 'F'},
                          le(static_cast<std::uint32_t>(smf.size() + 12)),
                          {'R', 'M', 'I', 'D'},
                          {'d', 'a', 't', 'a'},
                          le(static_cast<std::uint32_t>(smf.size())),
                          smf});
  EXPECT_EQ(read(f).notes.size(), 1u);
}

TEST(SmfReader, LongerHeaderExtraBytesSkipped) {
  Bytes f{'M', 'T', 'h', 'd', 0, 0, 0, 8, 0, 0, 0, 1, 0, 96, 0xAA, 0xBB};
  test::append(f, mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0})));
  EXPECT_EQ(read(f).notes.size(), 1u);
}

// ---- bad input: InputError naming the file and the byte offset ----

TEST(SmfReaderErrors, EmptyFile) {
  const std::string e = error_of({}, "empty.mid");
  EXPECT_NE(e.find("empty.mid: byte 0:"), std::string::npos) << e;
}

TEST(SmfReaderErrors, NotMThd) {
  const Bytes text{'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd', '!', '!', '!', '\n'};
  const std::string e = error_of(text, "text.mid");
  EXPECT_NE(e.find("text.mid: byte 0:"), std::string::npos) << e;
  EXPECT_NE(e.find("MThd"), std::string::npos) << e;
  EXPECT_NE(error_of({'M', 'T', 'h'}), "");
}

TEST(SmfReaderErrors, HeaderTooShort) {
  EXPECT_NE(error_of({'M', 'T', 'h', 'd', 0, 0}).find("header too short"), std::string::npos);
  EXPECT_NE(error_of({'M', 'T', 'h', 'd', 0, 0, 0, 6, 0, 0, 0}).find("header too short"), std::string::npos);
  const Bytes length4{'M', 'T', 'h', 'd', 0, 0, 0, 4, 0, 0, 0, 1, 0, 96};
  const std::string e = error_of(length4);
  EXPECT_NE(e.find("bad.mid: byte 4: header too short"), std::string::npos) << e;
}

TEST(SmfReaderErrors, NoTrackChunk) {
  const std::string e = error_of(mthd(0, 0, 96));
  EXPECT_NE(e.find("bad.mid: byte 14:"), std::string::npos) << e;
  EXPECT_NE(e.find("no MTrk"), std::string::npos) << e;
  EXPECT_NE(error_of(concat({mthd(1, 3, 96), test::chunk("Junk", {1, 2, 3})})), "");
}

TEST(SmfReaderErrors, ZeroDivision) {
  const std::string e = error_of(concat({mthd(0, 1, 0), mtrk(with_eot({}))}));
  EXPECT_NE(e.find("byte 12"), std::string::npos) << e;
}

TEST(SmfReaderFile, MissingFileAndDirectoryNameThePath) {
  const std::string missing = "/nonexistent/dir/nothing.mid";
  try {
    read_smf_file(missing);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string dir = std::filesystem::temp_directory_path().string();
  try {
    read_smf_file(dir);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir), std::string::npos) << e.what();
  }
}

TEST(SmfReaderFile, ReadsFileAndNamesItInErrors) {
  const auto dir = std::filesystem::temp_directory_path() / "gtr_test_midi_reader";
  std::filesystem::create_directories(dir);
  const auto good = dir / "good_piece.mid";
  const auto bad = dir / "bad_piece.mid";
  const Bytes f = concat({mthd(0, 1, 96), mtrk(with_eot({0x00, 0x90, 60, 80, 0x60, 0x80, 60, 0}))});
  std::ofstream(good, std::ios::binary)
      .write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size()));
  std::ofstream(bad, std::ios::binary) << "not midi at all";
  const Score s = read_smf_file(good.string());
  EXPECT_EQ(s.notes.size(), 1u);
  EXPECT_EQ(s.title, "good_piece");
  try {
    read_smf_file(bad.string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad.string() + ": byte 0"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gtr::midi
