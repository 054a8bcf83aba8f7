#include "gtr/tabs/musicxml.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>

#include "gtr/core/error.h"
#include "gtr/core/text.h"
#include "xml_dom.h"
#include "zip_reader.h"

namespace gtr::tabs {

namespace {

std::string escape(const std::string& raw) {
  const std::string s = text::valid_utf8(raw);  // text the readers did not decode (callers' strings)
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else if (static_cast<unsigned char>(c) < 0x20 && c != '\t')
      continue;
    else
      o += c;
  }
  return o;
}

struct Spelling {
  char step;
  int alter;
  int octave;
};
Spelling spell(int pitch) {
  static const char steps[] = {'C', 'C', 'D', 'D', 'E', 'F', 'F', 'G', 'G', 'A', 'A', 'B'};
  static const int alters[] = {0, 1, 0, 1, 0, 0, 1, 0, 1, 0, 1, 0};
  int pc = ((pitch % 12) + 12) % 12;
  return {steps[pc], alters[pc], pitch / 12 - 1};
}

// Note values in divisions when a quarter has `q` divisions, longest first: (length, type, dots).
struct Value {
  int length;
  const char* type;
  int dots;
};
std::vector<Value> values(int q) {
  struct V {
    double quarters;
    const char* type;
    int dots;
  };
  static const V all[] = {{4, "whole", 0},   {3, "half", 1},      {2, "half", 0},     {1.5, "quarter", 1},
                          {1, "quarter", 0}, {0.75, "eighth", 1}, {0.5, "eighth", 0}, {0.375, "16th", 1},
                          {0.25, "16th", 0}, {0.1875, "32nd", 1}, {0.125, "32nd", 0}, {0.0625, "64th", 0}};
  std::vector<Value> out;
  for (const V& v : all) {
    double len = v.quarters * q;
    if (len >= 1 && std::abs(len - std::round(len)) < 1e-9)
      out.push_back({static_cast<int>(std::lround(len)), v.type, v.dots});
  }
  return out;
}

// A chord or rest of `length` divisions starting at `pos`, split at bar lines and into single
// (dotted) note values; each piece gets its tie flags.
struct Piece {
  int pos, length;
  const char* type;
  int dots;
};
std::vector<Piece> pieces(int pos, int length, int measure, const std::vector<Value>& vals) {
  std::vector<Piece> out;
  while (length > 0) {
    int room = measure - pos % measure;
    int want = std::min(length, room);
    const Value* v = &vals.back();
    for (const Value& c : vals)
      if (c.length <= want) {
        v = &c;
        break;
      }
    out.push_back({pos, v->length, v->type, v->dots});
    pos += v->length;
    length -= v->length;
  }
  return out;
}

double median_step_s(const Score& score) {
  std::vector<double> steps;
  for (std::size_t i = 1; i < score.notes.size(); ++i) {
    double d = score.notes[i].onset_s - score.notes[i - 1].onset_s;
    if (d > 1e-3) steps.push_back(d);
  }
  if (steps.empty()) return 0.5;
  std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
  return steps[steps.size() / 2];
}

}  // namespace

