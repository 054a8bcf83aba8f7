#include <cxxabi.h>
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <pthread.h>
#include <semaphore.h>
#include <sys/uio.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <new>
#include <thread>

#include "gtr/core/spsc_queue.h"
#include "gtr/synth/stream_engine.h"
#include "jack_cancel.h"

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

// Locks, prints and throws, counted the same way: this program defines the C library's and the C++
// runtime's entry points itself (the executable's definitions come first for every caller, the
// synth's code and libstdc++ alike; the target exports them, ENABLE_EXPORTS), counts the calls made
// on a flagged thread and forwards to the real function found with dlsym(RTLD_NEXT).
namespace {
std::atomic<long> g_locks{0}, g_prints{0}, g_throws{0};

// The next definition of `name` (the C library's, libstdc++'s), looked up once. No function-local
// static: its guard could itself lock.
template <typename F>
F real(std::atomic<void*>& slot, const char* name) {
  void* f = slot.load(std::memory_order_acquire);
  if (!f) {
    f = dlsym(RTLD_NEXT, name);
    if (!f) std::abort();
    slot.store(f, std::memory_order_release);
  }
  return reinterpret_cast<F>(f);
}
void count(std::atomic<long>& counter) {
  if (t_counting) counter.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#define GTR_FORWARD(counter, ret, name, params, args) \
  extern "C" ret name params {                        \
    count(counter);                                   \
    static std::atomic<void*> slot{nullptr};          \
    return real<ret(*) params>(slot, #name) args;     \
  }
GTR_FORWARD(g_locks, int, pthread_mutex_lock, (pthread_mutex_t * m), (m))
GTR_FORWARD(g_locks, int, pthread_mutex_trylock, (pthread_mutex_t * m), (m))
GTR_FORWARD(g_locks, int, pthread_mutex_timedlock, (pthread_mutex_t * m, const struct timespec* t), (m, t))
GTR_FORWARD(g_locks, int, pthread_rwlock_rdlock, (pthread_rwlock_t * l), (l))
GTR_FORWARD(g_locks, int, pthread_rwlock_wrlock, (pthread_rwlock_t * l), (l))
GTR_FORWARD(g_locks, int, pthread_spin_lock, (pthread_spinlock_t * l), (l))
GTR_FORWARD(g_locks, int, sem_wait, (sem_t * s), (s))
GTR_FORWARD(g_prints, ssize_t, write, (int fd, const void* buf, size_t n), (fd, buf, n))
GTR_FORWARD(g_prints, ssize_t, writev, (int fd, const struct iovec* iov, int n), (fd, iov, n))
GTR_FORWARD(g_prints, size_t, fwrite, (const void* p, size_t size, size_t n, FILE* f), (p, size, n, f))
GTR_FORWARD(g_prints, int, fputs, (const char* text, FILE* f), (text, f))
GTR_FORWARD(g_prints, int, puts, (const char* text), (text))
GTR_FORWARD(g_prints, int, fputc, (int c, FILE* f), (c, f))
GTR_FORWARD(g_prints, int, putc, (int c, FILE* f), (c, f))
GTR_FORWARD(g_prints, int, putchar, (int c), (c))
GTR_FORWARD(g_prints, int, fflush, (FILE * f), (f))
GTR_FORWARD(g_prints, int, vprintf, (const char* format, va_list ap), (format, ap))
GTR_FORWARD(g_prints, int, vfprintf, (FILE * f, const char* format, va_list ap), (f, format, ap))
#undef GTR_FORWARD

// The printf family is variadic: forwarded through the v- functions.
extern "C" int printf(const char* format, ...) {
  count(g_prints);
  static std::atomic<void*> slot{nullptr};
  const auto fn = real<int (*)(const char*, va_list)>(slot, "vprintf");
  va_list ap;
  va_start(ap, format);
  const int r = fn(format, ap);
  va_end(ap);
  return r;
}
extern "C" int fprintf(FILE* f, const char* format, ...) {
  count(g_prints);
  static std::atomic<void*> slot{nullptr};
  const auto fn = real<int (*)(FILE*, const char*, va_list)>(slot, "vfprintf");
  va_list ap;
  va_start(ap, format);
  const int r = fn(f, format, ap);
  va_end(ap);
  return r;
}

// A throw starts with __cxa_allocate_exception, then __cxa_throw (both from the compiler's code
// and from libstdc++'s own std::__throw_* helpers).
namespace __cxxabiv1 {
extern "C" void* __cxa_allocate_exception(std::size_t size) noexcept {
  count(g_throws);
  static std::atomic<void*> slot{nullptr};
  return real<void* (*)(std::size_t)>(slot, "__cxa_allocate_exception")(size);
}
extern "C" void __cxa_throw(void* object, std::type_info* type, void (*destructor)(void*)) {
  count(g_throws);
  using Throw = void (*)(void*, std::type_info*, void (*)(void*));
  static std::atomic<void*> slot{nullptr};
  real<Throw>(slot, "__cxa_throw")(object, type, destructor);
  std::abort();  // not reached: the real __cxa_throw does not return
}
}  // namespace __cxxabiv1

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

// The interposers see what they are meant to see, and only on the flagged thread.
TEST(CallCounter, SeesLocksPrintsAndThrowsOnTheFlaggedThread) {
  std::mutex m;
  FILE* null = std::fopen("/dev/null", "w");
  ASSERT_NE(null, nullptr);
  const long locks = g_locks.load(), prints = g_prints.load(), throws = g_throws.load();
  t_counting = true;
  { std::lock_guard<std::mutex> lock(m); }
  const bool got = m.try_lock();
  if (got) m.unlock();
  std::fprintf(null, "%d", 1);
  std::fwrite("x", 1, 1, null);
  std::fputs("x", null);
  const ssize_t w = write(-1, "x", 1);  // EBADF: a call, no output
  bool caught = false;
  try {
    throw std::runtime_error("counted");
  } catch (const std::exception&) {
    caught = true;
  }
  t_counting = false;
  std::fclose(null);
  EXPECT_TRUE(got);
  EXPECT_EQ(w, -1);
  EXPECT_TRUE(caught);
  EXPECT_EQ(g_locks.load() - locks, 2);    // lock, try_lock
  EXPECT_GE(g_prints.load() - prints, 4);  // fprintf, fwrite, fputs, write (and whatever they call)
  EXPECT_EQ(g_throws.load() - throws, 2);  // allocate the exception, throw it
  // Nothing counted on another thread.
  const long after = g_locks.load();
  std::thread([&] { std::lock_guard<std::mutex> lock(m); }).join();
  EXPECT_EQ(g_locks.load(), after);
}

// The real-time path (events through the queue, the callback block by block, mixed block sizes)
// gives exactly the offline render's samples, and the callback allocates, locks, prints and throws
// nothing while events stream in from another thread.
TEST(StreamEngine, CallbackMatchesOfflineBitExactlyAndNeverAllocatesLocksPrintsOrThrows) {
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
  const long before = g_allocations.load(), locks = g_locks.load(), prints = g_prints.load(), throws = g_throws.load();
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
  EXPECT_EQ(g_locks.load() - locks, 0) << "the audio callback locked";
  EXPECT_EQ(g_prints.load() - prints, 0) << "the audio callback printed or wrote";
  EXPECT_EQ(g_throws.load() - throws, 0) << "the audio callback threw";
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

// JACK2 runs a client's process thread with asynchronous cancellation and pthread_cancel()s it
// when the client is deactivated or closed, wherever it is (RtAudio's stop; RtAudio's own close when
// the JACK server dies). A cancel landing inside the noexcept render ended the program with
// std::terminate. Here a thread set up like JACK's renders block after block and is cancelled at a
// different moment each time: every time it must end cancelled, the program still running. With
// 256-frame blocks the cancel nearly always finds the thread inside the (deferred) render; with
// empty blocks, in the callback's own code around the render, which runs asynchronously
// cancellable: a cancel there ended the program under ASan (its use-after-scope cleanup gave that
// frame an exception table) once in ~40 runs of the 256-frame trials, and in 10 runs of 10 of these.
namespace {
struct AudioState {
  synth::StreamEngine engine{synth::SynthConfig{}, synth::StreamOptions{4096, 512, 2, 8192}};
  std::vector<float> out = std::vector<float>(2 * 256);
  unsigned frames = 0;
};
int cancel_the_audio_thread_mid_stream(int trials, unsigned frames) {
  return test::cancel_jack_like_threads(
      trials, 37,
      [frames] {
        auto s = std::make_unique<AudioState>();
        s->frames = frames;
        for (int k = 1; k <= 6; ++k) s->engine.push({0.0, k, 40 + 5 * k, 0.8f, SoundKind::kPluck});  // strings ringing
        return s;
      },
      +[](AudioState* s) { synth::rtaudio_render_callback(s->out.data(), nullptr, s->frames, 0.0, 0, &s->engine); });
}
}  // namespace

TEST(StreamEngineDeathTest, AJackStyleCancelOfTheAudioThreadNeverLandsInsideTheRender) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(std::exit(cancel_the_audio_thread_mid_stream(60, 256)), ::testing::ExitedWithCode(0), "");
  EXPECT_EXIT(std::exit(cancel_the_audio_thread_mid_stream(200, 0)), ::testing::ExitedWithCode(0), "");
}
