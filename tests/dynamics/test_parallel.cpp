// parallel_for: every index runs exactly once on any thread count, results
// by index do not depend on it, the first exception reaches the caller and
// bad counts are refused; an installed InterruptCheck stops the work, also
// when only the calling thread's poll can answer it.
#include <boost/test/unit_test.hpp>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/interrupt.hpp>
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

namespace {

// Stops after `allowed` polls from any thread.
class CountingCheck final : public InterruptCheck {
 public:
  explicit CountingCheck(int allowed) : allowed_(allowed) {}
  void poll() override {
    if (polls.fetch_add(1) >= allowed_) throw Interrupted();
  }
  std::atomic<int> polls{0};

 private:
  int allowed_;
};

// Answers only on the thread that made it (like Python's signals), and only
// once `trip` is set.
class OwnerCheck final : public InterruptCheck {
 public:
  void poll() override {
    if (tripped.load()) throw Interrupted();
    if (std::this_thread::get_id() != owner_) return;
    ++owner_polls;
    if (trip.load()) {
      tripped.store(true);
      throw Interrupted();
    }
  }
  std::atomic<bool> trip{false}, tripped{false};
  std::atomic<int> owner_polls{0};

 private:
  std::thread::id owner_ = std::this_thread::get_id();
};

}  // namespace

BOOST_AUTO_TEST_CASE(an_installed_check_stops_the_loop_and_is_scoped) {
  BOOST_TEST(current_interrupt_check() == nullptr);
  poll_interrupt();  // nothing installed: a no-op
  for (const int threads : {1, 2}) {
    CountingCheck check(5);
    std::atomic<int> ran{0};
    {
      const ScopedInterruptCheck scope(&check);
      BOOST_TEST(current_interrupt_check() == &check);
      BOOST_CHECK_THROW(parallel_for(1000, threads, [&](int) { ran.fetch_add(1); }), Interrupted);
    }
    BOOST_TEST(current_interrupt_check() == nullptr);
    // Polled before each index: at most the allowed 5 (plus one per other
    // thread already past its poll) ran, far from all 1000.
    BOOST_TEST(ran.load() >= 5);
    BOOST_TEST(ran.load() <= 5 + threads);
  }
  // Interrupted is not an Error, so `catch (const Error&)` lets it pass.
  BOOST_TEST(!(std::is_base_of_v<Error, Interrupted>));
}

BOOST_AUTO_TEST_CASE(the_caller_polls_while_its_workers_run) {
  // The workers' items poll too, but only the caller's poll can trip the
  // check, and the caller only waits: parallel_for must poll for it.
  OwnerCheck check;
  const ScopedInterruptCheck scope(&check);
  std::atomic<int> started{0};
  const auto t0 = std::chrono::steady_clock::now();
  BOOST_CHECK_THROW(parallel_for(2, 2,
                                 [&](int) {
                                   started.fetch_add(1);
                                   if (started.load() == 2) check.trip.store(true);
                                   // A long item that polls as library loops do.
                                   for (int k = 0; k < 100000; ++k) {
                                     poll_interrupt();
                                     std::this_thread::sleep_for(std::chrono::microseconds(100));
                                   }
                                 }),
                    Interrupted);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  BOOST_TEST(check.owner_polls.load() >= 1);
  // Each item alone would take 10 s; stopped within a few polling periods.
  BOOST_TEST(seconds < 2.0);
}

BOOST_AUTO_TEST_SUITE_END()
