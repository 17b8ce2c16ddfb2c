// `sratrl train`: the SAC family (SAC-Lag, SAC, SRATRL, EGPO-D, Fine-tuning) on a scenario, with per-epoch CSV,
// checkpoints and --resume.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <sstream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/core/config_text.h"
#include "sratrl/core/methods.h"
#include "sratrl/core/runtime.h"
#include "sratrl/rl/ppo_lag.h"
#include "sratrl/rl/trainer.h"

namespace sratrl::cli {
namespace {

struct TrainOptions {
  EnvOptions env;
  rl::TrainConfig train;
  rl::PpoLagConfig ppo;
  std::string out;
  bool resume = false;
  std::int64_t hidden = 0;  // 0: the algorithm's default
  std::vector<std::int64_t> hidden_sizes;  // depth and widths; overrides `hidden`
  double gamma = 0.99, grad_clip = 40.0;  // shared by both families
  bool show_config = false;
  bool no_ci = false, no_rs = false, no_cw = false, no_rho_cost = false;  // SRATRL's switches, as given
  std::string train_config;
  std::string cost_estimate = "all";
  std::string critic_norm = "layer";
  std::string cost_horizon = "episode";
  std::string precision = "fp32";
  std::string engine{kDefaultEngine};  // the SAC family's; PPO-Lag runs on LibTorch
  std::string algo = "sac-lag";       // parsed into train.method
  std::string lagrange = "q_budget";  // parsed into train.sac.lagrange_mode
  std::string lagrangian = "naive";   // parsed into ppo.lagrangian
};

/// Applies a --train-config TOML file to every option the command line did not set (flags override the file), with
/// the options' own validators; unknown and non-configurable keys are InputErrors naming the key. (CLI11 2.1 reads
/// config files on the root app only, hence this.) An empty value leaves the option's default.
void ApplyTrainConfig(CLI::App* cmd, const std::string& path) {
  std::vector<CLI::ConfigItem> items;
  const std::string text = ReadFile(path);
  CheckConfigText(text, "--train-config " + path);
  try {
    std::istringstream in(text);
    items = CLI::ConfigTOML().from_config(in);
  } catch (const CLI::Error& e) {
    throw InputError(fmt::format("--train-config {}: {}", path, e.what()));
  }
  for (const auto& item : items) {
    if (item.name == "++" || item.name == "--") continue;  // section markers
    const std::string key = item.fullname();
    if (!item.parents.empty()) throw InputError(fmt::format("--train-config {}: unknown section in '{}'", path, key));
    CLI::Option* opt = cmd->get_option_no_throw("--" + item.name);
    if (opt == nullptr) throw InputError(fmt::format("--train-config {}: unknown key '{}'", path, key));
    if (!opt->get_configurable()) {
      throw InputError(fmt::format("--train-config {}: '{}' is given on the command line, not in the file", path, key));
    }
    if (opt->count() > 0) continue;  // the command line wins
    if (item.inputs.empty() || (item.inputs.size() == 1 && item.inputs[0].empty())) continue;
    // CLI11 reads `steps = "1000"` as 1000: a number written as a TOML string is refused, as the env config does.
    const std::string type = opt->get_type_name();
    if ((type.rfind("INT", 0) == 0 || type.rfind("UINT", 0) == 0 || type.rfind("FLOAT", 0) == 0) &&
        std::regex_search(text, std::regex("(^|\\n)[ \\t]*" + item.name + "[ \\t]*=[ \\t]*[\"']"))) {  // (names are [a-z0-9-])
      throw InputError(fmt::format("--train-config {}: '{}' is a string, not a number (write it without quotes)", path, key));
    }
    // A default value sets nothing (so a --show-config file of one method can start another).
    if (item.inputs.size() == 1 && (item.inputs[0] == opt->get_default_str() ||
                                    (opt->get_expected_min() == 0 && item.inputs[0] == "false"))) {
      continue;
    }
    try {
      for (const auto& v : item.inputs) {
        if (opt->get_expected_min() > 0) {
          opt->add_result(v);
          continue;
        }
        // A flag: `key = true` is the flag given (the switches are plain flags, so the file reads as the CLI).
        if (v != "true" && v != "false") throw InputError(fmt::format("--train-config {}: '{}' must be true or false", path, key));
        opt->add_result(v);
      }
      opt->run_callback();
    } catch (const CLI::Error& e) {
      throw InputError(fmt::format("--train-config {}: '{}': {}", path, key, e.what()));
    }
  }
}

// Which runs an option acts in, read from its description's "SCOPE: " prefix, so --help and this check cannot
// disagree. A scope is "SAC family" (the off-policy loop), "mode A" (its q_budget multiplier), or a comma-separated
// list of method names with an optional qualifier after a space: "--no-ci" (the switch given), "pid" or "naive" (the
// --lagrangian). Options without such a prefix act in every run.
bool ActsIn(const std::string& description, const TrainOptions& o) {
  const auto colon = description.find(": ");
  if (colon == std::string::npos) return true;
  const std::string scope = description.substr(0, colon);
  const MethodInfo& info = Info(o.train.method);
  const bool off_policy = info.trainer == TrainerKind::kOffPolicy;
  if (scope == "SAC family") return off_policy;
  if (scope == "mode A") return off_policy && info.uses_cost && o.train.sac.lagrange_mode == rl::LagrangeMode::kQBudget;
  const std::size_t space = scope.find(' ', scope.rfind(',') == std::string::npos ? 0 : scope.rfind(',') + 2);
  const std::string list = scope.substr(0, space), qualifier = space == std::string::npos ? "" : scope.substr(space + 1);
  std::vector<std::string> methods;
  for (std::size_t b = 0; b <= list.size();) {
    const std::size_t e = std::min(list.find(", ", b), list.size());
    methods.push_back(list.substr(b, e - b));
    b = e + 2;
  }
  if (!std::all_of(methods.begin(), methods.end(), [](const std::string& m) { return FindMethod(m) != nullptr; })) {
    return true;  // a description that merely contains ": "
  }
  const bool qualified = qualifier.empty() || (qualifier == "--no-ci" && o.no_ci) || qualifier == o.lagrangian;
  return qualified && std::find(methods.begin(), methods.end(), info.name) != methods.end();
}

/// An option given (on the command line or with a non-default value in --train-config) that does nothing in this
/// run is refused: a user who sets --r-star on a SAC-Lag run believes it acts.
void RefuseOptionsThatDoNothing(const CLI::App& cmd, const TrainOptions& o) {
  for (const CLI::Option* opt : cmd.get_options()) {
    if (opt->count() == 0 || ActsIn(opt->get_description(), o)) continue;
    const std::string& d = opt->get_description();
    const bool on_policy = Info(o.train.method).trainer == TrainerKind::kOnPolicy;
    throw InputError(fmt::format("{} does nothing with --algo {}{} (it is a '{}' option)", opt->get_name(), o.algo,
                                 on_policy ? fmt::format(" --lagrangian {}", o.lagrangian) : "",
                                 d.substr(0, d.find(": "))));
  }
  const MethodInfo& info = Info(o.train.method);
  if (info.trainer == TrainerKind::kOffPolicy && info.uses_cost && o.gamma >= 1 && o.cost_horizon == "bootstrap") {
    throw InputError("--gamma 1 with --cost-horizon bootstrap: the cost budget (d/T)/(1 - gamma) is infinite; use "
                     "--cost-horizon episode or a gamma below 1");
  }
}

int Run(TrainOptions o, const CLI::App& cmd) {
  if (o.show_config) {
    // Every option with its resolved value (defaults included), as a TOML file --train-config reads back.
    fmt::print("# sratrl train: resolved options (use as --train-config FILE; flags given with it override it)\n{}",
               cmd.config_to_str(true, true));
    return 0;
  }
  if (o.out.empty()) throw InputError("--out is required");
  namespace fs = std::filesystem;
  if (fs::exists(o.out) && !fs::is_directory(o.out)) {
    throw InputError(fmt::format("--out '{}' exists and is not a folder", o.out));
  }
  if (!o.resume && (fs::exists(o.out + "/metrics.csv") || fs::exists(o.out + "/checkpoint.pt"))) {
    // Training over a run would silently replace it and leave its evaluations behind for `report`.
    throw InputError(fmt::format("'{}' already holds a run: --resume continues it, or choose another --out", o.out));
  }
  o.train.method = MethodNamed(o.algo).id;
  o.train.sac.lagrange_mode = rl::ParseLagrangeMode(o.lagrange);
  o.ppo.lagrangian = rl::ParsePpoLagrangian(o.lagrangian);
  RefuseOptionsThatDoNothing(cmd, o);
  const bool on_policy = Info(o.train.method).trainer == TrainerKind::kOnPolicy;
  for (const std::string& a : CommandLine()) {
    if (a != "--resume") o.train.command.push_back(a);
  }
  o.train.sratrl.ci = !o.no_ci;
  o.train.sratrl.rs = !o.no_rs;
  o.train.sratrl.cw = !o.no_cw;
  o.train.sac.rho_on_cost_critic = !o.no_rho_cost;
  TuneAllocator();
  if (o.hidden > 0) o.train.sac.hidden = o.ppo.hidden = {o.hidden, o.hidden};
  if (o.hidden_sizes.size() > 16) {
    throw InputError(fmt::format("--hidden-sizes: {} layers (at most 16)", o.hidden_sizes.size()));
  }
  if (!o.hidden_sizes.empty()) o.train.sac.hidden = o.ppo.hidden = o.hidden_sizes;
  o.train.sac.gamma = o.ppo.gamma = o.gamma;
  o.train.sac.grad_clip = o.ppo.grad_clip = o.grad_clip;
  o.train.sac.student_rows_estimate = o.cost_estimate == "student";
  o.train.sac.critic_layer_norm = o.critic_norm == "layer";
  o.train.sac.episodic_cost = o.cost_horizon == "episode";
  // fp32 by default (bf16's outcome over 3 seeds x 1e5 steps differed in one of 24 cells: docs/learning.md, "bf16").
  // A resumed run keeps the precision it was started with (runs from before the option have none: fp32).
  // So does the engine (runs from before it: torch): the engines' results agree to rounding, not bit for bit.
  const bool precision_given = cmd.get_option("--precision")->count() > 0;
  const bool engine_given = cmd.get_option("--engine")->count() > 0;
  if ((!precision_given || !engine_given) && o.resume && std::filesystem::exists(o.out + "/train.json")) {
    try {
      const nlohmann::json stored = nlohmann::json::parse(ReadFile(o.out + "/train.json"));
      if (!precision_given) o.precision = stored.value("precision", "fp32");
      if (!engine_given) o.engine = RecordedEngine(stored);
    } catch (const nlohmann::json::exception&) {
      // left to the resume check, which names the file
    }
  }
  o.train.sac.precision = rl::ParsePrecision(o.precision);
  o.train.sac.engine = rl::ParseEngine(o.engine);
  if (o.train.sac.engine == rl::Engine::kNative && o.train.sac.parallel_critics) {
    throw InputError(
        std::string("--parallel-critics: the torch engine's option (the native engine updates the critics in turn)") +
        (engine_given ? "" : "; add --engine torch"));
  }
  if (on_policy) {
    if (precision_given && o.train.sac.precision == rl::Precision::kBf16) {
      throw InputError("--precision bf16: the SAC family only (ppo-lag trains in fp32)");
    }
    o.train.sac.precision = rl::Precision::kFp32;
  }
  if (o.train.sac.precision == rl::Precision::kBf16 && !rl::CpuHasBf16()) {
    // Emulated bf16 products would be slower than fp32: run (and record) fp32.
    if (precision_given) {
      fmt::print(stderr, "warning: this CPU has no bf16 matrix instructions (AVX512-BF16/AMX); training in fp32\n");
    }
    o.train.sac.precision = rl::Precision::kFp32;
  }
  const env::EnvConfig env_config = o.env.Resolve();
  o.ppo.cost_limit = o.train.sac.cost_limit;
  o.ppo.lambda_gae_cost = o.ppo.lambda_gae_reward;
  // Both loops validate their configuration (and the teacher) before anything is written.
  const std::unique_ptr<rl::Trainer> trainer = rl::MakeTrainer(env_config, o.train, o.ppo, o.out);
  const bool tty = isatty(fileno(stdout)) != 0;
  const std::int64_t epochs = (o.train.total_steps + o.train.epoch_steps - 1) / o.train.epoch_steps;
  fmt::print("# {} on {} (density {}), seed {}, {} steps, run dir {}\n", o.algo, env_config.scenario,
             env_config.density, o.train.seed, o.train.total_steps, o.out);
  std::fflush(stdout);  // a log read while (or after) the first epoch runs shows which run it is
  double wall_sum = 0;  // this process's epochs, for the ETA
  std::int64_t epochs_here = 0;
  const auto progress = [&](const rl::EpochRow& r, double wall) {
    if (epochs_here == 0 && o.resume && r.epoch > 1) fmt::print("# resumed from the checkpoint: continuing at epoch {} of {}\n", r.epoch, epochs);
    wall_sum += wall;
    ++epochs_here;
    const double eta = wall_sum / static_cast<double>(epochs_here) * (static_cast<double>(epochs) - static_cast<double>(r.epoch));
    const std::string line = fmt::format(
        "epoch {}/{} steps {} return {:.3f} cost {:.3f} crash {:.2f} v {:.2f} | eval return {:.3f} cost {:.3f} "
        "crash {:.2f} | beta {:.3f} alpha {:.4f} | teacher {:.3f} tau {:.3f} | train crashes {} ({:.1f} s)",
        r.epoch, epochs, r.env_steps, r.avg_return, r.avg_cost, r.crash_ratio, r.avg_velocity, r.eval_return,
        r.eval_cost, r.eval_crash_ratio, r.multiplier, r.temperature, r.intervention_rate, r.threshold,
        r.train_crashes_total, wall);
    if (tty) {
      const int width = 30, done = static_cast<int>(width * r.epoch / static_cast<double>(std::max<std::int64_t>(epochs, 1)));
      fmt::print("[{}{}] ETA {:.0f} min | {}\n", std::string(static_cast<std::size_t>(done), '#'),
                 std::string(static_cast<std::size_t>(width - done), '.'), eta / 60, line);
    } else {
      fmt::print("{} | ETA {:.1f} min\n", line, eta / 60);
    }
    std::fflush(stdout);
  };
  trainer->Run(o.resume, progress);
  fmt::print("# done: {}/metrics.csv\n", o.out);
  return 0;
}

}  // namespace

Command AddTrain(CLI::App& app) {
  auto o = std::make_shared<TrainOptions>();
  CLI::App* cmd = app.add_subcommand("train", "train SAC-Lag, SAC, SRATRL, EGPO-D, Fine-tuning or PPO-Lag and write a run directory");
  o->env.Register(cmd, "lanechange");
  rl::TrainConfig& t = o->train;
  std::string methods;
  for (const MethodInfo& m : Methods()) methods += fmt::format("{}{} ({})", methods.empty() ? "" : " | ", m.name, m.summary);
  cmd->add_option("--algo", o->algo, methods)->check(CLI::IsMember(MethodNames()))->capture_default_str();
  cmd->add_option("--teacher", t.teacher, "sratrl, egpo, ft: run directory of the teacher");
  // SRATRL's components (the paper's ablations are these switches).
  cmd->add_flag("--no-ci", o->no_ci, "sratrl: fixed intervention threshold --tau-fixed instead of the adaptive one");
  cmd->add_flag("--no-rs", o->no_rs, "sratrl: no teacher-guided value shaping");
  cmd->add_flag("--no-cw", o->no_cw, "sratrl: no compatibility weights");
  cmd->add_option("--r-star", t.sratrl.r_star, "sratrl: reference intervention rate r*")
      ->check(Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--kappa", t.sratrl.kappa, "sratrl: threshold step size")
      ->check(Range(0.0, 100.0))
      ->capture_default_str();
  cmd->add_option("--tau-fixed", t.sratrl.tau_fixed, "sratrl --no-ci: the fixed threshold")
      ->check(Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_flag("--teacher-greedy", t.sratrl.teacher_greedy, "sratrl: the teacher acts greedily (default: sampled)");
  cmd->add_option("--egpo-epsilon", t.egpo.epsilon, "egpo: takeover when pi_T(a_S|s) < epsilon")
      ->check(Range(0.0, 0.2))
      ->capture_default_str();
  cmd->add_option("--egpo-cost-weight", t.egpo.native_cost_weight,
                  "egpo: w_c of the reward it learns from, r - w_c c (cost to reward)")
      ->check(Range(0.0, 100.0))
      ->capture_default_str();
  cmd->add_option("--alpha-cql", t.egpo.alpha_cql, "egpo: conservative critic weight")
      ->check(Range(0.0, 1000.0))
      ->capture_default_str();
  cmd->add_option("--takeover-limit", t.egpo.takeover_limit, "egpo: allowed takeover starts per episode")
      ->check(Range(0.0, 1000.0))
      ->capture_default_str();
  cmd->add_option("--lagrangian", o->lagrangian, "ppo-lag: naive (projected Adam) | pid (PID-Lagrangian)")
      ->check(CLI::IsMember({"naive", "pid"}))
      ->capture_default_str();
  cmd->add_flag("--egpo-delay", t.egpo.one_step_delay, "egpo: the authors' one-step takeover delay");
  cmd->add_option("--out", o->out, "run directory (required unless --show-config)")->configurable(false);
  cmd->add_option("--train-config", o->train_config,
                  "TOML file of these options (keys: the long flag names, e.g. lr-critic = 3e-4); flags override it")
      ->configurable(false);
  cmd->add_flag("--show-config", o->show_config, "print every option's resolved value as a --train-config file, then exit")
      ->configurable(false);
  cmd->add_flag("--resume", o->resume, "continue the run in --out from its last checkpoint")->configurable(false);
  cmd->add_option("--seed", t.seed, "seed")->check(SeedValue())->capture_default_str();
  cmd->add_option("--steps", t.total_steps, "total env steps")->check(Range(1, 1000000000))->capture_default_str();
  cmd->add_option("--epoch-steps", t.epoch_steps, "env steps per epoch")
      ->check(Range(1, 100000000))
      ->capture_default_str();
  cmd->add_option("--update-every", t.update_every, "env steps between update phases")
      ->check(Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--updates-per-phase", t.updates_per_phase, "gradient steps per phase")
      ->check(Range(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--update-after", t.update_after, "env steps before the first update")->capture_default_str();
  cmd->add_option("--batch", t.batch, "minibatch size")->check(Range(1, 65536))->capture_default_str();
  cmd->add_option("--buffer", t.buffer_capacity, "replay capacity")
      ->check(Range(1, 100000000))
      ->capture_default_str();
  cmd->add_option("--hidden", o->hidden, "hidden width of every network (two layers); 0: 256 for the SAC family, 64 for PPO")
      ->check(Range(0, 4096))
      ->capture_default_str();
  cmd->add_option("--hidden-sizes", o->hidden_sizes, "widths of the hidden layers of every network (depth = count), e.g. 256,256,256; overrides --hidden")
      ->delimiter(',')
      ->check(Range(1, 4096));
  // The learning core's hyper-parameters (rl/sac_lag.h, rl/ppo_lag.h; docs/learning.md gives the defaults' sources).
  cmd->add_option("--gamma", o->gamma, "discount factor (every method)")->check(Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--grad-clip", o->grad_clip, "global gradient-norm clip per network (every method)")
      ->check(Range(0.0, 1e9))
      ->capture_default_str();
  cmd->add_option("--lr-actor", t.sac.lr_actor, "SAC family: actor Adam step size")
      ->check(Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--lr-critic", t.sac.lr_critic, "SAC family: reward critics' Adam step size")
      ->check(Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--lr-cost-critic", t.sac.lr_cost_critic, "SAC family: cost critic's Adam step size")
      ->check(Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--lr-alpha", t.sac.lr_alpha, "SAC family: temperature's Adam step size")
      ->check(Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--adam-eps", t.sac.adam_eps, "SAC family: Adam epsilon")->check(Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--polyak", t.sac.polyak, "SAC family: target-network averaging rate per gradient step")
      ->check(Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--target-entropy-scale", t.sac.target_entropy_scale,
                  "SAC family: target entropy = scale * ln |A|")
      ->check(Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--init-log-alpha", t.sac.init_log_alpha, "SAC family: initial log temperature")
      ->check(Range(-20.0, 20.0))
      ->capture_default_str();
  cmd->add_option("--ppo-lr", o->ppo.lr, "ppo-lag: Adam step size of the actor and both value networks")
      ->check(Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--clip-ratio", o->ppo.clip_ratio, "ppo-lag: PPO clip")->check(Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--target-kl", o->ppo.target_kl, "ppo-lag: early stop of the update passes")
      ->check(Range(0.0, 10.0))
      ->capture_default_str();
  cmd->add_option("--entropy-coef", o->ppo.entropy_coef, "ppo-lag: entropy bonus")
      ->check(Range(0.0, 10.0))
      ->capture_default_str();
  cmd->add_option("--update-iters", o->ppo.update_iters, "ppo-lag: passes over each epoch's data")
      ->check(Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--minibatch", o->ppo.minibatch, "ppo-lag: minibatch size")
      ->check(Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--gae-lambda", o->ppo.lambda_gae_reward, "ppo-lag: GAE lambda of the reward (the cost's too)")
      ->check(Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--lambda-lr", o->ppo.lambda_lr, "ppo-lag naive: the multiplier's Adam step size")
      ->check(Range(0.0, 10.0))
      ->capture_default_str();
  cmd->add_option("--pid-kp", o->ppo.kp, "ppo-lag pid: proportional gain")->check(Range(0.0, 1e6))->capture_default_str();
  cmd->add_option("--pid-ki", o->ppo.ki, "ppo-lag pid: integral gain")->check(Range(0.0, 1e6))->capture_default_str();
  cmd->add_option("--pid-kd", o->ppo.kd, "ppo-lag pid: derivative gain")->check(Range(0.0, 1e6))->capture_default_str();
  cmd->add_option("--cost-limit", t.sac.cost_limit, "d: allowed expected episode cost (every method)")
      ->check(Range(0.0, 1e6))
      ->capture_default_str();
  cmd->add_option("--lr-beta", t.sac.lr_beta, "mode A: Adam step size of zeta; also the bound on one step of beta")
      ->check(Range(0.0, 10.0))
      ->capture_default_str();
  cmd->add_option("--beta-min", t.sac.beta_min, "mode A: floor of beta against the slack wind-up of zeta (0: none)")
      ->check(Range(0.0, 1e3))
      ->capture_default_str();
  cmd->add_option("--dual-adam-eps", t.sac.dual_adam_eps, "mode A: Adam epsilon of zeta")
      ->check(Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--cost-estimate", o->cost_estimate,
                  "mode A: rows J_c averages over: all | student (SRATRL's D^S rows only)")
      ->check(CLI::IsMember({"all", "student"}))
      ->capture_default_str();
  cmd->add_option("--window-epochs", t.sratrl.window_epochs, "sratrl: epochs averaged in the intervention rate r-hat")
      ->check(Range(1, 100000))
      ->capture_default_str();
  cmd->add_flag("--no-rho-cost", o->no_rho_cost,
                "sratrl: rho weights the reward critics only, not the cost critic");
  cmd->add_flag("--clip-targets", t.sac.clip_targets,
                "SAC family: clip critic targets to the range the true values can take (an option against divergence)");
  cmd->add_option("--critic-norm", o->critic_norm, "SAC family: none | layer (LayerNorm in the critics' hidden layers)")
      ->check(CLI::IsMember({"none", "layer"}))
      ->capture_default_str();
  cmd->add_option("--precision", o->precision,
                  "SAC family: fp32 | bf16 (the hidden-to-hidden matrix products in bfloat16, fp32 master weights; "
                  "fp32 with a warning on CPUs without bf16 instructions); --resume keeps the run's own")
      ->check(CLI::IsMember({"fp32", "bf16"}))
      ->capture_default_str();
  cmd->add_option("--engine", o->engine,
                  "SAC family: native (oneDNN primitives and fused loops; bit-reproducible with --torch-threads 1) "
                  "| torch (LibTorch's operators, the reference, on the same weights and optimiser state; the "
                  "engines agree to rounding); --resume keeps the run's own")
      ->check(CLI::IsMember({"torch", "native"}))
      ->capture_default_str();
  cmd->add_flag("--parallel-critics", t.sac.parallel_critics,
                "SAC family: update the reward and cost critics as two concurrent tasks (bit-identical results; "
                "faster with a free core)");
  cmd->add_option("--cost-horizon", o->cost_horizon,
                  "SAC family: episode (Q_c of the remaining episode, time as input, J_c at t = 0 against b = d) | "
                  "bootstrap (Q_c through the time limit, b = (d/T)/(1-gamma))")
      ->check(CLI::IsMember({"bootstrap", "episode"}))
      ->capture_default_str();
  cmd->add_option("--lagrange", o->lagrange, "q_budget (mode A) | episode (mode B)")
      ->check(CLI::IsMember({"q_budget", "episode"}))
      ->capture_default_str();
  cmd->add_option("--eval-episodes", t.eval_episodes, "greedy evaluation episodes per epoch")
      ->check(Range(0, 100000))
      ->capture_default_str();
  cmd->add_option("--record-every", t.record_every_epochs,
                  "record the first training episode of every K-th epoch to RUN/train_episodes/ (who drove each step; 0: off)")
      ->check(Range(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--torch-threads", t.torch_threads, "LibTorch threads")
      ->check(Range(1, 256))
      ->capture_default_str();
  return {cmd, [o, cmd] {
            if (!o->train_config.empty()) ApplyTrainConfig(cmd, o->train_config);
            return Run(*o, *cmd);
          }};
}

}  // namespace sratrl::cli
