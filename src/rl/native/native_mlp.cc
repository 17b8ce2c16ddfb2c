#include "sratrl/rl/native_mlp.h"

#include <algorithm>
#include <cstdint>
#include <new>
#include <oneapi/dnnl/dnnl.hpp>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "../vector_clones.h"

namespace sratrl::rl::native {
namespace {

using dt = dnnl::memory::data_type;
using tag = dnnl::memory::format_tag;
using Args = std::unordered_map<int, dnnl::memory>;

constexpr float kLayerNormEps = 1e-5f;  // torch::nn::LayerNorm's default
// LayerNorm with its affine weight and bias (the module's own parameters, in the flat buffer).
const auto kNormFlags = dnnl::normalization_flags::use_scale | dnnl::normalization_flags::use_shift;

SRATRL_VECTOR_CLONES void Relu(float* h, std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i) h[i] = std::max(h[i], 0.0f);
}

// ReLU's backward from its own output: d where h > 0, else 0.
SRATRL_VECTOR_CLONES void ReluBackward(float* d, const float* h, std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i) d[i] = h[i] > 0.0f ? d[i] : 0.0f;
}

// The bias's gradient: the column sums of g [rows, cols], row after row (vectorised across the columns).
SRATRL_VECTOR_CLONES void ColumnSums(const float* g, std::int64_t rows, std::int64_t cols, float* out) {
  std::fill(out, out + cols, 0.0f);
  for (std::int64_t r = 0; r < rows; ++r) {
    const float* row = g + r * cols;
    for (std::int64_t j = 0; j < cols; ++j) out[j] += row[j];
  }
}

dnnl::memory::desc Md(std::int64_t rows, std::int64_t cols, dt type, tag layout = tag::ab) {
  return dnnl::memory::desc({rows, cols}, type, layout);
}

dnnl::primitive_attr UserScratchpad() {
  dnnl::primitive_attr attr;
  attr.set_scratchpad_mode(dnnl::scratchpad_mode::user);
  return attr;
}

// A memory object over the caller's buffers (parameters, gradients, the input): its handle is set per pass.
struct External {
  dnnl::memory memory;
  std::int64_t offset;  // into the parameter or gradient buffer
};

}  // namespace

// Per Linear k: its primitives, their arguments (built once; handles of the caller's buffers set per pass) and the
// activations it keeps for Backward.
struct Mlp::Plan {
  struct Linear {
    bool bf16 = false, norm = false, relu = false;
    dnnl::matmul forward, backward_data, backward_weights;
    dnnl::layer_normalization_forward norm_forward;
    dnnl::layer_normalization_forward::primitive_desc norm_forward_pd;  // also the backward's hint
    dnnl::layer_normalization_backward norm_backward;
    dnnl::reorder input_to_bf16, weight_to_bf16, grad_to_bf16;
    Args forward_args, backward_data_args, backward_weights_args, norm_forward_args, norm_backward_args;
    Args input_to_bf16_args, weight_to_bf16_args, grad_to_bf16_args;
    AlignedFloats pre_norm, mean, variance, grad_out, grad_pre_norm;  // grad_out: d loss / d (this layer's output)
    AlignedVector<std::uint16_t> input_bf16, weight_bf16, grad_bf16;
    dnnl::memory input;  // [rows, in] fp32: the previous layer's output (the caller's x for k = 0)
  };

  dnnl::engine engine{dnnl::engine::kind::cpu, 0};
  dnnl::stream stream{engine};
  std::int64_t rows = 0;
  std::vector<LayerOffsets> offsets;
  std::vector<Linear> linear;
  std::vector<AlignedFloats> activation;  // activation[k]: the input of Linear k (k >= 1); activation[n]: output
  std::vector<External> params, grads;
  dnnl::memory x, grad_in;  // the caller's input and d loss / d output
  AlignedVector<std::uint8_t> scratchpad;
  std::vector<std::pair<dnnl::memory::desc, Args*>> scratch_users;

  Plan(const MlpShape& s, std::int64_t batch);

