// MusicXML (score-partwise 3.1) tablature out and notes in. Plain functions; any thread.
//
// Writer: one guitar part on a tablature staff (TAB clef, six lines, the tuning and capo in
// <staff-details>), each note with <technical><string/><fret/></technical> and the left-hand
// finger as <fingering>. Rhythm: onsets and lengths are quantised to a grid (a 16th note by
// default) at the score's tempo (its first tempo, or, when the score has none, the tempo at which
// the median step between note events is an eighth note), then written as one voice of chords;
// a note that would overlap the next event ends there, gaps become rests, values that cross a bar
// line or have no single (dotted) note value are split into tied notes.
//
// Reader (.musicxml / .xml, and compressed .mxl): every part's notes with pitch, onset and length in
// seconds (divisions, <backup>/<forward>, <chord/>, tempo from <sound tempo>), tied notes merged
// into one, grace and cue notes left out, string/fret/fingering from <technical> when present,
// and the first <time> as the score's time signature.
// Where one part holds a notation staff and a tablature staff with the same notes, each note is
// kept once (with the tablature's string and fret).
#pragma once

#include <ostream>
#include <string>
#include <string_view>

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"

namespace gtr::tabs {

struct MusicXmlWriteOptions {
  int beats_per_bar = 0;  // time signature; 0 = the score's (Score::time_signature), else 4/4
  int beat_type = 0;
  int grid_per_quarter = 4;  // quantisation grid: 4 = 16th notes, 2 = eighths, 8 = 32nds
  int capo = 0;
  std::string part_name = "Guitar";
};

// Notes without string/fret get none in <technical> (they still get a pitch). MuseScore 3.2.3
// (Debian 12's musescore3) opens the file, draws the tablature staff and re-exports the same
// pitches, rhythm, ties and fingering, but its MusicXML import does not apply <string>/<fret>
// (not even from its own exports) and lays each note out at its lowest fret.
void write_musicxml(std::ostream& out, const Score& score, const Tuning& tuning,
                    const MusicXmlWriteOptions& options = {});

// Throws InputError naming `source` and the line of the problem (bad XML, a note without a
// duration, a file that is not score-partwise).
Score read_musicxml(std::string_view text, const std::string& source);
// Compressed MusicXML: a zip whose META-INF/container.xml names the score (without a container,
// the archive's one .xml file). Errors name `source`, the entry and a byte offset or line.
Score read_mxl(std::string_view bytes, const std::string& source);
// .mxl when the file starts with a zip signature, else uncompressed MusicXML.
Score read_musicxml_file(const std::string& path);

}  // namespace gtr::tabs
