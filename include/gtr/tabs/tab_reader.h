// ASCII tablature reader: the tabs people write (ClassTab and the like) into a Score whose notes
// carry the tab's string, fret and (where the legend says the left-hand fingering is below the
// tab) finger. Plain functions over text; any thread.
//
// What is read
//  - A system is six consecutive string lines, string 1 (high e) on top: labelled (e B G D A E in
//    any case, German H, or the letters of another tuning, with |, ||, :, - or nothing after the
//    label, text such as "Moderato" before it) or unlabelled lines of dashes, frets and bar lines.
//    Longer runs of such lines are cut into the best lined-up systems of six; everything else
//    (headers, lyrics, chord names, prose, measure-number and rhythm lines) is skipped, and so are
//    rows of chord diagrams (six lines of short boxes side by side: "|-3-| |-2-| |-0-|").
//  - A number is a fret (0-24). Runs of 3+ digits are tremolo or cramped notes: "000" is three
//    notes, "101010" three 10s, "108" 10 then 8 in a piece that uses two-digit frets and 1,0,8
//    otherwise. Marks around frets (h p / \ s ~ = * ( ) b r v) are skipped; natural harmonics
//    <12>, dead notes x, repeat counts x2 and bend targets (the 9 of 7b9) are not notes.
//  - Notes whose characters overlap in a column sound together (one event).
//  - Tuning: a header line "Tuning: D A D G B E", "DADGBE", "drop D", "6=D" / "(6) = D", or the
//    labels of the systems when they are note letters other than E B G D A E. A capo line
//    ("capo 2", "capo on II") raises the pitches; frets stay counted from the capo.
//  - Time signature: a header line "Time: 3/4" (or "time signature 6/8") sets Score::time_signature.
//  - Fingers: only when a legend line says "left hand fingering ... below", rows of single digits
//    under a system (a line or two of dynamics may stand between); under a chord one row per
//    fretted note, top row = highest string.
//
// Timing rule, in this order of precedence
//  1. `durations_beats` (the original design's separate list: one length per note event, in
//     beats, in order): onsets are the running sum, each note lasts its event's length.
//  2. A rhythm line above every system (ClassTab letters W H Q E S T, '.' dotted, at the column
//     of the event they time): the same, with the letters' lengths (Q = 1 beat).
//  3. The column spacing, the rule ClassTab's truth CSVs use: from one event to the next the onset
//     grows by 0.06 s per character column of distance (bar lines count), clamped to 0.10-0.60 s;
//     0.25 s from the last event of a system to the first of the next; a note lasts until the next
//     event on its string or the next onset of its pitch, at most 1.0 s and at least 0.08 s.
//  Beats are converted at `bpm` (a quarter note = one beat).
// Where one event holds the same pitch on two strings, only the higher string's note is kept.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"

namespace gtr::tabs {

struct TabReadOptions {
  std::optional<Tuning> tuning;         // overrides whatever the tab declares
  std::vector<double> durations_beats;  // one length per note event, in beats; empty = none
  bool use_rhythm_line = true;          // rule 2 above
  bool read_fingers = true;             // honour a "left hand fingering below" legend
  double bpm = 120.0;                   // beats (quarter notes) per minute for rules 1 and 2
  // Rule 3 (seconds).
  double seconds_per_column = 0.06;
  double min_step_s = 0.10;
  double max_step_s = 0.60;
  double system_gap_s = 0.25;
  double max_note_s = 1.0;
  double min_note_s = 0.08;
};

// What the reader found besides the notes (for tools and tests).
struct TabInfo {
  Tuning tuning;                         // the tuning the pitches were computed with
  int capo = 0;                          // fret of a declared capo
  int systems = 0;                       // six-line systems read
  int events = 0;                        // note events (columns holding notes)
  bool fingers_below = false;            // the legend announced a left-hand finger row
  std::string timing;                    // "durations", "rhythm line" or "spacing"
  int beats_per_bar = 0, beat_type = 0;  // a "time: 3/4" header, 0 = unknown
};

// Throws InputError naming `source` and a line when the text holds no readable six-line system,
// holds binary data, or `durations_beats` does not give one length per event.
Score read_ascii_tab(std::string_view text, const std::string& source, const TabReadOptions& options = {},
                     TabInfo* info = nullptr);
Score read_ascii_tab_file(const std::string& path, const TabReadOptions& options = {}, TabInfo* info = nullptr);

// A --durations file: numbers in beats ("0.5", "1/3", "1.5"), separated by white space or commas,
// '#' starts a comment. Throws InputError naming the line of a bad entry.
std::vector<double> parse_durations(std::string_view text, const std::string& source);
std::vector<double> read_durations_file(const std::string& path);

}  // namespace gtr::tabs
