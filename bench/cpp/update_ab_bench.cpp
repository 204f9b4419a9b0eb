// A / B of one E-TD3 update: the agent's (Td3Agent::Update, cpp/src/rl/
// networks.hpp) against the same update written as a LibTorch user would:
// torch::nn::Conv2d / Linear modules, autograd, torch::optim::Adam, Polyak
// by in-place tensor ops, and Q1 frozen (requires_grad false) for the actor
// step so that autograd skips the critic's weight gradients. The agent
// runs the same ops over views of flat parameter buffers; this benchmark
// decided against its former hand-written backward passes (1.02-1.12x this
// reference on one thread, docs/performance.md) and now checks that the
// agent's bookkeeping costs nothing against it.
//
// A second A / B, of the losses: the same torch::nn update with the losses
// written by hand (the Huber / squared error, its weighted mean and its
// gradient in scalar loops, then autograd from the critics' outputs with
// that gradient; the actor's -mean Q and penalty likewise) against
// LibTorch's functional losses (F::huber_loss / at::mse_loss, reduction
// none, weighted mean, backward from the scalar loss). The agent uses the
// functional form unless the hand-written one is at least 1.3x faster for the
// whole update. Measured (docs/training.md, "The losses"; a shared 2-core
// machine under load, so the rates are low and only the ratios count):
//   build/bench/update_ab_bench --seconds 2 --repeats 3
//   map        agent    torch::nn    ratio  hand losses  hand/functional
//   16x16       13.3         12.2    1.09x         12.4            1.02x
//   32x32        3.9          3.6    1.09x          3.6            1.00x
//
// Both run in this process, under the allocators the Trainer sets
// (TuneAllocator, uavrelay/rl/runtime.hpp: glibc malloc's M_MMAP_THRESHOLD
// 32 MiB and M_TRIM_THRESHOLD 1 GiB, and the caching CPU allocator), unless
// --default-malloc.
//
// The update (AgentOptions defaults of etd3, Table 1 networks): target
// policy smoothing (0.2 clipped at 0.5), clipped double-Q, PER-weighted
// Huber critic loss (delta 1), the actor's saturation penalty 0.1 mean(u^2)
// and the actor and target updates every policy_delay = 2 critic updates.
// Batch 100, vector 51, action 3; maps 16 x 16 and 32 x 32 (the raw map of
// TD3 and the E-TD3 stack of 4 compressed maps, 4 ceil(0.22 G) = G, share
// these shapes).
//
// Timing: 4 warm-up updates, then whole cycles of 2 updates for at least
// --seconds; the sides alternate --repeats times per shape and the best
// rate of each is kept. Output: one line per shape and a JSON object with
// --json FILE (bench/run.py reads it).
//
//   build/bench/update_ab_bench [--seconds 3] [--repeats 3] [--threads 1]
//       [--default-malloc] [--json FILE]
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "rl/torch_reference_net.hpp"
#include "uavrelay/rl/runtime.hpp"
#include "uavrelay/rl/td3.hpp"