  dnnl::memory Param(const dnnl::memory::desc& md, std::int64_t offset) {
    params.push_back({dnnl::memory(md, engine, DNNL_MEMORY_NONE), offset});
    return params.back().memory;
  }
  dnnl::memory Grad(const dnnl::memory::desc& md, std::int64_t offset) {
    grads.push_back({dnnl::memory(md, engine, DNNL_MEMORY_NONE), offset});
    return grads.back().memory;
  }
  template <typename T>
  dnnl::memory Own(const dnnl::memory::desc& md, AlignedVector<T>& b) {
    return dnnl::memory(md, engine, b.data());
  }
  // The arguments' scratchpad, filled in once every primitive is known (one buffer, the largest need).
  template <typename PrimitiveDesc>
  void Scratch(const PrimitiveDesc& pd, Args& args) {
    scratch_users.emplace_back(pd.scratchpad_desc(), &args);
  }
  void Reorder(dnnl::reorder& r, Args& args, const dnnl::memory& from, const dnnl::memory& to) {
    const dnnl::reorder::primitive_desc pd(engine, from.get_desc(), engine, to.get_desc(), UserScratchpad());
    r = dnnl::reorder(pd);
    args = {{DNNL_ARG_FROM, from}, {DNNL_ARG_TO, to}};
    Scratch(pd, args);
  }
  dnnl::matmul MatMul(const dnnl::memory& src, const dnnl::memory& weights, const dnnl::memory* bias,
                      const dnnl::memory& dst, bool relu, Args& args) {
    dnnl::primitive_attr attr = UserScratchpad();
    if (relu) {
      dnnl::post_ops ops;
      ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_relu, 0.0f, 0.0f);
      attr.set_post_ops(ops);
    }
    const dnnl::memory::desc no_bias;
    const dnnl::matmul::desc d(src.get_desc(), weights.get_desc(), bias != nullptr ? bias->get_desc() : no_bias,
                               dst.get_desc());
    const dnnl::matmul::primitive_desc pd(d, attr, engine);
    args = {{DNNL_ARG_SRC, src}, {DNNL_ARG_WEIGHTS, weights}, {DNNL_ARG_DST, dst}};
    if (bias != nullptr) args[DNNL_ARG_BIAS] = *bias;
    Scratch(pd, args);
    return dnnl::matmul(pd);
  }
  void BuildForward(const MlpShape& s, std::size_t k, const LayerOffsets& o);
  void BuildBackward(const MlpShape& s, std::size_t k, const LayerOffsets& o);
};

Mlp::Plan::Plan(const MlpShape& s, std::int64_t batch) : rows(batch) {
  const std::size_t n = s.NumLinears();
  offsets = ParameterOffsets(s);
  linear.resize(n);
  activation.resize(n + 1);
  for (std::size_t k = 1; k <= n; ++k)
    activation[k] = AlignedFloats(static_cast<std::size_t>(rows * s.OutputWidth(k - 1)));
  x = dnnl::memory(Md(rows, s.in, dt::f32), engine, DNNL_MEMORY_NONE);
  grad_in = dnnl::memory(Md(rows, s.out, dt::f32), engine, DNNL_MEMORY_NONE);
  for (std::size_t k = 0; k < n; ++k) BuildForward(s, k, offsets[k]);
  for (std::size_t k = n; k-- > 0;) BuildBackward(s, k, offsets[k]);
  std::size_t need = 0;
  for (const auto& [md, args] : scratch_users) need = std::max(need, md.get_size());
  scratchpad = AlignedVector<std::uint8_t>(std::max<std::size_t>(need, 1));
  for (auto& [md, args] : scratch_users) (*args)[DNNL_ARG_SCRATCHPAD] = dnnl::memory(md, engine, scratchpad.data());
}

