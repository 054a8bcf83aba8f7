#include "realtime_common.h"

#include "gtr/core/error.h"

#ifdef GTR_WITH_AUDIO

#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

namespace gtr::app {

void set_output_device(const std::string& device, synth::AudioOutputOptions& options) {
  if (device.empty()) return;
  if (device.find_first_not_of("0123456789") == std::string::npos && device.size() < 9)
    options.device = static_cast<unsigned>(std::stoul(device));
  else
    options.device_name = device;
}

std::unique_ptr<synth::RealtimeOutput> open_output(const synth::SynthConfig& config, const std::string& api,
                                                   unsigned buffer_frames, const std::string& device, bool start,
                                                   const std::string& advice) {
  synth::AudioOutputOptions ao;
  ao.api = api;
  ao.buffer_frames = buffer_frames;
  set_output_device(device, ao);
  try {
    auto out = std::make_unique<synth::RealtimeOutput>(config, ao);
    if (start) out->start();
    return out;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(std::string("no audio output (") + e.what() + ")" + advice);
  }
}

void finish_stream(synth::RealtimeOutput& out, double damp_at_s, double tail_s,
                   const std::function<void(const SoundEvent&)>& on_pushed, double max_wait_s) {
  for (int s = 1; s <= kStrings; ++s) {
    const SoundEvent damp{damp_at_s, s, 0, 0.0f, SoundKind::kDamp};
    if (out.push(damp) && on_pushed) on_pushed(damp);
  }
  const double until_s = damp_at_s + tail_s;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(max_wait_s);
  while (out.time_s() < until_s && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  try {
    out.stop();
  } catch (const std::exception& e) {
    std::cerr << "guitarist: warning: " << e.what() << '\n';
  }
}

StreamWatch::StreamWatch(const synth::RealtimeOutput& out)
    : out_(out),
      still_s_(std::max(1.0, 25.0 * out.latency_s())),  // 50 buffers: latency_s() is two
      last_clock_s_(out.time_s()),
      last_progress_(std::chrono::steady_clock::now()) {}

bool StreamWatch::lost() {
  if (out_.server_gone()) return true;
  const double now = out_.time_s();
  const auto wall = std::chrono::steady_clock::now();
  if (now != last_clock_s_) {
    last_clock_s_ = now;
    last_progress_ = wall;
    return false;
  }
  return std::chrono::duration<double>(wall - last_progress_).count() > still_s_;
}

std::string StreamWatch::message(const synth::RealtimeOutput& out) {
  return "the audio stream stopped (" + out.api_name() +
         (out.server_gone() ? ": the JACK server is gone)" : ": its clock stood still, the device is gone)");
}

// Whether any other thread of this process runs real-time (SCHED_FIFO/SCHED_RR) above `priority`:
// the audio threads do when the audio system schedules them so (a JACK server started with -R, the
// default of jackd; RtAudio's ALSA/Pulse thread with RTAUDIO_SCHEDULE_REALTIME and the permission).
// Read from /proc/self/task/*/stat (fields 40 rt_priority and 41 policy, proc(5)).
bool other_threads_realtime_above(int priority) {
  const long self = ::syscall(SYS_gettid);
  std::error_code ec;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    if (task.path().filename().string() == std::to_string(self)) continue;
    std::ifstream in(task.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream fields(stat.substr(close + 1));
    std::string f;
    long rt_priority = 0, policy = 0;
    for (int n = 3; n <= 41 && fields >> f; ++n) {
      if (n == 40) rt_priority = std::atol(f.c_str());
      if (n == 41) policy = std::atol(f.c_str());
    }
    if ((policy == SCHED_FIFO || policy == SCHED_RR) && rt_priority > priority) return true;
  }
  return false;
}

// The performer is soft real time: a note-on must be handed to the stream before the next audio
// buffer starts. It asks for a low real-time priority (SCHED_FIFO 10, below JACK's, which defaults
// to 70 and up), but only when the audio threads are real-time themselves: above audio threads at
// normal priority (a JACK server with --no-realtime) a busy performer (a flood of MIDI) would take
// the CPU from them and cause the xruns it must never cause. Called after the stream started (the
// audio threads exist then). Returns how it runs, for the start line.
std::string make_performer_realtime(pthread_t thread) {
  constexpr int kPriority = 10;
  if (!other_threads_realtime_above(kPriority))
    return "at normal priority (the audio threads are not real-time, so neither is it)";
  sched_param sp{};
  sp.sched_priority = kPriority;
  if (::pthread_setschedparam(thread, SCHED_FIFO, &sp) != 0) return "at normal priority (no real-time permission)";
  return "real-time (SCHED_FIFO 10)";
}

// Linux: nice applies per thread (setpriority on a thread id), and threads started from this one
// inherit it. Best effort: a refusal leaves the priority as it was.
void lower_this_threads_priority() { ::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 10); }

}  // namespace gtr::app

#endif
