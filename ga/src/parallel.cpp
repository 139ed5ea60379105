#include "animat/ga/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <stdexcept>
#include <thread>
#include <vector>

namespace animat::ga {

void parallel_for(std::size_t n, std::size_t threads, const std::function<void(std::size_t)>& fn) {
  if (threads == 0) throw std::invalid_argument("parallel_for: threads must be at least 1");
  if (n == 0) return;
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0};
  // Indices are handed out in increasing order, so every index below the lowest failure has
  // already been handed out when it is recorded: skipping later ones cannot change which wins.
  std::atomic<std::size_t> first_error{n};

  auto worker = [&] {
    for (std::size_t i = next.fetch_add(1); i < n; i = next.fetch_add(1)) {
      if (i > first_error.load()) continue;
      try {
        fn(i);
      } catch (...) {
        errors[i] = std::current_exception();
        for (std::size_t e = first_error.load(); i < e && !first_error.compare_exchange_weak(e, i);) {
        }
      }
    }
  };
  const std::size_t nthreads = std::min(threads, n);
  if (nthreads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(nthreads);
    for (std::size_t t = 0; t < nthreads; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  const std::size_t e = first_error.load();
  if (e < n) std::rethrow_exception(errors[e]);
}

}  // namespace animat::ga
