#include "gtr/render/video.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"
#include "gtr/render/offscreen.h"
#include "gtr/render/png.h"

extern char** environ;

namespace gtr::render {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string lower_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

std::string container_for(const std::string& path) {
  const std::string e = lower_extension(path);
  if (e == ".mkv") return "matroska";
  if (e == ".mov") return "mov";
  return "mp4";
}

std::string fps_text(double fps) {
  char b[32];
  if (std::abs(fps - std::round(fps)) < 1e-9)
    std::snprintf(b, sizeof b, "%.0f", fps);
  else
    std::snprintf(b, sizeof b, "%.6f", fps);
  return b;
}

std::string clock_text(double s) {
  const long t = std::lround(std::max(0.0, s));
  char b[32];
  if (t >= 3600)
    std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(b, sizeof b, "%ld:%02ld", t / 60, t % 60);
  return b;
}

std::string tail_of(const std::string& path, std::size_t max_chars = 1500) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  if (s.size() > max_chars) s = "..." + s.substr(s.size() - max_chars);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

// The ffmpeg child: raw RGB frames on its stdin, its log in a file.
class Encoder {
 public:
  Encoder(const VideoOptions& o, const std::string& tmp_path, const std::string& log_path) : log_(log_path) {
    const std::string size = std::to_string(o.width) + "x" + std::to_string(o.height);
    std::vector<std::string> args = {o.ffmpeg, "-hide_banner", "-loglevel",     "error", "-y",
                                     "-f",     "rawvideo",     "-pix_fmt",      "rgb24", "-video_size",
                                     size,     "-framerate",   fps_text(o.fps), "-i",    "pipe:0"};
    if (!o.audio_wav.empty()) args.insert(args.end(), {"-i", o.audio_wav});
    args.insert(args.end(), {"-map", "0:v:0"});
    if (!o.audio_wav.empty()) args.insert(args.end(), {"-map", "1:a:0", "-c:a", "aac", "-b:a", "192k"});
    args.insert(args.end(), {"-c:v", "libx264", "-preset", o.x264_preset, "-crf", std::to_string(o.crf), "-pix_fmt",
                             "yuv420p", "-r", fps_text(o.fps)});
    if (container_for(o.output_path) != "matroska") args.insert(args.end(), {"-movflags", "+faststart"});
    args.insert(args.end(), {"-f", container_for(o.output_path), tmp_path});

    int fds[2];
    if (pipe(fds) != 0) throw InputError(o.output_path + ": cannot create a pipe to ffmpeg: " + std::strerror(errno));
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[0], 0);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    posix_spawn_file_actions_addclose(&fa, fds[1]);
    posix_spawn_file_actions_addopen(&fa, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawnp(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    close(fds[0]);
    if (rc != 0) {
      close(fds[1]);
      throw InputError(o.output_path + ": cannot start '" + o.ffmpeg + "': " + std::strerror(rc) +
                       " (install Debian's ffmpeg package)");
    }
    fd_ = fds[1];
  }
  ~Encoder() {
    if (fd_ >= 0) close(fd_);
    if (pid_ > 0) {
      int st = 0;
      waitpid(pid_, &st, 0);
    }
  }
  // False when ffmpeg has gone (broken pipe).
  bool write_frame(const std::vector<std::uint8_t>& rgb) {
    std::size_t off = 0;
    while (off < rgb.size()) {
      const ssize_t n = ::write(fd_, rgb.data() + off, rgb.size() - off);
      if (n < 0) {
        if (errno == EINTR) continue;
        return false;
      }
      off += static_cast<std::size_t>(n);
    }
    return true;
  }
  // Closes the pipe and waits; returns ffmpeg's exit status (0 = success).
  int finish() {
    close(fd_);
    fd_ = -1;
    int st = 0;
    while (waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
  }
  const std::string& log() const { return log_; }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  std::string log_;
};

// SIGPIPE would kill the process when ffmpeg dies; while encoding a broken pipe is an error result.
class IgnoreSigpipe {
 public:
  IgnoreSigpipe() {
    struct sigaction sa {};
    sa.sa_handler = SIG_IGN;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGPIPE, &sa, &old_);
  }
  ~IgnoreSigpipe() { sigaction(SIGPIPE, &old_, nullptr); }

 private:
  struct sigaction old_ {};
};

class Progress {
 public:
  Progress(bool on, long total) : on_(on), total_(total), tty_(isatty(2) != 0), t0_(Clock::now()) {}
  void update(long done, bool final = false) {
    if (!on_) return;
    const double el = seconds_since(t0_);
    if (!final && el - last_ < (tty_ ? 0.2 : 5.0)) return;
    last_ = el;
    const double frac = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
    const int width = 30, fill = static_cast<int>(std::lround(frac * width));
    const double rate = el > 0 ? static_cast<double>(done) / el : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
    std::fprintf(stderr, "%srender [%s%s] %3.0f%%  %ld/%ld frames  %.1f fps  %s %s%s", tty_ ? "\r" : "",
                 std::string(static_cast<std::size_t>(fill), '#').c_str(),
                 std::string(static_cast<std::size_t>(width - fill), '-').c_str(), frac * 100.0, done, total_, rate,
                 final ? "took" : "ETA", clock_text(final ? el : eta).c_str(), tty_ && !final ? "   " : "\n");
    std::fflush(stderr);
  }

