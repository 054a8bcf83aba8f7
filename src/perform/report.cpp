#include "gtr/perform/report.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

namespace gtr::perform {

namespace {

double round_to(double v, double step) { return std::round(v / step) * step; }

}  // namespace

std::string report_json(const Score& score, const fingering::Plan& plan, const Performance& p) {
  using nlohmann::json;
  json notes = json::array(), misses = json::array();
  std::size_t unplayable = 0;
  for (std::size_t i = 0; i < score.notes.size() && i < plan.notes.size() && i < p.notes.size(); ++i) {
    const Note& n = score.notes[i];
    const fingering::NoteFingering& f = plan.notes[i];
    const NoteOutcome& o = p.notes[i];
    json e;
    e["onset_s"] = round_to(n.onset_s, 1e-6);
    e["pitch"] = n.pitch;
    e["string"] = f.string;
    e["fret"] = f.fret;
    e["finger"] = f.finger;
    e["status"] = to_string(o.status);
    e["sounded_pitch"] =
        o.sounded_pitch ? json(o.sounded_muted ? json(nullptr) : json(*o.sounded_pitch)) : json(nullptr);
    e["sounded_muted"] = o.sounded_muted;
    e["sounded_onset_s"] = o.sounded_onset_s ? json(round_to(*o.sounded_onset_s, 1e-6)) : json(nullptr);
    e["fingertip_error_mm"] = round_to(o.fingertip_error_mm, 1e-3);
    e["cause"] = o.status == NoteStatus::kHit ? json(nullptr) : json(to_string(o.cause));
    const char* why_not = cannot_play(f, o);
    e["cannot_play"] = why_not ? json(why_not) : json(nullptr);
    if (why_not) ++unplayable;
    if (o.status != NoteStatus::kHit)
      misses.push_back(json{{"index", i},
                            {"onset_s", e["onset_s"]},
                            {"pitch", n.pitch},
                            {"note", note_name(n.pitch)},
                            {"status", e["status"]},
                            {"cause", e["cause"]},
                            {"cannot_play", e["cannot_play"]}});
    notes.push_back(std::move(e));
  }
  const Summary& s = p.summary;
  json root;
  root["title"] = score.title;
  root["fingering"] = fingering::to_string(plan.method);
  root["notes"] = std::move(notes);
  root["summary"] = {{"notes", s.notes},
                     {"sounded", s.sounded},
                     {"hit", s.hits},
                     {"wrong", s.wrong},
                     {"missed", s.missed},
                     {"late", s.late},
                     {"cannot_play", unplayable},
                     {"precision", s.precision},
                     {"recall", s.recall},
                     {"f1", s.f1}};
  root["misses"] = std::move(misses);
  return root.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";  // never throws on text
}

void print_summary(std::ostream& out, const Score& score, const fingering::Plan& plan, const Performance& p,
                   std::size_t max_misses) {
  const Summary& s = p.summary;
  char line[256];
  std::snprintf(line, sizeof line,
                "%zu notes: %zu hit, %zu wrong, %zu missed, %zu late; precision %.3f recall %.3f F1 %.3f\n", s.notes,
                s.hits, s.wrong, s.missed, s.late, s.precision, s.recall, s.f1);
  out << "guitarist: " << line;
  // The misses the model cannot play as written, by reason (the rest are the hands' own).
  std::map<std::string, std::size_t> cannot;
  std::size_t n_cannot = 0;
  for (std::size_t i = 0; i < p.notes.size() && i < plan.notes.size(); ++i)
    if (const char* why = cannot_play(plan.notes[i], p.notes[i])) ++cannot[why], ++n_cannot;
  if (n_cannot) {
    out << "  " << n_cannot << " of the misses are notes the model cannot play as written:";
    const char* sep = " ";
    for (const auto& [why, count] : cannot) out << sep << count << " " << why, sep = "; ";
    out << "\n";
  }
  std::size_t listed = 0, total = 0;
  for (std::size_t i = 0; i < p.notes.size() && i < plan.notes.size(); ++i) {
    const NoteOutcome& o = p.notes[i];
    if (o.status == NoteStatus::kHit) continue;
    ++total;
    if (listed >= max_misses) continue;
    ++listed;
    const Note& n = score.notes[i];
    const fingering::NoteFingering& f = plan.notes[i];
    std::string sounded = !o.sounded_pitch ? "nothing" : o.sounded_muted ? "a muted thud" : note_name(*o.sounded_pitch);
    std::snprintf(line, sizeof line,
                  "  %8.3f s  %-4s string %d fret %2d finger %d: %s (%s), sounded %s, fingertip off by %.1f mm",
                  n.onset_s, note_name(n.pitch).c_str(), f.string, f.fret, f.finger, to_string(o.status),
                  to_string(o.cause), sounded.c_str(), o.fingertip_error_mm);
    out << line;
    if (const char* why = cannot_play(f, o)) out << "; cannot play as written: " << why;
    out << "\n";
  }
  if (total > listed) out << "  ... and " << total - listed << " more\n";
}

}  // namespace gtr::perform
