// The reader on the real tabs of ../shared/data/classtab, against the converter's truth CSVs.
// Skips when the data is absent. Prints every file that differs, with its first differing event.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "gtr/core/error.h"
#include "gtr/tabs/tab_reader.h"
#include "shared_data.h"

namespace {

struct Row {
  double onset_s;
  int string, fret, finger;
};

std::vector<Row> read_truth(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);
  std::vector<Row> rows;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string a, pitch, s, fr, fi;
    std::getline(ss, a, ',');
    std::getline(ss, pitch, ',');
    std::getline(ss, s, ',');
    std::getline(ss, fr, ',');
    std::getline(ss, fi, ',');
    rows.push_back({std::stod(a), std::stoi(s), std::stoi(fr), fi.empty() ? -1 : std::stoi(fi)});
  }
  return rows;
}

// Events as sets of (string, fret), in time order.
template <class T, class F>
std::vector<std::set<std::pair<int, int>>> events_of(const std::vector<T>& v, F get, std::vector<double>* onsets) {
  std::vector<std::set<std::pair<int, int>>> out;
  double last = -1;
  for (const T& x : v) {
    auto [t, s, f] = get(x);
    if (out.empty() || std::abs(t - last) > 1e-4) {
      out.emplace_back();
      if (onsets) onsets->push_back(t);
      last = t;
    }
    out.back().insert({s, f});
  }
  return out;
}

}  // namespace

// The files that differ, looked at by hand (first differing event printed by this test):
//  truth wrong  domeniconi_op020_24_praludien_21_sogno, domeniconi_op020_24_praludien_24_il_mercato,
//               garoto_jorge_do_fusa: a system holds prose ("Da Capo al Coda ...") between two
//               measures and the converter drops the measure right of the prose (the Coda);
//               carulli_op114_no01_prelude_in_c, aguado_..._l20, fbmision (previous session).
//  ambiguous    jsb0810 ("120" cramped on string 6: 12,0 or 1,2,0), jsba114z ("1012": 10,12 as we
//               read it, or 1,0,1,2 as the truth has it, an octave below the line around it).
//  ours wrong   koshkin_da_capo_08_dialogue: the "Notes" section repeats measures 8 and 13 with
//               other fingerings, side by side; we read them as more music.
TEST(ClassTab, ReadsAndAgreesWithTruth) {
  GTR_REQUIRE_SHARED(dir, "classtab");
  std::vector<std::filesystem::path> tabs;
  for (auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".txt") tabs.push_back(e.path());
  std::sort(tabs.begin(), tabs.end());
  ASSERT_FALSE(tabs.empty());
  std::size_t read = 0, agree = 0, with_truth = 0, timing_ok = 0, finger_ok = 0, finger_files = 0;
  for (const auto& p : tabs) {
    const std::string name = p.stem().string();
    gtr::Score score;
    try {
      gtr::tabs::TabReadOptions o;
      o.use_rhythm_line = false;  // the truth CSVs time by spacing
      score = gtr::tabs::read_ascii_tab_file(p.string(), o);
    } catch (const gtr::InputError& e) {
      std::printf("UNREAD %s: %s\n", name.c_str(), e.what());
      continue;
    }
    if (score.notes.empty()) {
      std::printf("UNREAD %s: no notes\n", name.c_str());
      continue;
    }
    ++read;
    auto truth_path = dir / (name + ".truth.csv");
    if (!std::filesystem::exists(truth_path)) continue;
    ++with_truth;
    auto truth = read_truth(truth_path);
    std::vector<double> mine_t, truth_t;
    auto mine_e = events_of(
        score.notes, [](const gtr::Note& n) { return std::tuple(n.onset_s, n.string, n.fret); }, &mine_t);
    auto truth_e = events_of(
        truth, [](const Row& r) { return std::tuple(r.onset_s, r.string, r.fret); }, &truth_t);
    if (mine_e == truth_e) {
      ++agree;
      bool times = true;
      for (std::size_t i = 0; i < mine_t.size(); ++i) times = times && std::abs(mine_t[i] - truth_t[i]) < 1e-3;
      timing_ok += times;
    } else {
      std::size_t i = 0;
      while (i < mine_e.size() && i < truth_e.size() && mine_e[i] == truth_e[i]) ++i;
      auto show = [](const std::set<std::pair<int, int>>& s) {
        std::string o;
        for (auto [a, b] : s) o += std::to_string(a) + ":" + std::to_string(b) + " ";
        return o;
      };
      std::printf(
          "DIFF %s: events mine %zu truth %zu, first difference at event %zu (truth t=%.3f): mine {%s} truth {%s}\n",
          name.c_str(), mine_e.size(), truth_e.size(), i, i < truth_t.size() ? truth_t[i] : -1.0,
          i < mine_e.size() ? show(mine_e[i]).c_str() : "", i < truth_e.size() ? show(truth_e[i]).c_str() : "");
    }
    // Fingers, where the truth has them and the notes line up.
    bool truth_fingers = std::any_of(truth.begin(), truth.end(), [](const Row& r) { return r.finger >= 0; });
    if (truth_fingers && score.notes.size() == truth.size()) {
      ++finger_files;
      bool same = true;
      for (std::size_t k = 0; k < truth.size(); ++k) same = same && score.notes[k].finger == truth[k].finger;
      finger_ok += same;
    }
  }
  const double read_pct = 100.0 * static_cast<double>(read) / static_cast<double>(tabs.size());
  const double agree_pct =
      100.0 * static_cast<double>(agree) / static_cast<double>(std::max<std::size_t>(with_truth, 1));
  std::printf(
      "classtab: read %zu/%zu tabs (%.1f%%); events agree with truth in %zu/%zu (%.1f%%); "
      "onsets within 1 ms in %zu of those; fingers identical in %zu/%zu fingered tabs\n",
      read, tabs.size(), read_pct, agree, with_truth, agree_pct, timing_ok, finger_ok, finger_files);
  EXPECT_GE(read_pct, 95.0);
  EXPECT_GE(agree_pct, 90.0);
}
