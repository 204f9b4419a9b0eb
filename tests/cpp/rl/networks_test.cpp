// The hand-written networks of cpp/src/rl/networks.hpp against LibTorch's
// own conv2d / linear with autograd (the only test that includes torch):
// forward outputs, every parameter gradient, the action gradient, the
// small-map padding, and the fused Adam and Polyak kernels against
// torch::optim::Adam and the Polyak formula.
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "rl/networks.hpp"

namespace uavrelay::rl::internal {
namespace {

NetworkSpec Spec(int rows, int cols, bool critic) {
  NetworkSpec s;
  s.rows = rows;
  s.cols = cols;
  s.vector_size = 5;
  s.action_size = critic ? 3 : 0;
  s.output_size = critic ? 1 : 3;
  s.tanh_output = !critic;
  s.conv_channels = {4, 6, 5};
  s.conv_kernels = {4, 2, 1};
  s.conv_strides = {2, 1, 1};
  s.dense = {8, 7};
  s.leaky_slope = 0.01f;
  return s;
}

torch::Tensor Random(std::vector<std::int64_t> shape, std::mt19937_64& rng) {
  torch::Tensor t = torch::empty(shape);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  float* p = t.data_ptr<float>();
  for (std::int64_t i = 0; i < t.numel(); ++i) p[i] = u(rng);
  return t;
}

// The same network with torch ops: NCHW convolutions with the weights
// permuted from (out, kh, kw, in) to (out, in, kh, kw), the features
// flattened in (h, w, c) order. Returns the output; params_out receives the
// torch leaves (in our layout's order), all requiring grad.
torch::Tensor Reference(const ConvMlp& net, const torch::Tensor& flat, const torch::Tensor& maps,
                        const torch::Tensor& vectors, const torch::Tensor& actions,
                        std::vector<torch::Tensor>* leaves) {
  const auto& blocks = net.blocks();
  leaves->clear();
  for (const auto& b : blocks) {
    leaves->push_back(flat.narrow(0, b.offset, b.size).clone().view(b.shape).requires_grad_());
  }
  const auto& s = net.spec();
  torch::Tensor x = maps.view({maps.size(0), 1, s.rows, s.cols});
  for (std::size_t i = 0; i < net.convs().size(); ++i) {
    const ConvGeometry& g = net.convs()[i];
    torch::Tensor w = (*leaves)[2 * i]
                          .view({g.out_channels, g.kernel, g.kernel, g.in_channels})
                          .permute({0, 3, 1, 2});
    x = torch::conv2d(x, w, (*leaves)[2 * i + 1], {g.stride, g.stride}, {g.pad_h, g.pad_w});
    x = torch::leaky_relu(x, s.leaky_slope);
  }
  x = x.permute({0, 2, 3, 1}).flatten(1);
  std::vector<torch::Tensor> parts = {x, vectors};
  if (actions.defined()) parts.push_back(actions);
  x = torch::cat(parts, 1);
  const std::size_t nc = net.convs().size();
  for (std::size_t j = 0; j < s.dense.size(); ++j) {
    x = torch::leaky_relu(torch::linear(x, (*leaves)[2 * (nc + j)], (*leaves)[2 * (nc + j) + 1]),
                          s.leaky_slope);
  }
  const std::size_t last = nc + s.dense.size();
  x = torch::linear(x, (*leaves)[2 * last], (*leaves)[2 * last + 1]);
  return s.tanh_output ? torch::tanh(x) : x;
}

void CheckAgainstAutograd(int rows, int cols, bool critic, int batch) {
  SCOPED_TRACE(std::to_string(rows) + " x " + std::to_string(cols) +
               (critic ? " critic" : " actor"));
  const ConvMlp net(Spec(rows, cols, critic));
  std::mt19937_64 rng(rows * 100 + cols);
  torch::Tensor flat = torch::empty({net.num_parameters()});
  net.Initialise(flat.data_ptr<float>(), rng);
  torch::Tensor maps = Random({batch, rows, cols}, rng);
  torch::Tensor vectors = Random({batch, 5}, rng);
  torch::Tensor actions = critic ? Random({batch, 3}, rng) : torch::Tensor();
  torch::Tensor grad_out = Random({batch, net.spec().output_size}, rng);

  Workspace ws;
  net.Resize(&ws, batch);
  torch::Tensor out = net.Forward(flat, maps.data_ptr<float>(), vectors.data_ptr<float>(),
                                  critic ? actions.data_ptr<float>() : nullptr, &ws, 2)
                          .clone();
  torch::Tensor grads = torch::full({net.num_parameters()}, 123.0f);  // overwritten
  torch::Tensor grad_action = critic ? torch::empty({batch, 3}) : torch::Tensor();
  net.Backward(flat, grad_out, &ws, grads, grad_action, 2);

  std::vector<torch::Tensor> leaves;
  torch::Tensor action_leaf = critic ? actions.clone().requires_grad_() : torch::Tensor();
  torch::Tensor ref = Reference(net, flat, maps, vectors, action_leaf, &leaves);
  (ref * grad_out).sum().backward();
  EXPECT_TRUE(torch::allclose(out, ref.detach(), 1e-4, 1e-5))
      << (out - ref).abs().max().item<float>();
  for (std::size_t k = 0; k < leaves.size(); ++k) {
    const auto& b = net.blocks()[k];
    torch::Tensor mine = grads.narrow(0, b.offset, b.size).view(b.shape);
    torch::Tensor theirs = leaves[k].grad();
    const float scale = std::max(1.0f, theirs.abs().max().item<float>());
    EXPECT_LT((mine - theirs).abs().max().item<float>(), 1e-4f * scale) << b.name;
  }
  if (critic) {
    EXPECT_TRUE(torch::allclose(grad_action, action_leaf.grad(), 1e-4, 1e-5));
    // The actor step's critic pass: no parameter gradients, same dQ/da.
    torch::Tensor grad_action2 = torch::empty({batch, 3});
    torch::Tensor untouched = grads.clone();
    net.Forward(flat, maps.data_ptr<float>(), vectors.data_ptr<float>(), actions.data_ptr<float>(),
                &ws, 1);
    net.Backward(flat, grad_out, &ws, torch::Tensor(), grad_action2, 1);
    EXPECT_TRUE(torch::equal(grad_action2, grad_action));
    EXPECT_TRUE(torch::equal(untouched, grads));
  }
}

TEST(NetworksTest, ForwardAndGradientsEqualAutograd) {
  CheckAgainstAutograd(9, 7, /*critic=*/true, 6);
  CheckAgainstAutograd(9, 7, /*critic=*/false, 6);
  CheckAgainstAutograd(16, 16, /*critic=*/true, 3);
}

TEST(NetworksTest, SmallMapsArePaddedAndStillExact) {
  // 16 x 4 (a compressed map), 3 x 2 and 1 x 1 are smaller than a kernel
  // in at least one dimension.
  CheckAgainstAutograd(16, 4, /*critic=*/true, 4);
  CheckAgainstAutograd(16, 4, /*critic=*/false, 4);
  CheckAgainstAutograd(3, 2, /*critic=*/true, 2);
  CheckAgainstAutograd(1, 1, /*critic=*/false, 2);
  const ConvMlp net(Spec(16, 4, true));
  ASSERT_EQ(net.convs().size(), 3u);
  EXPECT_EQ(net.convs()[0].pad_w, 0);
  EXPECT_EQ(net.convs()[0].out_h, 7);
  EXPECT_EQ(net.convs()[0].out_w, 1);
  EXPECT_EQ(net.convs()[1].pad_w, 1);
  EXPECT_EQ(net.convs()[1].out_w, 2);
  EXPECT_EQ(net.feature_size(), 6 * 2 * 5);
}

TEST(NetworksTest, Table1ParameterCount) {
  NetworkSpec s = Spec(16, 16, true);
  s.conv_channels = {32, 64, 64};
  s.dense = {512, 256, 256};
  s.vector_size = 51;
  const ConvMlp net(s);
  // conv: 16*32+32, 128*64+64, 64*64+64; dense: (2304+54)*512+512,
  // 512*256+256, 256*256+256; out 256+1.
  const std::int64_t expected = (16 * 32 + 32) + (128 * 64 + 64) + (64 * 64 + 64) +
                                (2358 * 512 + 512) + (512 * 256 + 256) + (256 * 256 + 256) +
                                (256 + 1);
  EXPECT_EQ(net.feature_size(), 6 * 6 * 64);
  EXPECT_EQ(net.num_parameters(), expected);
}

TEST(NetworksTest, InitialisationIsPyTorchsDefaultRange) {
  const ConvMlp net(Spec(9, 7, true));
  std::mt19937_64 rng(1);
  std::vector<float> p(net.num_parameters());
  net.Initialise(p.data(), rng);
  for (const auto& b : net.blocks()) {
    const float bound = 1.0f / std::sqrt(static_cast<float>(b.fan_in));
    float lo = 1e9f, hi = -1e9f;
    for (std::int64_t i = 0; i < b.size; ++i) {
      lo = std::min(lo, p[b.offset + i]);
      hi = std::max(hi, p[b.offset + i]);
    }
    EXPECT_GE(lo, -bound) << b.name;
    EXPECT_LE(hi, bound) << b.name;
  }
}

TEST(NetworksTest, AdamEqualsTorchOptimAdam) {
  std::mt19937_64 rng(7);
  const std::int64_t n = 50000;  // above the parallel threshold
  torch::Tensor p0 = Random({n}, rng);
  torch::Tensor mine = p0.clone(), m = torch::zeros({n}), v = torch::zeros({n});
  torch::Tensor theirs = p0.clone().requires_grad_();
  torch::optim::Adam adam({theirs}, torch::optim::AdamOptions(6.4e-4));
  for (int step = 1; step <= 5; ++step) {
    torch::Tensor g = Random({n}, rng);
    AdamStep(mine.data_ptr<float>(), g.data_ptr<float>(), m.data_ptr<float>(),
             v.data_ptr<float>(), n, 6.4e-4, 0.9, 0.999, 1e-8, step, 2);
    theirs.mutable_grad() = g.clone();
    adam.step();
  }
  EXPECT_LT((mine - theirs.detach()).abs().max().item<float>(), 1e-6f);
}

TEST(NetworksTest, PolyakIsTheFormula) {
  std::mt19937_64 rng(3);
  const std::int64_t n = 40000;
  torch::Tensor online = Random({n}, rng), target = Random({n}, rng);
  torch::Tensor expected = 0.005f * online + (1.0f - 0.005f) * target;
  PolyakUpdate(target.data_ptr<float>(), online.data_ptr<float>(), n, 0.005f, 2);
  EXPECT_LT((target - expected).abs().max().item<float>(), 1e-7f);
}

}  // namespace
}  // namespace uavrelay::rl::internal
