#pragma once
/// \file
/// A parallel loop whose results do not depend on the number of threads: every index writes
/// only its own slot, and reductions run afterwards in index order. An exception thrown by the
/// body in a worker stops the loop (no new index starts) and is rethrown in the caller.

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace tricept {

/// The number of threads to use for a request of `threads` (0: all cores).
inline int resolve_threads(int threads) noexcept {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

/// True when a cancel flag is given and set.
inline bool cancelled(const std::atomic<bool>* cancel) noexcept {
  return cancel != nullptr && cancel->load(std::memory_order_relaxed);
}

/// Calls fn(i) for i in [0, n) on `threads` threads (dynamic scheduling): the calling thread and
/// threads - 1 started for the call. When `cancel` is set, no further index is started (those
/// under way finish). The first exception thrown by `fn` stops the loop the same way and is
/// rethrown here once every worker has joined. When the system refuses a thread, the loop runs
/// on those it has (the results do not depend on their number).
///
/// The caller takes part rather than waiting: a thread started while its parent runs is queued
/// on another CPU, and with two threads started on two cores the second was measured queued
/// behind the first (tens of us to 3 ms late on the 2-core VM of docs/benchmarks.md); the caller
/// is already running on its own.
template <class Fn>
void parallel_for(int n, int threads, Fn&& fn, const std::atomic<bool>* cancel = nullptr) {
  const int t = std::min(resolve_threads(threads), std::max(n, 1));
  if (t <= 1) {
    for (int i = 0; i < n && !cancelled(cancel); ++i) fn(i);
    return;
  }
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto work = [&] {
    try {
      for (int i = next++; i < n && !cancelled(cancel) && !failed.load(std::memory_order_relaxed); i = next++) fn(i);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      failed.store(true, std::memory_order_relaxed);
    }
  };
  std::vector<std::thread> pool;
  try {
    pool.reserve(static_cast<std::size_t>(t - 1));
    for (int k = 1; k < t; ++k) pool.emplace_back(work);
  } catch (const std::exception&) {
    // std::system_error (no thread) or std::bad_alloc: go on with the threads there are.
  }
  work();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace tricept
