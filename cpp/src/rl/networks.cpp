// The Table 1 networks: shapes, initialisation, forward and backward passes,
// and the fused Adam and Polyak kernels (networks.hpp).
#include "rl/networks.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace uavrelay::rl::internal {

namespace {

// Loops shorter than this stay on the calling thread.
constexpr std::int64_t kParallelMin = 1 << 15;

int LoopThreads(std::int64_t n, int threads) {
  return (threads > 1 && n >= kParallelMin) ? threads : 1;
}

// LeakyReLU and its backward through ATen's kernels (vectorised for the
// CPU at run time; a scalar loop with a branch on the random sign of the
// activations was a fifth of the update). `threads` is unused: ATen's
// element-wise kernels follow at::set_num_threads.
void LeakyInPlace(const at::Tensor& t, float slope, int /*threads*/) {
  at::Tensor x = t;
  at::leaky_relu_(x, slope);
}

// grad *= LeakyReLU'(x), read from the activation's output y (same sign as x).
void LeakyBackward(const at::Tensor& grad, const at::Tensor& y, float slope, int /*threads*/) {
  at::Tensor g = grad;
  at::leaky_relu_backward_out(g, grad, y, slope, /*self_is_result=*/true);
}

// (B, in_h, in_w, C) channels-last -> (B * out_h * out_w, k * k * C).
void Im2Col(const float* in, const ConvGeometry& g, int batch, float* out, int threads) {
  const int k = g.kernel, c = g.in_channels;
  const std::int64_t width = g.col_width();
  const std::int64_t rows = std::int64_t{batch} * g.out_h;
#pragma omp parallel for num_threads(LoopThreads(rows * g.out_w * width, threads)) schedule(static)
  for (std::int64_t bo = 0; bo < rows; ++bo) {
    const std::int64_t b = bo / g.out_h;
    const int oh = static_cast<int>(bo % g.out_h);
    const float* image = in + b * g.in_h * g.in_w * c;
    for (int ow = 0; ow < g.out_w; ++ow) {
      float* dst = out + (bo * g.out_w + ow) * width;
      const int iw0 = ow * g.stride - g.pad_w;
      for (int kh = 0; kh < k; ++kh) {
        const int ih = oh * g.stride - g.pad_h + kh;
        float* d = dst + std::int64_t{kh} * k * c;
        if (ih < 0 || ih >= g.in_h) {
          std::memset(d, 0, sizeof(float) * k * c);
        } else if (iw0 >= 0 && iw0 + k <= g.in_w) {
          std::memcpy(d, image + (std::int64_t{ih} * g.in_w + iw0) * c, sizeof(float) * k * c);
        } else {
          for (int kw = 0; kw < k; ++kw) {
            const int iw = iw0 + kw;
            if (iw < 0 || iw >= g.in_w) {
              std::memset(d + kw * c, 0, sizeof(float) * c);
            } else {
              std::memcpy(d + kw * c, image + (std::int64_t{ih} * g.in_w + iw) * c,
                          sizeof(float) * c);
            }
          }
        }
      }
    }
  }
}

// The adjoint of Im2Col: grad_in (B, in_h, in_w, C) = sum of the column
// gradients over the positions each input cell feeds.
void Col2Im(const float* col, const ConvGeometry& g, int batch, float* grad_in, int threads) {
  const int k = g.kernel, c = g.in_channels;
  const std::int64_t width = g.col_width();
  const std::int64_t image = std::int64_t{g.in_h} * g.in_w * c;
#pragma omp parallel for num_threads(LoopThreads(batch * image, threads)) schedule(static)
  for (int b = 0; b < batch; ++b) {
    float* gi = grad_in + b * image;
    std::memset(gi, 0, sizeof(float) * image);
    for (int oh = 0; oh < g.out_h; ++oh) {
      for (int ow = 0; ow < g.out_w; ++ow) {
        const float* src = col + ((std::int64_t{b} * g.out_h + oh) * g.out_w + ow) * width;
        for (int kh = 0; kh < k; ++kh) {
          const int ih = oh * g.stride - g.pad_h + kh;
          if (ih < 0 || ih >= g.in_h) continue;
          for (int kw = 0; kw < k; ++kw) {
            const int iw = ow * g.stride - g.pad_w + kw;
            if (iw < 0 || iw >= g.in_w) continue;
            float* d = gi + (std::int64_t{ih} * g.in_w + iw) * c;
            const float* s = src + (std::int64_t{kh} * k + kw) * c;
            for (int ch = 0; ch < c; ++ch) d[ch] += s[ch];
          }
        }
      }
    }
  }
}

at::Tensor Empty(std::initializer_list<std::int64_t> shape) {
  return at::empty(shape, at::TensorOptions().dtype(at::kFloat));
}

void Require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument(field + ": " + what);
}

}  // namespace

