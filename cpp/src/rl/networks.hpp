// Internal (LibTorch): the actor and critic networks of Table 1 of the paper
// (Viana et al.; docs/training.md), with
// a hand-written forward and backward pass over one flat parameter buffer.
//
// Architecture (actor and critic alike; widths from AgentOptions):
//   map (B, H, W) -> Conv2d(1, 32, k4, s2) -> LeakyReLU -> Conv2d(32, 64, k2,
//   s1) -> LeakyReLU -> Conv2d(64, 64, k1, s1) -> LeakyReLU -> flatten ->
//   concat(vector [, action for a critic]) -> Dense 512 -> LeakyReLU -> 256
//   -> LeakyReLU -> 256 -> LeakyReLU -> Dense out (actor: tanh, action_size
//   units in [-1, 1]; critic: 1 unit, linear). LeakyReLU slope 0.01.
//
// Small maps: Table 1 has no padding; a map dimension n smaller than a
// layer's kernel k gets ceil((k - n) / 2) zero cells on both sides, the
// least that leaves an output of 1 (a 16 x 4 compressed map: the k4 s2 layer
// gives 7 x 1, the k2 layer pads the width to 3 and gives 6 x 2). Larger
// dimensions are not padded.
//
// Why not torch::nn and autograd: an E-TD3 update is dominated by GEMMs and
// by element-wise passes over ~10^6-10^7 parameters; autograd allocates a
// fresh gradient per weight per step (page faults on multi-MB buffers) and
// computes gradients nobody needs (the critic's weights and convolutions in
// the actor step). Here every buffer is allocated once per batch size, the
// GEMMs write weight gradients straight into the flat gradient buffer
// (at::addmm_out / at::mm_out, OpenBLAS), and the actor step back-propagates
// through the critic's dense layers only down to the action columns. The
// gradients equal autograd's (tests/cpp/rl/networks_test.cpp).
//
// Layout: activations are channels-last (NHWC); a convolution is an im2col
// into (B * out_h * out_w, k * k * in) rows (column order kh, kw, channel)
// times the weight (out, k * k * in); a 1 x 1, stride 1 convolution reads
// its input directly. Parameters, in order, per conv layer then per dense
// layer then the output layer: weight (out, in_features) row-major, bias
// (out). The dense-1 weight's input columns are the flattened features in
// (h, w, channel) order, then the vector, then the action. Initialisation
// is PyTorch's default for Conv2d and Linear: every weight and bias uniform
// in +-1 / sqrt(fan_in).
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <ATen/ATen.h>

namespace uavrelay::rl::internal {

struct NetworkSpec {
  int rows = 0, cols = 0;   // map image
  int vector_size = 0;      // concatenated after the convolutions
  int action_size = 0;      // a critic's action input; 0 for the actor
  int output_size = 1;      // actor: action size; critic: 1
  bool tanh_output = false;
  std::vector<int> conv_channels, conv_kernels, conv_strides, dense;
  float leaky_slope = 0.01f;
};

struct ConvGeometry {
  int in_channels = 0, out_channels = 0, kernel = 0, stride = 0;
  int in_h = 0, in_w = 0, pad_h = 0, pad_w = 0, out_h = 0, out_w = 0;
  bool direct = false;  // 1 x 1, stride 1, no padding: no im2col
  std::int64_t positions() const { return std::int64_t{out_h} * out_w; }
  std::int64_t col_width() const { return std::int64_t{kernel} * kernel * in_channels; }
};

struct ParameterBlock {
  std::string name;  // "conv0.weight", "dense1.bias", "out.weight"
  std::int64_t offset = 0;
  std::vector<std::int64_t> shape;
  std::int64_t size = 0;
  std::int64_t fan_in = 0;
};

// The activations of one forward pass at one batch size, kept for the
// backward pass, and the backward's scratch. Allocated once (Resize).
struct Workspace {
  int batch = 0;
  const float* maps = nullptr;        // of the last Forward (a direct first layer reads it)
  std::vector<at::Tensor> cols;       // conv i: (B * P_i, K_i), undefined if direct
  std::vector<at::Tensor> conv_out;   // conv i: (B * P_i, C_i), after LeakyReLU
  at::Tensor input;                   // dense-1 input (B, features + vector + action)
  std::vector<at::Tensor> dense_out;  // dense j: (B, width_j), after LeakyReLU
  at::Tensor output;                  // (B, output_size), after tanh for the actor
  at::Tensor pre_tanh;                // (B, output_size), before it (tanh outputs only)
  // Backward.
  at::Tensor grad_output;              // (B, output_size), before the tanh
  std::vector<at::Tensor> grad_dense;  // (B, width_j)
  std::vector<at::Tensor> grad_conv;   // (B * P_i, C_i)
  at::Tensor grad_col;                 // largest (B * P_i, K_i) of layers i > 0
  at::Tensor ones;                     // (B * max P_i) ones, for bias gradients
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
  std::int64_t input_size() const {                         // dense-1 input
    return features_ + spec_.vector_size + spec_.action_size;
  }
  std::int64_t num_parameters() const { return num_parameters_; }
  const std::vector<ParameterBlock>& blocks() const { return blocks_; }
  // "conv 1x32 k4 s2 pad(0,0) -> 7x7, ..., dense 2358->512, ..." for messages.
  std::string Describe() const;