void Mlp::Plan::BuildForward(const MlpShape& s, std::size_t k, const LayerOffsets& o) {
  Linear& l = linear[k];
  const std::int64_t in = s.InputWidth(k), out = s.OutputWidth(k);
  l.bf16 = s.Bf16Linear(k);
  l.relu = k + 1 < s.NumLinears();
  l.norm = l.relu && s.layer_norm;
  if (l.relu) l.grad_out = AlignedFloats(static_cast<std::size_t>(rows * out));  // written by Linear k + 1's backward
  l.input = k == 0 ? x : Own(Md(rows, in, dt::f32), activation[k]);
  const dnnl::memory output = Own(Md(rows, out, dt::f32), activation[k + 1]);
  const dnnl::memory bias = Param(Md(1, out, dt::f32), o.bias);
  dnnl::memory src = l.input, weights = Param(Md(in, out, dt::f32, tag::ba), o.weight);
  if (l.bf16) {
    l.input_bf16 = AlignedVector<std::uint16_t>(static_cast<std::size_t>(rows * in));
    l.weight_bf16 = AlignedVector<std::uint16_t>(static_cast<std::size_t>(out * in));
    src = Own(Md(rows, in, dt::bf16), l.input_bf16);
    Reorder(l.input_to_bf16, l.input_to_bf16_args, l.input, src);
    Reorder(l.weight_to_bf16, l.weight_to_bf16_args, Param(Md(out, in, dt::f32), o.weight),
            Own(Md(out, in, dt::bf16), l.weight_bf16));
    weights = Own(Md(in, out, dt::bf16, tag::ba), l.weight_bf16);
  }
  if (!l.norm) {
    l.forward = MatMul(src, weights, &bias, output, l.relu, l.forward_args);
    return;
  }
  l.pre_norm = AlignedFloats(static_cast<std::size_t>(rows * out));
  l.mean = AlignedFloats(static_cast<std::size_t>(rows));
  l.variance = AlignedFloats(static_cast<std::size_t>(rows));
  const dnnl::memory pre = Own(Md(rows, out, dt::f32), l.pre_norm);
  l.forward = MatMul(src, weights, &bias, pre, false, l.forward_args);
  const dnnl::memory::desc stat({rows}, dt::f32, tag::a);
  l.norm_forward_pd = dnnl::layer_normalization_forward::primitive_desc(
      dnnl::layer_normalization_forward::desc(dnnl::prop_kind::forward_training, pre.get_desc(), stat, kLayerNormEps,
                                              kNormFlags),
      UserScratchpad(), engine);
  const auto& pd = l.norm_forward_pd;
  l.norm_forward = dnnl::layer_normalization_forward(pd);
  const dnnl::memory::desc vec({out}, dt::f32, tag::a);
  l.norm_forward_args = {{DNNL_ARG_SRC, pre},
                         {DNNL_ARG_DST, output},
                         {DNNL_ARG_MEAN, Own(stat, l.mean)},
                         {DNNL_ARG_VARIANCE, Own(stat, l.variance)},
                         {DNNL_ARG_SCALE, Param(vec, o.norm_weight)},
                         {DNNL_ARG_SHIFT, Param(vec, o.norm_bias)}};
  Scratch(pd, l.norm_forward_args);
}

void Mlp::Plan::BuildBackward(const MlpShape& s, std::size_t k, const LayerOffsets& o) {
  Linear& l = linear[k];
  const std::int64_t in = s.InputWidth(k), out = s.OutputWidth(k);
  // d loss / d (the Linear's output): the caller's for the output layer, else this layer's buffers.
  dnnl::memory grad_linear = l.relu ? Own(Md(rows, out, dt::f32), l.grad_out) : grad_in;
  if (l.norm) {
    l.grad_pre_norm = AlignedFloats(static_cast<std::size_t>(rows * out));
    const dnnl::memory grad_pre = Own(Md(rows, out, dt::f32), l.grad_pre_norm);
    const dnnl::memory::desc stat({rows}, dt::f32, tag::a), vec({out}, dt::f32, tag::a);
    const dnnl::memory::desc data = Md(rows, out, dt::f32);
    const dnnl::layer_normalization_backward::primitive_desc pd(
        dnnl::layer_normalization_backward::desc(dnnl::prop_kind::backward, data, data, stat, kLayerNormEps,
                                                 kNormFlags),
        UserScratchpad(), engine, l.norm_forward_pd);
    l.norm_backward = dnnl::layer_normalization_backward(pd);
    l.norm_backward_args = {{DNNL_ARG_SRC, Own(data, l.pre_norm)},
                            {DNNL_ARG_MEAN, Own(stat, l.mean)},
                            {DNNL_ARG_VARIANCE, Own(stat, l.variance)},
                            {DNNL_ARG_DIFF_DST, grad_linear},
                            {DNNL_ARG_SCALE, Param(vec, o.norm_weight)},
                            {DNNL_ARG_SHIFT, Param(vec, o.norm_bias)},
                            {DNNL_ARG_DIFF_SRC, grad_pre},
                            {DNNL_ARG_DIFF_SCALE, Grad(vec, o.norm_weight)},
                            {DNNL_ARG_DIFF_SHIFT, Grad(vec, o.norm_bias)}};
    Scratch(pd, l.norm_backward_args);
    grad_linear = grad_pre;
  }
  const dnnl::memory grad_weight = Grad(Md(out, in, dt::f32), o.weight);
  // The previous layer's d loss / d output, or nothing for the first layer.
  const bool data_grad = k > 0;
  auto grad_input = [&] { return Own(Md(rows, in, dt::f32), linear[k - 1].grad_out); };
  if (l.bf16) {
    l.grad_bf16 = AlignedVector<std::uint16_t>(static_cast<std::size_t>(rows * out));
    const dnnl::memory grad_b = Own(Md(rows, out, dt::bf16), l.grad_bf16);
    Reorder(l.grad_to_bf16, l.grad_to_bf16_args, grad_linear, grad_b);
    l.backward_weights =
        MatMul(Own(Md(out, rows, dt::bf16, tag::ba), l.grad_bf16), Own(Md(rows, in, dt::bf16), l.input_bf16), nullptr,
               grad_weight, false, l.backward_weights_args);
    if (data_grad) {
      l.backward_data =
          MatMul(grad_b, Own(Md(out, in, dt::bf16), l.weight_bf16), nullptr, grad_input(), false, l.backward_data_args);
    }
    return;
  }
  const dnnl::memory grad_t(Md(out, rows, dt::f32, tag::ba), engine, DNNL_MEMORY_NONE);
  l.backward_weights = MatMul(grad_t, l.input, nullptr, grad_weight, false, l.backward_weights_args);
  if (data_grad) {
    l.backward_data =
        MatMul(grad_linear, Param(Md(out, in, dt::f32), o.weight), nullptr, grad_input(), false, l.backward_data_args);
  }
}

