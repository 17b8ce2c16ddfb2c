#include "sratrl/experiments/plan.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <nlohmann/json.hpp>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/core/methods.h"
#include "sratrl/experiments/run_csv.h"

namespace sratrl::experiments {
namespace {

constexpr const char* kDensities[] = {"low", "medium", "high"};
constexpr const char* kScriptedPolicies[] = {"idle", "random", "keep-right", "expert", "expert-cautious"};

struct Variant {
  std::string name, algo;
  std::vector<std::string> extra;
  bool teacher = false;
};

std::vector<Variant> MainVariants(const Budget& b) {
  std::vector<Variant> v;
  for (const std::string& m : b.methods) {
    const MethodInfo* info = FindMethod(m);
    if (info == nullptr || !info->compared) {
      throw InputError(fmt::format("unknown method '{}' ({})", m, fmt::join(ComparedMethodNames(), ", ")));
    }
    v.push_back({m, m, {}, info->needs_teacher});
  }
  return v;
}

std::vector<Variant> AblationRuns() {
  std::vector<Variant> v;
  for (const AblationVariant& a : AblationVariants()) v.push_back({a.name, "sratrl", a.flags, true});
  return v;
}

std::string SeedList(const std::vector<std::uint64_t>& seeds) {
  std::string s;
  for (const std::uint64_t x : seeds) s += (s.empty() ? "" : ",") + std::to_string(x);
  return s;
}

// The run's last env_steps cell; -1 for a run without one (not started, or a metrics.csv that does not parse:
// the job runs again with --resume, which rewrites it from the checkpoint).
std::int64_t LastEnvSteps(const std::string& metrics_path) {
  std::error_code ec;
  if (!std::filesystem::exists(metrics_path, ec)) return -1;
  try {
    const std::optional<double> steps = LastValue(ReadCsvColumns(metrics_path), "env_steps");
    return steps ? static_cast<std::int64_t>(*steps) : -1;
  } catch (const InputError&) {
    return -1;
  }
}

}  // namespace

const std::vector<AblationVariant>& AblationVariants() {
  using S = std::vector<std::string>;  // spelled out: two string literals in braces would pick the iterator-pair constructor
  static const std::vector<AblationVariant> variants = {
      {"sratrl-no-ci", "w/o CI", S{"--no-ci"}},
      {"sratrl-no-ci-rs", "w/o CI and RS", S{std::string("--no-ci"), "--no-rs"}},
      {"sratrl-no-ci-rs-cw", "w/o CI, RS and CW", S{std::string("--no-ci"), "--no-rs", "--no-cw"}},
      {"sratrl-no-rs", "w/o RS", S{"--no-rs"}},
      {"sratrl-no-cw", "w/o CW", S{"--no-cw"}},
      {"sratrl-rstar-0.1", "r* = 0.1", S{std::string("--r-star"), "0.1"}},
      {"sratrl-rstar-0.01", "r* = 0.01", S{std::string("--r-star"), "0.01"}},
      {"sratrl-rstar-0.001", "r* = 0.001", S{std::string("--r-star"), "0.001"}},
  };
  return variants;
}

Budget BudgetByName(const std::string& name) {
  Budget b;
  b.name = name;
  if (name == "smoke") {
    b.teacher_steps = 2000;
    b.student_steps = 2000;
    b.epoch_steps = 500;
    b.update_after = 500;
    b.epoch_eval_episodes = 2;
    b.main_seeds = {0};
    b.eval_episodes = 5;
    b.eval_seeds = {0};
    b.ablations = false;
    b.methods = std::vector<std::string>{"sratrl", "sac-lag"};
  } else if (name == "quick") {
    b.teacher_steps = 40000;
    b.student_steps = 30000;
    b.main_seeds = {0, 1};
    b.ablation_seeds = {0};
    b.eval_episodes = 20;
  } else if (name == "full") {
    b.teacher_steps = 500000;
    b.student_steps = 500000;
    b.main_seeds = {0, 1, 2, 3, 4};
    b.ablation_seeds = {0, 1, 2};
    b.eval_episodes = 100;
  } else {
    throw InputError("unknown budget '" + name + "' (smoke, quick or full)");
  }
  return b;
}

namespace {

/// A train job: `sratrl train` of one run (the source task's teacher at low density, the rest at medium).
Job TrainJob(const Budget& b, const std::string& run, const std::string& algo, const std::string& scenario,
             std::uint64_t seed, std::int64_t steps, const std::vector<std::string>& extra,
             std::vector<std::string> deps, int stage) {
  Job j;
  j.name = "train " + run;
  j.run = run;
  j.args = {"train",          "--algo",        algo,
            "--scenario",     scenario,        "--density",
            scenario == "source" ? "low" : "medium",
            "--seed",         std::to_string(seed),
            "--steps",        std::to_string(steps),
            "--epoch-steps",  std::to_string(b.epoch_steps),
            "--update-after", std::to_string(b.update_after),
            "--eval-episodes", std::to_string(steps <= 1 ? 0 : b.epoch_eval_episodes),
            "--out",          "runs/" + run};
  j.args.insert(j.args.end(), extra.begin(), extra.end());
  const bool off_policy = MethodNamed(algo).trainer == TrainerKind::kOffPolicy;
  if (b.precision != "fp32" && off_policy) j.args.insert(j.args.end(), {"--precision", b.precision});
  if (b.engine != kDefaultEngine && off_policy) j.args.insert(j.args.end(), {"--engine", b.engine});
  if (b.updates_per_phase > 0 && off_policy && steps > 1) {
    j.args.insert(j.args.end(), {"--updates-per-phase", std::to_string(b.updates_per_phase)});
  }
  j.deps = std::move(deps);
  j.stage = stage;
  j.weight = static_cast<double>(std::max<std::int64_t>(steps, 100));
  j.is_train = true;
  j.steps = steps;
  return j;
}

constexpr const char* kTeacherRun = "teacher_s0";

/// The teacher, the initial students and every variant's seeds; returns the comparison's runs of the latch method
/// (Theorem 1 is measured on them).
std::set<std::string> AddTrainJobs(const Budget& b, std::vector<Job>& jobs) {
  const std::vector<std::string> teachers = TeacherMethodNames();
  if (std::find(teachers.begin(), teachers.end(), b.teacher_algo) == teachers.end()) {
    throw InputError(fmt::format("unknown teacher algorithm '{}' ({})", b.teacher_algo, fmt::join(teachers, " or ")));
  }
  const std::string teacher = kTeacherRun;
  Budget teacher_budget = b;
  teacher_budget.engine = b.TeacherEngine();
  jobs.push_back(TrainJob(teacher_budget, teacher, b.teacher_algo, "source", 0, b.teacher_steps, {}, {}, 0));
  // The initial student: the untrained weights every SAC-family student of that seed starts from (Table VI).
  for (const std::uint64_t s : b.main_seeds) {
    jobs.push_back(TrainJob(b, fmt::format("student-init_s{}", s), std::string(Info(Method::kSacLag).name),
                            b.scenario, s, 1, {}, {}, 0));
  }
  std::set<std::string> bounded;
  auto add_variants = [&](const std::vector<Variant>& variants, const std::vector<std::uint64_t>& seeds,
                          bool comparison) {
    for (const Variant& v : variants) {
      for (const std::uint64_t s : seeds) {
        std::vector<std::string> extra = v.extra;
        extra.insert(extra.begin(), {"--record-every", std::to_string(b.record_every_epochs)});
        std::vector<std::string> deps;
        if (v.teacher) {
          extra.insert(extra.begin(), {"--teacher", "runs/" + teacher});
          deps.push_back("train " + teacher);
        }
        const std::string run = fmt::format("{}_s{}", v.name, s);
        if (comparison && MethodNamed(v.algo).guidance == Guidance::kLatch) bounded.insert(run);
        jobs.push_back(TrainJob(b, run, v.algo, b.scenario, s, b.student_steps, extra, deps, 1));
      }
    }
  };
  add_variants(MainVariants(b), b.main_seeds, true);
  if (b.ablations) add_variants(AblationRuns(), b.ablation_seeds.empty() ? b.main_seeds : b.ablation_seeds, false);
  return bounded;
}

/// The scripted drivers on the same evaluation episodes: the task's difficulty card (docs/scenarios.md).
void AddScriptedJobs(const Budget& b, std::vector<Job>& jobs) {
  for (const char* policy : kScriptedPolicies) {
    for (const char* d : kDensities) {
      Job e;
      e.run = fmt::format("scripted-{}", policy);
      e.name = fmt::format("eval {} {}", e.run, d);
      const std::string base = fmt::format("runs/{}/eval_{}_{}", e.run, b.scenario, d);
      e.args = {"eval",       "--policy", policy, "--scenario", b.scenario, "--density", d, "--episodes",
                std::to_string(b.eval_episodes), "--seeds", SeedList(b.eval_seeds), "--out", base, "--record", "1"};
      e.stage = 0;
      e.weight = static_cast<double>(b.eval_episodes * static_cast<int>(b.eval_seeds.size())) *
                 (std::string(policy).rfind("expert", 0) == 0 ? 0.5 : 0.05);
      e.output = base + ".json";
      jobs.push_back(std::move(e));
    }
  }
}

/// Every final policy (the train jobs among `trains`) on every density, with the same evaluation episodes for all.
void AddEvalJobs(const Budget& b, const std::vector<Job>& trains, std::vector<Job>& jobs) {
  for (const Job& t : trains) {
    if (!t.is_train) continue;
    for (const char* d : kDensities) {
      Job e;
      e.name = fmt::format("eval {} {}", t.run, d);
      e.run = t.run;
      // --record 1: the first evaluation episode, the same for every policy, for the report's snapshots.
      e.args = {"eval",     "--run",   "runs/" + t.run,          "--scenario", b.scenario, "--density", d,
                "--episodes", std::to_string(b.eval_episodes), "--seeds", SeedList(b.eval_seeds), "--record", "1"};
      e.deps = {t.name};
      e.stage = 2;
      e.weight = static_cast<double>(b.eval_episodes * static_cast<int>(b.eval_seeds.size())) * 0.5;
      e.output = fmt::format("runs/{}/eval_{}_{}.json", t.run, b.scenario, d);
      jobs.push_back(std::move(e));
    }
  }
}

/// Theorem 1 for every run in `bounded`.
void AddBoundJobs(const Budget& b, const std::vector<Job>& trains, const std::set<std::string>& bounded,
                  std::vector<Job>& jobs) {
  for (const Job& t : trains) {
    if (!t.is_train || !bounded.contains(t.run)) continue;
    Job e;
    e.name = fmt::format("bound {}", t.run);
    e.run = t.run;
    e.args = {"bound", "--run", "runs/" + t.run, "--episodes", std::to_string(b.eval_episodes)};
    e.deps = {t.name, std::string("train ") + kTeacherRun};
    e.stage = 2;
    e.weight = static_cast<double>(b.eval_episodes) * 1.5;
    e.output = fmt::format("runs/{}/bound.json", t.run);
    jobs.push_back(std::move(e));
  }
}

/// Table III: the compared methods' final policies (greedy: one pass over the windows), the expert and random on
/// the recorded windows.
void AddNgsimJobs(const Budget& b, const std::vector<Job>& trains, std::vector<Job>& jobs) {
  for (const char* policy : {"expert", "random"}) {
    Job e;
    e.run = fmt::format("scripted-{}", policy);
    e.name = fmt::format("eval {} ngsim", e.run);
    const std::string base = fmt::format("runs/{}/eval_ngsim", e.run);
    const std::string seeds = std::string(policy) == "random" ? SeedList(b.eval_seeds) : "0";
    e.args = {"eval", "--policy", policy, "--ngsim", b.ngsim, "--seeds", seeds, "--out", base};
    e.weight = std::string(policy) == "expert" ? 50 : 5;
    e.output = base + ".json";
    jobs.push_back(std::move(e));
  }
  for (const Job& t : trains) {
    if (!t.is_train || std::find(b.methods.begin(), b.methods.end(), RunVariant(t.run)) == b.methods.end()) continue;
    Job e;
    e.name = fmt::format("eval {} ngsim", t.run);
    e.run = t.run;
    e.args = {"eval", "--run", "runs/" + t.run, "--ngsim", b.ngsim, "--seeds", "0"};
    e.deps = {t.name};
    e.stage = 2;
    e.weight = 5;
    e.output = fmt::format("runs/{}/eval_ngsim.json", t.run);
    jobs.push_back(std::move(e));
  }
}

}  // namespace

std::vector<Job> Plan(const Budget& b) {
  if (b.main_seeds.empty()) throw InputError("the programme needs at least one training seed");
  std::vector<Job> jobs;
  const std::set<std::string> bounded = AddTrainJobs(b, jobs);
  AddScriptedJobs(b, jobs);
  const std::vector<Job> trains = jobs;  // a copy: the jobs below are appended to `jobs`
  AddEvalJobs(b, trains, jobs);
  AddBoundJobs(b, trains, bounded, jobs);
  if (!b.ngsim.empty()) AddNgsimJobs(b, trains, jobs);
  return jobs;
}

bool JobDone(const Job& job, const std::string& out_dir) {
  if (job.is_train) return LastEnvSteps(out_dir + "/runs/" + job.run + "/metrics.csv") >= job.steps;
  return std::filesystem::exists(out_dir + "/" + job.output);
}

double JobProgress(const Job& job, const std::string& out_dir) {
  if (!job.is_train) return JobDone(job, out_dir) ? 1.0 : 0.0;
  const std::int64_t steps = LastEnvSteps(out_dir + "/runs/" + job.run + "/metrics.csv");
  return std::clamp(static_cast<double>(steps) / static_cast<double>(std::max<std::int64_t>(job.steps, 1)), 0.0, 1.0);
}

std::vector<const Job*> LaunchOrder(const std::vector<Job>& jobs) {
  std::vector<const Job*> order;
  for (const Job& j : jobs) order.push_back(&j);
  std::stable_partition(order.begin(), order.end(), [](const Job* j) { return !j->is_train; });
  return order;
}

bool JobResumable(const Job& job, const std::string& out_dir) {
  return job.is_train && std::filesystem::exists(out_dir + "/runs/" + job.run + "/checkpoint.pt");
}

std::vector<std::string> JobCommand(const Job& job, const std::string& out_dir) {
  std::vector<std::string> args = job.args;
  if (JobResumable(job, out_dir)) args.emplace_back("--resume");
  return args;
}

namespace {

// "--key value" pairs and bare flags ("") of a command's arguments (the subcommand is the key "").
std::map<std::string, std::string> Options(const std::vector<std::string>& args) {
  std::map<std::string, std::string> m;
  for (std::size_t k = 0; k < args.size(); ++k) {
    if (!args[k].starts_with("--")) {
      m[""] += (m[""].empty() ? "" : " ") + args[k];
      continue;
    }
    const std::string& key = args[k];
    const bool has_value = k + 1 < args.size() && !args[k + 1].starts_with("--");
    m[key] = has_value ? args[k + 1] : "";
    if (has_value) ++k;
  }
  return m;
}

std::string Differences(const std::map<std::string, std::string>& recorded,
                        const std::map<std::string, std::string>& planned) {
  std::vector<std::string> d;
  const auto show = [](const std::map<std::string, std::string>& m, const std::string& key) {
    const auto it = m.find(key);
    return it == m.end() ? std::string("absent") : it->second.empty() ? std::string("given") : it->second;
  };
  std::set<std::string> keys;
  for (const auto& [k, v] : recorded) keys.insert(k);
  for (const auto& [k, v] : planned) keys.insert(k);
  for (const std::string& k : keys) {
    if (show(recorded, k) != show(planned, k)) {
      d.push_back(fmt::format("{} ({} -> {})", k.empty() ? "command" : k, show(recorded, k), show(planned, k)));
    }
  }
  return fmt::format("{}", fmt::join(d, ", "));
}

}  // namespace

std::vector<std::string> PlanDifferences(const std::vector<Job>& jobs, const std::string& out_dir) {
  std::vector<std::string> out;
  for (const Job& job : jobs) {
    const std::string file = out_dir + "/" + (job.is_train ? "runs/" + job.run + "/train.json" : job.output);
    if (!std::filesystem::exists(file) || std::filesystem::is_directory(file)) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(ReadFile(file));
    } catch (const nlohmann::json::exception&) {
      out.push_back(fmt::format("{}: {} is not valid JSON", job.name, file));
      continue;
    }
    if (!j.is_object()) continue;
    const std::map<std::string, std::string> given = Options(job.args);
    std::map<std::string, std::string> recorded, planned;
    if (job.is_train) {
      planned = given;
      if (j.contains("command") && j["command"].is_array() && !j["command"].empty()) {
        recorded = Options(j["command"].get<std::vector<std::string>>());
      } else {  // a run from before train.json recorded its command: its step count and cadence can be compared
        recorded = planned;
        if (j.contains("total_steps")) recorded["--steps"] = j["total_steps"].dump();
        if (j.contains("updates_per_phase")) {  // the cadence: 100 unless --updates-per-phase says otherwise
          const std::string upp = planned.count("--updates-per-phase") != 0 ? planned.at("--updates-per-phase") : "100";
          recorded["--updates-per-phase"] = j["updates_per_phase"].dump();
          planned["--updates-per-phase"] = upp;
        }
      }
      if (j.contains("plan_changes")) recorded["--steps"] = j.value("total_steps", nlohmann::json()).dump();
      // The engine as the run recorded it and as the plan would run it, not as the commands spell it: the default
      // changed (torch -> native), so the same command line meant another engine before.
      const auto algo = planned.find("--algo");
      if (algo != planned.end() && MethodNamed(algo->second).trainer == TrainerKind::kOffPolicy) {
        recorded["--engine"] = RecordedEngine(j);
        planned["--engine"] = given.count("--engine") != 0 ? given.at("--engine") : std::string(kDefaultEngine);
      }
    } else {
      // What an output file records of its command: episodes and seeds.
      for (const char* key : {"episodes_per_seed", "episodes"}) {
        if (j.contains(key) && given.count("--episodes") != 0) {
          recorded["--episodes"] = j[key].dump();
          planned["--episodes"] = given.at("--episodes");
          break;
        }
      }
      if (j.contains("seeds") && j["seeds"].is_array() && given.count("--seeds") != 0) {
        std::vector<std::string> seeds;
        for (const auto& v : j["seeds"]) seeds.push_back(v.dump());
        recorded["--seeds"] = fmt::format("{}", fmt::join(seeds, ","));
        planned["--seeds"] = given.at("--seeds");
      }
    }
    const std::string d = Differences(recorded, planned);
    if (!d.empty()) out.push_back(fmt::format("{} ({}): {}", job.name, file, d));
  }
  return out;
}