void write_musicxml(std::ostream& out, const Score& score, const Tuning& tuning, const MusicXmlWriteOptions& o) {
  const int q = std::clamp(o.grid_per_quarter, 1, 16);  // divisions per quarter = grid steps per quarter
  double bpm = score.tempo.empty() ? 0.0 : score.tempo.front().bpm;
  if (!(bpm > 0)) bpm = std::clamp(std::round(60.0 / (2.0 * median_step_s(score))), 40.0, 240.0);
  const double grid_s = 60.0 / bpm / q;
  // The options' metre, else the score's, else 4/4.
  const bool given = o.beats_per_bar > 0 && o.beat_type > 0;
  const int beats = given ? o.beats_per_bar : score.time_signature.known() ? score.time_signature.beats : 4;
  const int beat_type = given ? o.beat_type : score.time_signature.known() ? score.time_signature.beat_type : 4;
  const int measure = std::max(1, static_cast<int>(std::lround(beats * 4.0 / beat_type * q)));
  const std::vector<Value> vals = values(q);

  // Events on the grid.
  struct Ev {
    int pos = 0, length = 1;
    std::vector<const Note*> notes;
  };
  std::vector<Ev> evs;
  for (const Note& n : score.notes) {
    int pos = static_cast<int>(std::lround(n.onset_s / grid_s));
    int len = std::max(1, static_cast<int>(std::lround(n.duration_s / grid_s)));
    if (evs.empty() || evs.back().pos != pos) evs.push_back({pos, len, {}});
    Ev& e = evs.back();
    bool dup = false;
    for (const Note* m : e.notes) dup = dup || m->pitch == n.pitch || (m->string > 0 && m->string == n.string);
    if (!dup) e.notes.push_back(&n), e.length = std::max(e.length, len);
  }
  for (std::size_t i = 0; i + 1 < evs.size(); ++i) evs[i].length = std::min(evs[i].length, evs[i + 1].pos - evs[i].pos);

  out << "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>\n"
         "<!DOCTYPE score-partwise PUBLIC \"-//Recordare//DTD MusicXML 3.1 Partwise//EN\" "
         "\"http://www.musicxml.org/dtds/partwise.dtd\">\n"
         "<score-partwise version=\"3.1\">\n";
  if (!score.title.empty()) out << "  <work><work-title>" << escape(score.title) << "</work-title></work>\n";
  out << "  <identification><encoding><software>guitarist</software></encoding></identification>\n"
         "  <part-list><score-part id=\"P1\"><part-name>"
      << escape(o.part_name)
      << "</part-name><score-instrument id=\"P1-I1\"><instrument-name>Guitar</instrument-name></score-instrument>"
         "<midi-instrument id=\"P1-I1\"><midi-program>25</midi-program></midi-instrument></score-part></part-list>\n"
         "  <part id=\"P1\">\n";
  int measure_no = 0, pos = 0;
  auto open_measure = [&] {
    ++measure_no;
    out << "    <measure number=\"" << measure_no << "\">\n";
    if (measure_no == 1) {
      out << "      <attributes>\n        <divisions>" << q << "</divisions>\n"
          << "        <key><fifths>0</fifths></key>\n        <time><beats>" << beats << "</beats><beat-type>"
          << beat_type << "</beat-type></time>\n        <clef><sign>TAB</sign><line>5</line></clef>\n"
          << "        <staff-details>\n          <staff-lines>6</staff-lines>\n";
      for (int s = kStrings; s >= 1; --s) {  // line 1 is the lowest string
        Spelling sp = spell(tuning.open(s));
        out << "          <staff-tuning line=\"" << kStrings + 1 - s << "\"><tuning-step>" << sp.step
            << "</tuning-step>";
        if (sp.alter) out << "<tuning-alter>" << sp.alter << "</tuning-alter>";
        out << "<tuning-octave>" << sp.octave << "</tuning-octave></staff-tuning>\n";
      }
      if (o.capo > 0) out << "          <capo>" << o.capo << "</capo>\n";
      out << "        </staff-details>\n      </attributes>\n";
      out << "      <direction "
             "placement=\"above\"><direction-type><metronome><beat-unit>quarter</beat-unit><per-minute>"
          << bpm << "</per-minute></metronome></direction-type><sound tempo=\"" << bpm << "\"/></direction>\n";
    }
  };
  auto close_measure = [&] { out << "    </measure>\n"; };
  auto emit = [&](const std::vector<const Note*>* chord, int length) {
    auto ps = pieces(pos, length, measure, vals);
    for (std::size_t k = 0; k < ps.size(); ++k) {
      if (ps[k].pos % measure == 0 && !(measure_no == 1 && ps[k].pos == 0)) {
        close_measure();
        open_measure();
      }
      bool tie_stop = k > 0, tie_start = k + 1 < ps.size();
      if (!chord) {
        out << "      <note><rest/><duration>" << ps[k].length << "</duration><voice>1</voice><type>" << ps[k].type
            << "</type>";
        for (int d = 0; d < ps[k].dots; ++d) out << "<dot/>";
        out << "</note>\n";
        continue;
      }
      for (std::size_t c = 0; c < chord->size(); ++c) {
        const Note& n = *(*chord)[c];
        Spelling sp = spell(n.pitch);
        out << "      <note>" << (c > 0 ? "<chord/>" : "") << "<pitch><step>" << sp.step << "</step>";
        if (sp.alter) out << "<alter>" << sp.alter << "</alter>";
        out << "<octave>" << sp.octave << "</octave></pitch><duration>" << ps[k].length << "</duration>";
        if (tie_stop) out << "<tie type=\"stop\"/>";
        if (tie_start) out << "<tie type=\"start\"/>";
        out << "<voice>1</voice><type>" << ps[k].type << "</type>";
        for (int d = 0; d < ps[k].dots; ++d) out << "<dot/>";
        out << "<notations>";
        if (tie_stop) out << "<tied type=\"stop\"/>";
        if (tie_start) out << "<tied type=\"start\"/>";
        if (n.string >= 1 && n.string <= kStrings && n.fret >= 0) {
          out << "<technical>";
          if (n.finger >= 1 && n.finger <= 4) out << "<fingering>" << n.finger << "</fingering>";
          out << "<string>" << n.string << "</string><fret>" << n.fret << "</fret></technical>";
        }
        out << "</notations></note>\n";
      }
    }
    pos += length;
  };
  open_measure();
  for (const Ev& e : evs) {
    if (e.pos > pos) emit(nullptr, e.pos - pos);
    emit(&e.notes, e.length);
  }
  if (pos % measure != 0 || pos == 0) emit(nullptr, measure - pos % measure);
  close_measure();
  out << "  </part>\n</score-partwise>\n";
}

