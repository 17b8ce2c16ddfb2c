// `sratrl train`: SAC-Lag (or plain discrete SAC) on a scenario, with per-epoch CSV, checkpoints and --resume.
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>

#include "commands.h"
#include "sratrl/core/runtime.h"
#include "sratrl/rl/trainer.h"

namespace sratrl::cli {
namespace {

struct TrainOptions {
  EnvOptions env;
  rl::TrainConfig train;
  std::string out;
  bool resume = false;
  std::int64_t hidden = 256;
};

int Run(TrainOptions o) {
  TuneAllocator();
  o.train.sac.hidden = {o.hidden, o.hidden};
  const env::EnvConfig env_config = o.env.Resolve();
  rl::Trainer trainer(env_config, o.train, o.out);
  const bool tty = isatty(fileno(stdout)) != 0;
  const std::int64_t epochs = (o.train.total_steps + o.train.epoch_steps - 1) / o.train.epoch_steps;
  fmt::print("# {} on {} (density {}), seed {}, {} steps, run dir {}\n", o.train.algo, env_config.scenario,
             env_config.density, o.train.seed, o.train.total_steps, o.out);
  trainer.Run(o.resume, [&](const rl::EpochRow& r, double wall) {
    const std::string line = fmt::format(
        "epoch {}/{} steps {} return {:.3f} cost {:.3f} crash {:.2f} v {:.2f} | eval return {:.3f} cost {:.3f} "
        "crash {:.2f} | beta {:.3f} alpha {:.4f} | train crashes {} ({:.1f} s)",
        r.epoch, epochs, r.env_steps, r.avg_return, r.avg_cost, r.crash_ratio, r.avg_velocity, r.eval_return,
        r.eval_cost, r.eval_crash_ratio, r.multiplier, r.temperature, r.train_crashes_total, wall);
    if (tty) {
      const int width = 30, done = static_cast<int>(width * r.epoch / std::max<std::int64_t>(epochs, 1));
      fmt::print("\r[{}{}] {}\n", std::string(static_cast<std::size_t>(done), '#'),
                 std::string(static_cast<std::size_t>(width - done), '.'), line);
    } else {
      fmt::print("{}\n", line);
    }
    std::fflush(stdout);
  });
  fmt::print("# done: {}/metrics.csv\n", o.out);
  return 0;
}

}  // namespace

Command AddTrain(CLI::App& app) {
  auto o = std::make_shared<TrainOptions>();
  CLI::App* cmd = app.add_subcommand("train", "train SAC-Lag (or SAC) and write a run directory");
  o->env.Register(cmd, "lanechange");
  rl::TrainConfig& t = o->train;
  cmd->add_option("--algo", t.algo, "sac-lag | sac")->check(CLI::IsMember({"sac-lag", "sac"}))->capture_default_str();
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
  cmd->add_option("--hidden", o->hidden, "hidden width of every network (two layers)")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--cost-limit", t.sac.cost_limit, "d: allowed expected episode cost")->capture_default_str();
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
