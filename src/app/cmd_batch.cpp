// `guitarist batch LIST -o DIR`: a corpus rendered item by item, each into DIR/NAME/ with the audio
// (NAME.wav), the tab as played (NAME.csv), the report (NAME.report.json), the notes as sounded
// with their fingering in JAMS (NAME.jams) and, with --bvh, the hands' motion (NAME.bvh), with
// --video the animated guitarist (NAME.mp4).
//
// An item is written into a private folder beside DIR/NAME and renamed onto it whole, its status
// file (.done) last, so DIR/NAME is either complete or absent: a rerun after a crash redoes only
// what is missing, and items whose .done matches the input's bytes and the options are skipped.
// --shard K/N takes the items i with i % N == K, so any scheduler can split the list; every
// process reads the whole list, so names never depend on the split. A failing item is recorded in
// DIR/.failed/NAME and DIR/failures.csv (rebuilt under a lock by every run), and the others go on.
// Outputs hold no times or host names: the same item gives the same bytes on any machine.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"
#include "gtr/ik/bvh.h"
#include "gtr/perform/report.h"
#include "gtr/synth/guitar_synth.h"
#include "gtr/tabs/tab_writer.h"
#include "options.h"
#include "pipeline.h"

namespace gtr::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

struct BatchOptions {
  PipelineOptions pipeline;  // the input file is each item's
  std::string list;
  std::string output_dir;
  std::string shard = "0/1";
  double rate = 48000.0;
  bool bvh = false;
  bool video = false;  // --video: NAME.mp4
  std::string resolution = "1280x720";
  std::string camera = "audience";
  double fps = 60.0;
  std::string options_text;  // the options that change the outputs, as the status file records them
};

struct Item {
  std::size_t index = 0;  // among the list's items, 0-based
  int line = 0;           // in the list, 1-based
  std::string text;       // the line as written (what the status and failures name)
  std::string path;       // resolved against the list's folder
  std::string name;       // DIR/NAME
};

