// `lookahead report`: running the plan on parallel jobs, with a progress
// line and an ETA weighted by each experiment's expected time.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "report.hpp"

namespace lookahead::cli::report {

namespace {

using Clock = std::chrono::steady_clock;

std::string clock_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

}  // namespace

std::vector<std::size_t> start_order(const std::vector<double>& weight) {
  std::vector<std::size_t> order(weight.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return weight[a] > weight[b]; });
  return order;
}

std::vector<Outcome> run_plan(std::vector<Planned>& plan, int jobs, bool quiet) {
  const std::size_t n = plan.size();
  std::vector<Outcome> outcomes(n);
  auto fraction = std::make_unique<std::atomic<double>[]>(n);
  auto state = std::make_unique<std::atomic<int>[]>(n);  // 0 waiting, 1 running, 2 done
  for (std::size_t i = 0; i < n; ++i) {
    fraction[i] = 0.0;
    state[i] = 0;
    plan[i].settings.progress = [&fraction, i](int done, int total) {
      if (total > 0) fraction[i] = std::clamp(double(done) / total, 0.0, 1.0);
    };
  }
  // Expected times order the start and weigh each experiment's progress in the ETA.
  std::vector<double> weight(n);
  double total_weight = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    total_weight += weight[i] =
        std::max(0.1, plan[i].spec->expected_seconds.at(plan[i].settings.profile));
  const std::vector<std::size_t> order = start_order(weight);

  // The scheduler: a worker takes the first waiting experiment in `order` it
  // may start. One that measures time starts only when nothing else runs,
  // and nothing starts beside it; the others fill the cores meanwhile.
  std::mutex m;
  std::condition_variable cv;
  std::vector<bool> taken(n, false);
  int running = 0;
  bool exclusive = false;
  std::atomic<int> finished{0};
  auto pick = [&]() -> std::ptrdiff_t {  // under m; -1 none now, -2 none left
    bool left = false;
    for (const std::size_t i : order) {
      if (taken[i]) continue;
      left = true;
      if (exclusive) break;
      if (!plan[i].spec->measures_time || running == 0) return static_cast<std::ptrdiff_t>(i);
    }
    return left ? -1 : -2;
  };
  std::mutex monitor_mutex;
  std::condition_variable monitor_cv;
  const auto start = Clock::now();
  auto worker = [&] {
    for (;;) {
      std::unique_lock<std::mutex> lock(m);
      std::ptrdiff_t k;
      cv.wait(lock, [&] { return (k = pick()) != -1; });
      if (k == -2) return;
      const auto i = static_cast<std::size_t>(k);
      const bool alone = plan[i].spec->measures_time;
      taken[i] = true;
      exclusive = alone;
      outcomes[i].others_at_start = running++;
      lock.unlock();
      outcomes[i].load_at_start = lab::machine_load().load_average;
      state[i] = 1;
      const auto t0 = Clock::now();
      try {
        outcomes[i].result = lab::run_experiment(*plan[i].spec, plan[i].settings);
      } catch (const std::exception& e) {
        outcomes[i].error = e.what();
      }
      outcomes[i].wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      outcomes[i].load_at_end = lab::machine_load().load_average;
      fraction[i] = 1.0;
      state[i] = 2;
      lock.lock();
      outcomes[i].others_at_end = --running;
      if (alone) exclusive = false;
      ++finished;
      lock.unlock();
      cv.notify_all();
      monitor_cv.notify_all();
    }
  };
  // Progress: a live line on a terminal, plain lines every 15 s and at each
  // finished experiment in a log.
  const bool tty = ::isatty(2) == 1;
  auto line = [&](bool final_line) {
    double done = 0;
    std::string now;
    for (std::size_t i = 0; i < n; ++i) {
      done += weight[i] * fraction[i];
      if (state[i] == 1)
        now += (now.empty() ? "" : ", ") + plan[i].spec->name + " " +
               std::to_string(static_cast<int>(100 * fraction[i])) + "%";
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    const double frac = done / total_weight;
    const double eta = frac > 0.01 ? elapsed * (1 - frac) / frac : NAN;
    std::ostringstream os;
    os << "report: " << finished.load() << "/" << n << " experiments"
       << (now.empty() ? "" : " | " + now) << " | elapsed " << clock_text(elapsed) << " | ETA "
       << (final_line ? "0:00" : clock_text(eta));
    return os.str();
  };
  std::thread monitor;
  if (!quiet) {
    monitor = std::thread([&] {
      std::unique_lock<std::mutex> lock(monitor_mutex);
      int reported = 0;
      auto last_plain = Clock::now();
      while (finished < static_cast<int>(n)) {
        monitor_cv.wait_for(lock, std::chrono::milliseconds(tty ? 500 : 1000));
        const int f = finished;
        if (tty) {
          std::cerr << "\r\033[K" << line(false) << std::flush;
        } else if (f != reported || Clock::now() - last_plain > std::chrono::seconds(15)) {
          std::cerr << line(f == static_cast<int>(n)) << "\n" << std::flush;
          last_plain = Clock::now();
        }
        reported = f;
      }
      // On a terminal the live line becomes the final one; a log already
      // has the line of the last finished experiment.
      if (tty || reported != static_cast<int>(n))
        std::cerr << (tty ? "\r\033[K" : "") << line(true) << "\n" << std::flush;
    });
  }
  std::vector<std::thread> workers;
  for (int j = 0; j < std::min<int>(jobs, static_cast<int>(n)); ++j) workers.emplace_back(worker);
  for (auto& w : workers) w.join();
  monitor_cv.notify_all();
  if (monitor.joinable()) monitor.join();
  return outcomes;
}

}  // namespace lookahead::cli::report
