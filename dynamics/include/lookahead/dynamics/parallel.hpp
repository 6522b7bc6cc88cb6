#pragma once
/// \file
/// parallel_for: run fn(i) for i in [0, count) on `threads` threads, each
/// taking a contiguous block of indices. Results written by index are
/// therefore the same for any thread count; the first exception thrown by fn
/// is rethrown to the caller after all threads finish.

#include <algorithm>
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
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int t = 0; t < threads; ++t) {
    const int begin = static_cast<int>(static_cast<long>(count) * t / threads);
    const int end = static_cast<int>(static_cast<long>(count) * (t + 1) / threads);
    pool.emplace_back([&, begin, end] {
      try {
        for (int i = begin; i < end; ++i) fn(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(m);
        if (!first) first = std::current_exception();
      }
    });
  }
  for (auto& th : pool) th.join();
  if (first) std::rethrow_exception(first);
}

}  // namespace lookahead
