// One E-TD3 update (Td3Agent::Update, LibTorch), batch 100, the Table 1
// networks; compare with bench/etd3_update_torch.py (plain PyTorch):
//
//   build/bench/etd3_update_bench [--benchmark_filter=...]
//   /usr/bin/python3 bench/etd3_update_torch.py --cpp build/bench/etd3_update_bench
//   python bench/run.py --build build --parts etd3   (both; the table of
//                                                    docs/performance.md)
//
// Shapes (vector 3 x (1 + 1 + 15) = 51, action 3; k = ceil(0.22 G)):
//   raw16 16 x 16, pca16 16 x 4, stack16 16 x 16 (4k = 16),
//   raw32 32 x 32, pca32 32 x 8, stack32 32 x 32 (4k = 32).
// With k = ceil(0.22 G) the E-TD3 stack has the raw map's shape; both are
// listed so the rows match the Python table.
//
// Counters: updates_per_s, and GFLOP/s of the GEMM work (counted layer by
// layer: forward 2MKN per layer and network pass, weight gradient 2MKN,
// input gradient 2MKN except for the first convolution; the actor step's
// critic pass only down to the action columns), against BM_SgemmPeak: a
// 512^3 OpenBLAS sgemm and the largest layer's, dense-1 of the critic at
// 16 x 16 (100 x 2358 x 512) and at 32 x 32 (100 x 12598 x 512). Each
// benchmark sets the process's compute threads (SetComputeThreads) to its
// threads:N. The timed loop runs whole cycles of policy_delay = 2 updates
// (one critic-only, one with the actor step; KeepRunningBatch), and the
// iterations, times and counters are per update. At 2 threads run it with
// OMP_WAIT_POLICY=passive: with libgomp's default spinning, 2 threads are
// slower than 1 on 2 cores (docs/performance.md).
#include <cblas.h>

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "uavrelay/rl/td3.hpp"

