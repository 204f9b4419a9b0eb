// The Table 1 networks: shapes, parameter layout, initialisation and the
// forward pass (networks.hpp).
#include "rl/networks.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace uavrelay::rl::internal {

namespace {

void Require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument(field + ": " + what);
}

}  // namespace

ConvMlp::ConvMlp(NetworkSpec spec) : spec_(std::move(spec)) {
  const NetworkSpec& s = spec_;
  Require(s.rows >= 1, "map_rows", "must be >= 1, got " + std::to_string(s.rows));
  Require(s.cols >= 1, "map_cols", "must be >= 1, got " + std::to_string(s.cols));
  Require(s.in_channels >= 1, "map_channels", "must be >= 1, got " + std::to_string(s.in_channels));
  Require(s.vector_size >= 0, "vector_size", "must be >= 0, got " + std::to_string(s.vector_size));
  Require(s.action_size >= 0, "action_size", "must be >= 0, got " + std::to_string(s.action_size));
  Require(s.output_size >= 1, "output_size", "must be >= 1, got " + std::to_string(s.output_size));
  Require(s.conv_channels.size() == s.conv_kernels.size() &&
              s.conv_channels.size() == s.conv_strides.size(),
          "agent.conv_channels",
          "conv_channels, conv_kernels and conv_strides must be of equal length");
  Require(!s.conv_channels.empty() || s.vector_size + s.action_size >= 1, "agent.conv_channels",
          "[] (no map input) needs a vector or an action input");
  int h = s.rows, w = s.cols, c = s.in_channels;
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
    convs_.push_back(g);
    h = g.out_h;
    w = g.out_w;
    c = g.out_channels;
  }
  // Without convolutions the map is not an input: a dense network on the
  // vector (and the action, for a critic).
  features_ = convs_.empty() ? 0 : std::int64_t{h} * w * c;

  auto add_layer = [&](const std::string& name, std::vector<std::int64_t> shape) {
    const std::int64_t out = shape[0];
    std::int64_t in = 1;
    for (std::size_t d = 1; d < shape.size(); ++d) in *= shape[d];
    ParameterBlock weight{name + ".weight", num_parameters_, std::move(shape), out * in, in};
    num_parameters_ += weight.size;
    ParameterBlock bias{name + ".bias", num_parameters_, {out}, out, in};
    num_parameters_ += bias.size;
    blocks_.push_back(std::move(weight));
    blocks_.push_back(std::move(bias));
  };
  for (std::size_t i = 0; i < convs_.size(); ++i) {
    const ConvGeometry& g = convs_[i];
    add_layer("conv" + std::to_string(i), {g.out_channels, g.in_channels, g.kernel, g.kernel});
  }
  std::int64_t in = input_size();
  for (std::size_t j = 0; j < s.dense.size(); ++j) {
    Require(s.dense[j] >= 1, "agent.dense", "widths must be >= 1");
    add_layer("dense" + std::to_string(j), {s.dense[j], in});
    in = s.dense[j];
  }
  add_layer("out", {s.output_size, in});
}

std::string ConvMlp::Describe() const {
  std::ostringstream out;
  out << "map " << spec_.rows << " x " << spec_.cols;
  if (spec_.in_channels != 1) out << " x " << spec_.in_channels << " channels";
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

std::vector<at::Tensor> ConvMlp::Views(const at::Tensor& flat) const {
  std::vector<at::Tensor> views;
  for (const auto& b : blocks_) views.push_back(flat.narrow(0, b.offset, b.size).view(b.shape));
  return views;
}

at::Tensor ConvMlp::Features(const std::vector<at::Tensor>& params, const at::Tensor& maps) const {
  if (convs_.empty()) return at::empty({maps.size(0), 0}, maps.options());
  at::Tensor x = maps.view({maps.size(0), spec_.in_channels, spec_.rows, spec_.cols});
  std::size_t layer = 0;
  for (const ConvGeometry& g : convs_) {
    x = at::conv2d(x, params[2 * layer], params[2 * layer + 1], {g.stride, g.stride},
                   {g.pad_h, g.pad_w});
    x = at::leaky_relu(x, spec_.leaky_slope);
    ++layer;
  }
  return x.flatten(1);
}

at::Tensor ConvMlp::Head(const std::vector<at::Tensor>& params, at::Tensor x,
                         at::Tensor* pre_tanh) const {
  const NetworkSpec& s = spec_;
  std::size_t layer = convs_.size() + 1;
  x = at::leaky_relu(x, s.leaky_slope);
  for (std::size_t j = 1; j < s.dense.size(); ++j, ++layer) {
    x = at::leaky_relu(at::linear(x, params[2 * layer], params[2 * layer + 1]), s.leaky_slope);
  }
  x = at::linear(x, params[2 * layer], params[2 * layer + 1]);
  if (!s.tanh_output) return x;
  if (pre_tanh != nullptr) *pre_tanh = x;
  return at::tanh(x);
}

at::Tensor ConvMlp::Forward(const std::vector<at::Tensor>& params, const at::Tensor& maps,
                            const at::Tensor& vectors, const at::Tensor& actions,
                            at::Tensor* pre_tanh) const {
  std::vector<at::Tensor> parts = {Features(params, maps), vectors};
  if (actions.defined()) parts.push_back(actions);
  const std::size_t first = convs_.size();
  return Head(params, at::linear(at::cat(parts, 1), params[2 * first], params[2 * first + 1]),
              pre_tanh);
}

at::Tensor ConvMlp::ForwardThroughAction(const std::vector<at::Tensor>& params,
                                         const at::Tensor& maps, const at::Tensor& vectors,
                                         const at::Tensor& actions) const {
  const std::size_t first = convs_.size();
  const at::Tensor& weight = params[2 * first];  // (512, features + vector + action)
  const std::int64_t na = spec_.action_size, in = weight.size(1);
  at::Tensor fixed;  // bias + the map and vector columns' product
  {
    at::NoGradGuard no_grad;
    fixed = at::addmm(params[2 * first + 1], at::cat({Features(params, maps), vectors}, 1),
                      weight.narrow(1, 0, in - na).t());
  }
  return Head(params, fixed + at::mm(actions, weight.narrow(1, in - na, na).t()), nullptr);
}

}  // namespace uavrelay::rl::internal