namespace {

std::string trimmed(const std::string& s) {
  std::size_t a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

double number(const xml::Node* n, const std::string& source, const char* what) {
  std::string t = trimmed(n->text);
  try {
    std::size_t used = 0;
    double v = std::stod(t, &used);
    if (used != t.size() || !std::isfinite(v)) throw std::invalid_argument("x");
    return v;
  } catch (const std::exception&) {
    throw InputError::at_line(source, n->line, std::string("<") + what + "> '" + t + "' is not a number");
  }
}

// The number in child <what> of `parent`.
double child_number(const xml::Node& parent, const char* what, const std::string& source) {
  const xml::Node* n = parent.child(what);
  if (!n) throw InputError::at_line(source, parent.line, "<" + parent.name + "> without <" + what + ">");
  return number(n, source, what);
}

// A small whole number, or -1 (casting a huge double to int would be undefined).
int small_int(double v) { return v >= 0 && v <= 1000 ? static_cast<int>(std::lround(v)) : -1; }

struct RawNote {
  double onset_q = 0, length_q = 0;  // quarter notes
  int pitch = 60, string = -1, fret = -1, finger = -1;
  int part = 0, staff = 1;
  bool tie_start = false, tie_stop = false;
  std::size_t line = 1;
};

}  // namespace

namespace {

// The encoding the XML declaration names, or "" (XML's default, UTF-8).
std::string declared_encoding(std::string_view text) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  if (text.substr(0, 5) != "<?xml") return {};
  const std::string_view decl = text.substr(0, text.find("?>"));
  const std::size_t at = decl.find("encoding");
  if (at == std::string_view::npos) return {};
  const std::size_t quote = decl.find_first_of("\"'", at);
  if (quote == std::string_view::npos) return {};
  const std::size_t end = decl.find(decl[quote], quote + 1);
  if (end == std::string_view::npos) return {};
  return std::string(decl.substr(quote + 1, end - quote - 1));
}

// The document as UTF-8, whatever it was written in: UTF-16 by its byte-order mark, the declared
// encoding, else UTF-8; bytes that are not valid UTF-8 where UTF-8 is meant are read as legacy
// text (as MIDI meta text is), with a warning, rather than refused.
std::string document_as_utf8(std::string_view text, const std::string& source, std::vector<std::string>& warnings) {
  const auto byte = [&](std::size_t i) { return i < text.size() ? static_cast<unsigned char>(text[i]) : 0u; };
  const bool utf16 = (byte(0) == 0xFF && byte(1) == 0xFE) || (byte(0) == 0xFE && byte(1) == 0xFF) ||
                     (byte(0) == 0 && byte(1) == '<') || (byte(0) == '<' && byte(1) == 0);
  if (utf16) {
    std::string_view body = text;
    std::string name = "UTF-16";
    if (byte(0) == 0 || byte(1) == 0) name = byte(0) == 0 ? "UTF-16BE" : "UTF-16LE";
    auto s = text::convert_from(body, name);
    if (!s) throw InputError::at_line(source, 1, "starts as UTF-16 but is not valid UTF-16");
    return *s;
  }
  const std::string declared = declared_encoding(text);
  std::string upper;
  for (char c : declared) upper += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (!declared.empty() && upper != "UTF-8" && upper != "UTF8") {
    auto s = text::convert_from(text, declared);
    // Line 1: the declaration's (MusicXML errors name a line, as xml::parse does).
    if (!s)
      throw InputError::at_line(source, 1,
                                "the XML declaration's encoding '" + text::single_line(declared) +
                                    "' is unknown, or the file is not valid in it");
    return *s;
  }
  const std::size_t bad = text::valid_utf8_prefix(text);
  if (bad == text.size()) return std::string(text);
  const text::Decoded d = text::decode(text);
  warnings.push_back("byte " + std::to_string(bad) +
                     ": not valid UTF-8 (as the file declares or XML assumes); read as " +
                     text::encoding_name(d.encoding));
  return d.utf8;
}

}  // namespace