ConvMlp::ConvMlp(NetworkSpec spec) : spec_(std::move(spec)) {
  const NetworkSpec& s = spec_;
  Require(s.rows >= 1, "map_rows", "must be >= 1, got " + std::to_string(s.rows));
  Require(s.cols >= 1, "map_cols", "must be >= 1, got " + std::to_string(s.cols));
  Require(s.vector_size >= 0, "vector_size", "must be >= 0, got " + std::to_string(s.vector_size));
  Require(s.action_size >= 0, "action_size", "must be >= 0, got " + std::to_string(s.action_size));
  Require(s.output_size >= 1, "output_size", "must be >= 1, got " + std::to_string(s.output_size));
  Require(!s.conv_channels.empty() && s.conv_channels.size() == s.conv_kernels.size() &&
              s.conv_channels.size() == s.conv_strides.size(),
          "agent.conv_channels", "conv_channels, conv_kernels and conv_strides must be "
                                 "non-empty and of equal length");
  int h = s.rows, w = s.cols, c = 1;
  for (std::size_t i = 0; i < s.conv_channels.size(); ++i) {
    ConvGeometry g;
    g.in_channels = c;
    g.out_channels = s.conv_channels[i];
    g.kernel = s.conv_kernels[i];
    g.stride = s.conv_strides[i];
    Require(g.out_channels >= 1 && g.kernel >= 1 && g.stride >= 1, "agent.conv_channels",
            "channels, kernels and strides must be >= 1");
    g.in_h = h;
    g.in_w = w;
    g.pad_h = h < g.kernel ? (g.kernel - h + 1) / 2 : 0;
    g.pad_w = w < g.kernel ? (g.kernel - w + 1) / 2 : 0;
    g.out_h = (h + 2 * g.pad_h - g.kernel) / g.stride + 1;
    g.out_w = (w + 2 * g.pad_w - g.kernel) / g.stride + 1;
    g.direct = g.kernel == 1 && g.stride == 1 && g.pad_h == 0 && g.pad_w == 0;
    convs_.push_back(g);
    h = g.out_h;
    w = g.out_w;
    c = g.out_channels;
  }
  features_ = std::int64_t{h} * w * c;

  auto add_layer = [&](const std::string& name, std::int64_t out, std::int64_t in) {
    ParameterBlock weight{name + ".weight", num_parameters_, {out, in}, out * in, in};
    num_parameters_ += weight.size;
    ParameterBlock bias{name + ".bias", num_parameters_, {out}, out, in};
    num_parameters_ += bias.size;
    blocks_.push_back(std::move(weight));
    blocks_.push_back(std::move(bias));
  };
  for (std::size_t i = 0; i < convs_.size(); ++i) {
    add_layer("conv" + std::to_string(i), convs_[i].out_channels, convs_[i].col_width());
  }
  std::int64_t in = input_size();
  for (std::size_t j = 0; j < s.dense.size(); ++j) {
    Require(s.dense[j] >= 1, "agent.dense", "widths must be >= 1");
    add_layer("dense" + std::to_string(j), s.dense[j], in);
    in = s.dense[j];
  }
  add_layer("out", s.output_size, in);
}

std::string ConvMlp::Describe() const {
  std::ostringstream out;
  out << "map " << spec_.rows << " x " << spec_.cols;
  for (const auto& g : convs_) {
    out << ", conv " << g.in_channels << "->" << g.out_channels << " k" << g.kernel << " s"
        << g.stride << " pad (" << g.pad_h << ", " << g.pad_w << ") -> " << g.out_h << " x "
        << g.out_w;
  }
  out << ", features " << features_ << " + vector " << spec_.vector_size;
  if (spec_.action_size > 0) out << " + action " << spec_.action_size;
  for (int width : spec_.dense) out << ", dense " << width;
  out << ", out " << spec_.output_size << (spec_.tanh_output ? " tanh" : "");
  return out.str();
}

void ConvMlp::Initialise(float* params, std::mt19937_64& rng) const {
  for (const auto& block : blocks_) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(block.fan_in));
    float* p = params + block.offset;
    for (std::int64_t i = 0; i < block.size; ++i) {
      const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1)
      p[i] = static_cast<float>((2.0 * u - 1.0) * bound);
    }
  }
}

at::Tensor ConvMlp::Weight(const at::Tensor& flat, std::size_t layer) const {
  const ParameterBlock& b = blocks_[2 * layer];
  return flat.narrow(0, b.offset, b.size).view({b.shape[0], b.shape[1]});
}

