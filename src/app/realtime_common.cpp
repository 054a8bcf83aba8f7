#include "realtime_common.h"

#ifdef GTR_WITH_AUDIO

#include <algorithm>
#include <chrono>
#include <iostream>
#include <thread>

namespace gtr::app {

void set_output_device(const std::string& device, synth::AudioOutputOptions& options) {
  if (device.empty()) return;
  if (device.find_first_not_of("0123456789") == std::string::npos && device.size() < 9)
    options.device = static_cast<unsigned>(std::stoul(device));
  else
    options.device_name = device;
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

}  // namespace gtr::app

#endif