  // PyTorch's default initialisation into params[0, num_parameters()).
  void Initialise(float* params, std::mt19937_64& rng) const;

  void Resize(Workspace* ws, int batch) const;

  // Forward pass for ws->batch samples; maps (B, rows, cols), vectors
  // (B, vector_size), actions (B, action_size) or nullptr for the actor.
  // Returns ws->output. params: a 1-D float tensor of num_parameters().
  // threads: OpenMP threads of the element-wise loops (GEMMs use BLAS's).
  const at::Tensor& Forward(const at::Tensor& params, const float* maps, const float* vectors,
                            const float* actions, Workspace* ws, int threads = 1) const;

  // Backward pass of the last Forward on `ws`, for dLoss/dOutput =
  // grad_output (B, output_size). With grads (1-D, num_parameters()) defined,
  // writes every parameter's gradient there (overwriting, no accumulation)
  // and back-propagates through the convolutions. With grad_action defined
  // ((B, action_size), a critic), writes dLoss/dAction; without grads the
  // pass stops there (the critic in the actor step). For a tanh output,
  // preactivation_l2 > 0 adds the gradient of preactivation_l2 * mean(u^2)
  // over the batch and outputs, u the pre-tanh output (the actor's
  // saturation penalty, agent.preactivation_penalty).
  void Backward(const at::Tensor& params, const at::Tensor& grad_output, Workspace* ws,
                const at::Tensor& grads, const at::Tensor& grad_action, int threads = 1,
                float preactivation_l2 = 0.0f) const;

 private:
  // Weight (out, in) and bias (out) views of layer `index` of blocks_ / 2.
  at::Tensor Weight(const at::Tensor& flat, std::size_t layer) const;
  at::Tensor Bias(const at::Tensor& flat, std::size_t layer) const;

  NetworkSpec spec_;
  std::vector<ConvGeometry> convs_;
  std::int64_t features_ = 0;
  std::vector<ParameterBlock> blocks_;  // weight, bias per layer
  std::int64_t num_parameters_ = 0;
};

// Element-wise kernels on flat buffers, one pass each, over `threads`
// OpenMP threads (1: the calling thread).
//
// Adam as torch.optim.Adam (1.13, no weight decay, no amsgrad), step
// counting from 1: m = b1 m + (1 - b1) g; v = b2 v + (1 - b2) g^2;
// p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps).
void AdamStep(float* params, const float* grads, float* m, float* v, std::int64_t n,
              double lr, double beta1, double beta2, double eps, std::int64_t step, int threads);
// Polyak averaging theta' = tau theta + (1 - tau) theta', in float.
void PolyakUpdate(float* target, const float* online, std::int64_t n, float tau, int threads);

}  // namespace uavrelay::rl::internal