at::Tensor ConvMlp::Bias(const at::Tensor& flat, std::size_t layer) const {
  const ParameterBlock& b = blocks_[2 * layer + 1];
  return flat.narrow(0, b.offset, b.size);
}

void ConvMlp::Resize(Workspace* ws, int batch) const {
  if (ws->batch == batch) return;
  *ws = Workspace();
  ws->batch = batch;
  std::int64_t max_rows = batch, max_col = 0;
  for (std::size_t i = 0; i < convs_.size(); ++i) {
    const ConvGeometry& g = convs_[i];
    const std::int64_t rows = batch * g.positions();
    max_rows = std::max(max_rows, rows);
    ws->cols.push_back(g.direct ? at::Tensor() : Empty({rows, g.col_width()}));
    ws->conv_out.push_back(Empty({rows, g.out_channels}));
    ws->grad_conv.push_back(Empty({rows, g.out_channels}));
    if (i > 0 && !g.direct) max_col = std::max(max_col, rows * g.col_width());
  }
  ws->input = Empty({batch, input_size()});
  for (int width : spec_.dense) {
    ws->dense_out.push_back(Empty({batch, width}));
    ws->grad_dense.push_back(Empty({batch, width}));
  }
  ws->output = Empty({batch, spec_.output_size});
  if (spec_.tanh_output) ws->pre_tanh = Empty({batch, spec_.output_size});
  ws->grad_output = Empty({batch, spec_.output_size});
  if (max_col > 0) ws->grad_col = Empty({max_col});
  ws->ones = at::ones({max_rows}, at::TensorOptions().dtype(at::kFloat));
}

const at::Tensor& ConvMlp::Forward(const at::Tensor& params, const float* maps,
                                   const float* vectors, const float* actions, Workspace* ws,
                                   int threads) const {
  const int batch = ws->batch;
  const float slope = spec_.leaky_slope;
  ws->maps = maps;
  for (std::size_t i = 0; i < convs_.size(); ++i) {
    const ConvGeometry& g = convs_[i];
    at::Tensor col;
    if (g.direct) {
      col = i == 0 ? at::from_blob(const_cast<float*>(maps), {batch * g.positions(), 1},
                                   at::TensorOptions().dtype(at::kFloat))
                   : ws->conv_out[i - 1];
    } else {
      const float* in = i == 0 ? maps : ws->conv_out[i - 1].data_ptr<float>();
      Im2Col(in, g, batch, ws->cols[i].data_ptr<float>(), threads);
      col = ws->cols[i];
    }
    at::addmm_out(ws->conv_out[i], Bias(params, i), col, Weight(params, i).t());
    LeakyInPlace(ws->conv_out[i], slope, threads);
  }
  // dense-1 input: [features | vector | action] per row.
  const std::int64_t f = features_, v = spec_.vector_size, a = spec_.action_size;
  const std::int64_t width = input_size();
  const float* features = ws->conv_out.back().data_ptr<float>();
  float* x0 = ws->input.data_ptr<float>();
  for (int b = 0; b < batch; ++b) {
    float* row = x0 + b * width;
    std::memcpy(row, features + b * f, sizeof(float) * f);
    if (v > 0) std::memcpy(row + f, vectors + b * v, sizeof(float) * v);
    if (a > 0) std::memcpy(row + f + v, actions + b * a, sizeof(float) * a);
  }
  const std::size_t nc = convs_.size();
  at::Tensor x = ws->input;
  for (std::size_t j = 0; j < spec_.dense.size(); ++j) {
    at::addmm_out(ws->dense_out[j], Bias(params, nc + j), x, Weight(params, nc + j).t());
    LeakyInPlace(ws->dense_out[j], slope, threads);
    x = ws->dense_out[j];
  }
  const std::size_t last = nc + spec_.dense.size();
  at::addmm_out(ws->output, Bias(params, last), x, Weight(params, last).t());
  if (spec_.tanh_output) {
    ws->pre_tanh.copy_(ws->output);
    ws->output.tanh_();
  }
  return ws->output;
}

