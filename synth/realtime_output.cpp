#include "gtr/synth/realtime_output.h"

#include <RtAudio.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#ifdef GTR_HAVE_JACK
#include <jack/jack.h>
#endif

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
    throw InputError("audio API '" + name + "' is not compiled in (compiled: " + known + ")");
  }
  return api;
}

#ifdef GTR_HAVE_JACK
// RtAudio 5.2's own handler of a JACK server shutdown (jackShutdown) starts a thread that closes the
// stream while the JACK notification thread that called it is still printing to std::cerr; closing
// the client cancels that thread, asynchronously, mid-print. Seen under ThreadSanitizer: std::cerr
// left failed (every later message lost: `guitarist live` ended with status 1 and not a word) or
// the program terminated; and that close racing ours crashed in jack_client_close. So
// RealtimeOutput replaces RtAudio's shutdown callbacks on its client with its own, which only raise
// a flag; the main thread then abandons the dead stream (see ~RealtimeOutput).
//
// RtAudio keeps that client private: it is reached through RtAudio's protected members (a pointer
// to member named through a derived class, the language's own way in) and the first member of the
// JackHandle RtAudio.cpp keeps in stream_.apiHandle (`jack_client_t* client`, RtAudio 4 to 5.2).
struct RtAudioApi : RtAudio {
  static RtApi* of(RtAudio& audio) { return audio.*(&RtAudioApi::rtapi_); }
};
struct RtApiHandle : RtApi {
  static void* of(RtApi& api) { return (api.*(&RtApiHandle::stream_)).apiHandle; }
};
jack_client_t* rtaudio_jack_client(RtAudio& audio) {
  if (audio.getCurrentApi() != RtAudio::UNIX_JACK || !audio.isStreamOpen()) return nullptr;
  RtApi* api = RtAudioApi::of(audio);
  void* handle = api ? RtApiHandle::of(*api) : nullptr;
  return handle ? *static_cast<jack_client_t**>(handle) : nullptr;
}
// JACK's notification or process thread: a flag, nothing else. JACK2 calls the info callback the
// first time it shuts a client down and the plain one (RtAudio's, unless replaced) if it does so
// again from its other thread: both are ours.
void on_jack_shutdown(void* gone) { static_cast<std::atomic<bool>*>(gone)->store(true, std::memory_order_release); }
void on_jack_info_shutdown(jack_status_t, const char*, void* gone) { on_jack_shutdown(gone); }

// RtAudio 5.2 names its JACK ports "outport 0", "outport 1" (a space, no side); patchbays and
// session managers expect "out_left" / "out_right". Renamed before startStream, which connects
// them by their names as they are then. A port that refuses keeps RtAudio's name.
void name_jack_ports(jack_client_t* client, unsigned channels) {
  const std::string prefix = std::string(jack_get_client_name(client)) + ":outport ";
  for (unsigned c = 0; c < channels; ++c) {
    jack_port_t* port = jack_port_by_name(client, (prefix + std::to_string(c)).c_str());
    if (!port || !jack_port_is_mine(client, port)) continue;
    const std::string name = channels == 1   ? "out"
                             : channels == 2 ? (c == 0 ? "out_left" : "out_right")
                                             : "out_" + std::to_string(c + 1);
    jack_port_rename(client, port, name.c_str());
  }
}
#endif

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
  std::atomic<bool> server_gone{false};  // set by JACK's notification thread

  // Stops the stream. Over JACK, RtAudio 5's stopStream() "drains" by waiting on a condition the
  // callback signals two periods later, with a mutex it never locked: a lost wake-up (the signal
  // before the wait) hangs it forever, as it did every time under ThreadSanitizer. JACK holds no
  // audio beyond the period being computed, so there is nothing to drain: abortStream() deactivates
  // the client at once (jack_deactivate waits for the running cycle). Other APIs drain real
  // buffers, so they keep stopStream(); the caller has already waited out the sound's tail.
  // A stream whose JACK server is gone is left alone (see the destructor).
  void halt() {
    if (!audio.isStreamRunning() || server_gone.load(std::memory_order_acquire)) return;
    if (audio.getCurrentApi() == RtAudio::UNIX_JACK)
      audio.abortStream();
    else
      audio.stopStream();
  }
};

