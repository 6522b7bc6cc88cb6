#pragma once
/// \file
/// The processes of an MPI run (`mpirun -n N lookahead ...`): which one this
/// is, and tasks sent from rank 0 to the others. Rank 0 schedules; ranks 1..N-1
/// run the tasks they are sent and send back their output as bytes. A
/// process not started by an MPI launcher never initialises MPI and is rank 0
/// of 1, so plain `lookahead ...` behaves as if MPI did not exist.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace lookahead::dist {

/// True when this build has MPI support (LOOKAHEAD_MPI and an MPI library).
bool built_with_mpi();

struct World {
  int rank = 0;
  int size = 1;
  bool root() const { return rank == 0; }
};

/// This process's rank and the number of ranks. On first use, MPI is
/// initialised (MPI_THREAD_SERIALIZED; finalised at exit) when a launcher
/// started the process (OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_RANK set).
/// Error when a launcher started more than one process but the build has no
/// MPI support, saying how to get it.
const World& world();

/// Rank 0's side: sends tasks to worker ranks and waits for their output.
/// run() may be called from several threads at once, each with its own
/// worker rank; calls are serialised internally.
class Scheduler {
 public:
  /// Error unless this is rank 0 of a world of at least 2 ranks.
  Scheduler();
  /// Sends every worker the order to stop (once).
  ~Scheduler();
  Scheduler(const Scheduler&) = delete;
  Scheduler& operator=(const Scheduler&) = delete;

  /// The worker ranks, 1..size-1.
  int workers() const { return world().size - 1; }
  /// Has rank `rank` run task `task` and returns its output; Error naming the
  /// rank, the task and the worker's message when the task threw there.
  std::string run(int rank, std::uint64_t task) { return run(rank, task, std::string()); }
  /// The same with `payload` sent along with the task (e.g. network weights).
  std::string run(int rank, std::uint64_t task, const std::string& payload);
  /// Sends every worker the order to stop; later run() calls are errors.
  void stop();

 private:
  bool stopped_ = false;
};

/// A worker rank's side: runs `task(i)` for every task i rank 0 sends and
/// sends back its output (or the message of what it threw), until rank 0
/// says stop. Returns the number of tasks run.
std::size_t serve(const std::function<std::string(std::uint64_t)>& task);
/// The same for tasks sent with a payload (Scheduler::run's third argument).
std::size_t serve(const std::function<std::string(std::uint64_t, const std::string&)>& task);

}  // namespace lookahead::dist
