// Google Benchmark: coverage-map cost against cells per side and diffraction
// method (make bench). The growth table of docs/performance.md comes from here.
#include <benchmark/benchmark.h>

#include "uavrelay/coverage/coverage.hpp"

namespace {

using uavrelay::Diffraction;

void BM_CoverageMap(benchmark::State& state) {
  const int cells = static_cast<int>(state.range(0));
  const auto method = static_cast<Diffraction>(state.range(1));
  const int threads = static_cast<int>(state.range(2));
  const uavrelay::Terrain terrain = uavrelay::Terrain::Synthetic(28000.0, cells, 1);
  uavrelay::RadioModel radio;
  radio.diffraction = method;
  uavrelay::CoverageOptions options;
  options.num_threads = threads;
  const std::vector<uavrelay::Point3> uav = {{9000.0, 15000.0, 120.0}};
  for (auto _ : state) {
    benchmark::DoNotOptimize(uavrelay::CoverageMap(terrain, radio, uav, options));
  }
  state.SetLabel(uavrelay::DiffractionName(method));
  state.counters["cells_per_s"] = benchmark::Counter(static_cast<double>(cells) * cells,
                                                     benchmark::Counter::kIsIterationInvariantRate);
}

void Args(benchmark::internal::Benchmark* b) {
  for (int threads : {1, 2}) {
    for (int method = 0; method < 4; ++method) {
      for (int cells : {16, 32, 64, 128, 256}) b->Args({cells, method, threads});
    }
  }
  b->ArgNames({"cells", "method", "threads"});
  b->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_CoverageMap)->Apply(Args);

}  // namespace

BENCHMARK_MAIN();
