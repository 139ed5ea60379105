// animat_bench's main: Google Benchmark's, and --stage_results=FILE, where the stage benchmarks'
// figures are written as JSON when the run ends (stage_results.hpp).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "stage_results.hpp"

int main(int argc, char** argv) {
  const std::string flag = "--stage_results=";
  std::string results;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind(flag, 0) == 0)
      results = a.substr(flag.size());
    else
      args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (results.empty()) return 0;
  std::ifstream loadavg("/proc/loadavg");
  std::string l1, l5, l15;
  loadavg >> l1 >> l5 >> l15;
  if (!animat::bench::write_stage_results(results, std::thread::hardware_concurrency(), l1 + " " + l5 + " " + l15)) {
    std::fprintf(stderr, "animat_bench: --stage_results=%s: cannot write the file\n", results.c_str());
    return 1;
  }
  return 0;
}
