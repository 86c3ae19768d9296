/// Many runs at once: scenarios run on a pool of threads, each an independent Simulation, so every
/// result is the same bits whatever the number of threads or the order members finish in. The calling
/// thread hands out the results as they come (chute.sweep's embedded executor, chute.run_batch).
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "chute/driver.hpp"

namespace chute {

/// Runs every scenario to its t_end on `threads` threads (at least one, at most one per scenario).
/// `done(k, Result&&)` is called on the calling thread for member k as it finishes, in the order
/// members finish; `keep_going()` is called on the calling thread at least every `poll` of wall time:
/// false stops the members still running (their results are not handed out) and returns. A member
/// that throws (a numerical fault is not an exception: its result is incomplete) is handed out as an
/// incomplete Result carrying the message.
template <class Done, class KeepGoing>
void run_batch(const std::vector<Scenario>& scenarios, int threads, Done&& done, KeepGoing&& keep_going,
               std::chrono::milliseconds poll = std::chrono::milliseconds(100)) {
  const std::size_t n = scenarios.size();
  if (n == 0) return;
  const std::size_t workers = std::clamp<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), 1, n);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex lock;
  std::condition_variable finished;
  std::deque<std::pair<std::size_t, Result>> ready;
  std::size_t running = workers;

  const auto work = [&] {
    for (std::size_t k; !stop.load(std::memory_order_relaxed) && (k = next.fetch_add(1)) < n;) {
      Result r;
      try {
        Simulation sim(scenarios[k]);
        r = simulate(sim, [&](double, long long) { return !stop.load(std::memory_order_relaxed); });
      } catch (const std::exception& e) {
        r.complete = false, r.message = e.what();
      }
      std::lock_guard<std::mutex> guard(lock);
      ready.emplace_back(k, std::move(r));
      finished.notify_one();
    }
    std::lock_guard<std::mutex> guard(lock);
    --running;
    finished.notify_one();
  };
  std::vector<std::thread> pool;
  pool.reserve(workers);
  for (std::size_t i = 0; i < workers; ++i) pool.emplace_back(work);

  const auto join = [&] {
    stop = true;
    for (auto& t : pool) t.join();
  };
  try {
    for (;;) {
      std::unique_lock<std::mutex> guard(lock);
      finished.wait_for(guard, poll, [&] { return !ready.empty() || running == 0; });
      std::deque<std::pair<std::size_t, Result>> batch;
      batch.swap(ready);
      const bool all_done = running == 0;
      guard.unlock();
      for (auto& [k, r] : batch) done(k, std::move(r));
      if (all_done && batch.empty()) break;
      if (!keep_going()) break;
    }
  } catch (...) {  // done or keep_going threw (in Python: Ctrl-C): stop the members, then rethrow
    join();
    throw;
  }
  join();
}

}  // namespace chute