RealtimeOutput::RealtimeOutput(const SynthConfig& config, const AudioOutputOptions& options) {
  try {
    impl_ = std::make_unique<Impl>(config, options);
    RtAudio& audio = impl_->audio;
    // Over JACK every query opens and closes a client of its own (RtAudio 5.2): counting the
    // devices and asking for the default (which counts and probes device 0, the only one it marks
    // default, and else falls back to 0) took 0.2 s of `play`'s start. Its default is device 0;
    // openStream refuses a server with no device.
    const bool jack = audio.getCurrentApi() == RtAudio::UNIX_JACK;
    const bool named = options.device || !options.device_name.empty();
    if (!(jack && !named) && audio.getDeviceCount() == 0) throw std::runtime_error("audio: no output device found");
    RtAudio::StreamParameters out;
    out.deviceId = jack && !named ? 0 : audio.getDefaultOutputDevice();
    if (options.device) {
      if (*options.device >= audio.getDeviceCount())
        throw InputError("no audio device " + std::to_string(*options.device) + " (" +
                         std::to_string(audio.getDeviceCount()) + " devices)");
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
      if (!found) throw InputError("no audio output device named like '" + options.device_name + "'");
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
#ifdef GTR_HAVE_JACK
    if (jack_client_t* client = rtaudio_jack_client(audio)) {
      jack_on_shutdown(client, &on_jack_shutdown, &impl_->server_gone);
      jack_on_info_shutdown(client, &on_jack_info_shutdown, &impl_->server_gone);
      name_jack_ports(client, out.nChannels);
    }
#endif
  } catch (const RtAudioError& e) {
    throw std::runtime_error(std::string("audio: ") + e.what());
  }
}

RealtimeOutput::~RealtimeOutput() {
  if (!impl_) return;
  if (impl_->server_gone.load(std::memory_order_acquire)) {
    // Closing a client whose server died is JACK2's least trodden path: closed here while RtAudio's
    // own handler was closing it too, it crashed (a virtual call through the freed client, 2 runs
    // in 6 of PlayJack.KillingTheJackServer...), and others report jack_client_close blocking for
    // ever after a shutdown. The program is about to end with an error anyway: the dead stream is
    // abandoned, not closed, and kept reachable (so a leak checker does not count it).
    static auto* abandoned = new std::vector<std::unique_ptr<Impl>>;  // never destroyed, even at exit
    abandoned->push_back(std::move(impl_));
    return;
  }
  try {
    impl_->halt();
    if (impl_->audio.isStreamOpen()) impl_->audio.closeStream();
  } catch (const RtAudioError&) {
    // Closing a broken device: nothing more to do.
  }
}

void RealtimeOutput::start() {
  // A busy JACK server can time out a client's activation while the client's side is already marked
  // active (the server did activate it, only its answer came late): a second startStream then
  // finds it active and connects the ports. Seen on a loaded machine with the dummy driver; a
  // device that really refuses fails every attempt, with RtAudio's own message.
  constexpr int kAttempts = 3;
  for (int attempt = 1;; ++attempt) {
    try {
      impl_->audio.startStream();
      return;
    } catch (const RtAudioError& e) {
      if (attempt == kAttempts || impl_->audio.isStreamRunning() || !impl_->audio.isStreamOpen())
        throw std::runtime_error(std::string("audio: ") + e.what());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100 * attempt));
  }
}

void RealtimeOutput::stop() {
  try {
    impl_->halt();
  } catch (const RtAudioError& e) {
    throw std::runtime_error(std::string("audio: ") + e.what());
  }
}

bool RealtimeOutput::push(const SoundEvent& event) noexcept { return impl_->engine.push(event); }
double RealtimeOutput::time_s() const noexcept { return impl_->engine.time_s(); }
bool RealtimeOutput::server_gone() const noexcept { return impl_->server_gone.load(std::memory_order_acquire); }
double RealtimeOutput::latency_s() const noexcept {
  return 2.0 * static_cast<double>(impl_->buffer_frames) / impl_->rate;
}
std::uint64_t RealtimeOutput::late_events() const noexcept { return impl_->engine.late_events(); }
unsigned RealtimeOutput::buffer_frames() const noexcept { return impl_->buffer_frames; }
std::string RealtimeOutput::api_name() const { return RtAudio::getApiName(impl_->audio.getCurrentApi()); }

}  // namespace gtr::synth