std::pair<std::size_t, std::size_t> parse_shard(const std::string& s) {
  std::size_t k = 0, n = 0;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%zu/%zu%c", &k, &n, &tail) != 2 || n == 0 || k >= n)
    throw InputError("expected K/N with 0 <= K < N, such as 0/4, got '" + s + "'");
  return {k, n};
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

// Every item of the list, named by its file's stem; a stem that occurs more than once gets the
// line number of each occurrence (song-L3, song-L9), so names depend on the list alone.
std::vector<Item> read_list(const std::string& list) {
  std::ifstream f(list, std::ios::binary);
  if (!f) throw InputError(list + ": cannot read the list");
  const fs::path base = fs::path(list).parent_path();
  std::vector<Item> items;
  std::string line;
  for (int number = 1; std::getline(f, line); ++number) {
    const std::string text = trim(line);
    if (text.empty() || text[0] == '#') continue;
    Item it;
    it.index = items.size();
    it.line = number;
    it.text = text;
    const fs::path p(text);
    it.path = (p.is_absolute() || base.empty() ? p : base / p).string();
    it.name = p.stem().string();
    if (it.name.empty() || it.name[0] == '.') it.name = "item" + it.name;  // never a hidden folder
    items.push_back(std::move(it));
  }
  std::map<std::string, int> count;
  for (const Item& it : items) ++count[it.name];
  for (Item& it : items)
    if (count[it.name] > 1) it.name += "-L" + std::to_string(it.line);
  return items;
}

// FNV-1a over the input's bytes: what the status file compares, cheaper than a rename check of mtimes
// and the same on every machine that shares DIR.
std::optional<std::string> file_fingerprint(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return std::nullopt;
  std::uint64_t h = 1469598103934665603ull, size = 0;
  char buf[65536];
  while (f.read(buf, sizeof buf) || f.gcount() > 0) {
    const auto n = static_cast<std::size_t>(f.gcount());
    for (std::size_t i = 0; i < n; ++i) h = (h ^ static_cast<unsigned char>(buf[i])) * 1099511628211ull;
    size += n;
  }
  char out[64];
  std::snprintf(out, sizeof out, "%llu bytes, fnv1a64 %016llx", static_cast<unsigned long long>(size),
                static_cast<unsigned long long>(h));
  return std::string(out);
}

std::vector<std::string> item_files(const Item& it, const BatchOptions& o) {
  std::vector<std::string> files{it.name + ".wav", it.name + ".csv", it.name + ".report.json", it.name + ".jams"};
  if (o.bvh) files.push_back(it.name + ".bvh");
  if (o.video) files.push_back(it.name + ".mp4");
  return files;
}

std::string status_text(const Item& it, const std::string& fingerprint, const BatchOptions& o, double audio_s) {
  ordered_json j;
  j["item"] = it.text;
  j["input"] = fingerprint;
  j["options"] = o.options_text;
  j["audio_s"] = audio_s;
  j["files"] = item_files(it, o);
  return j.dump(1) + "\n";
}

// Done already: the status names the same input bytes and options and every file is there.
std::optional<double> completed(const fs::path& folder, const Item& it, const std::string& fingerprint,
                                const BatchOptions& o) {
  std::ifstream f(folder / ".done");
  if (!f) return std::nullopt;
  const ordered_json j = ordered_json::parse(f, nullptr, false);
  // Whole-file comparison with what this run would write, but for the seconds of audio it found.
  if (j.is_discarded() || !j.is_object() || !j.contains("audio_s") || !j["audio_s"].is_number()) return std::nullopt;
  const double audio_s = j["audio_s"].get<double>();
  if (j.dump(1) + "\n" != status_text(it, fingerprint, o, audio_s)) return std::nullopt;
  for (const std::string& name : item_files(it, o))
    if (!fs::is_regular_file(folder / name)) return std::nullopt;
  return audio_s;
}

double round_to(double v, double step) { return std::round(v / step) * step; }

// JAMS as GuitarSet lays it out: one note_midi annotation per string, data_source "0" (low E) to
// "5" (high E), each note as it sounded: the time the string was plucked at the sounded pitch
// (what the report gives as sounded_onset_s / sounded_pitch, muted thuds left out) until the next
// event on that string. The fingering of every note and the file's metadata go in the sandbox.
std::string jams_text(const Item& it, const Pipeline& p, const GuitarOptions& guitar, double duration_s) {
  const Score& score = p.score;
  const auto& events = p.performance.events;
  std::vector<ordered_json> by_string(kStrings, ordered_json::array());
  ordered_json fingering = ordered_json::array();
  for (std::size_t i = 0; i < score.notes.size() && i < p.plan.notes.size() && i < p.performance.notes.size(); ++i) {
    const Note& n = score.notes[i];
    const fingering::NoteFingering& f = p.plan.notes[i];
    const perform::NoteOutcome& o = p.performance.notes[i];
    fingering.push_back({{"time", round_to(n.onset_s, 1e-6)},
                         {"pitch", n.pitch},
                         {"string", f.string},
                         {"fret", f.fret},
                         {"finger", f.finger},
                         {"pluck", std::string(1, static_cast<char>(f.pluck))},
                         {"status", perform::to_string(o.status)}});
    if (!o.sounded_pitch || !o.sounded_onset_s || o.sounded_muted || f.string < 1 || f.string > kStrings) continue;
    const double t = *o.sounded_onset_s;
    double end = duration_s;  // rings to the end unless something stops or replucks the string
    auto e = std::upper_bound(events.begin(), events.end(), t + 1e-9,
                              [](double v, const SoundEvent& x) { return v < x.time_s; });
    for (; e != events.end(); ++e)
      if (e->string == f.string) {
        end = e->time_s;
        break;
      }
    by_string[static_cast<std::size_t>(kStrings - f.string)].push_back(
        {{"time", round_to(t, 1e-6)},
         {"duration", round_to(std::max(0.0, end - t), 1e-6)},
         {"value", *o.sounded_pitch},
         {"confidence", nullptr}});
  }
  ordered_json annotations = ordered_json::array();
  for (int s = 0; s < kStrings; ++s)
    annotations.push_back({{"annotation_metadata",
                            {{"curator", {{"name", ""}, {"email", ""}}},
                             {"annotator", ordered_json::object()},
                             {"version", ""},
                             {"corpus", ""},
                             {"annotation_tools", "guitarist"},
                             {"annotation_rules", "notes as sounded by the posed hands"},
                             {"validation", ""},
                             {"data_source", std::to_string(s)}}},
                           {"namespace", "note_midi"},
                           {"data", by_string[static_cast<std::size_t>(s)]},
                           {"sandbox", ordered_json::object()},
                           {"time", 0},
                           {"duration", round_to(duration_s, 1e-6)}});
  ordered_json parts = ordered_json::array();
  for (const Part& part : score.parts)
    parts.push_back({{"track", part.track},
                     {"channel", part.channel + 1},
                     {"program", part.program},
                     {"name", part.name},
                     {"notes", part.notes},
                     {"played", part.played}});
  ordered_json meta = {{"source", it.text},
                       {"title", score.title},
                       {"length_s", round_to(score.length_s, 1e-6)},
                       {"tuning", guitar.tuning},
                       {"capo", guitar.capo},
                       {"guitar", guitar.preset},
                       {"fingering_method", fingering::to_string(p.plan.method)},
                       {"parts", parts}};
  if (score.time_signature.known())
    meta["time_signature"] =
        std::to_string(score.time_signature.beats) + "/" + std::to_string(score.time_signature.beat_type);
  if (!score.tempo.empty()) meta["bpm"] = score.tempo.front().bpm;
  ordered_json root;
  root["annotations"] = std::move(annotations);
  root["file_metadata"] = {{"title", score.title},
                           {"artist", ""},
                           {"release", ""},
                           {"duration", round_to(duration_s, 1e-6)},
                           {"identifiers", ordered_json::object()},
                           {"jams_version", "0.3.4"}};
  root["sandbox"] = {{"guitarist", {{"metadata", meta}, {"fingering", fingering}}}};
  return root.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

// Renders one item into `tmp` (a fresh folder) and returns the seconds of audio.
double render_item(const Item& it, const BatchOptions& o, const fs::path& tmp, const std::string& fingerprint) {
  PipelineOptions run = o.pipeline;
  run.input.file = it.path;
  // The BVH is written as the stream goes; the video performs the hands again as its frames reach
  // them (write_video): no window is kept for either.
  std::unique_ptr<StreamedBvh> bvh;
  if (o.bvh) bvh = std::make_unique<StreamedBvh>((tmp / (it.name + ".bvh")).string(), o.fps);
  ChunkSink each;
  if (bvh) each = [&](const perform::StreamChunk& c) { bvh->add(c); };
  const auto p = run_pipeline(run, each);
  const synth::SynthConfig config = make_synth_config(p->board, o.rate, o.pipeline.performance);
  const double audio_s =
      static_cast<double>(stream_wav((tmp / (it.name + ".wav")).string(), *p, config, o.rate)) / o.rate;
  Score played = p->score;
  apply_plan(played, p->plan);
  std::ostringstream csv;
  tabs::write_csv(csv, played);
  write_file_atomically((tmp / (it.name + ".csv")).string(), csv.str());
  write_file_atomically((tmp / (it.name + ".report.json")).string(),
                        perform::report_json(p->score, p->plan, p->performance));
  write_file_atomically((tmp / (it.name + ".jams")).string(), jams_text(it, *p, o.pipeline.guitar, audio_s));
  if (bvh) bvh->commit();
  if (o.video) {
#ifdef GTR_WITH_RENDER
    write_video(VideoOutput{(tmp / (it.name + ".mp4")).string(), o.rate, o.resolution, o.fps, "", o.camera}, run, *p,
                config);
#endif
  }
  write_file_atomically((tmp / ".done").string(), status_text(it, fingerprint, o, audio_s));  // last
  return audio_s;
}

// The one line of an error, as failures.csv holds it (a CSV field, quoted when it needs to be).
std::string csv_field(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// DIR/failures.csv from the failure records of the list's items, in list order. Under an flock so
// that concurrent shards ending together cannot lose each other's records: each writes its own
// record before it takes the lock, so the last to hold it sees them all.
void write_failures(const fs::path& dir, const std::vector<Item>& items) {
  const std::string lock_path = (dir / ".failures.lock").string();
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd >= 0) ::flock(fd, LOCK_EX);
  std::string text = "item,error\n";
  for (const Item& it : items) {
    std::ifstream f(dir / ".failed" / it.name);
    std::string error;
    if (f && std::getline(f, error)) text += csv_field(it.text) + "," + csv_field(error) + "\n";
  }
  try {
    write_file_atomically((dir / "failures.csv").string(), text);
  } catch (...) {
    if (fd >= 0) ::close(fd);
    throw;
  }
  if (fd >= 0) ::close(fd);  // releases the lock
}

// Folders of this host's earlier runs of the item that died before renaming (pid no longer running).
void remove_dead_partials(const fs::path& dir, const Item& it, const std::string& host) {
  const std::string prefix = "." + it.name + ".partial-" + host + "-";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string n = entry.path().filename().string();
    if (n.rfind(prefix, 0) != 0) continue;
    const long pid = std::atol(n.c_str() + prefix.size());
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove_all(entry.path(), ec);
  }
}

std::string host_name() {
  char h[256] = {};
  if (::gethostname(h, sizeof h - 1) != 0) return "host";
  std::string s(h);
  for (char& c : s)
    if (c == '/' || c == '-') c = '_';
  return s;
}

enum class Outcome { kDone, kSkipped, kFailed };

void run_batch(const BatchOptions& o) {
  const auto [shard, shards] = parse_shard(o.shard);
#ifndef GTR_WITH_RENDER
  if (o.video) throw InputError("batch: --video needs a build with GTR_WITH_RENDER=ON");
#endif
  if (o.bvh && o.pipeline.performance.mode == PerformanceMode::kIdeal)
    throw InputError("--bvh: the ideal performance has no hands to write (use --performance hands)");
  const std::vector<Item> items = read_list(o.list);
  const fs::path dir(o.output_dir);
  std::error_code ec;
  fs::create_directories(dir / ".failed", ec);
  if (!fs::is_directory(dir / ".failed")) throw InputError(o.output_dir + ": cannot create the output folder");
  const std::string host = host_name();
  std::size_t done = 0, skipped = 0, failed = 0, mine = 0;
  double audio_s = 0.0;
  for (const Item& it : items) {
    if (it.index % shards != shard) continue;
    ++mine;
    const fs::path folder = dir / it.name, record = dir / ".failed" / it.name;
    Outcome outcome = Outcome::kFailed;
    double item_audio_s = 0.0;
    std::string error;
    try {
      const std::optional<std::string> fingerprint = file_fingerprint(it.path);
      if (!fingerprint) throw InputError(it.path + ": cannot read the file");
      if (const auto previous = completed(folder, it, *fingerprint, o)) {
        outcome = Outcome::kSkipped, item_audio_s = *previous;
      } else {
        remove_dead_partials(dir, it, host);
        const fs::path tmp = dir / ("." + it.name + ".partial-" + host + "-" + std::to_string(::getpid()));
        fs::remove_all(tmp);
        fs::create_directory(tmp);
        try {
          item_audio_s = render_item(it, o, tmp, *fingerprint);
          fs::remove_all(folder);  // an older, incomplete or other-option render of the item
          fs::rename(tmp, folder);
        } catch (...) {
          fs::remove_all(tmp, ec);
          throw;
        }
        outcome = Outcome::kDone;
      }
    } catch (const std::exception& e) {
      error = e.what();
      if (error.find(it.path) == std::string::npos) error = it.path + ": " + error;
    }
    if (outcome == Outcome::kFailed) {
      ++failed;
      fs::remove_all(folder, ec);  // what is left there is another input's or other options'
      write_file_atomically(record.string(), error + "\n");
      std::cerr << "guitarist: batch: " << it.name << ": failed: " << error << '\n';
    } else {
      fs::remove(record, ec);
      (outcome == Outcome::kDone ? done : skipped) += 1;
      audio_s += item_audio_s;
    }
    // One line per item for drivers (scripts/batch_dask.py): outcome, name, seconds of audio.
    std::printf("%s\t%s\t%.6f\n",
                outcome == Outcome::kDone      ? "done"
                : outcome == Outcome::kSkipped ? "skipped"
                                               : "failed",
                it.name.c_str(), item_audio_s);
    std::fflush(stdout);
  }
  write_failures(dir, items);
  std::cerr << "guitarist: batch: " << mine << " item" << (mine == 1 ? "" : "s") << " (shard " << shard << "/" << shards
            << " of " << items.size() << "): " << done << " done, " << skipped << " skipped, " << failed << " failed; "
            << audio_s << " s of audio; failures in " << (dir / "failures.csv").string() << '\n';
  // Failing items are recorded and the run goes on; only a run where every item failed says so in its status.
  if (mine > 0 && failed == mine)
    throw InputError("batch: every item failed (see " + (dir / "failures.csv").string() + ")");
}

}  // namespace

