#include "gtr/core/run_tasks.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <future>
#include <mutex>
#include <system_error>
#include <vector>

namespace gtr {

RunTasks on_threads(int jobs) {
  return [jobs](std::size_t n, const std::function<void(std::size_t)>& task) {
    std::atomic<std::size_t> next{0};
    std::mutex error_mutex;
    std::exception_ptr error;
    // Each worker takes the next task until none is left; the first exception is kept and
    // rethrown once every worker has ended.
    auto work = [&] {
      for (std::size_t i; (i = next.fetch_add(1)) < n;) try {
          task(i);
        } catch (...) {
          std::lock_guard lock(error_mutex);
          if (!error) error = std::current_exception();
        }
    };
    std::vector<std::future<void>> others;
    const std::size_t extra = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, jobs))) - (n > 0);
    for (std::size_t k = 0; k < extra; ++k) try {
        others.push_back(std::async(std::launch::async, work));
      } catch (const std::system_error&) {
        break;  // no thread to be had: this one does the rest
      }
    work();
    for (auto& f : others) f.get();
    if (error) std::rethrow_exception(error);
  };
}

}  // namespace gtr