void ConvMlp::Backward(const at::Tensor& params, const at::Tensor& grad_output, Workspace* ws,
                       const at::Tensor& grads, const at::Tensor& grad_action,
                       int threads, float preactivation_l2) const {
  const int batch = ws->batch;
  const float slope = spec_.leaky_slope;
  const bool weights = grads.defined();
  const std::size_t nc = convs_.size(), nd = spec_.dense.size();
  const std::size_t last = nc + nd;
  const at::Tensor ones_b = ws->ones.narrow(0, 0, batch);

  at::Tensor delta = ws->grad_output;
  if (spec_.tanh_output) {
    const float* g = grad_output.data_ptr<float>();
    const float* y = ws->output.data_ptr<float>();
    float* d = delta.data_ptr<float>();
    for (std::int64_t i = 0; i < delta.numel(); ++i) d[i] = g[i] * (1.0f - y[i] * y[i]);
    if (preactivation_l2 > 0.0f) {
      const float* u = ws->pre_tanh.data_ptr<float>();
      const float scale = 2.0f * preactivation_l2 / static_cast<float>(delta.numel());
      for (std::int64_t i = 0; i < delta.numel(); ++i) d[i] += scale * u[i];
    }
  } else {
    delta.copy_(grad_output);
  }
  // Dense layers, top down: the layer `layer` reads x, its gradient is delta.
  for (std::size_t layer = last;; --layer) {
    const std::size_t j = layer - nc;  // dense index (nd = the output layer)
    const at::Tensor& x = j > 0 ? ws->dense_out[j - 1] : ws->input;
    if (weights) {
      at::Tensor gw = Weight(grads, layer), gb = Bias(grads, layer);
      at::mm_out(gw, delta.t(), x);
      at::mv_out(gb, delta.t(), ones_b);
    }
    if (j == 0) break;
    at::mm_out(ws->grad_dense[j - 1], delta, Weight(params, layer));
    LeakyBackward(ws->grad_dense[j - 1], ws->dense_out[j - 1], slope, threads);
    delta = ws->grad_dense[j - 1];
  }
  // delta: the gradient of the layer reading [features | vector | action].
  const at::Tensor w_in = Weight(params, nc);
  const std::int64_t f = features_, v = spec_.vector_size, a = spec_.action_size;
  if (grad_action.defined()) {
    at::Tensor out = grad_action;  // a handle: mm_out writes its storage
    at::mm_out(out, delta, w_in.narrow(1, f + v, a));
  }
  if (!weights) return;
  at::Tensor grad_features = ws->grad_conv[nc - 1].view({batch, f});
  at::mm_out(grad_features, delta, w_in.narrow(1, 0, f));
  for (std::size_t i = nc; i-- > 0;) {
    const ConvGeometry& g = convs_[i];
    const std::int64_t rows = batch * g.positions();
    at::Tensor& gy = ws->grad_conv[i];
    LeakyBackward(gy, ws->conv_out[i], slope, threads);
    at::Tensor col;
    if (g.direct) {
      col = i == 0 ? at::from_blob(const_cast<float*>(ws->maps), {rows, 1},
                                   at::TensorOptions().dtype(at::kFloat))
                   : ws->conv_out[i - 1];
    } else {
      col = ws->cols[i];
    }
    at::Tensor gw = Weight(grads, i), gb = Bias(grads, i);
    at::mm_out(gw, gy.t(), col);
    at::mv_out(gb, gy.t(), ws->ones.narrow(0, 0, rows));
    if (i == 0) break;  // the map needs no gradient
    if (g.direct) {
      at::mm_out(ws->grad_conv[i - 1], gy, Weight(params, i));
    } else {
      at::Tensor gcol = ws->grad_col.narrow(0, 0, rows * g.col_width()).view({rows, g.col_width()});
      at::mm_out(gcol, gy, Weight(params, i));
      Col2Im(gcol.data_ptr<float>(), g, batch, ws->grad_conv[i - 1].data_ptr<float>(), threads);
    }
  }
}

void AdamStep(float* params, const float* grads, float* m, float* v, std::int64_t n, double lr,
              double beta1, double beta2, double eps, std::int64_t step, int threads) {
  const double bias1 = 1.0 - std::pow(beta1, static_cast<double>(step));
  const double bias2 = 1.0 - std::pow(beta2, static_cast<double>(step));
  const float step_size = static_cast<float>(lr / bias1);
  const float inv_bias2_sqrt = static_cast<float>(1.0 / std::sqrt(bias2));
  const float b1 = static_cast<float>(beta1), b2 = static_cast<float>(beta2);
  const float c1 = static_cast<float>(1.0 - beta1), c2 = static_cast<float>(1.0 - beta2);
  const float e = static_cast<float>(eps);
#pragma omp parallel for num_threads(LoopThreads(n, threads)) schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    const float g = grads[i];
    const float mi = b1 * m[i] + c1 * g;
    const float vi = b2 * v[i] + c2 * g * g;
    m[i] = mi;
    v[i] = vi;
    params[i] -= step_size * mi / (std::sqrt(vi) * inv_bias2_sqrt + e);
  }
}

void PolyakUpdate(float* target, const float* online, std::int64_t n, float tau, int threads) {
  const float keep = 1.0f - tau;
#pragma omp parallel for num_threads(LoopThreads(n, threads)) schedule(static)
  for (std::int64_t i = 0; i < n; ++i) target[i] = tau * online[i] + keep * target[i];
}

}  // namespace uavrelay::rl::internal
