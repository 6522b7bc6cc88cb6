// `lookahead report`: running the plan on parallel jobs, with a progress
// line and an ETA weighted by each experiment's expected time.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include <unistd.h>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/interrupt.hpp>

#include <lookahead/lab/report.hpp>

namespace lookahead::lab::report {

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

std::vector<PlanCell> plan_cells(const std::vector<Planned>& plan,
                                 std::vector<std::string>& errors) {
  std::vector<PlanCell> items;
  errors.assign(plan.size(), "");
  for (std::size_t i = 0; i < plan.size(); ++i) {
    try {
      for (const lab::Cell& c : lab::experiment_cells(*plan[i].spec, plan[i].settings))
        items.push_back({i, c, lab::cell_key(*plan[i].spec, plan[i].settings, c)});
    } catch (const std::exception& e) {
      errors[i] = e.what();
    }
  }
  return items;
}

namespace {

using Item = PlanCell;

// What is known of one experiment while its cells run.
struct Progress {
  std::vector<lab::ExperimentResult> parts;
  std::size_t remaining = 0;
  bool started = false;
  Clock::time_point first_start;
};

}  // namespace

std::vector<Outcome> run_plan(std::vector<Planned>& plan, int jobs, bool quiet,
                              const lab::CellStore* store, RemoteCells* remote) {
  const std::size_t n = plan.size();
  std::vector<Outcome> outcomes(n);
  std::vector<Progress> progress(n);
  auto fraction = std::make_unique<std::atomic<double>[]>(n);
  auto state = std::make_unique<std::atomic<int>[]>(n);  // 0 waiting, 1 running, 2 done
  std::mutex m;  // guards outcomes, progress, the schedule below
  // The cells of every experiment; one whose settings are refused fails here.
  std::vector<std::string> errors;
  const std::vector<Item> items = plan_cells(plan, errors);
  std::vector<double> weight(n, 0.0);
  for (const Item& it : items) {
    weight[it.experiment] += std::max(0.1, it.cell.expected_seconds);
    ++progress[it.experiment].remaining;
  }
  for (std::size_t i = 0; i < n; ++i) {
    fraction[i] = 0.0;
    state[i] = 0;
    outcomes[i].error = errors[i];
    if (!errors[i].empty()) weight[i] = 0.1;
    progress[i].parts.resize(progress[i].remaining);
    outcomes[i].cell_ids.resize(progress[i].remaining);
    outcomes[i].cell_seconds.assign(progress[i].remaining, std::nan(""));
    // A whole experiment reports its runs; a split one's finished cells are
    // counted by the scheduler.
    plan[i].settings.progress = [&fraction, i](int done, int total) {
      if (total > 0) fraction[i] = std::clamp(double(done) / total, 0.0, 1.0);
    };
  }
  for (const Item& it : items) outcomes[it.experiment].cell_ids[it.cell.index] = it.cell.id;
  double total_weight = 0.0;
  for (double w : weight) total_weight += w;
  // The longest cells first, so that the last to finish is a short one.
  std::vector<double> item_weight;
  for (const Item& it : items) item_weight.push_back(it.cell.expected_seconds);
  const std::vector<std::size_t> order = start_order(item_weight);

  std::condition_variable cv;
  std::vector<bool> taken(items.size(), false);
  std::atomic<int> finished{0};
  int reused = 0;
  const auto finish = [&](std::size_t i) {  // under m
    state[i] = 2;
    fraction[i] = 1.0;
    ++finished;
  };
  // Cells a killed earlier run finished are not run again.
  for (std::size_t k = 0; k < items.size(); ++k) {
    const Item& it = items[k];
    Progress& p = progress[it.experiment];
    if (!store || !outcomes[it.experiment].error.empty()) continue;
    try {
      if (auto found = store->find(it.key)) {
        p.parts[it.cell.index] = std::move(*found);
        taken[k] = true;
        ++reused;
        --p.remaining;
      }
    } catch (const std::exception& e) {
      outcomes[it.experiment].error = e.what();
    }
  }
  const auto combine = [&](std::size_t i) {  // under m, when no cell is left
    try {
      outcomes[i].result = lab::combine_cells(*plan[i].spec, plan[i].settings, progress[i].parts);
      progress[i].parts.clear();
    } catch (const std::exception& e) {
      outcomes[i].error = e.what();
    }
    finish(i);
  };
  for (std::size_t i = 0; i < n; ++i)
    if (!outcomes[i].error.empty() || progress[i].remaining == 0) {
      if (outcomes[i].error.empty())
        combine(i);
      else
        finish(i);
    }
  if (!quiet && reused > 0)
    std::cerr << "report: " << reused << " of " << items.size()
              << " cells were finished by an earlier run and are reused from " << store->directory()
              << "\n";

  // The scheduler: a worker takes the first waiting cell in `order` it may
  // start. The cells of an experiment that measures time start only when
  // nothing else runs, and nothing starts beside them; the others fill the
  // cores meanwhile.
  std::vector<int> running_of(n, 0);
  int running = 0;
  bool exclusive = false;
  std::atomic<bool> stopping{false};     // interrupted: no cell starts any more
  auto pick = [&]() -> std::ptrdiff_t {  // under m; -1 none now, -2 none left
    if (stopping) return -2;
    bool left = false;
    for (const std::size_t k : order) {
      if (taken[k]) continue;
      const std::size_t i = items[k].experiment;
      if (!outcomes[i].error.empty()) {  // a failed experiment runs no more cells
        taken[k] = true;
        continue;
      }
      left = true;
      if (exclusive) break;
      if (!plan[i].spec->measures_time || running == 0) return static_cast<std::ptrdiff_t>(k);
    }
    return left ? -1 : -2;
  };
  std::mutex monitor_mutex;
  std::condition_variable monitor_cv;
  const auto start = Clock::now();
  // The caller's interrupt check (Ctrl-C in the Python package) goes with
  // every worker, so a running cell stops at its next poll once it trips.
  InterruptCheck* const check = current_interrupt_check();
  int workers_done = 0;  // under m
  auto worker = [&](int job) {
    const ScopedInterruptCheck scope(check);
    for (;;) {
      std::unique_lock<std::mutex> lock(m);
      std::ptrdiff_t picked;
      cv.wait(lock, [&] { return (picked = pick()) != -1; });
      if (picked == -2) {
        ++workers_done;
        cv.notify_all();
        return;
      }
      const auto k = static_cast<std::size_t>(picked);
      const Item& it = items[k];
      const std::size_t i = it.experiment;
      const bool alone = plan[i].spec->measures_time;
      taken[k] = true;
      exclusive = alone;
      Progress& p = progress[i];
      if (!p.started) {
        p.started = true;
        p.first_start = Clock::now();
        outcomes[i].others_at_start = running - running_of[i];
        outcomes[i].load_at_start = lab::machine_load().load_average;
        state[i] = 1;
      }
      ++running;
      ++running_of[i];
      lock.unlock();
      lab::ExperimentResult part;
      std::string error;
      const auto cell_start = Clock::now();
      try {
        // On its own thread here, or on remote worker `job` (the same cell
        // of the same plan there) with its output sent back as exact text.
        part = remote ? lab::decode_result(
                            remote->run(job, k),
                            remote->name(job) + " cell " + plan[i].spec->name + "/" + it.cell.id)
                      : lab::run_cell(*plan[i].spec, plan[i].settings, it.cell);
        if (store) store->put(it.key, part);
      } catch (const std::exception& e) {
        error = e.what();
      }
      const double cell_seconds = std::chrono::duration<double>(Clock::now() - cell_start).count();
      lock.lock();
      outcomes[i].cell_seconds[it.cell.index] = cell_seconds;
      --running;
      --running_of[i];
      if (alone) exclusive = false;
      if (!error.empty()) {
        if (outcomes[i].error.empty()) outcomes[i].error = error;
      } else if (outcomes[i].error.empty()) {
        p.parts[it.cell.index] = std::move(part);
        --p.remaining;
        if (p.parts.size() > 1) fraction[i] = 1.0 - double(p.remaining) / double(p.parts.size());
      }
      if (running_of[i] == 0 && (p.remaining == 0 || !outcomes[i].error.empty()) && state[i] != 2) {
        outcomes[i].wall_seconds =
            std::chrono::duration<double>(Clock::now() - p.first_start).count();
        outcomes[i].load_at_end = lab::machine_load().load_average;
        outcomes[i].others_at_end = running;
        if (outcomes[i].error.empty())
          combine(i);
        else
          finish(i);
      }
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
      while (finished < static_cast<int>(n) && !stopping) {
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
  if (remote) jobs = remote->workers();
  const int started = std::min<int>(jobs, static_cast<int>(items.size()));
  for (int j = 0; j < started; ++j) workers.emplace_back(worker, j);
  // While the workers run, this thread polls the interrupt check (only the
  // calling thread can answer Python's signals). On an interrupt no cell
  // starts any more, the running ones stop at their next poll (their
  // failure is not stored), and Interrupted leaves after every thread ended.
  std::exception_ptr interrupted;
  if (check != nullptr) {
    std::unique_lock<std::mutex> lock(m);
    while (workers_done < started) {
      if (cv.wait_for(lock, std::chrono::milliseconds(20), [&] { return workers_done == started; }))
        break;
      if (interrupted) continue;
      lock.unlock();
      try {
        check->poll();
      } catch (...) {
        interrupted = std::current_exception();
        stopping = true;
      }
      lock.lock();
      if (interrupted) cv.notify_all();
    }
  }
  for (auto& w : workers) w.join();
  stopping = stopping || interrupted != nullptr;
  monitor_cv.notify_all();
  if (monitor.joinable()) monitor.join();
  if (interrupted) std::rethrow_exception(interrupted);
  return outcomes;
}

}  // namespace lookahead::lab::report
