#include "animat/ga/mpi/evaluator.hpp"

// Only the C API: the deprecated C++ bindings add nothing and do not build warning-free.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <limits>
#include <thread>
#include <utility>

#include "animat/ga/mpi/wire.hpp"

namespace animat::ga::mpi {
namespace {

// Message tags of the protocol (wire.hpp gives each message's bytes).
constexpr int kTagProblem = 1;  // rank 0 → worker: ProblemMessage
constexpr int kTagAck = 2;      // worker → rank 0: AckMessage
constexpr int kTagWork = 3;     // rank 0 → worker: WorkMessage
constexpr int kTagResult = 4;   // worker → rank 0: ResultMessage
constexpr int kTagStop = 5;     // rank 0 → worker: no bytes; the worker returns from serve()

std::string mpi_error_text(int code) {
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  if (MPI_Error_string(code, text, &length) != MPI_SUCCESS) return "MPI error " + std::to_string(code);
  return std::string(text, static_cast<std::size_t>(length));
}

void check(int code, const std::string& what) {
  if (code != MPI_SUCCESS) throw MpiError("MPI: " + what + " failed: " + mpi_error_text(code));
}

int my_rank() {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}

void send(int to, int tag, const std::string& bytes) {
  if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw MpiError("MPI: message of " + std::to_string(bytes.size()) + " bytes to rank " + std::to_string(to) +
                   " exceeds the 2 GiB a single send can carry");
  check(MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD),
        "rank " + std::to_string(my_rank()) + " sending to rank " + std::to_string(to));
}

std::string receive(const MPI_Status& probed) {
  int count = 0;
  check(MPI_Get_count(&probed, MPI_BYTE, &count), "reading the size of a message");
  std::string bytes(static_cast<std::size_t>(count), '\0');
  check(MPI_Recv(bytes.data(), count, MPI_BYTE, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "rank " + std::to_string(my_rank()) + " receiving from rank " + std::to_string(probed.MPI_SOURCE));
  return bytes;
}

// Waiting without holding a core: Open MPI's blocking receive spins, which on a node whose cores
// are all evaluating would take one away from the evaluations. Polls back-to-back for the first
// kSpin (an answer that is on its way, such as a worker's next chunk, is caught without a
// context switch), then sleeps, doubling from kFirstSleep up to a cap. The cap follows the work:
// 1/kCapDivisor of the time the last chunk took to evaluate, within [kMinCap, kMaxCap], so a
// message that arrives while a rank sleeps waits at most about 0.5 % of an evaluation, and a rank
// waiting through a long evaluation wakes only a few hundred times (docs/performance.md, "MPI
// evaluator").
using Micros = std::chrono::microseconds;
constexpr Micros kSpin{100};
constexpr Micros kFirstSleep{10};
constexpr Micros kMinCap{20};
constexpr Micros kMaxCap{2000};
constexpr long kCapDivisor = 200;

Micros sleep_cap(std::chrono::steady_clock::duration chunk_time) {
  return std::clamp(std::chrono::duration_cast<Micros>(chunk_time) / kCapDivisor, kMinCap, kMaxCap);
}

class Backoff {
 public:
  explicit Backoff(Micros cap) : cap_(cap) {}
  void wait() {
    if (std::chrono::steady_clock::now() - start_ < kSpin) return;
    std::this_thread::sleep_for(sleep_);
    sleep_ = std::min(cap_, sleep_ * 2);
  }

 private:
  Micros cap_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  Micros sleep_ = kFirstSleep;
};

// Polls for a message from `source` with `tag` (MPI_ANY_* allowed) until one is there.
MPI_Status wait_for(int source, int tag, Micros cap, const std::function<bool()>& interrupted = {}) {
  Backoff backoff(cap);
  for (;;) {
    int flag = 0;
    MPI_Status status;
    check(MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, &status),
          "rank " + std::to_string(my_rank()) + " waiting for a message");
    if (flag) return status;
    if (interrupted && interrupted()) throw MpiError("MPI evaluator: interrupted while waiting for the other ranks");
    backoff.wait();
  }
}

std::vector<std::size_t> gather_threads(std::size_t mine, int size) {
  unsigned long long value = mine;
  std::vector<unsigned long long> all(static_cast<std::size_t>(size));
  check(MPI_Gather(&value, 1, MPI_UNSIGNED_LONG_LONG, all.data(), 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD),
        "gathering the thread count of every rank");
  return {all.begin(), all.end()};
}

}  // namespace

