#pragma once
// The bytes the MPI evaluator sends between ranks: a problem description, a chunk of genomes, a
// chunk of results. Plain little-endian integers and the raw bits of every double, so a result
// that crosses the wire is the result the worker computed, bit for bit (NaN payloads, −0,
// subnormals included), whatever the ranks' byte order. Standard library only; no MPI here.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "animat/ga/problem.hpp"

namespace animat::ga::mpi {

// A message that does not decode: cut short, trailing bytes, counts that do not add up.
class WireError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A problem sent once to every worker, with the id later work chunks refer to.
struct ProblemMessage {
  std::uint64_t id = 0;
  ProblemDescription description;
};

// Genomes [first, first + genomes.size()) of the batch being evaluated.
struct WorkMessage {
  std::uint64_t problem_id = 0;
  std::uint64_t first = 0;
  std::vector<Genome> genomes;
};

// Their results, in the same order.
struct ResultMessage {
  std::uint64_t first = 0;
  std::vector<EvaluationResult> results;
};

// A worker's answer to a ProblemMessage: empty when it rebuilt the problem, else why not.
struct AckMessage {
  std::string error;
};

std::string encode(const ProblemMessage& m);
std::string encode(const WorkMessage& m);
std::string encode(const ResultMessage& m);
std::string encode(const AckMessage& m);

ProblemMessage decode_problem(std::string_view bytes);
WorkMessage decode_work(std::string_view bytes);
ResultMessage decode_result(std::string_view bytes);
AckMessage decode_ack(std::string_view bytes);

}  // namespace animat::ga::mpi
