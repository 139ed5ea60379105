#pragma once
// What `animat evolve` and `animat table1` hand the batch runner (scenes/jobs.hpp) from the
// command-line layer: the evaluator (threads, or under an MPI launcher every rank), the progress
// display and the end-of-run pictures. docs/evolution.md, section 3; MPI: docs/cluster.md.
#include <cstddef>

#include "animat/scenes/jobs.hpp"

namespace animat::tools::evolve {

// Runs `job` evaluating on `threads` threads (under mpirun/srun: rank 0 runs it, every rank
// evaluates on `threads` threads, and ranks other than 0 return 0 when it ends). `render`: at the
// end of each run fitness.png, and best_strip.png for a stage with a body. Returns the runner's
// status (0, or 128 + signal); `worker` (if given) is set on the MPI ranks that only evaluated.
int run_job(const scenes::jobs::Job& job, std::size_t threads, bool render, bool* worker = nullptr);

}  // namespace animat::tools::evolve