namespace {

using uavrelay::rl::AgentOptions;
using uavrelay::rl::BatchView;
using uavrelay::rl::DefaultsFor;
using uavrelay::rl::ObservationShape;
using uavrelay::rl::SetComputeThreads;
using uavrelay::rl::Td3Agent;

constexpr int kBatch = 100, kVector = 51, kAction = 3;

struct Shape {
  const char* name;
  int rows, cols;
};

std::vector<Shape> Shapes() {
  std::vector<Shape> s;
  static std::vector<std::string> names;  // keeps the c_str alive
  for (int g : {16, 32}) {
    const int k = static_cast<int>(std::ceil(0.22 * g));
    s.push_back({nullptr, g, g});
    s.push_back({nullptr, g, k});
    s.push_back({nullptr, g, 4 * k});
  }
  names = {"raw16", "pca16", "stack16", "raw32", "pca32", "stack32"};
  for (std::size_t i = 0; i < s.size(); ++i) s[i].name = names[i].c_str();
  return s;
}

// GEMM FLOPs of one network pass per layer, as (M, K, N) triples.
struct Gemm {
  double m, k, n;
  double flops() const { return 2.0 * m * k * n; }
};
std::vector<Gemm> Layers(const AgentOptions& o, int rows, int cols, int extra, int out) {
  std::vector<Gemm> g;
  int h = rows, w = cols, c = 1;
  for (std::size_t i = 0; i < o.conv_channels.size(); ++i) {
    const int k = o.conv_kernels[i], s = o.conv_strides[i];
    const int ph = h < k ? (k - h + 1) / 2 : 0, pw = w < k ? (k - w + 1) / 2 : 0;
    h = (h + 2 * ph - k) / s + 1;
    w = (w + 2 * pw - k) / s + 1;
    g.push_back({double(kBatch) * h * w, double(k) * k * c, double(o.conv_channels[i])});
    c = o.conv_channels[i];
  }
  double in = double(h) * w * c + kVector + extra;
  for (int width : o.dense) {
    g.push_back({double(kBatch), in, double(width)});
    in = width;
  }
  g.push_back({double(kBatch), in, double(out)});
  return g;
}

double UpdateFlops(const AgentOptions& o, int rows, int cols) {
  const auto actor = Layers(o, rows, cols, 0, kAction);
  const auto critic = Layers(o, rows, cols, kAction, 1);
  const std::size_t nc = o.conv_channels.size();
  auto forward = [](const std::vector<Gemm>& net) {
    double f = 0;
    for (const auto& l : net) f += l.flops();
    return f;
  };
  auto backward = [&](const std::vector<Gemm>& net) {  // weights + inputs (not conv0's)
    double f = 0;
    for (std::size_t i = 0; i < net.size(); ++i) f += net[i].flops() * (i == 0 ? 1 : 2);
    return f;
  };
  double critic_step = forward(actor) + 4 * forward(critic) + 2 * backward(critic);
  double critic_to_action = 0;  // input gradients of the dense layers, dense-0 to the action
  for (std::size_t i = nc + 1; i < critic.size(); ++i) critic_to_action += critic[i].flops();
  critic_to_action += 2.0 * kBatch * critic[nc].n * kAction;
  double actor_step = forward(actor) + forward(critic) + critic_to_action + backward(actor);
  return critic_step + actor_step / o.policy_delay;
}

struct Data {
  std::vector<float> maps, vectors, actions, rewards, dones, next_maps, next_vectors, weights;
  BatchView view() const {
    return {kBatch,         maps.data(),      vectors.data(),      actions.data(),
            rewards.data(), dones.data(),     next_maps.data(),    next_vectors.data(),
            weights.data()};
  }
};

Data MakeData(int rows, int cols) {
  std::mt19937_64 rng(0);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto fill = [&](std::size_t n, float lo, float hi) {
    std::vector<float> v(n);
    for (float& x : v) x = lo + (hi - lo) * u(rng);
    return v;
  };
  const std::size_t map = std::size_t(rows) * cols;
  Data d;
  d.maps = fill(kBatch * map, 0, 1);
  d.vectors = fill(kBatch * kVector, 0, 1);
  d.actions = fill(kBatch * kAction, -1, 1);
  d.rewards = fill(kBatch, 0, 1);
  d.dones.assign(kBatch, 0.0f);
  d.next_maps = fill(kBatch * map, 0, 1);
  d.next_vectors = fill(kBatch * kVector, 0, 1);
  d.weights = fill(kBatch, 0.5, 1);
  return d;
}

void BM_Etd3Update(benchmark::State& state, Shape shape, int threads) {
  SetComputeThreads(threads);
  const AgentOptions o = DefaultsFor("etd3");
  Td3Agent agent(o, ObservationShape{shape.rows, shape.cols, kVector, kAction});
  const Data data = MakeData(shape.rows, shape.cols);
  const BatchView batch = data.view();
  for (int i = 0; i < 4; ++i) agent.Update(batch);  // allocation, first calls
  const int cycle = o.policy_delay;  // updates per actor step
  while (state.KeepRunningBatch(cycle)) {
    for (int i = 0; i < cycle; ++i) benchmark::DoNotOptimize(agent.Update(batch));
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["updates_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  state.counters["GFLOP_per_s"] =
      benchmark::Counter(n * UpdateFlops(o, shape.rows, shape.cols) * 1e-9,
                         benchmark::Counter::kIsRate);
  state.counters["parameters"] = static_cast<double>(agent.parameter_count());
  state.SetLabel(std::to_string(shape.rows) + "x" + std::to_string(shape.cols));
}

void BM_SgemmPeak(benchmark::State& state, int m, int k, int n, int threads) {
  SetComputeThreads(threads);
  std::vector<float> a(std::size_t(m) * k, 0.5f), b(std::size_t(k) * n, 0.25f),
      c(std::size_t(m) * n);
  for (auto _ : state) {
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, m, n, k, 1.0f, a.data(), k, b.data(), k,
                0.0f, c.data(), n);
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["GFLOP_per_s"] = benchmark::Counter(
      double(state.iterations()) * 2.0 * m * k * n * 1e-9, benchmark::Counter::kIsRate);
}

const bool kRegistered = [] {
  for (int threads : {1, 2}) {
    for (const Shape& s : Shapes()) {
      benchmark::RegisterBenchmark(
          ("BM_Etd3Update/" + std::string(s.name) + "/threads:" + std::to_string(threads)).c_str(),
          BM_Etd3Update, s, threads)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
    for (const auto& g : std::vector<std::array<int, 3>>{
             {512, 512, 512}, {100, 2358, 512}, {100, 12598, 512}}) {
      benchmark::RegisterBenchmark(("BM_SgemmPeak/" + std::to_string(g[0]) + "x" +
                                    std::to_string(g[1]) + "x" + std::to_string(g[2]) +
                                    "/threads:" + std::to_string(threads))
                                       .c_str(),
                                   BM_SgemmPeak, g[0], g[1], g[2], threads)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
    }
  }
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
