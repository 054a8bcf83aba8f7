#include "gtr/compare/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "png.h"

namespace gtr::compare {

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

std::string pitch_name(int pitch) {
  static const char* names[] = {"C", "C#", "D", "D#", "E", "F", "F#", "G", "G#", "A", "A#", "B"};
  if (pitch < 0) return "-";
  return std::string(names[pitch % 12]) + std::to_string(pitch / 12 - 1);
}

// The layout shared by the piano roll and the spectrograms, so their time axes line up.
struct Layout {
  double px_per_s = 40.0;
  double duration_s = 1.0;
  int left = 50;  // pixels for the pitch labels
  int width() const { return left + static_cast<int>(std::ceil(duration_s * px_per_s)) + 10; }
};

Layout layout_of(const Comparison& c) {
  Layout l;
  l.duration_s = std::max({c.reference_duration_s, 0.5});
  for (const auto& n : c.reference) l.duration_s = std::max(l.duration_s, n.offset_s);
  for (const auto& n : c.found) l.duration_s = std::max(l.duration_s, n.offset_s);
  l.px_per_s = std::clamp(4000.0 / l.duration_s, 4.0, 40.0);
  return l;
}

void pitch_span(const Comparison& c, int& low, int& high) {
  low = 127, high = 0;
  for (const auto& n : c.reference)
    low = std::min(low, static_cast<int>(n.pitch)), high = std::max(high, static_cast<int>(n.pitch));
  for (const auto& n : c.found) low = std::min(low, n.pitch), high = std::max(high, n.pitch);
  if (low > high) low = 40, high = 84;
  low = std::max(0, low - 2);
  high = std::min(127, high + 2);
}

const char *kMatchedFill = "#9dbbd6", *kMissingFill = "#e0302b", *kWrongFill = "#8e44ad", *kExtraFill = "#f39c12",
           *kFoundOk = "#1e6b30";

}  // namespace

std::string to_json(const Comparison& c) {
  nlohmann::json j;
  j["reference_kind"] = c.reference_kind;
  if (!c.transcriber.empty()) j["transcriber"] = c.transcriber;
  j["precision"] = c.scores.precision;
  j["recall"] = c.scores.recall;
  j["f1"] = c.scores.f1;
  j["matched"] = c.scores.matched;
  j["reference_notes"] = c.scores.reference_notes;
  j["found_notes"] = c.scores.estimated_notes;
  if (c.with_offsets) {
    j["with_offsets"] = {
        {"precision", c.with_offsets->precision}, {"recall", c.with_offsets->recall}, {"f1", c.with_offsets->f1}};
  }
  if (c.reference_kind == "midi") j["lag_s"] = c.lag_s;
  nlohmann::json errors = nlohmann::json::array();
  for (const NoteError& e : c.errors) {
    nlohmann::json x;
    x["time_s"] = std::round(e.time_s * 1000.0) / 1000.0;
    x["kind"] = to_string(e.kind);
    x["expected_pitch"] = e.expected_pitch >= 0 ? nlohmann::json(e.expected_pitch) : nlohmann::json(nullptr);
    x["found_pitch"] = e.found_pitch >= 0 ? nlohmann::json(e.found_pitch) : nlohmann::json(nullptr);
    errors.push_back(x);
  }
  j["errors"] = errors;
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";  // never throws on text
}

