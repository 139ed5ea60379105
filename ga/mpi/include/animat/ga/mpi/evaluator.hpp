#pragma once
// Evaluation over MPI ranks (Open MPI, or any MPI-3 library), behind the GA's ga::Evaluator
// interface: the GA does not know it runs on a cluster and gives exactly the threaded result.
//
// Roles. Rank 0 runs the GA, writes every file and owns an MpiEvaluator. Every other rank calls
// serve(): it waits for problems (sent once each as ProblemDescription bytes and rebuilt through
// a registered ProblemFactory) and for chunks of genomes, evaluates each chunk on its threads
// with evaluate_guarded, and sends the results back, until rank 0 says stop.
//
// Load balancing is dynamic: a worker gets its next chunk (as many genomes as it has evaluating
// threads) when it returns the previous one, so a worker held up by a slow evaluation gets less
// of the batch. Rank 0 evaluates too, one genome at a time on its own threads, taking from the
// same queue, while its main thread only passes messages: on a machine or node whose cores are
// all given to ranks this keeps rank 0's cores busy (the GA step and the checkpoint between
// generations take well under a millisecond). Results are stored by index, so the output is the
// same whoever evaluated what. Message format: wire.hpp. Design and measurements:
// docs/cluster.md, docs/performance.md.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "animat/ga/evaluator.hpp"
#include "animat/ga/problem.hpp"

namespace animat::ga::mpi {

// Whether an MPI launcher (mpirun, mpiexec, srun with PMI/PMIx) started this process: one of the
// environment variables such launchers set. A program started by hand is not, and never
// initialises MPI, so it behaves exactly as it does without MPI.
bool launched_by_mpi_launcher();

// The MPI library's state for this process. Initialises MPI (MPI_THREAD_FUNNELED: only the main
// thread calls MPI) when launched_by_mpi_launcher(), else stays inactive (rank 0 of 1). Errors on
// MPI_COMM_WORLD are returned (MPI_ERRORS_RETURN) and become exceptions naming the operation and
// the rank. One per process.
class Session {
 public:
  Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  // MPI_Finalize after a clean end; when an exception is unwinding the process (a broken
  // job), MPI_Abort instead, so the other ranks do not wait for a rank that has gone.
  ~Session();

  bool active() const { return active_; }
  int rank() const { return rank_; }
  int size() const { return size_; }

  // Ends the whole job now with `code` (MPI_Abort); for a rank that cannot go on.
  [[noreturn]] void abort(int code) const;

 private:
  bool active_ = false;
  int rank_ = 0;
  int size_ = 1;
  int uncaught_at_start_ = 0;
};

// The evaluator failed as a whole: a lost rank, a worker that could not rebuild the problem, a
// message that does not decode. The GA leaves its state untouched when this is thrown.
class MpiError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The factories a worker can rebuild problems with, by ProblemDescription::kind.
using FactoryRegistry = std::map<std::string, ProblemFactory>;

// Rank 0's evaluator. Collective with serve() on the other ranks: the constructor learns every
// rank's thread count. `threads` ≥ 1 evaluating threads on rank 0; 0 is allowed when there are
// other ranks and makes rank 0 only pass messages. A session of one rank evaluates on rank 0's
// threads alone. `lanes` K ≥ 1: each of rank 0's threads evaluates K genomes at a time from the
// queue (Problem::evaluate_lanes) and a worker's chunk is K genomes per thread, evaluated so on
// its threads (ThreadPoolEvaluator); the results are the same for every K. The destructor tells every worker to stop
// (the clean shutdown).
class MpiEvaluator final : public Evaluator {
 public:
  MpiEvaluator(const Session& session, std::size_t threads, std::size_t lanes = 1);
  ~MpiEvaluator() override;

  std::vector<EvaluationResult> evaluate(const Problem& problem, std::span<const Genome> genomes) override;

  // E.g. "3 MPI ranks × 2 threads (6 evaluating threads)", with " × 8 lanes" for lanes 8.
  std::string description() const override;

  // Called between messages while a batch is out; when it returns true, evaluate stops handing
  // out work, waits for rank 0's own evaluations in progress and throws MpiError (for a job
  // being terminated: the last checkpoint stays the last one).
  void set_interrupt_check(std::function<bool()> check) { interrupt_ = std::move(check); }

  int ranks() const { return size_; }
  // Evaluating threads of each rank, rank 0 first.
  const std::vector<std::size_t>& threads_per_rank() const { return threads_; }

  // Sends stop to every worker now (the destructor does it if not done).
  void shutdown();

 private:
  std::uint64_t send_problem(const Problem& problem);

  int size_ = 1;
  std::size_t lanes_ = 1;
  std::vector<std::size_t> threads_;
  std::function<bool()> interrupt_;
  std::map<std::string, std::uint64_t> problem_ids_;  // encoded description → id sent to the workers
  std::uint64_t next_problem_id_ = 1;
  std::chrono::steady_clock::duration
      last_chunk_time_{};  // how long workers take: sets how long rank 0 sleeps between polls
  bool stopped_ = false;
};

// A worker rank's whole life: answers rank 0 until it says stop, evaluating on `threads` ≥ 1
// threads (one when a problem is not thread_safe()), each taking `lanes` genomes of a chunk at a time. A description of
// an unregistered kind or a factory that throws is reported to rank 0, which ends the job with that message. Throws
// MpiError when the communication itself fails.
void serve(const Session& session, const FactoryRegistry& factories, std::size_t threads, std::size_t lanes = 1);

}  // namespace animat::ga::mpi
