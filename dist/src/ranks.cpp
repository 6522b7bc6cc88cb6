#include <lookahead/dist/ranks.hpp>

#include <chrono>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <thread>

#include <lookahead/dynamics/error.hpp>

#ifdef LOOKAHEAD_HAVE_MPI
#include <mpi.h>
#endif

namespace lookahead::dist {

namespace {

enum Tag : int { kTask = 1, kStop = 2, kOutput = 3, kFailed = 4 };

// The process count a launcher announced (0 when none started us).
int launched_size() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* v = std::getenv(var)) return std::atoi(v);
  if (std::getenv("PMIX_RANK")) return 1;  // a PMIx launcher without a size variable
  return 0;
}

#ifdef LOOKAHEAD_HAVE_MPI
std::mutex mpi_mutex;  // MPI_THREAD_SERIALIZED: one call at a time

void finalize_at_exit() {
  int initialised = 0, finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  if (initialised && !finalised) MPI_Finalize();
}

void send_bytes(const std::string& bytes, int to, int tag) {
  if (bytes.size() > static_cast<std::size_t>(INT_MAX))
    throw make_error("dist: an output of ", bytes.size(), " bytes is more than MPI's limit of ",
                     INT_MAX);
  MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}
#endif

}  // namespace

bool built_with_mpi() {
#ifdef LOOKAHEAD_HAVE_MPI
  return true;
#else
  return false;
#endif
}

const World& world() {
  static const World w = [] {
    World out;
    const int size = launched_size();
    if (size == 0) return out;
#ifdef LOOKAHEAD_HAVE_MPI
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
    std::atexit(finalize_at_exit);
    if (provided < MPI_THREAD_SERIALIZED)
      throw Error("dist: the MPI library does not support MPI_THREAD_SERIALIZED");
    MPI_Comm_rank(MPI_COMM_WORLD, &out.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &out.size);
#else
    if (size > 1)
      throw make_error("this lookahead was started as one of ", size,
                       " MPI processes but was built without MPI support: install OpenMPI "
                       "(scripts/setup installs libopenmpi-dev and openmpi-bin), then "
                       "reconfigure with -DLOOKAHEAD_MPI=ON and rebuild");
#endif
    return out;
  }();
  return w;
}

Scheduler::Scheduler() {
  const World& w = world();
  if (!w.root() || w.size < 2)
    throw make_error("dist::Scheduler: needs rank 0 of at least 2 ranks (this is rank ", w.rank,
                     " of ", w.size, ")");
}

Scheduler::~Scheduler() {
  try {
    stop();
  } catch (...) {
  }
}

#ifdef LOOKAHEAD_HAVE_MPI

std::string Scheduler::run(int rank, std::uint64_t task, const std::string& payload) {
  if (stopped_) throw Error("dist::Scheduler: run after stop");
  if (rank < 1 || rank >= world().size)
    throw make_error("dist::Scheduler: rank ", rank, " is not a worker (1..", world().size - 1,
                     ")");
  {
    // One message: the task number (8 bytes) and the payload.
    std::string message(sizeof task, '\0');
    std::memcpy(message.data(), &task, sizeof task);
    message += payload;
    const std::lock_guard<std::mutex> lock(mpi_mutex);
    send_bytes(message, rank, kTask);
  }
  // Poll, so that the other threads' sends and receives are not blocked
  // while this rank's task runs.
  for (;;) {
    {
      const std::lock_guard<std::mutex> lock(mpi_mutex);
      int ready = 0;
      MPI_Status st;
      MPI_Iprobe(rank, MPI_ANY_TAG, MPI_COMM_WORLD, &ready, &st);
      if (ready) {
        int count = 0;
        MPI_Get_count(&st, MPI_CHAR, &count);
        std::string bytes(static_cast<std::size_t>(count), '\0');
        MPI_Recv(bytes.data(), count, MPI_CHAR, rank, st.MPI_TAG, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE);
        if (st.MPI_TAG == kFailed) throw make_error("rank ", rank, ", task ", task, ": ", bytes);
        return bytes;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

void Scheduler::stop() {
  if (stopped_) return;
  stopped_ = true;
  const std::lock_guard<std::mutex> lock(mpi_mutex);
  const std::uint64_t none = 0;
  for (int r = 1; r < world().size; ++r) MPI_Send(&none, 1, MPI_UINT64_T, r, kStop, MPI_COMM_WORLD);
}

std::size_t serve(const std::function<std::string(std::uint64_t, const std::string&)>& task) {
  const World& w = world();
  if (w.root()) throw Error("dist::serve: rank 0 schedules, it does not serve");
  std::size_t done = 0;
  for (;;) {
    MPI_Status st;
    MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
    if (st.MPI_TAG == kStop) {
      std::uint64_t none = 0;
      MPI_Recv(&none, 1, MPI_UINT64_T, 0, kStop, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      return done;
    }
    int count = 0;
    MPI_Get_count(&st, MPI_CHAR, &count);
    std::string message(static_cast<std::size_t>(count), '\0');
    MPI_Recv(message.data(), count, MPI_CHAR, 0, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    std::string out;
    int tag = kOutput;
    try {
      std::uint64_t index = 0;
      if (message.size() < sizeof index) throw Error("dist: a task message without its number");
      std::memcpy(&index, message.data(), sizeof index);
      out = task(index, message.substr(sizeof index));
    } catch (const std::exception& e) {
      out = e.what();
      tag = kFailed;
    }
    send_bytes(out, 0, tag);
    ++done;
  }
}

std::size_t serve(const std::function<std::string(std::uint64_t)>& task) {
  return serve([&task](std::uint64_t index, const std::string&) { return task(index); });
}

#else

std::string Scheduler::run(int, std::uint64_t, const std::string&) {
  throw Error("dist::Scheduler: this build has no MPI support");
}

void Scheduler::stop() {
  stopped_ = true;
}

std::size_t serve(const std::function<std::string(std::uint64_t)>&) {
  throw Error("dist::serve: this build has no MPI support");
}

std::size_t serve(const std::function<std::string(std::uint64_t, const std::string&)>&) {
  throw Error("dist::serve: this build has no MPI support");
}

#endif

}  // namespace lookahead::dist
