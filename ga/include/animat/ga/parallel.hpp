#pragma once
// The one work loop behind every batch of independent evaluations (GA generations, parameter
// sweeps): indices handed out from an atomic counter, so a slow item never holds up the others,
// and every result stored by its index, so the output does not depend on which thread ran what.
#include <cstddef>
#include <functional>

namespace animat::ga {

// Calls fn(i) for every i in [0, n) on min(threads, n) threads (the calling thread counts as one
// when only one is needed: no thread is started for threads = 1 or n ≤ 1). fn must be safe to call
// concurrently for different i and should write its result to slot i of storage sized beforehand.
// threads = 0 throws std::invalid_argument.
//
// If fn throws, no index above the lowest failing one that is not yet started is started (their
// work would be thrown away), every thread is joined, and the exception of the lowest failing
// index is rethrown, so the error is the same for any thread count. Callers that must go on past
// a failing item catch inside fn.
void parallel_for(std::size_t n, std::size_t threads, const std::function<void(std::size_t)>& fn);

}  // namespace animat::ga
