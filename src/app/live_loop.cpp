#include "live_loop.h"

#if defined(GTR_WITH_AUDIO) && defined(GTR_WITH_LIVE_MIDI)

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>
#include <vector>

#include "realtime_common.h"
#include "signals.h"

#if defined(GTR_WITH_RENDER)
#include <exception>
#include <iostream>
#include <memory>

#include "app_window.h"
#include "gtr/render/camera.h"
#include "gtr/render/window.h"
#endif

namespace gtr::app {

namespace {

double steady_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

}  // namespace

void perform_loop(LiveSession& s, const std::atomic<bool>& quit, LiveViewQueue* view) {
  synth::RealtimeOutput& out = s.out;
  // Events decided but not yet handed to the stream, sorted by time (a delayed pluck may come
  // after the immediate events of later notes).
  std::vector<SoundEvent> pending;
  pending.reserve(1024);
  double last_asked_s = 0.0;
  perform::LivePerformer::Step step;
  LiveViewItem item;

  auto add_events = [&](const perform::LiveEvents& ev) {
    for (int i = 0; i < ev.count; ++i) {
      const SoundEvent& e = ev.items[static_cast<std::size_t>(i)];
      pending.insert(std::upper_bound(pending.begin(), pending.end(), e,
                                      [](const SoundEvent& a, const SoundEvent& b) { return a.time_s < b.time_s; }),
                     e);
    }
  };

  auto take = [&](const perform::LivePerformer::Step& st) {
    for (int k = 0; view && k < st.note_count; ++k) {
      item.is_note = true;
      item.note = st.notes[static_cast<std::size_t>(k)];
      s.view_dropped += !view->push(item);
    }
    add_events(st.events);
  };

  StreamWatch watch(out);
  // The clock pair of the previous pass (wall, stream), for the messages' stream times.
  double prev_wall = steady_s(), prev_now = out.time_s();
  auto last_status = std::chrono::steady_clock::now();
  while (!stop_requested() && !quit.load(std::memory_order_relaxed)) {
    const double wall = steady_s();
    const double now = out.time_s();
    if (watch.lost()) {
      s.audio_lost = true;
      break;
    }
    midi::LiveMidiMessage m;
    while (s.in.pop(m)) {
      // The message's time on the stream clock, never later than the stream's clock when it
      // arrived: the stream clock read on the previous pass, before the message came (the pass
      // before popped everything that had come by then), or earlier by the wall time between. Not
      // "now less the wall time it waited": a dummy or overloaded server runs its cycles unevenly
      // (a stall, then a burst), so the stream can advance faster than the wall clock, and that
      // estimate would put a note late — and a delayed pluck past --max-delay.
      const double t = std::max(last_asked_s, std::min(now, prev_now - std::max(0.0, prev_wall - m.arrival_s)));
      last_asked_s = t;
      s.performer.on_message(m.status, m.data1, m.data2, t, step);
      take(step);
    }
    s.performer.on_time(now, step);  // a gathered chord whose window has closed
    take(step);
    // Hand over what is due before the end of the next buffer and 3 ms more, never earlier than
    // the stream's clock (that would be late) nor than the last event handed over (the stream
    // needs order). The 3 ms let a delayed pluck reach the stream in time when this thread wakes
    // late (a loaded machine, no real-time priority); the price: a key struck within that window
    // before a delayed pluck is due sounds with it, up to a buffer and 3 ms late.
    const double horizon = out.time_s() + s.buffer_s + 0.003;
    std::size_t n = 0;
    while (n < pending.size() && pending[n].time_s <= horizon) {
      SoundEvent e = pending[n++];
      e.time_s = std::max({e.time_s, out.time_s(), s.last_pushed_s});
      if (out.push(e)) {
        s.last_pushed_s = e.time_s;
        ++s.pushed;
        if (s.recorder) s.recorder->add(e);
        s.performer.ledger().sounded(e);
        if (view) {
          item.is_note = false;
          item.sound = e;
          s.view_dropped += !view->push(item);
        }
      } else {
        ++s.dropped_events;
      }
    }
    pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(n));
    if (s.recorder) s.recorder->advance_to(static_cast<std::uint64_t>(std::llround(out.time_s() * s.rate)));
    if (!s.quiet && ::isatty(STDERR_FILENO) &&
        std::chrono::steady_clock::now() - last_status > std::chrono::milliseconds(250)) {
      last_status = std::chrono::steady_clock::now();
      const perform::Summary& counts = s.performer.ledger().counts();
      const perform::LiveHands& hands = s.performer.hands();
      std::fprintf(stderr, "\r%8.1f s  %zu notes, %zu wrong  hand at fret %d%s   ", now, counts.notes, counts.wrong,
                   std::max(hands.hand_position(), 0), hands.sustain() ? "  (pedal)" : "");
    }
    prev_wall = wall;
    prev_now = now;
    // Short naps: a note-on must reach the stream before the next buffer starts.
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

#if defined(GTR_WITH_RENDER)

void perform_with_window(LiveSession& session, std::atomic<bool>& quit, const Fretboard& board,
                         const std::string& skill, const std::string& camera,
                         const std::function<void(const std::string&)>& say_started) {
  LiveViewQueue queue(4096);
  std::exception_ptr failed;
  std::atomic<bool> done{false};
  std::atomic<int> gate{0};  // 0: wait; 1: go, with the window; 2: go, without one
  std::thread performer([&] {
    while (gate.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    try {
      perform_loop(session, quit, gate.load() == 1 ? &queue : nullptr);
    } catch (...) {
      failed = std::current_exception();
    }
    done.store(true);
  });
  std::string performer_priority;
  std::unique_ptr<LiveView> view;
  std::unique_ptr<render::Window> window;
  try {
    session.out.start();  // before the nice: JACK's client thread starts here and inherits this thread's
    performer_priority = make_performer_realtime(performer.native_handle());
    lower_this_threads_priority();
    view = std::make_unique<LiveView>(board, skill);
    window = open_window(view->scene(), "guitarist: live");
    if (window)
      if (const auto preset = render::parse_camera_preset(camera)) window->set_preset(*preset);
  } catch (...) {
    quit.store(true);
    gate.store(2);
    performer.join();
    throw;
  }
  say_started(performer_priority);
  gate.store(window ? 1 : 2);
  if (window) {
    std::cerr << "guitarist: live: window open (keys 1-4 camera, Esc closes)" << std::endl;
    render::FrameInput frame_in;
    auto next_frame = std::chrono::steady_clock::now();
    while (!stop_requested() && !done.load()) {
      view->frame(queue, session.out.time_s(), frame_in);
      if (!window->draw(frame_in) || window->should_close()) break;
      // About 60 frames a second at most.
      next_frame += std::chrono::microseconds(16667);
      const auto now = std::chrono::steady_clock::now();
      if (next_frame > now)
        std::this_thread::sleep_until(next_frame);
      else
        next_frame = now;
    }
    quit.store(true);
  }
  performer.join();
  window.reset();
  if (failed) std::rethrow_exception(failed);
}

#endif

}  // namespace gtr::app

#endif
