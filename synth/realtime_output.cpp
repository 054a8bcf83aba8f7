#include "gtr/synth/realtime_output.h"

#include <RtAudio.h>

#include <stdexcept>

#include "gtr/core/error.h"
#include "gtr/synth/stream_engine.h"

namespace gtr::synth {

namespace {

RtAudio::Api api_by_name(const std::string& name) {
  if (name.empty()) return RtAudio::UNSPECIFIED;
  const RtAudio::Api api = RtAudio::getCompiledApiByName(name);
  if (api == RtAudio::UNSPECIFIED) {
    std::vector<RtAudio::Api> apis;
    RtAudio::getCompiledApi(apis);
    std::string known;
    for (RtAudio::Api a : apis) known += (known.empty() ? "" : ", ") + RtAudio::getApiName(a);
    throw InputError("--audio-api: '" + name + "' is not a compiled audio API (compiled: " + known + ")");
  }
  return api;
}

}  // namespace

std::vector<AudioDevice> list_output_devices(const std::string& api) {
  std::vector<AudioDevice> out;
  try {
    RtAudio audio(api_by_name(api));
    const unsigned n = audio.getDeviceCount();
    for (unsigned id = 0; id < n; ++id) {
      const RtAudio::DeviceInfo info = audio.getDeviceInfo(id);
      if (!info.probed || info.outputChannels == 0) continue;
      out.push_back({id, info.name, info.outputChannels, info.isDefaultOutput});
    }
  } catch (const RtAudioError& e) {
    throw std::runtime_error(std::string("audio: ") + e.what());
  }
  return out;
}

struct RealtimeOutput::Impl {
  Impl(const SynthConfig& config, const AudioOutputOptions& o)
      : engine(config, StreamOptions{o.queue_capacity, 512, o.channels, 8192}), audio(api_by_name(o.api)) {}
  StreamEngine engine;
  RtAudio audio;
  unsigned buffer_frames = 0;
  double rate = 48000.0;
};

RealtimeOutput::RealtimeOutput(const SynthConfig& config, const AudioOutputOptions& options) {
  try {
    impl_ = std::make_unique<Impl>(config, options);
    RtAudio& audio = impl_->audio;
    if (audio.getDeviceCount() == 0) throw std::runtime_error("audio: no output device found");
    RtAudio::StreamParameters out;
    out.deviceId = audio.getDefaultOutputDevice();
    if (options.device) {
      if (*options.device >= audio.getDeviceCount())
        throw InputError("--device: no audio device " + std::to_string(*options.device));
      out.deviceId = *options.device;
    } else if (!options.device_name.empty()) {
      bool found = false;
      for (unsigned id = 0; id < audio.getDeviceCount() && !found; ++id) {
        const RtAudio::DeviceInfo info = audio.getDeviceInfo(id);
        if (info.probed && info.outputChannels > 0 && info.name.find(options.device_name) != std::string::npos) {
          out.deviceId = id;
          found = true;
        }
      }
      if (!found) throw InputError("--device: no output device named like '" + options.device_name + "'");
    }
    out.nChannels = impl_->engine.channels();
    out.firstChannel = 0;
    RtAudio::StreamOptions stream;
    stream.streamName = options.stream_name;
    stream.flags = RTAUDIO_SCHEDULE_REALTIME;
    unsigned frames = options.buffer_frames;
    impl_->rate = impl_->engine.sample_rate();
    audio.openStream(&out, nullptr, RTAUDIO_FLOAT32, static_cast<unsigned>(impl_->rate), &frames,
                     &rtaudio_render_callback, &impl_->engine, &stream);
    impl_->buffer_frames = frames;
  } catch (const RtAudioError& e) {
    throw std::runtime_error(std::string("audio: ") + e.what());
  }
}

RealtimeOutput::~RealtimeOutput() {
  if (!impl_) return;
  try {
    if (impl_->audio.isStreamRunning()) impl_->audio.stopStream();
    if (impl_->audio.isStreamOpen()) impl_->audio.closeStream();
  } catch (const RtAudioError&) {
    // Closing a broken device: nothing more to do.
  }
}

void RealtimeOutput::start() {
  try {
    impl_->audio.startStream();
  } catch (const RtAudioError& e) {
    throw std::runtime_error(std::string("audio: ") + e.what());
  }
}

void RealtimeOutput::stop() {
  try {
    if (impl_->audio.isStreamRunning()) impl_->audio.stopStream();
  } catch (const RtAudioError& e) {
    throw std::runtime_error(std::string("audio: ") + e.what());
  }
}

bool RealtimeOutput::push(const SoundEvent& event) noexcept { return impl_->engine.push(event); }
double RealtimeOutput::time_s() const noexcept { return impl_->engine.time_s(); }
double RealtimeOutput::latency_s() const noexcept {
  return 2.0 * static_cast<double>(impl_->buffer_frames) / impl_->rate;
}
std::uint64_t RealtimeOutput::late_events() const noexcept { return impl_->engine.late_events(); }
unsigned RealtimeOutput::buffer_frames() const noexcept { return impl_->buffer_frames; }
std::string RealtimeOutput::api_name() const { return RtAudio::getApiName(impl_->audio.getCurrentApi()); }

}  // namespace gtr::synth
