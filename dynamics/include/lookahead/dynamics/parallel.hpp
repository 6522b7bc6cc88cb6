#pragma once
/// \file
/// parallel_for: run fn(i) for i in [0, count) on `threads` threads. Each
/// thread takes the next unstarted index when it is free (dynamic
/// scheduling), so unequal items do not leave a thread idle at the end.
/// Results written by index are the same for any thread count. After an
/// exception no new index starts; the first one thrown by fn is rethrown to
/// the caller once all threads finish.
///
/// Interrupts (interrupt.hpp): the caller's InterruptCheck, if any, is
/// installed in every worker thread and polled before each index; while the
/// workers run, the calling thread polls it too (every 20 ms), so a check
/// that only the calling thread can answer (Python's signals) still stops
/// the work. An exception from the caller's own poll wins over the workers'.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/interrupt.hpp>

namespace lookahead {

inline void parallel_for(int count, int threads, const std::function<void(int)>& fn) {
  if (count < 0) throw make_error("parallel_for: count = ", count, " must be >= 0");
  if (threads < 1) throw make_error("parallel_for: threads = ", threads, " must be >= 1");
  threads = std::min(threads, std::max(count, 1));
  if (threads == 1) {
    for (int i = 0; i < count; ++i) {
      poll_interrupt();
      fn(i);
    }
    return;
  }
  InterruptCheck* const check = current_interrupt_check();
  std::exception_ptr first;
  std::mutex m;
  std::condition_variable finished_cv;
  int finished = 0;
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      const ScopedInterruptCheck scope(check);
      try {
        for (int i = next.fetch_add(1); i < count && !failed.load(); i = next.fetch_add(1)) {
          poll_interrupt();
          fn(i);
        }
      } catch (...) {
        failed.store(true);
        const std::lock_guard<std::mutex> lock(m);
        if (!first) first = std::current_exception();
      }
      const std::lock_guard<std::mutex> lock(m);
      ++finished;
      finished_cv.notify_one();
    });
  }
  std::exception_ptr caller;
  if (check != nullptr) {
    std::unique_lock<std::mutex> lock(m);
    while (finished < threads) {
      if (finished_cv.wait_for(lock, std::chrono::milliseconds(20),
                               [&] { return finished == threads; }))
        break;
      if (caller) continue;
      lock.unlock();
      try {
        check->poll();
      } catch (...) {
        caller = std::current_exception();
        failed.store(true);
      }
      lock.lock();
    }
  }
  for (auto& th : pool) th.join();
  if (caller) std::rethrow_exception(caller);
  if (first) std::rethrow_exception(first);
}

}  // namespace lookahead
