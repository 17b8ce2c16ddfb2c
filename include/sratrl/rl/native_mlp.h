// The SAC family's MLPs on oneDNN primitives (issue #29): the networks of networks.h's MlpImpl (ReLU, an optional
// LayerNorm after each hidden Linear, a linear output), computed from a flat parameter buffer laid out as the
// LibTorch module's parameters are in a FlatParams buffer, so that both engines read and write the same weights and
// checkpoints stay LibTorch's. Each Linear is one matmul primitive (bias, and ReLU where no LayerNorm follows, as
// post-ops), created once per batch size; the weight gradients are matmuls into the caller's gradient buffer; no
// allocation after the first pass of a batch size. Torch-free: LibTorch's headers stay out of it.
#pragma once

#include <cstdint>
#include <memory>
#include <new>
#include <vector>

namespace sratrl::rl::native {

/// 64-byte aligned storage for what the primitives read: oneDNN's kernels pick their loop peeling by an operand's
/// alignment, so the same values at another address mod 64 can sum in another order (different bits run to run).
template <typename T>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() = default;
  template <typename U>
  explicit AlignedAllocator(const AlignedAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new[](n * sizeof(T), std::align_val_t(64))); }
  void deallocate(T* p, std::size_t) { ::operator delete[](p, std::align_val_t(64)); }
  bool operator==(const AlignedAllocator&) const { return true; }
};
template <typename T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;
using AlignedFloats = AlignedVector<float>;

struct MlpShape {
  std::int64_t in = 0, out = 0;
  std::vector<std::int64_t> hidden;
  bool layer_norm = false;
  // The hidden-to-hidden products (all Linears but the first and the last) in bf16 from the fp32 master weights,
  // accumulated and returned in fp32 (networks.h's Precision::kBf16).
  bool bf16 = false;

  [[nodiscard]] std::size_t NumLinears() const { return hidden.size() + 1; }
  [[nodiscard]] std::int64_t InputWidth(std::size_t k) const { return k == 0 ? in : hidden[k - 1]; }
  [[nodiscard]] std::int64_t OutputWidth(std::size_t k) const { return k + 1 == NumLinears() ? out : hidden[k]; }
  [[nodiscard]] bool Bf16Linear(std::size_t k) const { return bf16 && k > 0 && k + 1 < NumLinears(); }
};

/// Where Linear k's parameters start in the flat buffer, in LibTorch's parameter order (Linear weight [out, in],
/// its bias, then the LayerNorm's weight and bias; -1 where there is none).
struct LayerOffsets {
  std::int64_t weight = 0, bias = 0, norm_weight = -1, norm_bias = -1;
};
[[nodiscard]] std::vector<LayerOffsets> ParameterOffsets(const MlpShape& shape);
[[nodiscard]] std::int64_t NumParameters(const MlpShape& shape);

/// One network's compute plan and the activations of its last pass (what Backward needs). The parameters are the
/// caller's and may change between passes (a network and its target can share one plan only if their passes do
/// not interleave with a Backward). Not thread-safe; one thread at a time.
class Mlp {
 public:
  explicit Mlp(MlpShape shape);
  ~Mlp();
  Mlp(Mlp&&) noexcept;
  Mlp& operator=(Mlp&&) noexcept;

  /// The output [rows, out] of the network with parameters `params` on `x` [rows, in] (row-major); the pointer is
  /// valid until the next Forward. `x` must stay unchanged until Backward.
  const float* Forward(const float* params, const float* x, std::int64_t rows);
  /// d loss / d parameters of the last Forward into `grads` (a buffer of NumParameters floats, overwritten),
  /// given d loss / d output [rows, out]; `params` as in that Forward.
  void Backward(const float* params, const float* grad_out, float* grads);

  [[nodiscard]] const MlpShape& shape() const { return shape_; }

 private:
  struct Plan;
  MlpShape shape_;
  std::unique_ptr<Plan> plan_;  // for the batch size of the last Forward
};

}  // namespace sratrl::rl::native