std::string piano_roll_svg(const Comparison& c) {
  const Layout l = layout_of(c);
  int low = 0, high = 0;
  pitch_span(c, low, high);
  const int row = 7, top = 10;
  const int height = top + (high - low + 1) * row + 30;
  auto y_of = [&](int pitch) { return top + (high - pitch) * row; };
  auto x_of = [&](double t) { return l.left + t * l.px_per_s; };
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << l.width() << "' height='" << height
    << "' font-family='sans-serif' font-size='10'>\n<rect width='100%' height='100%' fill='white'/>\n";
  // Rows: black keys shaded, C labelled.
  for (int p = low; p <= high; ++p) {
    const int pc = p % 12;
    const bool black = pc == 1 || pc == 3 || pc == 6 || pc == 8 || pc == 10;
    if (black)
      s << "<rect x='" << l.left << "' y='" << y_of(p) << "' width='" << l.width() - l.left << "' height='" << row
        << "' fill='#f0f0f0'/>\n";
    if (pc == 0 || p == low) s << "<text x='4' y='" << y_of(p) + row - 1 << "'>" << pitch_name(p) << "</text>\n";
  }
  // Seconds.
  const double tick = l.px_per_s >= 40 ? 1.0 : (l.px_per_s >= 15 ? 5.0 : 10.0);
  for (double t = 0; t <= l.duration_s; t += tick) {
    s << "<line x1='" << x_of(t) << "' y1='" << top << "' x2='" << x_of(t) << "' y2='" << height - 25
      << "' stroke='#ddd'/>\n";
    s << "<text x='" << x_of(t) - 3 << "' y='" << height - 12 << "'>" << t << "</text>\n";
  }
  // Reference notes: filled bars.
  for (std::size_t i = 0; i < c.reference.size(); ++i) {
    const auto& n = c.reference[i];
    const NoteStatus st = i < c.reference_status.size() ? c.reference_status[i] : NoteStatus::kMatched;
    const char* fill = st == NoteStatus::kMissing ? kMissingFill : st == NoteStatus::kWrong ? kWrongFill : kMatchedFill;
    const int p = static_cast<int>(std::lround(n.pitch));
    s << "<rect x='" << x_of(n.onset_s) << "' y='" << y_of(p) + 1 << "' width='"
      << std::max(2.0, (n.offset_s - n.onset_s) * l.px_per_s) << "' height='" << row - 2 << "' fill='" << fill
      << "' fill-opacity='0.8'><title>expected " << pitch_name(p) << " at " << fmt("%.3f", n.onset_s)
      << " s</title></rect>\n";
  }
  // Found notes: an outlined thin bar over the row, with a tick at the onset.
  for (std::size_t i = 0; i < c.found.size(); ++i) {
    const auto& n = c.found[i];
    const NoteStatus st = i < c.found_status.size() ? c.found_status[i] : NoteStatus::kMatched;
    const char* col = st == NoteStatus::kExtra ? kExtraFill : st == NoteStatus::kWrong ? kWrongFill : kFoundOk;
    const double x = x_of(n.onset_s), w = std::max(3.0, (n.offset_s - n.onset_s) * l.px_per_s);
    s << "<rect x='" << x << "' y='" << y_of(n.pitch) + 2.5 << "' width='" << w << "' height='" << row - 5
      << "' fill='none' stroke='" << col << "' stroke-width='1.2'><title>heard " << pitch_name(n.pitch) << " at "
      << fmt("%.3f", n.onset_s) << " s</title></rect>\n";
    s << "<rect x='" << x - 1 << "' y='" << y_of(n.pitch) << "' width='2.5' height='" << row << "' fill='" << col
      << "'/>\n";
  }
  s << "</svg>\n";
  return s.str();
}

std::string spectrogram_png(const Spectrogram& sp, double px_per_s, int low, int high) {
  low = std::max(low, kLowestBand);
  high = std::min(high, kHighestBand);
  const int rows_per_band = 2;
  const double duration = static_cast<double>(sp.frames) * sp.hop_s;
  const int width = std::max(1, static_cast<int>(std::ceil(duration * px_per_s)));
  const int height = (high - low + 1) * rows_per_band;
  // Level range: the loudest band value down 70 dB.
  float top = -120.0f;
  for (float v : sp.db) top = std::max(top, v);
  const float floor_db = top - 70.0f;
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3, 0);
  for (int x = 0; x < width; ++x) {
    // Each column takes the loudest of the frames it covers.
    const auto f0 = static_cast<std::size_t>(x / px_per_s / sp.hop_s);
    const auto f1 = std::max(f0 + 1, static_cast<std::size_t>((x + 1) / px_per_s / sp.hop_s));
    for (int band = low; band <= high; ++band) {
      float v = -200.0f;
      for (std::size_t f = f0; f < f1 && f < sp.frames; ++f) v = std::max(v, sp.at(f, band - kLowestBand));
      const float u = std::clamp((v - floor_db) / (top - floor_db), 0.0f, 1.0f);
      // Dark blue -> magenta -> yellow, a perceptually ordered ramp.
      const auto r = static_cast<std::uint8_t>(255.0f * std::min(1.0f, 1.6f * u));
      const auto g = static_cast<std::uint8_t>(255.0f * std::clamp(1.8f * u - 0.8f, 0.0f, 1.0f));
      const auto b = static_cast<std::uint8_t>(255.0f * std::clamp(0.35f + 1.2f * u - 1.6f * u * u, 0.0f, 1.0f));
      for (int k = 0; k < rows_per_band; ++k) {
        const int y = (high - band) * rows_per_band + k;
        std::uint8_t* px =
            &rgb[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3];
        px[0] = r, px[1] = g, px[2] = b;
      }
    }
  }
  return detail::encode_png_rgb(rgb, width, height);
}

