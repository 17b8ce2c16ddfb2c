// `sratrl bench sac`: one SAC-Lag gradient step against its FLOP floor, and the batch-1 policy forward latency.
#include <fmt/format.h>
#include <torch/torch.h>
#include <torch/csrc/autograd/profiler_legacy.h>

#include <algorithm>
#include <chrono>
#include <sstream>
#include <utility>
#include <vector>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/core/methods.h"
#include "sratrl/core/runtime.h"
#include "sratrl/rl/sac_lag.h"
#include "sratrl/rl/step_flops.h"

namespace sratrl::cli {
namespace {

struct BenchSacOptions {
  std::int64_t hidden = 256;
  std::int64_t batch = 256;
  int threads = 1;
  double seconds = 3;
  int repeats = 3;
  std::string critic_norm = "layer";
  std::string precision = "fp32";
  std::string trace;
  bool parallel_critics = false;
  bool autograd = false;
  std::string engine{kDefaultEngine};
};

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// GEMM rate [FLOP/s] on n x n matrices of the given type.
double MeasureGemmRate(std::int64_t n, double seconds, torch::ScalarType type) {
  const torch::Tensor a = torch::randn({n, n}).to(type), b = torch::randn({n, n}).to(type);
  torch::Tensor c = torch::mm(a, b);
  long iters = 0;
  const auto start = Clock::now();
  while (Seconds(start) < seconds) {
    for (int k = 0; k < 16; ++k) c = torch::mm(a, b);
    iters += 16;
  }
  return 2.0 * static_cast<double>(n * n * n) * static_cast<double>(iters) / Seconds(start);
}

// One step's matrix products alone (rl::SacLagStepGemms, each with the operand layout autograd gives it, into
// preallocated outputs), repeated for `seconds`: the step's time if everything but its GEMMs cost nothing. Against the
// FLOP floor it shows how far below peak the step's own shapes run; against the step, the time of everything else.
double GemmOnlyMs(const std::vector<rl::StepGemm>& gemms, bool bf16, double seconds) {
  struct Operands {
    torch::Tensor a, b, c;
  };
  std::vector<Operands> ops;
  for (const rl::StepGemm& g : gemms) {
    const auto type = bf16 && g.hidden_to_hidden ? torch::kBFloat16 : torch::kFloat32;
    const auto opts = torch::TensorOptions().dtype(type);
    Operands x;
    switch (g.kind) {
      case rl::StepGemm::Kind::kForward:  // x · Wᵀ
        x.a = torch::randn({g.m, g.k}, opts);
        x.b = torch::randn({g.n, g.k}, opts).t();
        break;
      case rl::StepGemm::Kind::kWeightGrad:  // gradᵀ · x
        x.a = torch::randn({g.k, g.m}, opts).t();
        x.b = torch::randn({g.k, g.n}, opts);
        break;
      case rl::StepGemm::Kind::kInputGrad:  // grad · W
        x.a = torch::randn({g.m, g.k}, opts);
        x.b = torch::randn({g.k, g.n}, opts);
        break;
    }
    x.c = torch::empty({g.m, g.n}, opts);
    ops.push_back(std::move(x));
  }
  long steps = 0;
  const auto start = Clock::now();
  while (steps == 0 || Seconds(start) < seconds) {
    for (Operands& x : ops) torch::mm_out(x.c, x.a, x.b);
    ++steps;
  }
  return 1e3 * Seconds(start) / static_cast<double>(steps);
}

// The native engine's network passes of one step alone (the plans of sac_lag_native.cc on random weights: the
// actor's training pass and its pass on s', the three target critics, the three critics' training passes and their
// passes after the update), repeated for `seconds`: the step's time if its loops, Adam, clip and Polyak cost nothing.
double NativeNetworksMs(const rl::SacLagConfig& c, std::int64_t batch, double seconds) {
  namespace native = rl::native;
  using rl::Network;
  struct Net {
    native::Mlp plan;
    native::AlignedFloats params, grads, x, grad_out;
    bool backward;
  };
  std::vector<Net> nets;
  Pcg64 rng(5);
  for (const auto& [which, backward] : std::vector<std::pair<Network, bool>>{
           {Network::kActor, true}, {Network::kActor, false}, {Network::kRewardCritic, false},
           {Network::kRewardCritic, false}, {Network::kCostCritic, false}, {Network::kRewardCritic, true},
           {Network::kRewardCritic, true}, {Network::kCostCritic, true}, {Network::kRewardCritic, false},
           {Network::kRewardCritic, false}, {Network::kCostCritic, false}}) {
    Net n{native::Mlp(rl::NetworkShape(c, which)), {}, {}, {}, {}, backward};
    const auto size = static_cast<std::size_t>(native::NumParameters(n.plan.shape()));
    n.params.resize(size);
    for (float& v : n.params) v = static_cast<float>(rng.Uniform(-0.05, 0.05));
    n.grads.resize(size);
    n.x.resize(static_cast<std::size_t>(batch * n.plan.shape().in));
    for (float& v : n.x) v = static_cast<float>(rng.Uniform(-1, 1));
    n.grad_out.assign(static_cast<std::size_t>(batch * c.num_actions), 1e-3f);
    nets.push_back(std::move(n));
  }
  long steps = 0;
  const auto start = Clock::now();
  while (steps < 3 || Seconds(start) < seconds) {
    for (Net& n : nets) {
      (void)n.plan.Forward(n.params.data(), n.x.data(), batch);
      if (n.backward) n.plan.Backward(n.params.data(), n.grad_out.data(), n.grads.data());
    }
    ++steps;
  }
  return 1e3 * Seconds(start) / static_cast<double>(steps);
}

int Run(const BenchSacOptions& o) {
  if (!o.trace.empty()) (void)OutputFileTarget(o.trace);  // a folder or device there is refused before the work
  TuneAllocator();
  torch::set_num_threads(o.threads);
  rl::SacLagConfig c;
  c.hidden = {o.hidden, o.hidden};
  c.critic_layer_norm = o.critic_norm == "layer";
  c.precision = rl::ParsePrecision(o.precision);
  c.parallel_critics = o.parallel_critics;
  c.hand_backward = !o.autograd;
  c.engine = rl::ParseEngine(o.engine);
  if (c.engine == rl::Engine::kNative && (o.parallel_critics || o.autograd)) {
    throw InputError(std::string(o.parallel_critics ? "--parallel-critics" : "--autograd") +
                     ": an option of the torch engine's step (add --engine torch)");
  }
  rl::SacLag sac(c, 0);
  rl::ReplayBuffer buffer(4096, c.obs_dim);
  Pcg64 rng(1);
  std::vector<float> obs(static_cast<std::size_t>(c.obs_dim)), next(obs.size());
  for (int k = 0; k < 4096; ++k) {
    for (auto& v : obs) v = static_cast<float>(rng.Uniform(-1, 1));
    for (auto& v : next) v = static_cast<float>(rng.Uniform(-1, 1));
    buffer.Add({.obs = obs.data(),
                .action = rng.Integers(5),
                .reward = rng.NextDouble(),
                .cost = rng.NextDouble() * 0.2,
                .next_obs = next.data(),
                .terminal = rng.NextDouble() < 0.05});
  }
  for (int k = 0; k < 20; ++k) sac.Update(buffer.Sample(o.batch, rng));  // warm-up
  if (!o.trace.empty()) {
    // 200 steps under LibTorch's profiler, as a Chrome trace (bench/trace_self_time.py sums it per operator).
    // Into memory, then written as every output is (LibTorch's own file writer fails with a backtrace on a folder).
    std::ostringstream trace;
    {
      torch::autograd::profiler::RecordProfile guard(trace);
      for (int k = 0; k < 200; ++k) sac.Update(buffer.Sample(o.batch, rng));
    }
    WriteFileAtomic(o.trace, trace.str());
  }
  std::vector<double> step_ms, forward_us;
  for (int r = 0; r < o.repeats; ++r) {
    long steps = 0;
    const auto start = Clock::now();
    while (Seconds(start) < o.seconds) {
      sac.Update(buffer.Sample(o.batch, rng));
      ++steps;
    }
    step_ms.push_back(1e3 * Seconds(start) / static_cast<double>(steps));
    long acts = 0;
    const auto start_act = Clock::now();
    while (Seconds(start_act) < std::min(1.0, o.seconds)) {
      for (int k = 0; k < 64; ++k) (void)sac.Act(obs.data(), false);
      acts += 64;
    }
    forward_us.push_back(1e6 * Seconds(start_act) / static_cast<double>(acts));
    fmt::print("# repeat {}: gradient step {:.3f} ms, policy forward (batch 1, sampled) {:.1f} us\n", r + 1,
               step_ms.back(), forward_us.back());
  }
  // The floor: the step's FLOPs at the peak GEMM rate of this process (large square matrices) in the precision each
  // product runs in (bf16: the hidden-to-hidden products at the bf16 rate, the first and output layers at fp32's).
  const std::int64_t n = std::max<std::int64_t>(512, o.hidden);
  const bool bf16 = c.precision == rl::Precision::kBf16;
  const double gemm_fp32 = MeasureGemmRate(n, std::min(2.0, o.seconds), torch::kFloat32);
  const double gemm_bf16 = bf16 ? MeasureGemmRate(n, std::min(2.0, o.seconds), torch::kBFloat16) : 0.0;
  const double flops = rl::SacLagStepFlops(o.batch, c.obs_dim, c.num_actions, c.hidden);
  const double flops_bf16 = bf16 ? rl::SacLagStepFlops(o.batch, c.obs_dim, c.num_actions, c.hidden, true) : 0.0;
  const double fp32_floor_ms = 1e3 * flops / gemm_fp32;
  const double floor_ms = bf16 ? 1e3 * (flops_bf16 / gemm_bf16 + (flops - flops_bf16) / gemm_fp32) : fp32_floor_ms;
  const double median_ms = Median(step_ms);
  const double gemm_only_ms =
      GemmOnlyMs(rl::SacLagStepGemms(o.batch, c.obs_dim, c.num_actions, c.hidden), bf16, std::min(2.0, o.seconds));
  const bool native = c.engine == rl::Engine::kNative;
  const double networks_ms = native ? NativeNetworksMs(c, o.batch, std::min(2.0, o.seconds)) : 0.0;
  const nlohmann::json j = {
      {"grad_step_ms", median_ms},  {"flop_floor_ms", floor_ms},  {"floor_multiple", median_ms / floor_ms},
      {"step_gflop", flops * 1e-9}, {"gemm_gflops", gemm_fp32 * 1e-9}, {"forward_us", Median(forward_us)},
      {"hidden", o.hidden},         {"batch", o.batch},           {"threads", o.threads},
      {"critic_norm", o.critic_norm}, {"blas", LoadedBlas()},     {"all_grad_step_ms", step_ms},
      {"precision", o.precision},   {"fp32_floor_ms", fp32_floor_ms}, {"bf16_gemm_gflops", gemm_bf16 * 1e-9},
      {"bf16_share_of_flops", flops_bf16 / flops}, {"cpu_bf16", rl::CpuHasBf16()},
      {"parallel_critics", o.parallel_critics}, {"backward", o.autograd ? "autograd" : "hand"},
      {"gemm_only_ms", gemm_only_ms}, {"engine", o.engine},
      // native: the step's network passes alone (oneDNN primitives and the networks' own loops), and the rest
      {"native_networks_ms", native ? nlohmann::json(networks_ms) : nlohmann::json(nullptr)},
      {"native_rest_ms", native ? nlohmann::json(median_ms - networks_ms) : nlohmann::json(nullptr)},
      {"non_gemm_ms", median_ms - gemm_only_ms}};
  fmt::print("{}\n", j.dump());
  return 0;
}

}  // namespace

SubCommand AddBenchSac(CLI::App* bench) {
  auto o = std::make_shared<BenchSacOptions>();
  CLI::App* cmd = bench->add_subcommand("sac", "SAC-Lag gradient step time vs its FLOP floor, policy latency");
  cmd->add_option("--hidden", o->hidden, "hidden width (two layers)")
      ->check(Range(1, 8192))
      ->capture_default_str();
  cmd->add_option("--batch", o->batch, "minibatch size")->check(Range(1, 65536))->capture_default_str();
  cmd->add_option("--threads", o->threads, "torch threads")->check(Range(1, 256))->capture_default_str();
  cmd->add_option("--seconds", o->seconds, "seconds per repeat")
      ->check(Range(0.01, 3600.0))
      ->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "repeats (the median is reported)")
      ->check(Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--critic-norm", o->critic_norm, "none | layer (the critics' LayerNorm, as in train)")
      ->check(CLI::IsMember({"none", "layer"}))
      ->capture_default_str();
  cmd->add_option("--precision", o->precision, "fp32 | bf16 (the hidden products; no fallback here)")
      ->check(CLI::IsMember({"fp32", "bf16"}))
      ->capture_default_str();
  cmd->add_flag("--parallel-critics", o->parallel_critics, "reward and cost critics as two concurrent tasks");
  cmd->add_flag("--autograd", o->autograd,
                "the networks' backward by autograd (the reference) instead of the hand-written one (bit-identical)");
  cmd->add_option("--engine", o->engine,
                  "native (oneDNN primitives; train's default) | torch (LibTorch's operators, the reference)")
      ->check(CLI::IsMember({"torch", "native"}))
      ->capture_default_str();
  cmd->add_option("--trace", o->trace, "also write a Chrome trace of 200 profiled steps to this file");
  return {cmd, [o] { return Run(*o); }};
}

}  // namespace sratrl::cli
