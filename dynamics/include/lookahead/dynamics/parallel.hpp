#pragma once
/// \file
/// parallel_for: run fn(i) for i in [0, count) on `threads` threads. Each
/// thread takes the next unstarted index when it is free (dynamic
/// scheduling), so unequal items do not leave a thread idle at the end.
/// Results written by index are the same for any thread count. After an
/// exception no new index starts; the first one thrown by fn is rethrown to
/// the caller once all threads finish.

#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

inline void parallel_for(int count, int threads, const std::function<void(int)>& fn) {
  if (count < 0) throw make_error("parallel_for: count = ", count, " must be >= 0");
  if (threads < 1) throw make_error("parallel_for: threads = ", threads, " must be >= 1");
  threads = std::min(threads, std::max(count, 1));
  if (threads == 1) {
    for (int i = 0; i < count; ++i) fn(i);
    return;
  }
  std::exception_ptr first;
  std::mutex m;
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      try {
        for (int i = next.fetch_add(1); i < count && !failed.load(); i = next.fetch_add(1)) fn(i);
      } catch (...) {
        failed.store(true);
        const std::lock_guard<std::mutex> lock(m);
        if (!first) first = std::current_exception();
      }
    });
  }
  for (auto& th : pool) th.join();
  if (first) std::rethrow_exception(first);
}

}  // namespace lookahead
