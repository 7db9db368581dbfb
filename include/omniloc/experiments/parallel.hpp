#pragma once
// Monte Carlo runs on several threads, with results identical to the serial loop.
//
// Each run of an experiment (one seed) is independent: it builds its own simulator and
// estimator and shares nothing mutable. parallelMap computes the runs on `jobs` threads and
// returns them in index order; the experiment then sums them in that order, so every
// floating-point operation happens in the same order as with one thread and the results are
// bit-identical whatever `jobs` is.

#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace omniloc {

struct ParallelOptions {
  int jobs = 1;  ///< threads; 1 runs on the caller's thread
  /// Called after each run (from the worker that did it, one call at a time) with the runs
  /// done so far and their total: progress for the terminal. May be empty.
  std::function<void(int done, int total)> on_done;
};

/// work(0) .. work(count - 1), each on one of min(jobs, count) threads, in index order. The
/// first exception a run throws is rethrown here once every thread has stopped.
template <typename Work>
auto parallelMap(int count, const Work& work, const ParallelOptions& options = {})
    -> std::vector<decltype(work(0))> {
  using Result = decltype(work(0));
  std::vector<std::optional<Result>> slots(static_cast<std::size_t>(std::max(count, 0)));
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::mutex report;
  int done = 0;
  std::exception_ptr error;
  const auto worker = [&] {
    for (int k = next++; k < count && !failed; k = next++) {
      try {
        slots[static_cast<std::size_t>(k)].emplace(work(k));
      } catch (...) {
        const std::lock_guard<std::mutex> lock(report);
        if (!error) {
          error = std::current_exception();
        }
        failed = true;
        return;
      }
      const std::lock_guard<std::mutex> lock(report);
      ++done;
      if (options.on_done) {
        options.on_done(done, count);
      }
    }
  };
  const int threads = std::clamp(options.jobs, 1, std::max(count, 1));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) {
    pool.emplace_back(worker);
  }
  worker();  // the caller's thread is one of the workers
  for (std::thread& t : pool) {
    t.join();
  }
  if (error) {
    std::rethrow_exception(error);
  }
  std::vector<Result> results;
  results.reserve(slots.size());
  for (std::optional<Result>& slot : slots) {
    results.push_back(std::move(*slot));
  }
  return results;
}

}  // namespace omniloc
