// The Score: what every input reader (midi/, tabs/) hands to the rest of the pipeline.
// Plain data; times in seconds, pitch as MIDI note numbers.
#pragma once

#include <string>
#include <vector>

namespace gtr {

struct Note {
  double onset_s = 0.0;     // from the start of the piece
  double duration_s = 0.0;  // >= 0
  int pitch = 60;           // MIDI note number (60 = C4)
  int velocity = 80;        // 1..127
  int channel = 0;          // 0..15 (MIDI channel 1 is 0, drums are 9)
  int track = 0;            // index of the track chunk (MIDI) or system (tab) it came from
  // Fingering stated by the source (a tab); -1 where the source says nothing.
  int string = -1;  // 1 (high E) .. 6 (low E)
  int fret = -1;    // 0 = open
  int finger = -1;  // 0 = open string, 1 index .. 4 little
};

struct TempoChange {
  double time_s = 0.0;
  double bpm = 120.0;
};

// The metre at the start of the piece; later changes are not kept. 0/0 = unknown.
struct TimeSignature {
  int beats = 0;      // numerator: beats per bar
  int beat_type = 0;  // denominator: 4 = quarter notes, 8 = eighths
  bool known() const { return beats > 0 && beat_type > 0; }
};

// One voice of a multi-part file as the reader found it: a MIDI track and channel that hold notes.
struct Part {
  int track = 0;     // track chunk, 0-based
  int channel = 0;   // 0..15 (drums are 9)
  int program = -1;  // GM program 0..127 in force at its first note; -1 = the file sets none
  std::string name;  // the track's name (meta 0x03), UTF-8; may be empty
  int notes = 0;     // in the file, whether played or not
  int lowest = 0;    // pitch range, MIDI numbers
  int highest = 0;
  bool played = false;  // its notes are in Score::notes
};

// Which parts a reader kept, and why.
enum class PartSelection {
  kAll,          // every part (a file with one part, or none on a guitar program)
  kGuitarParts,  // only the parts on GM guitar programs 24..31 (the default when a file has some)
  kChosen,       // the ones asked for (--part, --track, --channel)
};

struct Score {
  std::string title;                  // e.g. the file name or the piece's name
  std::vector<Note> notes;            // sorted by onset, then pitch from high to low
  std::vector<TempoChange> tempo;     // tempo map, for display and MusicXML; empty = unknown
  TimeSignature time_signature;       // MusicXML's first <time>, a tab's "Time: 3/4", MIDI's first meta 0x58
  double length_s = 0.0;              // end of the last note or of the last track, whichever is later
  std::vector<std::string> warnings;  // things the reader tolerated, one line each
  std::vector<Part> parts;            // MIDI: every part of the file, in track then channel order
  PartSelection part_selection = PartSelection::kAll;
};

// Sorts notes by onset, then pitch from high to low (the order of the CSV contract).
void sort_notes(Score& score);

// Keeps `length_s` at least the end of the last note.
void update_length(Score& score);

// Multiplies every time by 1/factor (factor 2 = twice as fast).
void scale_tempo(Score& score, double factor);

}  // namespace gtr
