#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <thread>

#include "gtr/core/spsc_queue.h"
#include "gtr/synth/stream_engine.h"

// Global operator new/delete replaced for this test program: allocations made on a thread while
// its flag is set are counted, so a test can prove the audio callback never allocates.
namespace {
thread_local bool t_counting = false;
std::atomic<long> g_allocations{0};
}  // namespace

// GCC flags free() in a replacement operator delete as mismatched; here it is the point.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (t_counting) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (t_counting) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept {
  if (p && t_counting) g_allocations.fetch_add(1, std::memory_order_relaxed);
  std::free(p);
}
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }
#pragma GCC diagnostic pop

using namespace gtr;

namespace {

// A fixed piece: every string, all three kinds, re-plucks and damps, over `seconds`.
std::vector<SoundEvent> event_stream(double seconds) {
  std::vector<SoundEvent> ev;
  const int open[6] = {64, 59, 55, 50, 45, 40};
  int step = 0;
  for (double t = 0.0; t < seconds; t += 0.0371, ++step) {
    const int s = 1 + (step * 5) % 6;
    const int fret = (step * 7) % 13;
    const SoundKind kind = step % 11 == 10 ? SoundKind::kMute : step % 7 == 6 ? SoundKind::kDamp : SoundKind::kPluck;
    ev.push_back({t, s, open[s - 1] + fret, 0.3f + 0.07f * static_cast<float>(step % 10), kind});
  }
  return ev;
}

}  // namespace

TEST(SpscQueue, FifoFullAndEmpty) {
  SpscQueue<int> q(3);  // rounds up to 4
  EXPECT_EQ(q.capacity(), 4u);
  int v = 0;
  EXPECT_FALSE(q.pop(v));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(q.push(i));
  EXPECT_FALSE(q.push(99));
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(q.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(q.pop(v));
}

TEST(SpscQueue, TwoThreadsKeepOrderAndLoseNothing) {
  SpscQueue<std::uint64_t> q(64);
  constexpr std::uint64_t kCount = 50000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount;) {
      if (q.push(i))
        ++i;
      else
        std::this_thread::yield();
    }
  });
  std::uint64_t expected = 0, v = 0;
  while (expected < kCount) {
    if (q.pop(v)) {
      ASSERT_EQ(v, expected++);
    } else {
      std::this_thread::yield();
    }
  }
  producer.join();
}

TEST(AllocationCounter, SeesAnAllocationOnTheFlaggedThread) {
  const long before = g_allocations.load();
  t_counting = true;
  auto* p = new int(3);
  delete p;
  t_counting = false;
  EXPECT_EQ(g_allocations.load() - before, 2);
}

// The real-time path (events through the queue, the callback block by block, mixed block sizes)
// gives exactly the offline render's samples, and the callback allocates nothing while events
// stream in from another thread.
TEST(StreamEngine, CallbackMatchesOfflineBitExactlyAndNeverAllocates) {
  synth::SynthConfig config;
  config.sample_rate = 44100.0;
  const auto events = event_stream(4.0);
  const double tail_s = 1.0;
  const auto offline = synth::render_offline(events, config, tail_s);

  synth::StreamEngine engine(config, synth::StreamOptions{64, 512, 1, 8192});  // small queue: it fills
  std::atomic<std::size_t> pushed{0};
  std::thread producer([&] {
    for (const SoundEvent& e : events) {
      while (!engine.push(e)) std::this_thread::yield();
      pushed.store(pushed.load() + 1, std::memory_order_release);
    }
  });

  std::vector<float> live(offline.size() + 8192, 0.0f);
  const std::size_t sizes[] = {64, 256, 100, 1, 512, 37, 1024, 333};
  const long before = g_allocations.load();
  std::size_t pos = 0, block = 0;
  while (pos < offline.size()) {
    const std::size_t n = std::min(sizes[block++ % 8], offline.size() - pos);
    // A real stream would be late if the producer fell behind; here the test waits (outside the
    // counted region) until every event due in this block has been pushed.
    const double block_end_s = static_cast<double>(pos + n) / config.sample_rate;
    while (true) {
      const std::size_t p = pushed.load(std::memory_order_acquire);
      if (p == events.size() || events[p].time_s > block_end_s + 0.01) break;
      std::this_thread::yield();
    }
    t_counting = true;
    synth::rtaudio_render_callback(live.data() + pos, nullptr, static_cast<unsigned>(n), 0.0, 0, &engine);
    t_counting = false;
    pos += n;
  }
  producer.join();
  EXPECT_EQ(g_allocations.load() - before, 0) << "the audio callback allocated";
  EXPECT_EQ(engine.late_events(), 0u);
  live.resize(offline.size());
  ASSERT_EQ(live.size(), offline.size());
  std::size_t first_diff = offline.size();
  for (std::size_t i = 0; i < offline.size(); ++i)
    if (live[i] != offline[i]) {
      first_diff = i;
      break;
    }
  EXPECT_EQ(first_diff, offline.size()) << "real-time and offline differ from frame " << first_diff;
  EXPECT_EQ(engine.frames_rendered(), offline.size());
}

TEST(StreamEngine, InterleavedChannelsCarryTheMonoSynth) {
  synth::SynthConfig config;
  const auto events = event_stream(0.5);
  const auto offline = synth::render_offline(events, config, 0.2);
  synth::StreamEngine engine(config, synth::StreamOptions{4096, 512, 2, 100});  // blocks split inside
  for (const SoundEvent& e : events) ASSERT_TRUE(engine.push(e));
  std::vector<float> stereo(offline.size() * 2);
  for (std::size_t pos = 0; pos < offline.size(); pos += 480) {
    const std::size_t n = std::min<std::size_t>(480, offline.size() - pos);
    engine.render_interleaved(stereo.data() + 2 * pos, n);
  }
  for (std::size_t i = 0; i < offline.size(); ++i) {
    ASSERT_EQ(stereo[2 * i], offline[i]) << i;
    ASSERT_EQ(stereo[2 * i + 1], offline[i]) << i;
  }
}

TEST(StreamEngine, LateEventsAreAppliedAtTheNextBlockAndCounted) {
  synth::SynthConfig config;
  synth::StreamEngine engine(config);
  std::vector<float> buf(256);
  engine.render(buf.data(), buf.size());
  ASSERT_TRUE(engine.push({0.0, 1, 64, 0.8f, SoundKind::kPluck}));  // time 0, but 256 frames have passed
  engine.render(buf.data(), buf.size());
  EXPECT_EQ(engine.late_events(), 1u);
  float peak = 0.0f;
  for (float v : buf) peak = std::max(peak, std::fabs(v));
  EXPECT_GT(peak, 0.01f);
}
