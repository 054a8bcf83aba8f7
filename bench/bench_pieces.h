// Shared by the benchmarks that run `guitarist` on generated pieces: the pieces, and a child
// process's CPU, wall time and peak memory.
#pragma once

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "gtr/core/builtin_piece.h"
#include "gtr/core/score.h"

namespace gtr::bench {

// One pitch per string, index 0 = string 6 (low E) .. 5 = string 1. Open chords, then barre shapes
// up the neck so the hand has to shift.
constexpr std::array<std::array<int, 6>, 16> kChords{{
    {40, 47, 52, 55, 59, 64},  // Em
    {40, 45, 52, 57, 60, 64},  // Am/E
    {42, 45, 50, 57, 62, 66},  // D/F#
    {43, 47, 50, 55, 59, 67},  // G
    {43, 48, 52, 55, 60, 64},  // C/G
    {40, 45, 52, 57, 60, 64},  // Am/E
    {42, 47, 51, 57, 59, 66},  // B7/F#
    {40, 47, 52, 55, 59, 64},  // Em
    {45, 52, 57, 60, 64, 69},  // Am, barre 5
    {45, 50, 57, 62, 65, 69},  // Dm/A, barre 5
    {43, 50, 55, 59, 62, 67},  // G, barre 3
    {48, 55, 60, 64, 67, 72},  // C, barre 8
    {41, 48, 53, 57, 60, 65},  // F, barre 1
    {47, 54, 59, 62, 66, 71},  // Bm, barre 7
    {47, 52, 59, 64, 68, 71},  // E/B, barre 7
    {45, 52, 57, 60, 64, 69},  // Am, barre 5
}};
// Strings (index into a chord) in the order they are plucked within a bar: all six every bar.
constexpr std::array<int, 8> kPattern{0, 2, 3, 4, 5, 4, 3, 1};
constexpr double kStepS = 0.2;  // sixteenths at 75 bpm

inline Score arpeggio_study(double minutes) {
  Score s;
  s.title = "six-string arpeggio study";
  s.tempo.push_back({0.0, 75.0});
  const double bar_s = kStepS * static_cast<double>(kPattern.size());
  const auto bars = static_cast<int>(std::ceil(minutes * 60.0 / bar_s));
  for (int b = 0; b < bars; ++b) {
    const auto& chord = kChords[static_cast<std::size_t>(b) % kChords.size()];
    const double bar_t = b * bar_s;
    for (std::size_t k = 0; k < kPattern.size(); ++k) {
      Note n;
      n.onset_s = bar_t + static_cast<double>(k) * kStepS;
      n.duration_s = bar_t + bar_s - n.onset_s;  // rings to the end of the bar
      n.pitch = chord[static_cast<std::size_t>(kPattern[k])];
      n.velocity = k == 0 ? 96 : 64 + static_cast<int>((k * 7 + static_cast<std::size_t>(b)) % 24);
      s.notes.push_back(n);
    }
  }
  sort_notes(s);
  update_length(s);
  return s;
}

// The built-in piece played again and again until `minutes` have passed.
inline Score loop_romance(double minutes) {
  const Score one = builtin_romance();
  Score s;
  s.title = one.title + " (looped)";
  s.tempo = one.tempo;
  const double period = one.length_s;
  for (int k = 0; k * period < minutes * 60.0; ++k)
    for (Note n : one.notes) {
      n.onset_s += k * period;
      s.notes.push_back(n);
    }
  sort_notes(s);
  update_length(s);
  return s;
}

// Chord shapes (MIDI pitches, standard tuning) a guitarist plays: E, A, D, G, C, Am, Em, B7, F.
inline const std::vector<std::vector<int>> kShapes = {
    {40, 47, 52, 56, 59, 64}, {45, 52, 57, 61, 64}, {50, 57, 62, 66},
    {43, 47, 50, 55, 59, 67}, {48, 52, 55, 60, 64}, {45, 52, 57, 60, 64},
    {40, 47, 52, 55, 59, 64}, {47, 51, 57, 59, 66}, {41, 48, 53, 57, 60, 65},
    {50, 57, 62, 65},         {40, 52, 55},         {45, 57, 60}};

inline gtr::Score chord_piece(long notes) {
  gtr::Score s;
  s.title = "scale bench " + std::to_string(notes);
  s.tempo.push_back({0.0, 120.0});
  s.notes.reserve(static_cast<std::size_t>(notes));
  long made = 0;
  for (long c = 0; made < notes; ++c) {
    const auto& shape = kShapes[static_cast<std::size_t>((c * 7 + c / 12) % static_cast<long>(kShapes.size()))];
    for (int p : shape) {
      if (made == notes) break;
      gtr::Note n;
      n.onset_s = static_cast<double>(c) * 0.125;
      n.duration_s = 0.12;
      n.pitch = p;
      n.velocity = 70 + static_cast<int>(c % 3) * 10;
      s.notes.push_back(n);
      ++made;
    }
  }
  gtr::sort_notes(s);
  gtr::update_length(s);
  return s;
}

// Runs args (stdout to /dev/null, stderr to `log`); its wall and CPU time, peak RSS and exit status.
struct Run {
  double wall_s = 0, cpu_s = 0;
  long peak_rss_kb = 0;
  int status = -1;
};

inline Run run_child(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> a = args;
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::fflush(stdout);  // the child would write our buffered lines again
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    if (!freopen("/dev/null", "w", stdout) || !freopen(log.c_str(), "w", stderr)) _exit(125);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int st = 0;
  rusage ru{};
  wait4(pid, &st, 0, &ru);
  Run r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
            1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  r.peak_rss_kb = ru.ru_maxrss;
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return r;
}

}  // namespace gtr::bench
