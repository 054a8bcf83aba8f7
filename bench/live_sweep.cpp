// live_sweep: real pieces played through the live path with a simulated clock. Every .mid file of
// a folder (default ../shared/data/classtab-midi) becomes the messages a keyboard would send at the
// file's written tempo: note-on at each onset, note-off at its end (offs first at equal times), fed
// to perform::LivePerformer exactly as `guitarist live`'s performer loop feeds it — on_message for
// each message at its time, on_time as the clock passes — so the live fingering, the live hands and
// the ledger are the code that runs in real time. Prints hit % per file, the totals and the misses
// by reason (the status and cause the report names).
//   live_sweep [--max-delay MS] [--gather MS] [--spread MS] [--seconds S] [--tempo F] [--misses]
//              [--notes] [--one-by-one] [--no-revoice] [--no-expect] [--expect-loose] [--param NAME=VALUE ...]
//              [FILE.mid|FOLDER ...]
// --one-by-one: each key decided on arrival, not the keys of one instant together
// (LiveHandsOptions::same_instant_chords off). --no-revoice: a chord is decided at its instant,
// not kept open until its fingers press (revoice_until_pressed off). --no-expect: no key waits for
// the rest of a chord its context led to before (expect_chords off); --expect-loose: the last event
// alone names a context too (expect_after_one_event). --misses: one line per miss;
// --notes: one line per note. Also prints how many single notes that needed no shift sounded
// later than asked (the price of expect_chords when the expected chord does not come).
// --spread MS: the notes of one chord arrive spread over MS (the k-th of n at k/(n-1) of it), as a
// keyboard player's do; default 0 (the file's own timing). --seconds S: only the notes starting in
// the first S seconds. --gather MS: the performer's chord gathering window (default the command's).
// Exit code 0 when it ran (a figure, not a gate), 2 for bad arguments.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "gtr/core/guitar.h"
#include "gtr/fingering/handrix.h"
#include "gtr/midi/smf_reader.h"
#include "gtr/perform/live_performer.h"