bool launched_by_mpi_launcher() {
  // Open MPI's mpirun, PMIx launchers (Open MPI 4+, Slurm's srun --mpi=pmix), PMI-1/2 launchers
  // (MPICH's hydra, srun --mpi=pmi2).
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}

Session::Session() {
  if (!launched_by_mpi_launcher()) return;
  int provided = MPI_THREAD_SINGLE;
  check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  active_ = true;
  uncaught_at_start_ = std::uncaught_exceptions();
  // Errors become exceptions here rather than ending the process inside the library, so rank 0
  // can say what failed; a lost rank still ends the job (MPI jobs are not fault tolerant).
  check(MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN), "MPI_Comm_set_errhandler");
  if (provided < MPI_THREAD_FUNNELED)
    throw MpiError("MPI: the library provides thread level " + std::to_string(provided) +
                   ", below MPI_THREAD_FUNNELED, which evaluating on threads needs");
  check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "MPI_Comm_rank");
  check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "MPI_Comm_size");
}

Session::~Session() {
  if (!active_) return;
  if (std::uncaught_exceptions() > uncaught_at_start_) MPI_Abort(MPI_COMM_WORLD, 1);
  MPI_Finalize();
}

void Session::abort(int code) const {
  if (active_) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

MpiEvaluator::MpiEvaluator(const Session& session, std::size_t threads, std::size_t lanes)
    : size_(session.size()), lanes_(lanes) {
  if (lanes == 0) throw MpiError("MpiEvaluator: lanes must be at least 1");
  if (session.rank() != 0)
    throw MpiError("MpiEvaluator belongs on rank 0; rank " + std::to_string(session.rank()) + " calls serve()");
  if (threads == 0 && size_ == 1) throw MpiError("MpiEvaluator: 0 threads on rank 0 needs other ranks to evaluate");
  threads_ = session.active() ? gather_threads(threads, size_) : std::vector<std::size_t>{threads};
}

MpiEvaluator::~MpiEvaluator() {
  try {
    shutdown();
  } catch (const std::exception& e) {
    std::cerr << "animat: " << e.what() << "\n";
  }
}

void MpiEvaluator::shutdown() {
  if (stopped_) return;
  stopped_ = true;
  for (int w = 1; w < size_; ++w) send(w, kTagStop, {});
}

std::string MpiEvaluator::description() const {
  std::size_t total = 0;
  for (std::size_t t : threads_) total += t;
  const bool uniform = std::all_of(threads_.begin(), threads_.end(), [&](std::size_t t) { return t == threads_[0]; });
  std::string per_rank;
  if (uniform) {
    per_rank = std::to_string(threads_[0]) + (threads_[0] == 1 ? " thread" : " threads");
  } else {
    for (std::size_t r = 0; r < threads_.size(); ++r) {
      if (r > 0) per_rank += '+';
      per_rank += std::to_string(threads_[r]);
    }
    per_rank += " threads";
  }
  return std::to_string(size_) + (size_ == 1 ? " MPI rank × " : " MPI ranks × ") + per_rank + " (" +
         std::to_string(total) + " evaluating threads)" +
         (lanes_ == 1 ? "" : " × " + std::to_string(lanes_) + " lanes");
}

std::uint64_t MpiEvaluator::send_problem(const Problem& problem) {
  std::optional<ProblemDescription> description = problem.describe();
  if (!description)
    throw MpiError(
        "MPI evaluator: this problem cannot be sent to other ranks (it has no plain-data description); "
        "run it without mpirun");
  std::string key = encode(ProblemMessage{0, *description});
  if (auto it = problem_ids_.find(key); it != problem_ids_.end()) return it->second;
  const std::uint64_t id = next_problem_id_++;
  const std::string message = encode(ProblemMessage{id, *description});
  for (int w = 1; w < size_; ++w) send(w, kTagProblem, message);
  std::string errors;
  for (int w = 1; w < size_; ++w) {
    const AckMessage ack = decode_ack(receive(wait_for(w, kTagAck, kMinCap, interrupt_)));
    if (ack.error.empty()) continue;
    if (!errors.empty()) errors += "; ";
    errors += "rank " + std::to_string(w) + ": " + ack.error;
  }
  if (!errors.empty())
    throw MpiError("MPI evaluator: problem '" + description->kind + "' could not be rebuilt: " + errors);
  problem_ids_.emplace(std::move(key), id);
  return id;
}

std::vector<EvaluationResult> MpiEvaluator::evaluate(const Problem& problem, std::span<const Genome> genomes) {
  if (stopped_) throw MpiError("MPI evaluator: used after shutdown");
  const std::size_t n = genomes.size();
  if (n == 0) return {};
  if (size_ == 1) return ThreadPoolEvaluator(threads_[0], lanes_).evaluate(problem, genomes);

  const std::uint64_t problem_id = send_problem(problem);
  const bool safe = problem.thread_safe();
  std::vector<EvaluationResult> results(n);

  // One queue of indices for rank 0's threads (one genome at a time, into `lanes` lanes each) and
  // the workers (a chunk of `lanes` genomes per thread they have), handed out in increasing order.
  std::atomic<std::size_t> next{0};
  std::atomic<bool> halt{false};
  auto claim = [&](std::size_t count) -> std::pair<std::size_t, std::size_t> {
    if (halt.load()) return {n, n};
    const std::size_t first = next.fetch_add(count);
    if (first >= n) return {n, n};
    return {first, std::min(n, first + count)};
  };

  std::vector<std::exception_ptr> local_errors;
  std::vector<std::thread> local;
  const std::size_t local_threads = safe ? threads_[0] : std::min<std::size_t>(1, threads_[0]);
  local_errors.resize(local_threads);
  for (std::size_t t = 0; t < local_threads; ++t) {
    local.emplace_back([&, t] {
      try {
        if (lanes_ == 1) {
          for (auto [first, end] = claim(1); first < end; std::tie(first, end) = claim(1))
            results[first] = evaluate_guarded(problem, genomes[first]);
          return;
        }
        // `lanes_` genomes at a time, each lane that frees up taking the next from the queue.
        struct Queue final : LaneQueue {
          decltype(claim)& take;
          std::vector<EvaluationResult>& out;
          Queue(decltype(claim)& t, std::vector<EvaluationResult>& o) : take(t), out(o) {}
          std::optional<std::size_t> next() override {
            const auto [first, end] = take(1);
            if (first >= end) return std::nullopt;
            return first;
          }
          void put(std::size_t index, EvaluationResult result) override { out[index] = std::move(result); }
        } queue(claim, results);
        evaluate_guarded(problem, genomes, lanes_, queue);
      } catch (...) {
        local_errors[t] = std::current_exception();
        halt.store(true);
      }
    });
  }
  auto join_local = [&] {
    halt.store(true);
    for (auto& thread : local) thread.join();
    local.clear();
  };

  try {
    std::vector<std::pair<std::size_t, std::size_t>> out(static_cast<std::size_t>(size_),
                                                         {0, 0});  // chunk each worker holds
    std::vector<std::chrono::steady_clock::time_point> sent_at(static_cast<std::size_t>(size_));
    auto& chunk_time = last_chunk_time_;
    int busy = 0;
    auto dispatch = [&](int w) {
      const std::size_t chunk = (safe ? std::max<std::size_t>(1, threads_[static_cast<std::size_t>(w)]) : 1) * lanes_;
      const auto [first, end] = claim(chunk);
      if (first >= end) return;
      WorkMessage m{
          problem_id,
          first,
          {genomes.begin() + static_cast<std::ptrdiff_t>(first), genomes.begin() + static_cast<std::ptrdiff_t>(end)}};
      send(w, kTagWork, encode(m));
      out[static_cast<std::size_t>(w)] = {first, end};
      sent_at[static_cast<std::size_t>(w)] = std::chrono::steady_clock::now();
      ++busy;
    };
    for (int w = 1; w < size_; ++w) dispatch(w);
    while (busy > 0) {
      const MPI_Status status = wait_for(MPI_ANY_SOURCE, kTagResult, sleep_cap(chunk_time), interrupt_);
      const int w = status.MPI_SOURCE;
      chunk_time = std::chrono::steady_clock::now() - sent_at[static_cast<std::size_t>(w)];
      ResultMessage m = decode_result(receive(status));
      auto& held = out[static_cast<std::size_t>(w)];
      if (m.first != held.first || m.results.size() != held.second - held.first)
        throw MpiError("MPI evaluator: rank " + std::to_string(w) + " returned results " + std::to_string(m.first) +
                       "+" + std::to_string(m.results.size()) + " for the chunk " + std::to_string(held.first) + "+" +
                       std::to_string(held.second - held.first) + " it was sent");
      std::move(m.results.begin(), m.results.end(), results.begin() + static_cast<std::ptrdiff_t>(held.first));
      held = {0, 0};
      --busy;
      dispatch(w);
    }
  } catch (...) {
    join_local();
    throw;
  }
  // The workers are done; rank 0's threads finish the genomes they hold.
  for (auto& thread : local) thread.join();
  local.clear();
  for (const auto& e : local_errors)
    if (e) std::rethrow_exception(e);
  return results;
}

void serve(const Session& session, const FactoryRegistry& factories, std::size_t threads, std::size_t lanes) {
  if (!session.active() || session.rank() == 0) throw MpiError("serve() runs on the worker ranks of an MPI job");
  if (threads == 0) throw MpiError("serve(): threads must be at least 1");
  if (lanes == 0) throw MpiError("serve(): lanes must be at least 1");
  gather_threads(threads, session.size());
  std::map<std::uint64_t, std::unique_ptr<Problem>> problems;
  const ThreadPoolEvaluator evaluator_prototype(threads, lanes);
  std::chrono::steady_clock::duration chunk_time{};  // of the last chunk evaluated
  for (;;) {
    const MPI_Status status = wait_for(0, MPI_ANY_TAG, sleep_cap(chunk_time));
    const std::string bytes = receive(status);
    switch (status.MPI_TAG) {
      case kTagStop:
        return;
      case kTagProblem: {
        ProblemMessage m = decode_problem(bytes);
        AckMessage ack;
        if (auto f = factories.find(m.description.kind); f == factories.end()) {
          ack.error = "no factory registered for problem kind '" + m.description.kind + "'";
        } else {
          try {
            std::unique_ptr<Problem> p = f->second(m.description.data);
            if (!p) throw std::runtime_error("the factory returned no problem");
            problems[m.id] = std::move(p);
          } catch (const std::exception& e) {
            ack.error = e.what();
          }
        }
        send(0, kTagAck, encode(ack));
        break;
      }
      case kTagWork: {
        WorkMessage m = decode_work(bytes);
        const auto p = problems.find(m.problem_id);
        if (p == problems.end())
          throw MpiError("MPI worker: work for problem " + std::to_string(m.problem_id) + ", which was never sent");
        for (const Genome& g : m.genomes)
          if (g.size() != p->second->dimension())
            throw MpiError("MPI worker: a genome of " + std::to_string(g.size()) +
                           " genes for a problem of dimension " + std::to_string(p->second->dimension()));
        ThreadPoolEvaluator evaluator = evaluator_prototype;
        const auto start = std::chrono::steady_clock::now();
        ResultMessage r{m.first, evaluator.evaluate(*p->second, m.genomes)};
        chunk_time = std::chrono::steady_clock::now() - start;
        send(0, kTagResult, encode(r));
        break;
      }
      default:
        throw MpiError("MPI worker: unexpected message tag " + std::to_string(status.MPI_TAG));
    }
  }
}

}  // namespace animat::ga::mpi
