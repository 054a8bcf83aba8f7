#include "gtr/midi/live_input.h"

#include <rtmidi/RtMidi.h>

#include <chrono>
#include <mutex>

#include "gtr/core/error.h"
#include "gtr/core/uncancellable.h"

namespace gtr::midi {

struct LiveMidiInput::Impl {
  std::unique_ptr<RtMidiIn> in;
  mutable std::mutex error_mutex;  // the error callback is not on the real-time path
  std::string last_error;
};

namespace {

double monotonic_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void on_error(RtMidiError::Type, const std::string& text, void* user) {
  auto* impl = static_cast<LiveMidiInput::Impl*>(user);
  std::lock_guard lock(impl->error_mutex);
  impl->last_error = text;
}

}  // namespace

MidiApi parse_midi_api(const std::string& text) {
  if (text == "jack") return MidiApi::kJack;
  if (text == "alsa") return MidiApi::kAlsa;
  throw InputError("MIDI API '" + text + "' is not one of jack, alsa");
}

LiveMidiInput::LiveMidiInput(MidiApi api, const std::string& client_name, std::size_t queue_capacity)
    : impl_(std::make_unique<Impl>()), sink_(queue_capacity) {
  const RtMidi::Api rt = api == MidiApi::kJack ? RtMidi::UNIX_JACK : RtMidi::LINUX_ALSA;
  try {
    impl_->in = std::make_unique<RtMidiIn>(rt, client_name, 1024);
  } catch (const RtMidiError& e) {
    throw InputError(std::string("MIDI input (") + (api == MidiApi::kJack ? "jack" : "alsa") + "): " + e.getMessage());
  }
  impl_->in->setErrorCallback(&on_error, impl_.get());
  impl_->in->ignoreTypes(true, true, true);  // sysex, timing clock, active sensing: not ours
  impl_->in->setCallback(&rtmidi_input_callback, &sink_);
}

LiveMidiInput::~LiveMidiInput() {
  // RtMidi's cancelCallback() and closePort() only set flags its input thread may be past already
  // (JACK's process thread can still be inside the callback, pushing into sink_). Destroying the
  // RtMidiIn closes its client, which stops and joins that thread: only then may sink_ go. Found by
  // ThreadSanitizer (the queue's delete[] racing a push at `live` shutdown).
  if (impl_ && impl_->in) {
    impl_->in->cancelCallback();
    impl_->in.reset();
  }
}

std::vector<std::string> LiveMidiInput::port_names() const {
  std::vector<std::string> names;
  const unsigned n = impl_->in->getPortCount();
  for (unsigned i = 0; i < n; ++i) names.push_back(impl_->in->getPortName(i));
  return names;
}

void LiveMidiInput::open_virtual(const std::string& port_name) {
  try {
    impl_->in->openVirtualPort(port_name);
  } catch (const RtMidiError& e) {
    throw InputError("MIDI input: cannot open virtual port '" + port_name + "': " + e.getMessage());
  }
}

void LiveMidiInput::open_port(const std::string& name_or_index) {
  const auto names = port_names();
  int index = -1;
  if (!name_or_index.empty() && name_or_index.find_first_not_of("0123456789") == std::string::npos &&
      name_or_index.size() < 6)
    index = std::stoi(name_or_index);
  else
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i].find(name_or_index) != std::string::npos) {
        index = static_cast<int>(i);
        break;
      }
  if (index < 0 || index >= static_cast<int>(names.size()))
    throw InputError("no MIDI input port '" + name_or_index + "' (" + std::to_string(names.size()) + " ports)");
  try {
    impl_->in->openPort(static_cast<unsigned>(index), "midi_in");
  } catch (const RtMidiError& e) {
    throw InputError("cannot open MIDI input port '" + names[static_cast<std::size_t>(index)] + "': " + e.getMessage());
  }
}

std::string LiveMidiInput::last_error() const {
  std::lock_guard lock(impl_->error_mutex);
  return impl_->last_error;
}

void LiveMidiSink::push(const unsigned char* bytes, std::size_t size, double arrival_s) noexcept {
  LiveMidiMessage m;  // a plain copy at once: nothing downstream touches RtMidi's vector
  m.arrival_s = arrival_s;
  m.size = static_cast<std::uint8_t>(size > 3 ? 3 : size);
  m.status = bytes[0];
  if (m.size > 1) m.data1 = bytes[1];
  if (m.size > 2) m.data2 = bytes[2];
  received_.fetch_add(1, std::memory_order_relaxed);
  if (!queue_.push(m)) dropped_.fetch_add(1, std::memory_order_relaxed);
}

namespace {

// Runs with cancellation deferred, so it may have any frame. No allocation, no locks.
[[gnu::noinline]] void push_deferred(LiveMidiSink* sink, const std::vector<unsigned char>* message) noexcept {
  if (!message || message->empty()) return;
  sink->push(message->data(), message->size(), monotonic_s());
}

}  // namespace

void rtmidi_input_callback(double, std::vector<unsigned char>* message, void* sink) {
  call_uncancellable(&push_deferred, static_cast<LiveMidiSink*>(sink),
                     static_cast<const std::vector<unsigned char>*>(message));
}

}  // namespace gtr::midi