namespace {

struct Message {
  double t;
  int order;  // 0 off, 1 on: offs first at equal times
  std::uint8_t status, data1, data2;
  bool single = false;  // a note-on alone at its onset (no chord)
};

struct Totals {
  std::size_t notes = 0, hits = 0, copies = 0, copy_hits = 0;
  // Single notes (alone at their onset) that needed no shift: how many, how many sounded later
  // than asked (an expected chord that did not come), and their added delay.
  std::size_t singles = 0, singles_late = 0;
  double singles_delay_s = 0.0, singles_max_delay_s = 0.0;
  std::map<std::string, std::size_t> reasons;
};

struct Settings {
  gtr::fingering::HandrixOptions fingering =
      gtr::fingering::HandrixOptions::preset(gtr::fingering::Skill::kIntermediate);
  gtr::perform::LiveHandsOptions hands;
  double spread_s = 0.0;
  double seconds = 0.0;  // 0: all
  double tempo = 1.0;
  bool misses = false;
  bool all_notes = false;  // --notes: every note, not only the misses
};

std::vector<Message> messages_of(const gtr::Score& score, const Settings& st) {
  std::vector<const gtr::Note*> notes;
  for (const gtr::Note& n : score.notes)
    if (st.seconds <= 0.0 || n.onset_s < st.seconds) notes.push_back(&n);
  std::stable_sort(notes.begin(), notes.end(),
                   [](const gtr::Note* a, const gtr::Note* b) { return a->onset_s < b->onset_s; });
  std::vector<Message> out;
  out.reserve(2 * notes.size());
  for (std::size_t i = 0; i < notes.size();) {
    std::size_t j = i;  // a chord: the notes sharing an onset (to the microsecond)
    while (j < notes.size() && notes[j]->onset_s - notes[i]->onset_s < 1e-6) ++j;
    const std::size_t n = j - i;
    for (std::size_t k = i; k < j; ++k) {
      const gtr::Note& note = *notes[k];
      const double on =
          note.onset_s + (n > 1 ? st.spread_s * static_cast<double>(k - i) / static_cast<double>(n - 1) : 0.0);
      const auto ch = static_cast<std::uint8_t>(note.channel & 15);
      const auto key = static_cast<std::uint8_t>(std::clamp(note.pitch, 0, 127));
      out.push_back({on, 1, static_cast<std::uint8_t>(0x90 | ch), key,
                     static_cast<std::uint8_t>(std::clamp(note.velocity, 1, 127)), n == 1});
      out.push_back({std::max(on, note.onset_s + note.duration_s), 0, static_cast<std::uint8_t>(0x80 | ch), key, 0});
    }
    i = j;
  }
  std::stable_sort(out.begin(), out.end(), [](const Message& a, const Message& b) {
    if (a.t != b.t) return a.t < b.t;
    return a.order < b.order;
  });
  return out;
}

void count(const gtr::perform::LiveNote& n, std::size_t& hits, std::map<std::string, std::size_t>& reasons, bool misses,
           bool all) {
  const bool hit = n.status == gtr::perform::NoteStatus::kHit;
  if (hit)
    ++hits;
  else
    ++reasons[std::string(gtr::perform::to_string(n.status)) + ": " + gtr::perform::to_string(n.cause)];
  if (all || (misses && !hit))
    std::printf("    %8.3f s  pitch %3d  s%d f%-2d hp %-2d: %s (%s), sounded %d at %+.3f s, tip off %.1f mm\n",
                n.asked_s, n.pitch, n.fingering.string, n.fingering.fret, n.fingering.hand_position,
                gtr::perform::to_string(n.status), gtr::perform::to_string(n.cause), n.sounded_pitch,
                n.sounded_s - n.asked_s, n.fingertip_error_mm);
}

void run(const std::string& name, gtr::Score score, const Settings& st, Totals& all) {
  const gtr::Fretboard board;
  if (st.tempo != 1.0) gtr::scale_tempo(score, st.tempo);
  const std::vector<Message> msgs = messages_of(score, st);
  gtr::perform::LivePerformer performer(board, st.fingering, st.hands, true, false);
  gtr::perform::LivePerformer::Step step;
  std::size_t notes = 0, hits = 0, copies = 0, copy_hits = 0;
  std::map<std::string, std::size_t> reasons;
  std::map<std::pair<double, int>, bool> single;  // (onset, key) of the note-ons
  for (const Message& m : msgs)
    if (m.order == 1) single[{m.t, m.data1}] = m.single;
  auto take = [&](const gtr::perform::LivePerformer::Step& s) {
    for (int k = 0; k < s.note_count; ++k) {
      const gtr::perform::LiveNote& n = s.notes[static_cast<std::size_t>(k)];
      ++notes;
      const auto it = single.find({n.asked_s, n.pitch});
      if (it != single.end() && it->second && !n.needs_shift && n.fingering.fret >= 0) {
        const double d = n.sounded_s - n.asked_s;
        ++all.singles;
        if (d > 1e-9) {
          ++all.singles_late;
          all.singles_delay_s += d;
          all.singles_max_delay_s = std::max(all.singles_max_delay_s, d);
        }
      }
      copies += n.unison_copy;
      copy_hits += n.unison_copy && n.status == gtr::perform::NoteStatus::kHit;
      count(n, hits, reasons, st.misses, st.all_notes);
    }
  };
  for (const Message& m : msgs) {
    // (on_message first plays what waited for a deadline before m.t, at that deadline.)
    performer.on_message(m.status, m.data1, m.data2, m.t, step);
    take(step);
  }
  performer.on_time(1e300, step);
  take(step);
  std::printf("%-58s %6zu notes %6.2f %% hit", name.c_str(), notes,
              notes ? 100.0 * static_cast<double>(hits) / static_cast<double>(notes) : 100.0);
  for (const auto& [k, v] : reasons) std::printf("  [%s %zu]", k.c_str(), v);
  std::printf("\n");
  std::fflush(stdout);
  all.notes += notes;
  all.hits += hits;
  all.copies += copies;
  all.copy_hits += copy_hits;
  for (const auto& [k, v] : reasons) all.reasons[k] += v;
}

}  // namespace

