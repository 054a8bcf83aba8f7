// Live MIDI input over a real (dummy-driver) JACK server: messages sent by a second client arrive
// as plain structs through the queue, in order, and a full queue counts drops instead of blocking;
// and the callback alone, as a JACK-like thread calls and cancels it.
#include <gtest/gtest.h>
#include <pthread.h>
#include <rtmidi/RtMidi.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <thread>
#include <vector>

#include "gtr/core/error.h"
#include "gtr/midi/live_input.h"
#include "jack_cancel.h"
#include "jack_server.h"
#include "never_destroyed.h"

using namespace gtr;
using namespace std::chrono_literals;

namespace {

// Finds the output-side port index of `needle` for an RtMidiOut.
int find_port(RtMidiOut& out, const std::string& needle) {
  for (unsigned i = 0; i < out.getPortCount(); ++i)
    if (out.getPortName(i).find(needle) != std::string::npos) return static_cast<int>(i);
  return -1;
}

template <typename F>
bool wait_for(F done, std::chrono::milliseconds limit = 3000ms) {
  auto until = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(2ms);
  }
  return true;
}

// Connects `out` to `in` and waits until a probe message has really come through: a JACK
// connection takes effect some cycles after the call, and what is sent before it is lost, so a
// fixed sleep is a race on a loaded machine. The probes are drained before returning.
void connect_and_wait(RtMidiOut& out, unsigned port, midi::LiveMidiInput& in) {
  out.openPort(port);
  const std::size_t before = in.received();
  std::vector<unsigned char> probe{0x90, 0, 1};
  const bool through = wait_for(
      [&] {
        out.sendMessage(&probe);
        std::this_thread::sleep_for(8ms);
        return in.received() > before;
      },
      5000ms);
  ASSERT_TRUE(through) << "no message came through the JACK connection in 5 s";
  std::this_thread::sleep_for(30ms);  // probes still in flight
  midi::LiveMidiMessage m;
  while (in.pop(m)) {
  }
}

}  // namespace

TEST(LiveInput, RejectsAnUnknownApiName) { EXPECT_THROW(midi::parse_midi_api("coreaudio"), InputError); }

TEST(LiveInput, MessagesFromAnotherJackClientArriveInOrder) {
  test::JackServer jack;
  ASSERT_TRUE(jack.ok()) << "jackd -d dummy did not start (scripts/install-deps.sh installs jackd2)";
  midi::LiveMidiInput in(midi::MidiApi::kJack, "guitarist");
  in.open_virtual("midi_in");
  // Never destroyed: RtMidi 5.0's ~MidiOutJack frees its ring buffer before it closes its JACK
  // client, so the client's process thread can read freed memory (a SIGSEGV in
  // jack_ringbuffer_peek, seen here about once in 15 runs). The test's process ends right after.
  RtMidiOut& out = *test::never_destroyed(new RtMidiOut(RtMidi::UNIX_JACK, "sender"));
  const int port = find_port(out, "guitarist");
  ASSERT_GE(port, 0) << "the virtual port is not visible to other JACK clients";
  connect_and_wait(out, static_cast<unsigned>(port), in);
  if (HasFatalFailure()) return;
  const std::size_t dropped_before = in.dropped();
  for (int i = 0; i < 20; ++i) {
    std::vector<unsigned char> on{0x90, static_cast<unsigned char>(60 + i), 100};
    out.sendMessage(&on);
    std::vector<unsigned char> off{0x80, static_cast<unsigned char>(60 + i), 0};
    out.sendMessage(&off);
    std::this_thread::sleep_for(3ms);
  }
  std::vector<midi::LiveMidiMessage> got;
  ASSERT_TRUE(wait_for([&] {
    midi::LiveMidiMessage m;
    while (in.pop(m)) got.push_back(m);
    return got.size() >= 40;
  })) << "got "
      << got.size();
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(got[2 * i].status, 0x90);
    EXPECT_EQ(got[2 * i].data1, 60 + i);
    EXPECT_EQ(got[2 * i].data2, 100);
    EXPECT_EQ(got[2 * i + 1].status, 0x80);
    EXPECT_EQ(got[2 * i].size, 3);
  }
  for (std::size_t i = 1; i < got.size(); ++i) EXPECT_GE(got[i].arrival_s, got[i - 1].arrival_s);
  EXPECT_EQ(in.dropped(), dropped_before);
}

