// `sratrl train`: the SAC family (SAC-Lag, SAC, SRATRL, EGPO-D, Fine-tuning) on a scenario, with per-epoch CSV,
// checkpoints and --resume.
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>

#include "commands.h"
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
  std::string cost_estimate = "all";
  std::string critic_norm = "layer";
  std::string cost_horizon = "bootstrap";
};

int Run(TrainOptions o) {
  TuneAllocator();
  if (o.hidden > 0) o.train.sac.hidden = o.ppo.hidden = {o.hidden, o.hidden};
  o.train.sac.student_rows_estimate = o.cost_estimate == "student";
  o.train.sac.critic_layer_norm = o.critic_norm == "layer";
  o.train.sac.episodic_cost = o.cost_horizon == "episode";
  const env::EnvConfig env_config = o.env.Resolve();
  o.ppo.cost_limit = o.train.sac.cost_limit;
  const bool ppo = o.train.algo == "ppo-lag";
  // Both loops validate their configuration (and the teacher) before anything is written.
  std::unique_ptr<rl::Trainer> sac;
  std::unique_ptr<rl::PpoTrainer> on_policy;
  if (ppo) {
    on_policy = std::make_unique<rl::PpoTrainer>(env_config, o.train, o.ppo, o.out);
  } else {
    sac = std::make_unique<rl::Trainer>(env_config, o.train, o.out);
  }
  const bool tty = isatty(fileno(stdout)) != 0;
  const std::int64_t epochs = (o.train.total_steps + o.train.epoch_steps - 1) / o.train.epoch_steps;
  fmt::print("# {} on {} (density {}), seed {}, {} steps, run dir {}\n", o.train.algo, env_config.scenario,
             env_config.density, o.train.seed, o.train.total_steps, o.out);
  const auto progress = [&](const rl::EpochRow& r, double wall) {
    const std::string line = fmt::format(
        "epoch {}/{} steps {} return {:.3f} cost {:.3f} crash {:.2f} v {:.2f} | eval return {:.3f} cost {:.3f} "
        "crash {:.2f} | beta {:.3f} alpha {:.4f} | teacher {:.3f} tau {:.3f} | train crashes {} ({:.1f} s)",
        r.epoch, epochs, r.env_steps, r.avg_return, r.avg_cost, r.crash_ratio, r.avg_velocity, r.eval_return,
        r.eval_cost, r.eval_crash_ratio, r.multiplier, r.temperature, r.intervention_rate, r.threshold,
        r.train_crashes_total, wall);
    if (tty) {
      const int width = 30, done = static_cast<int>(width * r.epoch / static_cast<double>(std::max<std::int64_t>(epochs, 1)));
      fmt::print("\r[{}{}] {}\n", std::string(static_cast<std::size_t>(done), '#'),
                 std::string(static_cast<std::size_t>(width - done), '.'), line);
    } else {
      fmt::print("{}\n", line);
    }
    std::fflush(stdout);
  };
  if (ppo) {
    on_policy->Run(o.resume, progress);
  } else {
    sac->Run(o.resume, progress);
  }
  fmt::print("# done: {}/metrics.csv\n", o.out);
  return 0;
}

}  // namespace