void register_batch_command(CLI::App& app) {
  auto o = std::make_shared<BatchOptions>();
  CLI::App* cmd =
      app.add_subcommand("batch", "Render every file of a list into a dataset: audio, tab, report, JAMS, BVH");
  add_input_options(*cmd, o->pipeline.input);
  cmd->remove_option(cmd->get_option("file"));
  cmd->remove_option(cmd->get_option("--durations"));  // one file of lengths cannot serve every item
  add_guitar_options(*cmd, o->pipeline.guitar);
  add_fingering_options(*cmd, o->pipeline.fingering);
  add_performance_options(*cmd, o->pipeline.performance);
  cmd->remove_option(cmd->get_option("--report"));  // every item has its own
  cmd->add_option(
         "list", o->list,
         "Text file: one input per line (MIDI, ASCII tab or MusicXML), relative to the list's folder; blank lines "
         "and # comments skipped")
      ->required();
  cmd->add_option("-o,--output-dir", o->output_dir, "Folder of the dataset: one subfolder per item")->required();
  cmd->add_option("--shard", o->shard, "K/N: only the items i with i % N == K (0-based), for a job array (default 0/1)")
      ->check(CLI::Validator(
          [](const std::string& s) {
            try {
              parse_shard(s);
              return std::string();
            } catch (const InputError& e) {
              return std::string(e.what());
            }
          },
          "K/N"));  // a usage error (status 2), before any work
  cmd->add_option("--rate", o->rate, "Sample rate in Hz (default 48000)")->check(CLI::Range(8000.0, 192000.0));
  cmd->add_flag("--bvh", o->bvh, "Also write the hands' motion as NAME.bvh");
  cmd->add_flag("--video", o->video,
                "Also write the animated guitarist with the audio as NAME.mp4 (needs a display or xvfb-run)");
  cmd->add_option("--resolution", o->resolution, "Video size WxH (default 1280x720)");
  cmd->add_option("--camera", o->camera, "Video camera: audience (default), player, closeup, side");
  cmd->add_option("--fps", o->fps, "BVH and video frames per second (default 60)")->check(CLI::Range(1.0, 240.0));
  cmd->callback([o, cmd] {
    // What the status file records: every option that changes the outputs, as given (the list, the
    // folder and the shard are where the work goes, not what it is).
    std::string text;
    for (const CLI::Option* opt : cmd->get_options()) {
      if (!opt->count() || opt->get_name() == "list" || opt->get_name() == "--output-dir" ||
          opt->get_name() == "--shard")
        continue;
      text += opt->get_name();
      for (const std::string& r : opt->results()) text += " " + r;
      text += ";";
    }
    o->options_text = text;
    run_batch(*o);
  });
}

}  // namespace gtr::app