std::string RunVariant(const std::string& run) {
  const std::size_t p = run.rfind("_s");
  return p == std::string::npos ? run : run.substr(0, p);
}

void EmitSlurm(const std::vector<Job>& jobs, const std::string& slurm_dir, const std::string& out_dir,
               const std::string& sratrl_binary, const std::vector<std::string>& reproduce_args) {
  std::filesystem::create_directories(slurm_dir);
  const std::string out_abs = std::filesystem::absolute(out_dir).string();
  std::string args;
  for (const std::string& a : reproduce_args) args += " '" + a + "'";
  std::string submit = "#!/usr/bin/env bash\n# Submits the programme: one array job per stage, each after the previous one, then the report.\n"
                       "set -euo pipefail\ncd \"$(dirname \"$0\")\"\nprev=\"\"\n";
  std::string listing;
  for (int stage = 0; stage <= 2; ++stage) {
    int n = 0;
    for (const Job& j : jobs) {
      if (j.stage != stage) continue;
      listing += fmt::format("stage {} task {}: {}\n", stage, n, j.name);
      ++n;
    }
    if (n == 0) continue;
    const std::string script = fmt::format(
        "#!/usr/bin/env bash\n"
        "#SBATCH --job-name=sratrl-stage{0}\n"
        "#SBATCH --array=0-{1}\n"
        "#SBATCH --cpus-per-task=1\n"
        "#SBATCH --mem=4G\n"
        "#SBATCH --time=24:00:00\n"
        "#SBATCH --output={2}/slurm/stage{0}_%a.log\n"
        "# Task I runs job I of stage {0} (see jobs.txt); finished jobs are skipped, partial ones resumed.\n"
        "exec '{3}' reproduce{4} --out '{2}' --stage {0} --job-index \"$SLURM_ARRAY_TASK_ID\"\n",
        stage, n - 1, out_abs, sratrl_binary, args);
    WriteFileAtomic(fmt::format("{}/stage{}.sbatch", slurm_dir, stage), script);
    submit += fmt::format(
        "id=$(sbatch --parsable ${{prev:+--dependency=afterok:$prev}} stage{}.sbatch)\necho \"stage {}: $id\"\n"
        "prev=$id\n",
        stage, stage);
  }
  WriteFileAtomic(slurm_dir + "/report.sbatch",
                  fmt::format("#!/usr/bin/env bash\n#SBATCH --job-name=sratrl-report\n#SBATCH --cpus-per-task=1\n"
                              "#SBATCH --time=01:00:00\n#SBATCH --output={0}/slurm/report.log\n"
                              "exec '{1}' report '{0}'\n",
                              out_abs, sratrl_binary));
  submit += "sbatch --parsable --dependency=afterok:$prev report.sbatch\n";
  WriteFileAtomic(slurm_dir + "/submit.sh", submit);
  std::filesystem::permissions(slurm_dir + "/submit.sh", std::filesystem::perms::owner_exec,
                               std::filesystem::perm_options::add);
  WriteFileAtomic(slurm_dir + "/jobs.txt", listing);
  std::filesystem::create_directories(out_abs + "/slurm");
}

}  // namespace sratrl::experiments
