// The Table 1 network (cpp/src/rl/networks.hpp) written with torch::nn
// modules as a LibTorch user would write it: the reference that
// tests/cpp/rl/networks_test.cpp checks the agent against, and the B side of
// bench/cpp/update_ab_bench.cpp. Conv2d(1, c0, k0, s0) -> LeakyReLU -> ... ->
// flatten -> concat(vector [, action]) -> Linear ... -> out (tanh for the
// actor). A map dimension n smaller than a kernel k is zero-padded by
// ceil((k - n) / 2) on both sides, as the agent does.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "uavrelay/config/agent_options.hpp"

namespace uavrelay::rl::reference {

struct NetImpl : torch::nn::Module {
  // extra: a critic's action inputs (0 for the actor); out: output units.
  NetImpl(const AgentOptions& o, int rows, int cols, int vector_size, int extra, int out,
          bool tanh_output)
      : tanh_output(tanh_output), slope(o.leaky_slope) {
    int h = rows, w = cols, c = 1;
    for (std::size_t i = 0; i < o.conv_channels.size(); ++i) {
      const int k = o.conv_kernels[i], s = o.conv_strides[i];
      const int ph = h < k ? (k - h + 1) / 2 : 0, pw = w < k ? (k - w + 1) / 2 : 0;
      convs.push_back(
          register_module("conv" + std::to_string(i),
                          torch::nn::Conv2d(torch::nn::Conv2dOptions(c, o.conv_channels[i], k)
                                                .stride(s)
                                                .padding(torch::ExpandingArray<2>({ph, pw})))));
      h = (h + 2 * ph - k) / s + 1;
      w = (w + 2 * pw - k) / s + 1;
      c = o.conv_channels[i];
    }
    int in = h * w * c + vector_size + extra;
    for (std::size_t j = 0; j < o.dense.size(); ++j) {
      dense.push_back(
          register_module("dense" + std::to_string(j), torch::nn::Linear(in, o.dense[j])));
      in = o.dense[j];
    }
    head = register_module("out", torch::nn::Linear(in, out));
  }

  // maps (B, rows, cols), vectors (B, vector_size), actions (B, extra) or
  // undefined; a tanh output keeps its input in pre_tanh.
  torch::Tensor forward(const torch::Tensor& maps, const torch::Tensor& vectors,
                        const torch::Tensor& actions = {}) {
    torch::Tensor x = maps.unsqueeze(1);
    for (auto& conv : convs) x = torch::leaky_relu(conv->forward(x), slope);
    std::vector<torch::Tensor> parts = {x.flatten(1), vectors};
    if (actions.defined()) parts.push_back(actions);
    x = torch::cat(parts, 1);
    for (auto& d : dense) x = torch::leaky_relu(d->forward(x), slope);
    x = head->forward(x);
    if (!tanh_output) return x;
    pre_tanh = x;
    return torch::tanh(x);
  }

  std::vector<torch::nn::Conv2d> convs;
  std::vector<torch::nn::Linear> dense;
  torch::nn::Linear head{nullptr};
  bool tanh_output;
  double slope;
  torch::Tensor pre_tanh;
};
TORCH_MODULE(Net);

// Polyak averaging theta' <- tau theta + (1 - tau) theta', in place.
inline void Polyak(const torch::nn::Module& online, torch::nn::Module& target, double tau) {
  torch::NoGradGuard no_grad;
  const auto src = online.parameters();
  auto dst = target.parameters();
  for (std::size_t i = 0; i < src.size(); ++i) dst[i].mul_(1.0 - tau).add_(src[i], tau);
}

}  // namespace uavrelay::rl::reference
