// Internal (LibTorch): the actor and critic networks of Table 1 of the paper
// (Viana et al.; docs/training.md), with
// one flat parameter buffer per network.
//
// Architecture (actor and critic alike; widths from AgentOptions):
//   map (B, C * H, W), viewed as (B, C, H, W) -> Conv2d(C, 32, k4, s2) -> LeakyReLU -> Conv2d(32,
//   64, k2, s1) -> LeakyReLU -> Conv2d(64, 64, k1, s1) -> LeakyReLU -> flatten -> concat(vector [,
//   action for a critic]) -> Dense 512 -> LeakyReLU -> 256
//   -> LeakyReLU -> 256 -> LeakyReLU -> Dense out (actor: tanh, action_size
//   units in [-1, 1]; critic: 1 unit, linear). LeakyReLU slope 0.01.
//
// Map channels: C = NetworkSpec::in_channels (1 by default, the paper's
// one coverage map). The maps arrive with their channels stacked along the
// rows, as Environment::map_shape() gives them ((C * H, W)); the first
// convolution takes C input channels.
//
// Small maps: Table 1 has no padding; a map dimension n smaller than a
// layer's kernel k gets ceil((k - n) / 2) zero cells on both sides, the
// least that leaves an output of 1 (a 16 x 4 compressed map: the k4 s2 layer
// gives 7 x 1, the k2 layer pads the width to 3 and gives 6 x 2). Larger
// dimensions are not padded.
//
// The forward pass is ATen's own (at::conv2d, at::linear, at::leaky_relu
// over views of one flat parameter buffer) and autograd computes the
// backward. bench/cpp/update_ab_bench.cpp measures this form against
// hand-written im2col passes (docs/performance.md, "E-TD3 update: hand-written backward passes
// against autograd").
//
// Layout: LibTorch's. Parameters, in order, per conv layer then per dense
// layer then the output layer: weight (a conv's (out, in, kh, kw), a dense
// layer's (out, in_features)) row-major, then bias (out). The dense-1
// weight's input columns are the flattened features in (channel, h, w)
// order, then the vector, then the action. Initialisation is PyTorch's
// default for Conv2d and Linear: every weight and bias uniform in
// +-1 / sqrt(fan_in).
#pragma once

#include <ATen/ATen.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace uavrelay::rl::internal {

struct NetworkSpec {
  int rows = 0, cols = 0;  // map image, one channel's rows
  int in_channels = 1;     // map channels, stacked along the rows of the input
  int vector_size = 0;     // concatenated after the convolutions
  int action_size = 0;     // a critic's action input; 0 for the actor
  int output_size = 1;     // actor: action size; critic: 1
  bool tanh_output = false;
  std::vector<int> conv_channels, conv_kernels, conv_strides, dense;
  float leaky_slope = 0.01f;
};

struct ConvGeometry {
  int in_channels = 0, out_channels = 0, kernel = 0, stride = 0;
  int in_h = 0, in_w = 0, pad_h = 0, pad_w = 0, out_h = 0, out_w = 0;
  std::int64_t positions() const { return std::int64_t{out_h} * out_w; }
  std::int64_t fan_in() const { return std::int64_t{kernel} * kernel * in_channels; }
};

struct ParameterBlock {
  std::string name;  // "conv0.weight", "dense1.bias", "out.weight"
  std::int64_t offset = 0;
  std::vector<std::int64_t> shape;
  std::int64_t size = 0;
  std::int64_t fan_in = 0;
};

// One architecture: shapes, parameter layout, forward and backward over a
// parameter buffer given per call (so the online and target networks share
// it).
class ConvMlp {
 public:
  explicit ConvMlp(NetworkSpec spec);

  const NetworkSpec& spec() const { return spec_; }
  const std::vector<ConvGeometry>& convs() const { return convs_; }
  std::int64_t feature_size() const { return features_; }  // flattened convolutions
  std::int64_t input_size() const {                        // dense-1 input
    return features_ + spec_.vector_size + spec_.action_size;
  }
  std::int64_t num_parameters() const { return num_parameters_; }
  const std::vector<ParameterBlock>& blocks() const { return blocks_; }
  // "conv 1x32 k4 s2 pad(0,0) -> 7x7, ..., dense 2358->512, ..." for messages.
  std::string Describe() const;

  // PyTorch's default initialisation into params[0, num_parameters()).
  void Initialise(float* params, std::mt19937_64& rng) const;

  // One tensor per parameter block, each a view of flat (1-D,
  // num_parameters()), shaped as blocks()[i].shape.
  std::vector<at::Tensor> Views(const at::Tensor& flat) const;

  // The forward pass on the block views `params` (Views of a parameter
  // buffer; autograd records it when they require grad): maps (B,
  // in_channels * rows, cols), vectors (B, vector_size), actions (B, action_size) for a critic
  // or undefined for the actor. Returns (B, output_size); for a tanh output
  // *pre_tanh, when given, receives the output before the tanh.
  at::Tensor Forward(const std::vector<at::Tensor>& params, const at::Tensor& maps,
                     const at::Tensor& vectors, const at::Tensor& actions,
                     at::Tensor* pre_tanh = nullptr) const;

  // A critic's forward pass where only `actions` carries a gradient (the
  // actor step: the critic's parameters and the batch are constants): the
  // convolutions and the map and vector columns of the first dense layer
  // run without autograd, and the action's columns are their own (B x
  // action_size) product, so the backward pass reaches the action without
  // the first dense layer's full input gradient (B x in_features x 512).
  // Equals Forward to rounding (the first dense layer's sum in two parts).
  at::Tensor ForwardThroughAction(const std::vector<at::Tensor>& params, const at::Tensor& maps,
                                  const at::Tensor& vectors, const at::Tensor& actions) const;

 private:
  // The convolutions (with their activations), flattened: (B, features).
  at::Tensor Features(const std::vector<at::Tensor>& params, const at::Tensor& maps) const;
  // The dense layers from the first one's activation x onwards.
  at::Tensor Head(const std::vector<at::Tensor>& params, at::Tensor x, at::Tensor* pre_tanh) const;

  NetworkSpec spec_;
  std::vector<ConvGeometry> convs_;
  std::int64_t features_ = 0;
  std::vector<ParameterBlock> blocks_;  // weight, bias per layer
  std::int64_t num_parameters_ = 0;
};

}  // namespace uavrelay::rl::internal