std::string html_report(const Comparison& c, const std::string& audio_name, const std::string& reference_name) {
  const Layout l = layout_of(c);
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>guitarist compare: " << escape(audio_name)
    << "</title>\n<style>body{font-family:sans-serif;margin:1em}.scroll{overflow-x:auto;border:1px solid #ccc}"
       "table{border-collapse:collapse}td,th{padding:2px 8px;border-bottom:1px solid #eee;text-align:left}"
       ".k{display:inline-block;width:1em;height:0.8em;margin:0 4px 0 12px}</style></head><body>\n";
  h << "<h1>" << escape(audio_name) << " against " << escape(reference_name) << "</h1>\n";
  h << "<p>Reference: "
    << (c.reference_kind == "midi" ? "MIDI score"
        : c.transcriber == "basic-pitch"
            ? "audio (transcribed by Basic Pitch, our notes checked in its onset posteriorgram; "
              "aligned by chroma DTW and onsets)"
            : "audio (transcribed with harmonic templates, aligned by chroma DTW)")
    << ". Precision <b>" << fmt("%.3f", c.scores.precision) << "</b>, recall <b>" << fmt("%.3f", c.scores.recall)
    << "</b>, F1 <b>" << fmt("%.3f", c.scores.f1) << "</b> (" << c.scores.matched << " of " << c.scores.reference_notes
    << " reference notes matched, " << c.scores.estimated_notes
    << " notes heard; onset within 50 ms, pitch within 50 cents).";
  if (c.with_offsets) h << " With offsets: F1 " << fmt("%.3f", c.with_offsets->f1) << ".";
  if (c.reference_kind == "midi") h << " Audio delay found: " << fmt("%.3f", c.lag_s) << " s.";
  h << "</p>\n<p><span class='k' style='background:" << kMatchedFill << "'></span>expected, heard"
    << "<span class='k' style='background:" << kMissingFill << "'></span>missing"
    << "<span class='k' style='background:" << kWrongFill << "'></span>wrong (outline: what was heard)"
    << "<span class='k' style='background:" << kExtraFill << "'></span>extra"
    << "<span class='k' style='background:" << kFoundOk << "'></span>heard, matching</p>\n";
  h << "<h2>Piano roll: reference (filled) and audio (outlined)</h2>\n<div class='scroll'>\n"
    << piano_roll_svg(c) << "</div>\n";
  const int low = 36, high = 108;
  auto image = [&](const Spectrogram& s, const std::string& title) {
    h << "<h2>" << escape(title) << "</h2>\n<div class='scroll'><div style='white-space:nowrap'>"
      << "<span style='display:inline-block;width:" << l.left << "px;vertical-align:top;font-size:10px'>C8<br>";
    h << "</span><img alt='" << escape(title) << "' src='data:image/png;base64,"
      << detail::base64(spectrogram_png(s, l.px_per_s, low, high)) << "'></div></div>\n";
  };
  image(c.audio_spectrogram, "Spectrogram of the audio (semitone bands C2 to C8, audio time)");
  image(c.reference_spectrogram, c.reference_kind == "midi"
                                     ? "What the score should sound like (template partials of its notes)"
                                     : "Spectrogram of the reference (reference time)");
  h << "<h2>Errors (" << c.errors.size()
    << ")</h2>\n<table><tr><th>time (s)</th><th>kind</th><th>expected</th><th>heard</th></tr>\n";
  for (const NoteError& e : c.errors)
    h << "<tr><td>" << fmt("%.3f", e.time_s) << "</td><td>" << to_string(e.kind) << "</td><td>"
      << pitch_name(e.expected_pitch) << "</td><td>" << pitch_name(e.found_pitch) << "</td></tr>\n";
  h << "</table>\n</body></html>\n";
  return h.str();
}

}  // namespace gtr::compare