Command AddTrain(CLI::App& app) {
  auto o = std::make_shared<TrainOptions>();
  CLI::App* cmd = app.add_subcommand("train", "train SAC-Lag, SAC, SRATRL, EGPO-D, Fine-tuning or PPO-Lag and write a run directory");
  o->env.Register(cmd, "lanechange");
  rl::TrainConfig& t = o->train;
  cmd->add_option("--algo", t.algo, "sac-lag | sac | sratrl | egpo | ft | ppo-lag")
      ->check(CLI::IsMember({"sac-lag", "sac", "sratrl", "egpo", "ft", "ppo-lag"}))
      ->capture_default_str();
  cmd->add_option("--teacher", t.teacher, "run directory of the teacher (sratrl, egpo, ft)");
  // SRATRL's components (the paper's ablations are these switches).
  cmd->add_flag("!--no-ci", t.sratrl.ci, "sratrl: fixed intervention threshold --tau-fixed instead of the adaptive one");
  cmd->add_flag("!--no-rs", t.sratrl.rs, "sratrl: no teacher-guided value shaping");
  cmd->add_flag("!--no-cw", t.sratrl.cw, "sratrl: no compatibility weights");
  cmd->add_option("--r-star", t.sratrl.r_star, "sratrl: reference intervention rate r*")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--kappa", t.sratrl.kappa, "sratrl: threshold step size")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  cmd->add_option("--tau-fixed", t.sratrl.tau_fixed, "sratrl --no-ci: the fixed threshold")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_flag("--teacher-greedy", t.sratrl.teacher_greedy, "sratrl: the teacher acts greedily (default: sampled)");
  cmd->add_option("--egpo-epsilon", t.egpo.epsilon, "egpo: takeover when pi_T(a_S|s) < epsilon")
      ->check(CLI::Range(0.0, 0.2))
      ->capture_default_str();
  cmd->add_option("--alpha-cql", t.egpo.alpha_cql, "egpo: conservative critic weight")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  cmd->add_option("--takeover-limit", t.egpo.takeover_limit, "egpo: allowed takeover starts per episode")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  cmd->add_option("--lagrangian", o->ppo.lagrangian, "ppo-lag: naive (projected Adam) | pid (PID-Lagrangian)")
      ->check(CLI::IsMember({"naive", "pid"}))
      ->capture_default_str();
  cmd->add_flag("--egpo-delay", t.egpo.one_step_delay, "egpo: the authors' one-step takeover delay");
  cmd->add_option("--out", o->out, "run directory")->required();
  cmd->add_flag("--resume", o->resume, "continue the run in --out from its last checkpoint");
  cmd->add_option("--seed", t.seed, "seed")->capture_default_str();
  cmd->add_option("--steps", t.total_steps, "total env steps")->check(CLI::Range(1, 1000000000))->capture_default_str();
  cmd->add_option("--epoch-steps", t.epoch_steps, "env steps per epoch")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  cmd->add_option("--update-every", t.update_every, "env steps between update phases")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--updates-per-phase", t.updates_per_phase, "gradient steps per phase")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--update-after", t.update_after, "env steps before the first update")->capture_default_str();
  cmd->add_option("--batch", t.batch, "minibatch size")->check(CLI::Range(1, 65536))->capture_default_str();
  cmd->add_option("--buffer", t.buffer_capacity, "replay capacity")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  cmd->add_option("--hidden", o->hidden, "hidden width of every network (two layers); 0: 256 for the SAC family, 64 for PPO")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
  cmd->add_option("--cost-limit", t.sac.cost_limit, "d: allowed expected episode cost (every method)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  cmd->add_option("--lr-beta", t.sac.lr_beta, "mode A: Adam step size of zeta; also the bound on one step of beta")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  cmd->add_option("--cost-estimate", o->cost_estimate,
                  "mode A: rows J_c averages over: all | student (SRATRL's D^S rows only)")
      ->check(CLI::IsMember({"all", "student"}))
      ->capture_default_str();
  cmd->add_option("--window-epochs", t.sratrl.window_epochs, "sratrl: epochs averaged in the intervention rate r-hat")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_flag("!--no-rho-cost", t.sac.rho_on_cost_critic,
                "sratrl: rho weights the reward critics only, not the cost critic");
  cmd->add_flag("--clip-targets", t.sac.clip_targets,
                "SAC family: clip critic targets to the range the true values can take (an option against divergence)");
  cmd->add_option("--critic-norm", o->critic_norm, "SAC family: none | layer (LayerNorm in the critics' hidden layers)")
      ->check(CLI::IsMember({"none", "layer"}))
      ->capture_default_str();
  cmd->add_option("--cost-horizon", o->cost_horizon,
                  "SAC family: bootstrap (Q_c through the time limit, b = (d/T)/(1-gamma)) | episode (Q_c of the "
                  "remaining episode, time as input, J_c at t = 0 against b = d)")
      ->check(CLI::IsMember({"bootstrap", "episode"}))
      ->capture_default_str();
  cmd->add_option("--lagrange", t.sac.lagrange_mode, "q_budget (mode A) | episode (mode B)")
      ->check(CLI::IsMember({"q_budget", "episode"}))
      ->capture_default_str();
  cmd->add_option("--eval-episodes", t.eval_episodes, "greedy evaluation episodes per epoch")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_option("--torch-threads", t.torch_threads, "LibTorch threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  return {cmd, [o] { return Run(*o); }};
}

}  // namespace sratrl::cli