namespace {

// The score's metre from an <attributes>' first plain <time> (not "3+2" or a senza-misura).
void read_time_signature(const xml::Node& attributes, Score& score) {
  const xml::Node* t = attributes.child("time");
  if (!t || score.time_signature.known()) return;
  const std::string b = trimmed(t->child_text("beats")), bt = trimmed(t->child_text("beat-type"));
  auto whole = [](const std::string& v) {
    return !v.empty() && v.size() <= 2 && std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (whole(b) && whole(bt) && std::stoi(b) > 0 && std::stoi(bt) > 0)
    score.time_signature = {std::stoi(b), std::stoi(bt)};
}

// A pitched <note> at `onset` (quarters) lasting `len`: its pitch, staff, ties and the string,
// fret and finger of its <technical>; none for a rest or an unpitched note.
std::optional<RawNote> read_pitched_note(const xml::Node& e, double onset, double len, int part_index,
                                         const std::string& source) {
  const xml::Node* p = e.child("pitch");
  if (!p) return std::nullopt;  // rest or unpitched
  std::string step = trimmed(p->child_text("step"));
  static const std::map<std::string, int> semis{{"C", 0}, {"D", 2}, {"E", 4}, {"F", 5}, {"G", 7}, {"A", 9}, {"B", 11}};
  auto it = semis.find(step);
  if (it == semis.end()) throw InputError::at_line(source, p->line, "bad <step> '" + step + "'");
  double alter = p->has("alter") ? child_number(*p, "alter", source) : 0.0;
  double octave = child_number(*p, "octave", source);
  const double pitch_d = (octave + 1) * 12 + it->second + alter;
  const int pitch = pitch_d >= 0 && pitch_d <= 127 ? static_cast<int>(std::lround(pitch_d)) : -1;
  if (pitch < 0 || pitch > 127) throw InputError::at_line(source, p->line, "pitch out of the MIDI range");
  RawNote r;
  r.onset_q = onset;
  r.length_q = len;
  r.pitch = pitch;
  r.part = part_index;
  r.staff = e.has("staff") ? small_int(child_number(e, "staff", source)) : 1;
  r.line = e.line;
  for (const xml::Node& c : e.children)
    if (c.name == "tie") (c.attribute("type") == "start" ? r.tie_start : r.tie_stop) = true;
  if (const xml::Node* nt = e.child("notations")) {
    for (const xml::Node& c : nt->children) {
      if (c.name == "tied") (c.attribute("type") == "stop" ? r.tie_stop : r.tie_start) = true;
      if (c.name == "technical") {
        if (c.has("string")) r.string = small_int(child_number(c, "string", source));
        if (c.has("fret")) r.fret = small_int(child_number(c, "fret", source));
        if (c.has("fingering")) {
          std::string f = trimmed(c.child_text("fingering"));
          if (f.size() == 1 && f[0] >= '0' && f[0] <= '4') r.finger = f[0] - '0';
        }
      }
    }
  }
  if (r.string < 1 || r.string > kStrings || r.fret < 0 || r.fret > 36) r.string = r.fret = -1;
  return r;
}

// Ties merged (a stopping note extends the open note of its pitch that ends where it starts),
// and a part's second staff of the same notes (notation + tablature) kept once.
std::vector<RawNote> merge_ties_and_staves(const std::vector<RawNote>& notes) {
  // Ties: a stopping note extends the open note of its pitch that ends where it starts.
  std::vector<RawNote> merged;
  std::map<std::pair<int, int>, std::size_t> open;  // (part, pitch) -> index in merged
  for (const RawNote& r : notes) {
    auto key = std::pair(r.part, r.pitch);
    auto it = open.find(key);
    if (r.tie_stop && it != open.end() &&
        std::abs(merged[it->second].onset_q + merged[it->second].length_q - r.onset_q) < 1e-6) {
      merged[it->second].length_q += r.length_q;
      if (!r.tie_start) open.erase(it);
      continue;
    }
    merged.push_back(r);
    if (r.tie_start)
      open[key] = merged.size() - 1;
    else if (it != open.end())
      open.erase(it);
  }
  // One part, two staves with the same notes (notation + tablature): keep each note once.
  std::vector<RawNote> kept;
  for (const RawNote& r : merged) {
    bool dup = false;
    for (auto k = kept.rbegin(); k != kept.rend() && k->onset_q > r.onset_q - 1e-6; ++k) {
      if (k->part == r.part && k->staff != r.staff && k->pitch == r.pitch && std::abs(k->onset_q - r.onset_q) < 1e-6) {
        if (k->string < 0) k->string = r.string, k->fret = r.fret;
        if (k->finger < 0) k->finger = r.finger;
        dup = true;
        break;
      }
    }
    if (!dup) kept.push_back(r);
  }
  return kept;
}

}  // namespace

Score read_musicxml(std::string_view raw, const std::string& source) {
  std::vector<std::string> encoding_warnings;
  const std::string text = document_as_utf8(raw, source, encoding_warnings);
  const xml::Node root = xml::parse(text, source);
  if (root.name == "score-timewise")
    throw InputError::at_line(source, root.line,
                              "score-timewise MusicXML is not supported (convert it to score-partwise)");
  if (root.name != "score-partwise")
    throw InputError::at_line(source, root.line, "not a MusicXML score (root <" + root.name + ">)");
  Score score;
  if (const xml::Node* w = root.child("work")) score.title = trimmed(w->child_text("work-title"));
  if (score.title.empty()) score.title = trimmed(root.child_text("movement-title"));

  std::vector<RawNote> notes;
  std::vector<std::pair<double, double>> tempo;  // quarter position, bpm
  int part_index = 0;
  for (const xml::Node& part : root.children) {
    if (part.name != "part") continue;
    double divisions = 1, measure_start = 0;
    for (const xml::Node& m : part.children) {
      if (m.name != "measure") continue;
      double pos = measure_start, furthest = measure_start, last_onset = measure_start;
      for (const xml::Node& e : m.children) {
        if (e.name == "attributes") {
          read_time_signature(e, score);
          if (const xml::Node* d = e.child("divisions")) {
            divisions = number(d, source, "divisions");
            if (!(divisions > 0)) throw InputError::at_line(source, d->line, "<divisions> must be > 0");
          }
        } else if (e.name == "backup" || e.name == "forward") {
          double d = child_number(e, "duration", source) / divisions;
          if (d < 0) throw InputError::at_line(source, e.line, "negative duration");
          pos += e.name == "backup" ? -d : d;
          if (pos < measure_start - 1e-9)
            throw InputError::at_line(source, e.line, "<backup> before the start of the measure");
        } else if (e.name == "direction" || e.name == "sound") {
          const xml::Node* s = e.name == "sound" ? &e : e.child("sound");
          std::string t = s ? s->attribute("tempo") : std::string();
          if (!t.empty()) {
            try {
              double bpm = std::stod(t);
              if (bpm > 0 && bpm < 2000) tempo.push_back({pos, bpm});
            } catch (const std::exception&) {
              throw InputError::at_line(source, s->line, "tempo '" + t + "' is not a number");
            }
          }
        } else if (e.name == "note") {
          const bool chord = e.has("chord");
          if (e.has("grace") || e.has("cue")) continue;  // no time of their own
          const xml::Node* dn = e.child("duration");
          if (!dn) throw InputError::at_line(source, e.line, "<note> without <duration>");
          double len = number(dn, source, "duration") / divisions;
          if (len < 0) throw InputError::at_line(source, dn->line, "negative duration");
          double onset = chord ? last_onset : pos;
          if (!chord) {
            last_onset = pos;
            pos += len;
          }
          furthest = std::max(furthest, pos);
          if (auto r = read_pitched_note(e, onset, len, part_index, source)) notes.push_back(*r);
        }
      }
      measure_start = std::max(furthest, pos);
    }
    ++part_index;
  }

  const std::vector<RawNote> kept = merge_ties_and_staves(notes);

  // Quarter notes to seconds through the tempo map (120 bpm until the first tempo).
  std::stable_sort(tempo.begin(), tempo.end(), [](auto& a, auto& b) { return a.first < b.first; });
  auto seconds = [&](double qpos) {
    double t = 0, at = 0, bpm = 120;
    for (auto& [p, b] : tempo) {
      if (p >= qpos) break;
      t += (p - at) * 60.0 / bpm;
      at = p;
      bpm = b;
    }
    return t + (qpos - at) * 60.0 / bpm;
  };
  for (const RawNote& r : kept) {
    Note n;
    n.onset_s = seconds(r.onset_q);
    n.duration_s = std::max(0.0, seconds(r.onset_q + r.length_q) - n.onset_s);
    n.pitch = r.pitch;
    n.track = r.part;
    n.string = r.string;
    n.fret = r.fret;
    n.finger = r.finger;
    score.notes.push_back(n);
  }
  for (auto& [p, b] : tempo) score.tempo.push_back({seconds(p), b});
  sort_notes(score);
  update_length(score);
  score.warnings.insert(score.warnings.begin(), encoding_warnings.begin(), encoding_warnings.end());
  return score;
}

Score read_mxl(std::string_view bytes, const std::string& source) {
  const zip::Archive archive(bytes, source);
  // META-INF/container.xml names the score: the first <rootfile> whose media type is MusicXML's
  // (or not given); other rootfiles are renderings such as a PDF.
  std::string score_path;
  if (const zip::Entry* c = archive.find("META-INF/container.xml")) {
    const std::string text = archive.extract(*c);
    const xml::Node root = xml::parse(text, source + ": " + c->name);
    const xml::Node* files = root.child("rootfiles");
    if (files)
      for (const xml::Node& f : files->children) {
        if (f.name != "rootfile") continue;
        const std::string type = f.attribute("media-type");
        if (!type.empty() && type != "application/vnd.recordare.musicxml+xml" &&
            type != "application/vnd.recordare.musicxml")
          continue;
        score_path = f.attribute("full-path");
        if (score_path.empty())
          throw InputError::at_line(source + ": " + c->name, f.line, "<rootfile> without full-path");
        break;
      }
    if (score_path.empty())
      throw InputError::at_line(source + ": " + c->name, root.line, "no MusicXML <rootfile> in the container");
  } else {
    // No container (not a valid .mxl, but seen): the one MusicXML file outside META-INF.
    for (const zip::Entry& e : archive.entries()) {
      const bool xmlish = e.name.size() > 4 && (e.name.ends_with(".xml") || e.name.ends_with(".musicxml"));
      if (!xmlish || e.name.starts_with("META-INF/")) continue;
      if (!score_path.empty())
        throw InputError::at_byte(source, e.directory_offset, "no META-INF/container.xml and more than one .xml file");
      score_path = e.name;
    }
    if (score_path.empty())
      throw InputError::at_byte(source, 0, "no META-INF/container.xml and no .xml file in the archive");
  }
  const zip::Entry* s = archive.find(score_path);
  if (!s) throw InputError(source + ": META-INF/container.xml names '" + score_path + "', which is not in the archive");
  return read_musicxml(archive.extract(*s), source + ": " + s->name);
}

Score read_musicxml_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open the file");
  std::string text{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
  if (text.size() >= 4 && text.compare(0, 4, "PK\x03\x04") == 0) return read_mxl(text, path);
  return read_musicxml(text, path);
}

}  // namespace gtr::tabs
