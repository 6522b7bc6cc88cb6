#pragma once
/// \file
/// Interrupting long work from outside (Ctrl-C in the Python package). A
/// caller installs an InterruptCheck for its thread with
/// ScopedInterruptCheck; long loops call poll_interrupt() between units of
/// work (an episode, a training step, an MPC tick, a batch item, a cell).
/// When the check decides to stop, it throws Interrupted, which leaves
/// through the loops like any error: nothing half-done is kept, since every
/// output of the library is committed only when its work completes.
///
/// Without a check installed, poll_interrupt() is one thread-local load.
/// parallel_for carries the caller's check into its worker threads and polls
/// it itself while it waits for them.

#include <exception>

namespace lookahead {

/// Thrown by an InterruptCheck to abandon the work. Deliberately not an
/// Error: handlers that record a failed item and go on (`catch (const
/// Error&)`) must let it pass.
class Interrupted : public std::exception {
 public:
  const char* what() const noexcept override { return "interrupted"; }
};

/// Decides whether the work should stop. poll() may be called from any
/// thread that runs a part of the work, concurrently; it returns to go on
/// and throws Interrupted to stop.
class InterruptCheck {
 public:
  virtual ~InterruptCheck() = default;
  virtual void poll() = 0;
};

namespace detail {
inline thread_local InterruptCheck* current_interrupt_check = nullptr;
}  // namespace detail

/// The check installed for this thread, or nullptr.
inline InterruptCheck* current_interrupt_check() noexcept {
  return detail::current_interrupt_check;
}

/// Called by long loops between units of work: runs this thread's check, if
/// any (which may throw Interrupted).
inline void poll_interrupt() {
  if (InterruptCheck* check = detail::current_interrupt_check) check->poll();
}

/// Installs `check` (may be nullptr) for this thread for the scope's
/// lifetime and restores the previous one after.
class ScopedInterruptCheck {
 public:
  explicit ScopedInterruptCheck(InterruptCheck* check) noexcept
      : previous_(detail::current_interrupt_check) {
    detail::current_interrupt_check = check;
  }
  ~ScopedInterruptCheck() { detail::current_interrupt_check = previous_; }
  ScopedInterruptCheck(const ScopedInterruptCheck&) = delete;
  ScopedInterruptCheck& operator=(const ScopedInterruptCheck&) = delete;

 private:
  InterruptCheck* previous_;
};

}  // namespace lookahead
