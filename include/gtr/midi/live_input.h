// Live MIDI input through RtMidi (JACK or ALSA), for `guitarist live`. Built only with
// GTR_WITH_LIVE_MIDI.
//
// Threads: construct, open and close on the main thread. RtMidi calls its callback on its own
// thread; that callback copies each channel message at once into a plain LiveMidiMessage and
// pushes it onto a lock-free single-producer single-consumer queue (nothing downstream touches
// RtMidi's vectors). Exactly one consumer thread calls `pop`. Messages that find the queue full
// are counted in `dropped()`, never blocked on.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "gtr/core/spsc_queue.h"

namespace gtr::midi {

struct LiveMidiMessage {
  double arrival_s = 0.0;   // seconds on the monotonic clock (steady_clock) when RtMidi handed it over
  std::uint8_t status = 0;  // with the channel in the low nibble
  std::uint8_t data1 = 0;
  std::uint8_t data2 = 0;
  std::uint8_t size = 0;  // 1..3 bytes used
};

// Where RtMidi's thread leaves the messages: a lock-free single-producer single-consumer queue and
// its counts. Exactly one producer (the callback below) and one consumer thread.
class LiveMidiSink {
 public:
  explicit LiveMidiSink(std::size_t queue_capacity) : queue_(queue_capacity) {}
  // Producer: the first three bytes of a message that arrived at `arrival_s` (steady clock), counted
  // as received, and as dropped when the queue is full (never blocked on).
  void push(const unsigned char* bytes, std::size_t size, double arrival_s) noexcept;
  // Consumer.
  bool pop(LiveMidiMessage& out) noexcept { return queue_.pop(out); }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t received() const noexcept { return received_.load(std::memory_order_relaxed); }

 private:
  SpscQueue<LiveMidiMessage> queue_;
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> received_{0};
};

// RtMidi's input callback (RtMidiIn::RtMidiCallback's signature): `sink` is a LiveMidiSink*; an
// empty or null message is ignored. It runs on RtMidi's thread, over JACK the client's process
// thread, which JACK cancels asynchronously when the client closes: the push runs with
// cancellation deferred (gtr/core/uncancellable.h) and this frame has no exception table. Declared
// here, without RtMidi, so tests drive it with no server.
void rtmidi_input_callback(double delta_s, std::vector<unsigned char>* message, void* sink);

enum class MidiApi { kJack, kAlsa };
MidiApi parse_midi_api(const std::string& text);  // "jack" | "alsa"; throws InputError otherwise

class LiveMidiInput {
 public:
  // `client_name` names the JACK client / ALSA client ("guitarist"). Throws InputError with a
  // one-line reason when the API is unavailable (e.g. no JACK server running).
  LiveMidiInput(MidiApi api, const std::string& client_name, std::size_t queue_capacity = 4096);
  ~LiveMidiInput();
  LiveMidiInput(const LiveMidiInput&) = delete;
  LiveMidiInput& operator=(const LiveMidiInput&) = delete;

  std::vector<std::string> port_names() const;
  // Opens a virtual input port that keyboards and sequencers connect to.
  void open_virtual(const std::string& port_name = "midi_in");
  // Connects to an existing output port, by index or by (a part of) its name.
  void open_port(const std::string& name_or_index);

  // Consumer thread only.
  bool pop(LiveMidiMessage& out) noexcept { return sink_.pop(out); }
  std::uint64_t dropped() const noexcept { return sink_.dropped(); }
  std::uint64_t received() const noexcept { return sink_.received(); }
  // The last error RtMidi reported through its error callback (main thread reads it).
  std::string last_error() const;

  struct Impl;  // RtMidi lives only in the .cpp

 private:
  std::unique_ptr<Impl> impl_;
  LiveMidiSink sink_;
};

}  // namespace gtr::midi
