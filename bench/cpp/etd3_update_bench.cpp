// One E-TD3 update (Td3Agent::Update, LibTorch), batch 100, the Table 1
// networks; compare with bench/references/etd3_update_torch.py (plain PyTorch):
//
//   build/bench/etd3_update_bench [--benchmark_filter=...]
//   /usr/bin/python3 bench/references/etd3_update_torch.py --cpp build/bench/etd3_update_bench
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
// threads:N, and the update benchmarks tune the allocators (TuneAllocator,
// uavrelay/rl/runtime.hpp) as the Trainer does. The timed loop runs whole cycles of policy_delay =
// 2 updates (one critic-only, one with the actor step; KeepRunningBatch), and the iterations, times
// and counters are per update. At 2 threads run it with OMP_WAIT_POLICY=passive: with libgomp's
// default spinning, 2 threads are slower than 1 on 2 cores (docs/performance.md).
//
// Scaling (bench/parts/scaling.py):
//   BM_PaperUpdate/algo:A/threads:1  the paper's scale (64 x 64 maps): each
//       algorithm's update on its own observation (TD3 the raw map, TD3-PCA
//       64 x k, E-TD3 64 x 4k; k = $UAVRELAY_BENCH_PAPER_K, else 15) with
//       its defaults, and
//       BM_PaperSgemm/MxKxN/algo:A the sgemm of the critic's first dense
//       layer there; BM_StreamTriad the memory bandwidth (a = b + s c over
//       3 x 64 MiB, GB/s counted as 12 bytes per element), with the bytes the
//       update's element-wise passes over the parameters must move at least
//       (counters adam_bytes, polyak_bytes per update: a fused Adam reads
//       p, g, m, v and writes p, m, v, 28 bytes per parameter; Polyak reads
//       the target and the source and writes the target, 12) for the bound
//       of docs/performance.md;
//   BM_Etd3UpdateScaling/cells:G/threads:1  the same update on the E-TD3
//       stack G x 4k, k = ceil(0.22 G), for G = 8, 16, 24, 32, 48; counters
//       also GFLOP_per_update (the GEMM count above), so the measured
//       growth can be set against the counted one (the convolutions and the
//       first dense layer grow with the map cells, the rest is constant);
//   BM_ReplayBytes/cells:G  the E-TD3 replay memory (prioritized, stack 4,
//       k = ceil(0.22 G), 15 users and 1 UAV): BytesPerTransition,
//       NaiveBytesPerTransition (s and s' as full stacks), their ratio (the
//       target: <= 0.3), the ratio with the episode-start slots of 100-step
//       episodes, and the resident bytes per slot measured around the
//       constructor (/proc/self/statm), uniform and prioritized (the sum
//       tree's share; in a forked child, see SlotResidentBytes). The timed
//       loop is one Sample of batch 100.
#include <benchmark/benchmark.h>
#include <cblas.h>
#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "uavrelay/replay/prioritized_replay.hpp"
#include "uavrelay/replay/replay.hpp"
#include "uavrelay/rl/runtime.hpp"
#include "uavrelay/rl/td3.hpp"