namespace {

using uavrelay::AgentOptions;
using uavrelay::DefaultsFor;
using uavrelay::rl::BatchView;
using uavrelay::rl::ObservationShape;
using uavrelay::rl::Td3Agent;

constexpr int kBatch = 100, kVector = 51, kAction = 3;

using Net = uavrelay::rl::reference::Net;
using uavrelay::rl::reference::Polyak;

void CopyParameters(const torch::nn::Module& from, torch::nn::Module& to) {
  torch::NoGradGuard no_grad;
  const auto src = from.parameters();
  auto dst = to.parameters();
  for (std::size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
}

std::vector<torch::Tensor> Concat(std::vector<torch::Tensor> a,
                                  const std::vector<torch::Tensor>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The E-TD3 update with autograd and torch::optim::Adam; with hand_losses,
// the losses and their gradients in scalar loops (the loss A / B).
class AutogradEtd3 {
 public:
  AutogradEtd3(const AgentOptions& o, int rows, int cols, bool hand_losses = false)
      : o_(o),
        hand_losses_(hand_losses),
        actor_(o, rows, cols, kVector, 0, kAction, true),
        actor_target_(o, rows, cols, kVector, 0, kAction, true),
        q1_(o, rows, cols, kVector, kAction, 1, false),
        q2_(o, rows, cols, kVector, kAction, 1, false),
        q1_target_(o, rows, cols, kVector, kAction, 1, false),
        q2_target_(o, rows, cols, kVector, kAction, 1, false),
        actor_opt_(actor_->parameters(), torch::optim::AdamOptions(o.actor_lr)),
        critic_opt_(Concat(q1_->parameters(), q2_->parameters()),
                    torch::optim::AdamOptions(o.critic_lr)) {
    CopyParameters(*actor_, *actor_target_);
    CopyParameters(*q1_, *q1_target_);
    CopyParameters(*q2_, *q2_target_);
  }

  // m, v, a, r, d, m2, v2, w as BatchView holds them.
  double Update(const std::vector<torch::Tensor>& b) {
    ++iteration_;
    const torch::Tensor &m = b[0], &v = b[1], &a = b[2], &r = b[3], &d = b[4], &m2 = b[5],
                        &v2 = b[6], &w = b[7];
    torch::Tensor y;
    {
      torch::NoGradGuard no_grad;
      const torch::Tensor noise =
          (torch::randn_like(a) * o_.policy_noise).clamp(-o_.noise_clip, o_.noise_clip);
      const torch::Tensor a2 = (actor_target_->forward(m2, v2) + noise).clamp(-1.0, 1.0);
      const torch::Tensor t =
          torch::min(q1_target_->forward(m2, v2, a2), q2_target_->forward(m2, v2, a2));
      y = r + o_.gamma * (1 - d) * t;
    }
    const torch::Tensor q1 = q1_->forward(m, v, a), q2 = q2_->forward(m, v, a);
    critic_opt_.zero_grad();
    const double loss =
        hand_losses_ ? HandCriticStep(q1, q2, y, w) : FunctionalCriticStep(q1, q2, y, w);
    critic_opt_.step();
    const torch::Tensor td = (q1 - y).detach().abs();  // the PER priorities
    if (iteration_ % o_.policy_delay == 0) {
      for (auto& p : q1_->parameters()) p.requires_grad_(false);
      const torch::Tensor q = q1_->forward(m, v, actor_->forward(m, v));
      actor_opt_.zero_grad();
      if (hand_losses_) {
        HandActorBackward(q, actor_->pre_tanh);
      } else {
        const torch::Tensor actor_loss =
            -q.mean() + o_.preactivation_penalty * actor_->pre_tanh.pow(2).mean();
        actor_loss.backward();
      }
      actor_opt_.step();
      for (auto& p : q1_->parameters()) p.requires_grad_(true);
      Polyak(*q1_, *q1_target_, o_.tau);
      Polyak(*q2_, *q2_target_, o_.tau);
      Polyak(*actor_, *actor_target_, o_.tau);
    }
    return td.sum().item<double>() + loss;
  }

 private:
  // LibTorch's Huber loss per sample, weighted mean, backward from the scalar.
  double FunctionalCriticStep(const torch::Tensor& q1, const torch::Tensor& q2,
                              const torch::Tensor& y, const torch::Tensor& w) {
    namespace F = torch::nn::functional;
    const auto huber = F::HuberLossFuncOptions().reduction(torch::kNone).delta(o_.huber_delta);
    const torch::Tensor loss =
        (w * F::huber_loss(q1, y, huber)).mean() + (w * F::huber_loss(q2, y, huber)).mean();
    loss.backward();
    return loss.item<double>();
  }

  // The same loss and its gradient dL/dQ in scalar loops (double), then
  // autograd from the critics' outputs with that gradient.
  double HandCriticStep(const torch::Tensor& q1t, const torch::Tensor& q2t, const torch::Tensor& yt,
                        const torch::Tensor& wt) {
    const int n = static_cast<int>(q1t.size(0));
    const float* q1 = q1t.data_ptr<float>();
    const float* q2 = q2t.data_ptr<float>();
    const float* y = yt.data_ptr<float>();
    const float* w = wt.data_ptr<float>();
    torch::Tensor g1t = torch::empty_like(q1t), g2t = torch::empty_like(q2t);
    float* g1 = g1t.data_ptr<float>();
    float* g2 = g2t.data_ptr<float>();
    const double delta = o_.huber_delta;
    auto huber = [&](double x, double* grad) {
      const double ax = std::abs(x);
      if (ax <= delta) {
        *grad = x;
        return 0.5 * x * x;
      }
      *grad = x > 0 ? delta : -delta;
      return delta * (ax - 0.5 * delta);
    };
    double sum1 = 0.0, sum2 = 0.0;
    for (int i = 0; i < n; ++i) {
      double d1 = 0.0, d2 = 0.0;
      sum1 += w[i] * huber(double(q1[i]) - y[i], &d1);
      sum2 += w[i] * huber(double(q2[i]) - y[i], &d2);
      g1[i] = static_cast<float>(w[i] * d1 / n);
      g2[i] = static_cast<float>(w[i] * d2 / n);
    }
    torch::autograd::backward({q1t, q2t}, {g1t, g2t});
    return (sum1 + sum2) / n;
  }

  // -mean Q + p mean(u^2): its gradients -1/n and 2 p u / count, by hand.
  void HandActorBackward(const torch::Tensor& q, const torch::Tensor& pre_tanh) {
    const double n = static_cast<double>(q.size(0));
    const double count = static_cast<double>(pre_tanh.numel());
    const torch::Tensor grad_q = torch::full_like(q, static_cast<float>(-1.0 / n));
    const torch::Tensor grad_u =
        pre_tanh.detach() * static_cast<float>(2.0 * o_.preactivation_penalty / count);
    torch::autograd::backward({q, pre_tanh}, {grad_q, grad_u});
  }

  AgentOptions o_;
  bool hand_losses_;
  Net actor_, actor_target_, q1_, q2_, q1_target_, q2_target_;
  torch::optim::Adam actor_opt_, critic_opt_;
  std::int64_t iteration_ = 0;
};

struct Data {
  std::vector<float> maps, vectors, actions, rewards, dones, next_maps, next_vectors, weights;
};

Data MakeData(int rows, int cols) {
  std::mt19937_64 rng(0);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto fill = [&](std::size_t n, float lo, float hi) {
    std::vector<float> x(n);
    for (float& e : x) e = lo + (hi - lo) * u(rng);
    return x;
  };
  const std::size_t map = std::size_t(rows) * cols;
  return {fill(kBatch * map, 0, 1),        fill(kBatch * kVector, 0, 1),
          fill(kBatch * kAction, -1, 1),   fill(kBatch, 0, 1),
          std::vector<float>(kBatch, 0.f), fill(kBatch * map, 0, 1),
          fill(kBatch * kVector, 0, 1),    fill(kBatch, 0.5, 1)};
}

// Updates per second over whole cycles of `cycle` updates, after 4 warm-up
// updates, for at least `seconds`.
template <typename F>
double Rate(F&& update, int cycle, double seconds) {
  for (int i = 0; i < 4; ++i) update();
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  long n = 0;
  double elapsed = 0;
  do {
    for (int i = 0; i < cycle; ++i) update();
    n += cycle;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < seconds);
  return double(n) / elapsed;
}

double Arg(int argc, char** argv, const std::string& name, double fallback) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (argv[i] == name) return std::atof(argv[i + 1]);
  }
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  bool default_malloc = false;
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--default-malloc") default_malloc = true;
    if (a == "--json" && i + 1 < argc) json_path = argv[i + 1];
  }
  const double seconds = Arg(argc, argv, "--seconds", 3.0);
  const int repeats = static_cast<int>(Arg(argc, argv, "--repeats", 3));
  const int threads = static_cast<int>(Arg(argc, argv, "--threads", 1));
  if (!default_malloc) uavrelay::rl::TuneAllocator();
  uavrelay::rl::SetComputeThreads(threads);
  torch::manual_seed(0);
  const AgentOptions o = DefaultsFor("etd3");
  std::string json = "{\"malloc\": \"" + std::string(default_malloc ? "default" : "tuned") +
                     "\", \"threads\": " + std::to_string(threads) +
                     ", \"seconds\": " + std::to_string(seconds) +
                     ", \"repeats\": " + std::to_string(repeats) + ", \"shapes\": {";
  std::printf("E-TD3 update, batch %d, %s malloc, %d thread(s): updates/s, best of %d x %.1f s\n",
              kBatch, default_malloc ? "default" : "tuned", threads, repeats, seconds);
  std::printf("%-8s %12s %12s %8s %12s %16s\n", "map", "agent", "torch::nn", "ratio", "hand losses",
              "hand/functional");
  bool first = true;
  for (int g : {16, 32}) {
    Data data = MakeData(g, g);
    const BatchView view{kBatch,
                         data.maps.data(),
                         data.vectors.data(),
                         data.actions.data(),
                         data.rewards.data(),
                         data.dones.data(),
                         data.next_maps.data(),
                         data.next_vectors.data(),
                         data.weights.data()};
    auto tensor = [](std::vector<float>& x, std::vector<std::int64_t> shape) {
      return torch::from_blob(x.data(), shape, torch::kFloat32);
    };
    const std::vector<torch::Tensor> batch = {tensor(data.maps, {kBatch, g, g}),
                                              tensor(data.vectors, {kBatch, kVector}),
                                              tensor(data.actions, {kBatch, kAction}),
                                              tensor(data.rewards, {kBatch, 1}),
                                              tensor(data.dones, {kBatch, 1}),
                                              tensor(data.next_maps, {kBatch, g, g}),
                                              tensor(data.next_vectors, {kBatch, kVector}),
                                              tensor(data.weights, {kBatch, 1})};
    double agent_rate = 0, reference_rate = 0, hand_rate = 0;
    for (int r = 0; r < repeats; ++r) {
      Td3Agent agent(o, ObservationShape{g, g, kVector, kAction});
      agent_rate = std::max(agent_rate, Rate([&] { agent.Update(view); }, o.policy_delay, seconds));
      AutogradEtd3 reference(o, g, g);
      reference_rate =
          std::max(reference_rate, Rate([&] { reference.Update(batch); }, o.policy_delay, seconds));
      AutogradEtd3 hand(o, g, g, /*hand_losses=*/true);
      hand_rate = std::max(hand_rate, Rate([&] { hand.Update(batch); }, o.policy_delay, seconds));
    }
    std::printf("%-8s %12.1f %12.1f %7.2fx %12.1f %15.2fx\n",
                (std::to_string(g) + "x" + std::to_string(g)).c_str(), agent_rate, reference_rate,
                agent_rate / reference_rate, hand_rate, hand_rate / reference_rate);
    std::fflush(stdout);
    json += std::string(first ? "" : ", ") + "\"" + std::to_string(g) + "x" + std::to_string(g) +
            "\": {\"agent_updates_per_s\": " + std::to_string(agent_rate) +
            ", \"torch_nn_updates_per_s\": " + std::to_string(reference_rate) +
            ", \"ratio\": " + std::to_string(agent_rate / reference_rate) +
            ", \"torch_nn_hand_losses_updates_per_s\": " + std::to_string(hand_rate) +
            ", \"hand_over_functional_losses\": " + std::to_string(hand_rate / reference_rate) +
            "}";
    first = false;
  }
  json += "}}\n";
  if (!json_path.empty()) {
    std::FILE* f = std::fopen(json_path.c_str(), "w");
    if (f == nullptr || std::fputs(json.c_str(), f) < 0) {
      std::fprintf(stderr, "update_ab_bench: cannot write %s\n", json_path.c_str());
      return 1;
    }
    std::fclose(f);
  }
  return 0;
}