 private:
  bool on_;
  long total_;
  bool tty_;
  Clock::time_point t0_;
  double last_ = -1e9;
};

}  // namespace

bool is_video_path(const std::string& path) {
  const std::string e = lower_extension(path);
  return e == ".mp4" || e == ".mkv" || e == ".mov";
}

VideoStats render_video(const ik::Scene& scene, const VideoOptions& o, const FrameSource& source) {
  const std::string what = o.output_path.empty() ? o.frames_dir : o.output_path;
  if (o.output_path.empty() && o.frames_dir.empty()) throw InputError("render: no video output or frames folder given");
  if (o.width < 16 || o.height < 16 || o.width % 2 || o.height % 2)
    throw InputError(what + ": resolution must be at least 16x16 and even (H.264 4:2:0), got " +
                     std::to_string(o.width) + "x" + std::to_string(o.height));
  if (!(o.fps > 0.0 && o.fps <= 240.0))
    throw InputError(what + ": the frame rate must be in (0, 240] frames a second, got " + std::to_string(o.fps));
  if (!(o.duration_s > 0.0)) throw InputError(what + ": nothing to render (duration 0)");
  if (!o.frames_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.frames_dir, ec);
    if (ec) throw InputError(o.frames_dir + ": cannot create the frames folder: " + ec.message());
  }

  const auto t0 = Clock::now();
  VideoStats stats;
  const long total = std::max(1L, static_cast<long>(std::ceil(o.duration_s * o.fps - 1e-6)));
  OffscreenRenderer gl(scene, o.width, o.height, o.msaa_samples);

  IgnoreSigpipe no_sigpipe;
  std::unique_ptr<Encoder> enc;
  std::string tmp, log;
  if (!o.output_path.empty()) {
    tmp = temporary_name_for(o.output_path);
    log = tmp + ".log";
    register_temporary(tmp);
    register_temporary(log);
    try {
      enc = std::make_unique<Encoder>(o, tmp, log);
    } catch (...) {
      unregister_temporary(tmp);
      unregister_temporary(log);
      std::remove(log.c_str());
      throw;
    }
  }
  auto cleanup = [&] {
    if (!tmp.empty()) {
      std::remove(tmp.c_str());
      std::remove(log.c_str());
      unregister_temporary(tmp);
      unregister_temporary(log);
    }
  };

  Progress bar(o.progress, total);
  FrameInput frame;
  RgbImage image;
  glm::vec3 focus(0.0f);
  try {
    for (long i = 0; i < total; ++i) {
      const double t = static_cast<double>(i) / o.fps;
      frame = FrameInput{};
      source(t, frame);
      // The close-up follows the hand with a quarter-second lag, as in the window.
      const float a = i == 0 ? 1.0f : static_cast<float>(1.0 - std::exp(-1.0 / (o.fps * 0.25)));
      focus += (frame.fretting_hand_world_mm - focus) * a;
      const Camera cam = camera_preset(o.camera, scene, focus);
      const auto r0 = Clock::now();
      gl.render(frame, cam, image);
      stats.render_s += seconds_since(r0);
      const auto w0 = Clock::now();
      if (enc && !enc->write_frame(image.rgb)) {
        const int rc = enc->finish();
        throw InputError(o.output_path + ": ffmpeg stopped (status " + std::to_string(rc) + "): " + tail_of(log));
      }
      if (!o.frames_dir.empty()) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%06ld.png", i);
        write_png((std::filesystem::path(o.frames_dir) / name).string(), image, 1);
      }
      stats.output_s += seconds_since(w0);
      ++stats.frames;
      bar.update(i + 1);
    }
    if (enc) {
      const auto w0 = Clock::now();
      const int rc = enc->finish();
      stats.output_s += seconds_since(w0);
      if (rc != 0)
        throw InputError(o.output_path + ": ffmpeg failed (status " + std::to_string(rc) + "): " + tail_of(log));
      if (std::rename(tmp.c_str(), o.output_path.c_str()) != 0)
        throw InputError(o.output_path + ": cannot rename the finished video into place: " + std::strerror(errno));
      std::remove(log.c_str());
      unregister_temporary(tmp);
      unregister_temporary(log);
      tmp.clear();
    }
  } catch (...) {
    enc.reset();
    cleanup();
    throw;
  }
  bar.update(total, true);
  stats.wall_s = seconds_since(t0);
  return stats;
}

}  // namespace gtr::render