namespace {

using uavrelay::AgentOptions;
using uavrelay::DefaultsFor;
using uavrelay::rl::BatchView;
using uavrelay::rl::ObservationShape;
using uavrelay::rl::SetComputeThreads;
using uavrelay::rl::Td3Agent;
using uavrelay::rl::TuneAllocator;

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

// Parameters of one network (weights and biases of every layer).
double ParameterCount(const AgentOptions& o, int rows, int cols, int extra, int out) {
  double n = 0;
  for (const Gemm& g : Layers(o, rows, cols, extra, out)) n += g.k * g.n + g.n;
  return n;
}

// The fewest bytes the update's passes over the parameters move, per update
// (see the header): Adam of the two critics every update and of the actor
// every policy_delay updates; Polyak of the three targets every
// policy_delay updates.
std::pair<double, double> ParameterBytes(const AgentOptions& o, int rows, int cols) {
  const double actor = ParameterCount(o, rows, cols, 0, kAction);
  const double critics = 2 * ParameterCount(o, rows, cols, kAction, 1);
  const double adam = 28.0 * (critics + actor / o.policy_delay);
  const double polyak = 12.0 * (critics + actor) / o.policy_delay;
  return {adam, polyak};
}

struct Data {
  std::vector<float> maps, vectors, actions, rewards, dones, next_maps, next_vectors, weights;
  BatchView view() const {
    return {kBatch,       maps.data(),      vectors.data(),      actions.data(), rewards.data(),
            dones.data(), next_maps.data(), next_vectors.data(), weights.data()};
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

void BM_Etd3Update(benchmark::State& state, Shape shape, int threads,
                   const char* algorithm = "etd3") {
  SetComputeThreads(threads);
  TuneAllocator();  // as the Trainer does (train.tune_allocator); rl/runtime.hpp
  const AgentOptions o = DefaultsFor(algorithm);
  Td3Agent agent(o, ObservationShape{shape.rows, shape.cols, kVector, kAction});
  const Data data = MakeData(shape.rows, shape.cols);
  const BatchView batch = data.view();
  for (int i = 0; i < 4; ++i) agent.Update(batch);  // allocation, first calls
  const int cycle = o.policy_delay;                 // updates per actor step
  while (state.KeepRunningBatch(cycle)) {
    for (int i = 0; i < cycle; ++i) benchmark::DoNotOptimize(agent.Update(batch));
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["updates_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  state.counters["GFLOP_per_s"] = benchmark::Counter(
      n * UpdateFlops(o, shape.rows, shape.cols) * 1e-9, benchmark::Counter::kIsRate);
  state.counters["parameters"] = static_cast<double>(agent.parameter_count());
  const auto bytes = ParameterBytes(o, shape.rows, shape.cols);
  state.counters["adam_bytes"] = bytes.first;
  state.counters["polyak_bytes"] = bytes.second;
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

// The update at map size G (the E-TD3 stack's shape, as stack16 and stack32).
Shape StackShape(int g) { return {nullptr, g, 4 * static_cast<int>(std::ceil(0.22 * g))}; }

void BM_Etd3UpdateScaling(benchmark::State& state, int g, int threads) {
  const Shape shape = StackShape(g);
  BM_Etd3Update(state, shape, threads);
  const AgentOptions o = DefaultsFor("etd3");
  state.counters["GFLOP_per_update"] = UpdateFlops(o, shape.rows, shape.cols) * 1e-9;
  state.counters["map_rows"] = shape.rows;
  state.counters["map_cols"] = shape.cols;
}

// The paper's scale (configs/paper.yaml: 64 x 64 maps): each algorithm's
// update on its own observation, the raw 64 x 64 map (TD3), one compressed
// map 64 x k (TD3-PCA) and the stack 64 x 4k (E-TD3). k: the environment
// variable UAVRELAY_BENCH_PAPER_K (bench/parts/paper_scale.py sets it to the
// components the preset's PCA keeps), else ceil(0.22 G) = 15 (the paper's
// "about 22% of the features").
constexpr int kPaperCells = 64;

int PaperComponents() {
  const char* k = std::getenv("UAVRELAY_BENCH_PAPER_K");
  const int fallback = static_cast<int>(std::ceil(0.22 * kPaperCells));
  if (k == nullptr || *k == '\0') return fallback;
  const int n = std::atoi(k);
  return n >= 1 && n <= kPaperCells ? n : fallback;
}

Shape PaperShape(const std::string& algorithm) {
  const int g = kPaperCells, k = PaperComponents();
  if (algorithm == "td3") return {nullptr, g, g};
  return {nullptr, g, algorithm == "td3_pca" ? k : 4 * k};
}

void BM_PaperUpdate(benchmark::State& state, std::string algorithm, int threads) {
  const Shape shape = PaperShape(algorithm);
  BM_Etd3Update(state, shape, threads, algorithm.c_str());
  const AgentOptions o = DefaultsFor(algorithm);
  state.counters["GFLOP_per_update"] = UpdateFlops(o, shape.rows, shape.cols) * 1e-9;
  state.counters["map_rows"] = shape.rows;
  state.counters["map_cols"] = shape.cols;
}

void BM_StreamTriad(benchmark::State& state) {
  const std::size_t n = std::size_t(64) << 20 >> 2;  // 64 MiB of floats per array
  std::vector<float> a(n, 0.0f), b(n, 1.0f), c(n, 2.0f);
  const float s = 0.5f;
  for (auto _ : state) {
    float* __restrict pa = a.data();
    const float* __restrict pb = b.data();
    const float* __restrict pc = c.data();
    for (std::size_t i = 0; i < n; ++i) pa[i] = pb[i] + s * pc[i];
    benchmark::DoNotOptimize(a.data());
    benchmark::ClobberMemory();
  }
  state.counters["GB_per_s"] = benchmark::Counter(
      double(state.iterations()) * 12.0 * double(n) * 1e-9, benchmark::Counter::kIsRate);
}

// The critic's first dense layer at the paper's scale, (M, K, N) for the
// sgemm peak of that size.
std::array<int, 3> PaperDense1(const std::string& algorithm) {
  const Shape shape = PaperShape(algorithm);
  const auto critic = Layers(DefaultsFor(algorithm), shape.rows, shape.cols, kAction, 1);
  const Gemm& g = critic[DefaultsFor(algorithm).conv_channels.size()];
  return {static_cast<int>(g.m), static_cast<int>(g.k), static_cast<int>(g.n)};
}

// Resident bytes of this process (/proc/self/statm), -1 when unreadable.
double ResidentBytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return -1.0;
  long size = 0, resident = 0;
  const int n = std::fscanf(f, "%ld %ld", &size, &resident);
  std::fclose(f);
  return n == 2 ? double(resident) * double(sysconf(_SC_PAGESIZE)) : -1.0;
}

// Resident bytes per slot that constructing a replay memory of these options
// adds, measured in a forked child (its own allocator state: with mmap for
// every block over 64 KiB, and malloc_trim first, so that free heap blocks
// left by the parent's earlier benchmarks, already resident, cannot hide the
// new allocation; see also ResidentPerSlot); -1 on failure.
double SlotResidentBytes(const uavrelay::ReplayOptions& o, bool prioritized) {
  int fds[2];
  if (pipe(fds) != 0) return -1.0;
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return -1.0;
  }
  if (pid == 0) {
    close(fds[0]);
    // Free blocks the parent left in the heap are resident (and shared with
    // the parent): give their pages back first, so that reusing them counts.
    malloc_trim(0);
    mallopt(M_MMAP_THRESHOLD, 64 * 1024);
    double per_slot = -1.0;
    const double before = ResidentBytes();
    if (prioritized) {
      uavrelay::PrioritizedReplayMemory m(o);
      per_slot = (ResidentBytes() - before) / double(o.capacity);
    } else {
      uavrelay::ReplayMemory m(o);
      per_slot = (ResidentBytes() - before) / double(o.capacity);
    }
    const ssize_t written = write(fds[1], &per_slot, sizeof per_slot);
    _exit(written == sizeof per_slot ? 0 : 1);
  }
  close(fds[1]);
  double per_slot = -1.0;
  if (read(fds[0], &per_slot, sizeof per_slot) != sizeof per_slot) per_slot = -1.0;
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return per_slot;
}

constexpr int kReplayCells[] = {8, 16, 24, 32, 48, 64};

uavrelay::ReplayOptions ReplayOptionsFor(int g) {
  uavrelay::ReplayOptions o;
  o.capacity = 20000;
  o.map_rows = g;
  o.frame_cols = static_cast<int>(std::ceil(0.22 * g));
  o.stack_depth = 4;
  o.vector_size = kVector;
  o.action_size = kAction;
  return o;
}

// {G: (uniform, prioritized) resident bytes per slot}, measured for every G
// at the first call, before this process allocates any replay memory itself
// (a forked child reuses the parent's free heap blocks, already resident).
const std::map<int, std::pair<double, double>>& ResidentPerSlot() {
  static const std::map<int, std::pair<double, double>> table = [] {
    std::map<int, std::pair<double, double>> t;
    for (int g : kReplayCells) {
      const auto o = ReplayOptionsFor(g);
      t[g] = {SlotResidentBytes(o, false), SlotResidentBytes(o, true)};
    }
    return t;
  }();
  return table;
}

void BM_ReplayBytes(benchmark::State& state) {
  using uavrelay::PrioritizedReplayMemory;
  using uavrelay::ReplayBatch;
  const int g = static_cast<int>(state.range(0));
  constexpr int kEpisode = 100;  // env.episode.steps default
  const auto o = ReplayOptionsFor(g);
  const auto it = ResidentPerSlot().find(g);
  const double uniform_rss = it == ResidentPerSlot().end() ? -1.0 : it->second.first;
  const double prioritized_rss = it == ResidentPerSlot().end() ? -1.0 : it->second.second;
  PrioritizedReplayMemory memory(o);

  std::mt19937_64 rng(0);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> frame(o.frame_size()), vec(o.vector_size), act(o.action_size);
  auto fill = [&](std::vector<float>& v) {
    for (float& x : v) x = u(rng);
  };
  for (int step = 0; step < 2000; ++step) {  // 20 episodes
    fill(frame);
    fill(vec);
    if (step % kEpisode == 0) {
      memory.AddFirst(frame.data(), vec.data());
    } else {
      fill(act);
      memory.Add(act.data(), u(rng), false, frame.data(), vec.data());
    }
  }
  ReplayBatch batch;
  for (auto _ : state) {
    memory.Sample(kBatch, rng, batch);
    benchmark::DoNotOptimize(batch.maps.data());
  }
  const double bytes = double(memory.BytesPerTransition());
  const double naive = double(memory.NaiveBytesPerTransition());
  state.counters["frame_cols"] = o.frame_cols;
  state.counters["bytes_per_transition"] = bytes;
  state.counters["naive_bytes_per_transition"] = naive;
  state.counters["bytes_ratio"] = memory.BytesRatio();
  state.counters["bytes_ratio_with_starts"] = bytes * (kEpisode + 1.0) / kEpisode / naive;
  state.counters["rss_bytes_per_slot_uniform"] = uniform_rss;
  state.counters["rss_bytes_per_slot_prioritized"] = prioritized_rss;
  state.SetLabel(std::to_string(g) + "x" + std::to_string(o.frame_cols) + " frames, stack 4");
}
BENCHMARK(BM_ReplayBytes)
    ->ArgName("cells")
    ->Apply([](benchmark::internal::Benchmark* b) {
      for (int g : kReplayCells) b->Arg(g);
    })
    ->Unit(benchmark::kMicrosecond);

const bool kRegistered = [] {
  for (int g : {8, 16, 24, 32, 48}) {
    benchmark::RegisterBenchmark(
        ("BM_Etd3UpdateScaling/cells:" + std::to_string(g) + "/threads:1").c_str(),
        BM_Etd3UpdateScaling, g, 1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  for (const std::string algorithm : {"td3", "td3_pca", "etd3"}) {
    benchmark::RegisterBenchmark(("BM_PaperUpdate/algo:" + algorithm + "/threads:1").c_str(),
                                 BM_PaperUpdate, algorithm, 1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    const auto g = PaperDense1(algorithm);
    benchmark::RegisterBenchmark(
        ("BM_PaperSgemm/" + std::to_string(g[0]) + "x" + std::to_string(g[1]) + "x" +
         std::to_string(g[2]) + "/algo:" + algorithm + "/threads:1")
            .c_str(),
        BM_SgemmPeak, g[0], g[1], g[2], 1)
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
  }
  benchmark::RegisterBenchmark("BM_StreamTriad", BM_StreamTriad)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  for (int threads : {1, 2}) {
    for (const Shape& s : Shapes()) {
      benchmark::RegisterBenchmark(
          ("BM_Etd3Update/" + std::string(s.name) + "/threads:" + std::to_string(threads)).c_str(),
          BM_Etd3Update, s, threads, "etd3")
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
    for (const auto& g :
         std::vector<std::array<int, 3>>{{512, 512, 512}, {100, 2358, 512}, {100, 12598, 512}}) {
      benchmark::RegisterBenchmark(
          ("BM_SgemmPeak/" + std::to_string(g[0]) + "x" + std::to_string(g[1]) + "x" +
           std::to_string(g[2]) + "/threads:" + std::to_string(threads))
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
