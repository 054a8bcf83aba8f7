// How a stage runs independent pieces of work. The stages start no threads (only the app wires
// them, DESIGN.md): a caller that has threads hands in a RunTasks (the app and the benches:
// on_threads); without one the tasks run one after the other on the calling thread.
#pragma once

#include <cstddef>
#include <functional>

namespace gtr {

// Runs task(0) .. task(n - 1), which share nothing they write, in any order and side by side as
// the runner's threads allow, and returns once every one has ended; an exception from a task
// comes out of the call after all have ended.
using RunTasks = std::function<void(std::size_t n, const std::function<void(std::size_t)>& task)>;

inline void run_tasks(const RunTasks& runner, std::size_t n, const std::function<void(std::size_t)>& task) {
  if (runner)
    runner(n, task);
  else
    for (std::size_t i = 0; i < n; ++i) task(i);
}

// A runner of up to `jobs` tasks at a time (the calling thread among them); where no thread can
// be had, the calling thread runs the rest. For the app and the benches, never a stage.
RunTasks on_threads(int jobs);

}  // namespace gtr
