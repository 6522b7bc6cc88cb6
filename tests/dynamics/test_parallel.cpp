// parallel_for: every index runs exactly once on any thread count, results
// by index do not depend on it, the first exception reaches the caller and
// bad counts are refused.
#include <boost/test/unit_test.hpp>

#include <atomic>
#include <stdexcept>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/parallel.hpp>

using namespace lookahead;

BOOST_AUTO_TEST_SUITE(dynamics_parallel)

BOOST_AUTO_TEST_CASE(each_index_once_for_any_thread_count) {
  for (const int threads : {1, 2, 3, 8}) {
    for (const int count : {0, 1, 5, 64}) {
      std::vector<std::atomic<int>> runs(static_cast<std::size_t>(count));
      std::vector<long> out(static_cast<std::size_t>(count), -1);
      parallel_for(count, threads, [&](int i) {
        runs[static_cast<std::size_t>(i)].fetch_add(1);
        // Unequal items: the later ones cost more.
        long acc = 0;
        for (int k = 0; k < 1000 * i; ++k) acc += k % 7;
        out[static_cast<std::size_t>(i)] = acc + i;
      });
      for (int i = 0; i < count; ++i) {
        BOOST_TEST(runs[static_cast<std::size_t>(i)].load() == 1);
        long acc = 0;
        for (int k = 0; k < 1000 * i; ++k) acc += k % 7;
        BOOST_TEST(out[static_cast<std::size_t>(i)] == acc + i);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(exceptions_reach_the_caller_and_bad_arguments_are_refused) {
  for (const int threads : {1, 2, 4})
    BOOST_CHECK_THROW(parallel_for(20, threads,
                                   [](int i) {
                                     if (i == 7) throw std::runtime_error("item 7");
                                   }),
                      std::runtime_error);
  BOOST_CHECK_THROW(parallel_for(-1, 2, [](int) {}), Error);
  BOOST_CHECK_THROW(parallel_for(3, 0, [](int) {}), Error);
}

BOOST_AUTO_TEST_SUITE_END()
