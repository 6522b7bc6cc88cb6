#pragma once
// Ctrl-C inside long calls. A binding that releases the GIL for a long call
// constructs an InterruptScope first (with the GIL held):
//
//   InterruptScope interrupt;
//   py::gil_scoped_release release;
//   ... long library call ...
//
// The scope installs itself as the thread's InterruptCheck, so the library's
// loops poll it (poll_interrupt, parallel_for). Python runs signal handlers
// only on its main thread, so a poll from the calling thread, when that is
// the main thread, takes the GIL at most every 50 ms and runs
// PyErr_CheckSignals; once that reports a pending exception (Ctrl-C's
// KeyboardInterrupt, or whatever the SIGINT handler raised), every poll on
// every thread of the call throws lookahead::Interrupted, and errors.cpp
// turns it into KeyboardInterrupt. A call from another Python thread cannot
// be interrupted (Python delivers Ctrl-C to the main thread), as with any
// blocking call.

#include <atomic>
#include <chrono>
#include <thread>

#include <pybind11/pybind11.h>

#include <lookahead/dynamics/interrupt.hpp>

namespace lookahead::python {

class InterruptScope final : public InterruptCheck {
 public:
  InterruptScope()
      : owner_(std::this_thread::get_id()),
        main_thread_(PyGILState_Check() != 0 && is_main_thread()),
        scope_(this) {}

  void poll() override {
    if (tripped_.load(std::memory_order_relaxed)) throw Interrupted();
    if (!main_thread_ || std::this_thread::get_id() != owner_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now < next_check_) return;
    next_check_ = now + std::chrono::milliseconds(50);
    bool pending = false;
    {
      pybind11::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) {
        PyErr_Clear();
        pending = true;
      }
    }
    if (pending) {
      tripped_.store(true);
      throw Interrupted();
    }
  }

 private:
  static bool is_main_thread() {
    namespace py = pybind11;
    const py::module_ threading = py::module_::import("threading");
    return threading.attr("current_thread")().is(threading.attr("main_thread")());
  }

  std::thread::id owner_;
  bool main_thread_;
  std::atomic<bool> tripped_{false};
  std::chrono::steady_clock::time_point next_check_{};
  ScopedInterruptCheck scope_;
};

}  // namespace lookahead::python