TEST(LiveInput, AFullQueueCountsDropsAndNeverBlocks) {
  test::JackServer jack;
  ASSERT_TRUE(jack.ok()) << "jackd -d dummy did not start (scripts/install-deps.sh installs jackd2)";
  midi::LiveMidiInput in(midi::MidiApi::kJack, "guitarist", 16);
  in.open_virtual("midi_in");
  // Never destroyed: RtMidi 5.0's ~MidiOutJack frees its ring buffer before it closes its JACK
  // client, so the client's process thread can read freed memory (a SIGSEGV in
  // jack_ringbuffer_peek, seen here about once in 15 runs). The test's process ends right after.
  RtMidiOut& out = *test::never_destroyed(new RtMidiOut(RtMidi::UNIX_JACK, "sender"));
  const int port = find_port(out, "guitarist");
  ASSERT_GE(port, 0);
  connect_and_wait(out, static_cast<unsigned>(port), in);
  if (HasFatalFailure()) return;
  const std::size_t received_before = in.received(), dropped_before = in.dropped();
  for (int i = 0; i < 100; ++i) {
    std::vector<unsigned char> on{0x90, 64, 90};
    out.sendMessage(&on);
  }
  ASSERT_TRUE(wait_for([&] { return in.received() >= received_before + 100; }));
  std::size_t popped = 0;
  midi::LiveMidiMessage m;
  while (in.pop(m)) ++popped;
  EXPECT_EQ(popped, 16u);
  EXPECT_EQ(in.dropped() - dropped_before, 100u - 16u);
}

// The callback alone, no server: the first three bytes of a message are copied at once, empty and
// null messages ignored, a full queue counted.
TEST(LiveInput, TheCallbackCopiesAMessageAndCountsWhatAFullQueueDrops) {
  midi::LiveMidiSink sink(2);
  std::vector<unsigned char> on{0x91, 60, 100, 7};
  std::vector<unsigned char> empty;
  midi::rtmidi_input_callback(0.0, &on, &sink);
  midi::rtmidi_input_callback(0.0, &empty, &sink);
  midi::rtmidi_input_callback(0.0, nullptr, &sink);
  on[1] = 61;
  midi::rtmidi_input_callback(0.0, &on, &sink);
  midi::rtmidi_input_callback(0.0, &on, &sink);
  EXPECT_EQ(sink.received(), 3u);
  EXPECT_EQ(sink.dropped(), 1u);
  midi::LiveMidiMessage m;
  ASSERT_TRUE(sink.pop(m));
  EXPECT_EQ(m.size, 3u);
  EXPECT_EQ(m.status, 0x91);
  EXPECT_EQ(m.data1, 60);
  EXPECT_EQ(m.data2, 100);
  EXPECT_GT(m.arrival_s, 0.0);
  ASSERT_TRUE(sink.pop(m));
  EXPECT_EQ(m.data1, 61);
  EXPECT_FALSE(sink.pop(m));
}

// JACK cancels a client's process thread asynchronously when the client closes, wherever it is; a
// cancel landing in a frame with an exception table ends the program (std::terminate; the audio
// callback's StreamEngineDeathTest). Here a thread set up like JACK's calls the MIDI callback over
// and over (full and empty messages, a queue nobody drains) and is cancelled at a different moment
// each time: every time it must end cancelled, the program still running.
namespace {
struct MidiState {
  midi::LiveMidiSink sink{64};  // nobody drains it: most pushes find it full
  std::vector<unsigned char> message;
};
int cancel_the_midi_thread_mid_message(int trials, bool empty) {
  return test::cancel_jack_like_threads(
      trials, 13,
      [empty] {
        auto s = std::make_unique<MidiState>();
        if (!empty) s->message = {0x90, 64, 90};
        return s;
      },
      +[](MidiState* s) { midi::rtmidi_input_callback(0.0, &s->message, &s->sink); });
}
}  // namespace

TEST(LiveInputDeathTest, AJackStyleCancelOfTheMidiThreadNeverLandsInsideThePush) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(std::exit(cancel_the_midi_thread_mid_message(100, false)), ::testing::ExitedWithCode(0), "");
  EXPECT_EXIT(std::exit(cancel_the_midi_thread_mid_message(100, true)), ::testing::ExitedWithCode(0), "");
}