int main(int argc, char** argv) {
  Settings st;
  std::vector<std::filesystem::path> inputs;
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (!std::strcmp(argv[i], "--max-delay") && has_value)
      st.hands.max_delay_s = std::atof(argv[++i]) / 1000.0;
    else if (!std::strcmp(argv[i], "--gather") && has_value)
      st.hands.gather_s = std::atof(argv[++i]) / 1000.0;
    else if (!std::strcmp(argv[i], "--spread") && has_value)
      st.spread_s = std::atof(argv[++i]) / 1000.0;
    else if (!std::strcmp(argv[i], "--seconds") && has_value)
      st.seconds = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--tempo") && has_value)
      st.tempo = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--misses"))
      st.misses = true;
    else if (!std::strcmp(argv[i], "--notes"))
      st.all_notes = true;
    else if (!std::strcmp(argv[i], "--one-by-one"))
      st.hands.same_instant_chords = false;
    else if (!std::strcmp(argv[i], "--no-revoice"))
      st.hands.revoice_until_pressed = false;
    else if (!std::strcmp(argv[i], "--no-expect"))
      st.hands.expect_chords = false;
    else if (!std::strcmp(argv[i], "--expect-loose"))
      st.hands.expect_after_one_event = true;
    else if (!std::strcmp(argv[i], "--param") && has_value) {
      const std::string kv = argv[++i];
      const auto eq = kv.find('=');
      if (eq == std::string::npos) return std::fprintf(stderr, "live_sweep: --param NAME=VALUE\n"), 2;
      try {
        gtr::fingering::set_parameter(st.fingering, kv.substr(0, eq), std::atof(kv.c_str() + eq + 1));
      } catch (const std::exception& e) {
        return std::fprintf(stderr, "live_sweep: %s\n", e.what()), 2;
      }
    } else if (argv[i][0] == '-') {
      return std::fprintf(stderr, "live_sweep: unknown or incomplete option %s\n", argv[i]), 2;
    } else {
      inputs.emplace_back(argv[i]);
    }
  }
  if (inputs.empty()) inputs.emplace_back(GTR_SHARED_CLASSTAB_MIDI);
  std::vector<std::filesystem::path> files;
  for (const auto& in : inputs) {
    std::error_code ec;
    if (std::filesystem::is_directory(in, ec)) {
      for (const auto& e : std::filesystem::directory_iterator(in))
        if (e.path().extension() == ".mid") files.push_back(e.path());
    } else if (std::filesystem::exists(in, ec)) {
      files.push_back(in);
    } else {
      std::printf("live_sweep: %s is absent: skipped (give a folder of .mid files or files)\n", in.c_str());
    }
  }
  if (files.empty()) return std::printf("live_sweep: no .mid files to play: nothing measured\n"), 0;
  std::sort(files.begin(), files.end());
  std::printf("live path, simulated clock: max delay %.0f ms, gather %.1f ms, chord spread %.1f ms, tempo x%.2f%s%s\n",
              st.hands.max_delay_s * 1000.0, st.hands.gather_s * 1000.0, st.spread_s * 1000.0, st.tempo,
              st.hands.same_instant_chords ? "" : ", keys one by one",
              st.seconds > 0.0 ? (", first " + std::to_string(st.seconds) + " s").c_str() : "");
  Totals all;
  for (const auto& f : files) {
    try {
      run(f.filename().string(), gtr::midi::read_smf_file(f.string()), st, all);
    } catch (const std::exception& e) {
      std::printf("%-58s error: %s\n", f.filename().c_str(), e.what());
    }
  }
  std::printf("total: %zu files, %zu notes, %zu hit, %.2f %% hit", files.size(), all.notes, all.hits,
              all.notes ? 100.0 * static_cast<double>(all.hits) / static_cast<double>(all.notes) : 100.0);
  for (const auto& [k, v] : all.reasons) std::printf("  [%s %zu]", k.c_str(), v);
  std::printf("\n");
  // The offline path (make_playable) merges such keys before it plans: the figure without them.
  const std::size_t own = all.notes - all.copies, own_hits = all.hits - all.copy_hits;
  std::printf("single notes needing no shift: %zu, %zu of them later than asked (mean %.2f ms, max %.2f ms)\n",
              all.singles, all.singles_late,
              all.singles_late ? 1000.0 * all.singles_delay_s / static_cast<double>(all.singles_late) : 0.0,
              1000.0 * all.singles_max_delay_s);
  std::printf(
      "unison copies (a key doubling a pitch its chord sounds, played once on its string): %zu, %zu of them hit; "
      "without them: %zu notes, %.2f %% hit\n",
      all.copies, all.copy_hits, own, own ? 100.0 * static_cast<double>(own_hits) / static_cast<double>(own) : 100.0);
  return 0;
}