std::vector<LayerOffsets> ParameterOffsets(const MlpShape& s) {
  std::vector<LayerOffsets> o(s.NumLinears());
  std::int64_t at = 0;
  for (std::size_t k = 0; k < o.size(); ++k) {
    const std::int64_t in = s.InputWidth(k), out = s.OutputWidth(k);
    o[k].weight = at;
    o[k].bias = at + out * in;
    at = o[k].bias + out;
    if (s.layer_norm && k + 1 < o.size()) {
      o[k].norm_weight = at;
      o[k].norm_bias = at + out;
      at += 2 * out;
    }
  }
  return o;
}

std::int64_t NumParameters(const MlpShape& s) {
  const std::vector<LayerOffsets> o = ParameterOffsets(s);
  return o.back().bias + s.out;
}

Mlp::Mlp(MlpShape shape) : shape_(std::move(shape)) {
  if (shape_.in <= 0 || shape_.out <= 0) throw std::invalid_argument("native::Mlp: empty input or output");
  for (const std::int64_t h : shape_.hidden) {
    if (h <= 0) throw std::invalid_argument("native::Mlp: empty hidden layer");
  }
}
Mlp::~Mlp() = default;
Mlp::Mlp(Mlp&&) noexcept = default;
Mlp& Mlp::operator=(Mlp&&) noexcept = default;

const float* Mlp::Forward(const float* params, const float* x, std::int64_t rows) {
  if (rows <= 0) throw std::invalid_argument("native::Mlp::Forward: no rows");
  if (!plan_ || plan_->rows != rows) plan_ = std::make_unique<Plan>(shape_, rows);
  Plan& p = *plan_;
  for (External& e : p.params) e.memory.set_data_handle(const_cast<float*>(params) + e.offset);
  p.x.set_data_handle(const_cast<float*>(x));
  for (std::size_t k = 0; k < p.linear.size(); ++k) {
    Plan::Linear& l = p.linear[k];
    if (l.bf16) {
      l.input_to_bf16.execute(p.stream, l.input_to_bf16_args);
      l.weight_to_bf16.execute(p.stream, l.weight_to_bf16_args);
    }
    l.forward.execute(p.stream, l.forward_args);
    if (l.norm) {
      l.norm_forward.execute(p.stream, l.norm_forward_args);
      Relu(p.activation[k + 1].data(), rows * shape_.OutputWidth(k));
    }
  }
  return p.activation.back().data();
}

void Mlp::Backward(const float* params, const float* grad_out, float* grads) {
  if (!plan_) throw std::logic_error("native::Mlp::Backward before Forward");
  Plan& p = *plan_;
  for (External& e : p.params) e.memory.set_data_handle(const_cast<float*>(params) + e.offset);
  for (External& e : p.grads) e.memory.set_data_handle(grads + e.offset);
  p.grad_in.set_data_handle(const_cast<float*>(grad_out));
  const std::int64_t rows = p.rows;
  for (std::size_t k = p.linear.size(); k-- > 0;) {
    Plan::Linear& l = p.linear[k];
    const std::int64_t out = shape_.OutputWidth(k);
    const float* g = grad_out;  // d loss / d (the Linear's output)
    if (l.relu) {               // ReLU's backward from its own output (the next layer's input)
      ReluBackward(l.grad_out.data(), p.activation[k + 1].data(), rows * out);
      g = l.grad_out.data();
    }
    if (l.norm) {
      l.norm_backward.execute(p.stream, l.norm_backward_args);
      g = l.grad_pre_norm.data();
    }
    ColumnSums(g, rows, out, grads + p.offsets[k].bias);
    if (l.bf16) {
      l.grad_to_bf16.execute(p.stream, l.grad_to_bf16_args);
    } else {
      l.backward_weights_args.at(DNNL_ARG_SRC).set_data_handle(const_cast<float*>(g));
    }
    l.backward_weights.execute(p.stream, l.backward_weights_args);
    if (k > 0) l.backward_data.execute(p.stream, l.backward_data_args);
  }
}

}  // namespace sratrl::rl::native
