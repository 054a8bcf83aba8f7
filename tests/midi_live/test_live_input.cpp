// Live MIDI input over a real (dummy-driver) JACK server: messages sent by a second client arrive
// as plain structs through the queue, in order, and a full queue counts drops instead of blocking.
#include <gtest/gtest.h>
#include <rtmidi/RtMidi.h>

#include <chrono>
#include <thread>

#include "gtr/core/error.h"
#include "gtr/midi/live_input.h"
#include "jack_server.h"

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

}  // namespace

TEST(LiveInput, RejectsAnUnknownApiName) { EXPECT_THROW(midi::parse_midi_api("coreaudio"), InputError); }

TEST(LiveInput, MessagesFromAnotherJackClientArriveInOrder) {
  test::JackServer jack;
  ASSERT_TRUE(jack.ok()) << "jackd -d dummy did not start (scripts/install-deps.sh installs jackd2)";
  midi::LiveMidiInput in(midi::MidiApi::kJack, "guitarist");
  in.open_virtual("midi_in");
  RtMidiOut out(RtMidi::UNIX_JACK, "sender");
  const int port = find_port(out, "guitarist");
  ASSERT_GE(port, 0) << "the virtual port is not visible to other JACK clients";
  out.openPort(static_cast<unsigned>(port));
  std::this_thread::sleep_for(50ms);  // let JACK settle the connection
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
  })) << "got " << got.size();
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(got[2 * i].status, 0x90);
    EXPECT_EQ(got[2 * i].data1, 60 + i);
    EXPECT_EQ(got[2 * i].data2, 100);
    EXPECT_EQ(got[2 * i + 1].status, 0x80);
    EXPECT_EQ(got[2 * i].size, 3);
  }
  for (std::size_t i = 1; i < got.size(); ++i) EXPECT_GE(got[i].arrival_s, got[i - 1].arrival_s);
  EXPECT_EQ(in.dropped(), 0u);
}

TEST(LiveInput, AFullQueueCountsDropsAndNeverBlocks) {
  test::JackServer jack;
  ASSERT_TRUE(jack.ok()) << "jackd -d dummy did not start (scripts/install-deps.sh installs jackd2)";
  midi::LiveMidiInput in(midi::MidiApi::kJack, "guitarist", 16);
  in.open_virtual("midi_in");
  RtMidiOut out(RtMidi::UNIX_JACK, "sender");
  const int port = find_port(out, "guitarist");
  ASSERT_GE(port, 0);
  out.openPort(static_cast<unsigned>(port));
  std::this_thread::sleep_for(50ms);
  for (int i = 0; i < 100; ++i) {
    std::vector<unsigned char> on{0x90, 64, 90};
    out.sendMessage(&on);
  }
  ASSERT_TRUE(wait_for([&] { return in.received() >= 100; }));
  std::size_t popped = 0;
  midi::LiveMidiMessage m;
  while (in.pop(m)) ++popped;
  EXPECT_EQ(popped, 16u);
  EXPECT_EQ(in.dropped(), 100u - 16u);
}
