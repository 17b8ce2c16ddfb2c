// The experiment programme and its report: the plan's jobs and dependencies, completion and resume checks, Slurm
// emission, and tables that agree with the per-run files they aggregate (hand-made runs with known numbers), plus
// the same check on a real smoke reproduction when SRATRL_SMOKE_DIR names one (the CLI fixture sets it).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/experiments/plan.h"
#include "sratrl/experiments/report.h"
#include "sratrl/experiments/run_csv.h"

namespace sratrl::experiments {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("sratrl_experiments_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

TEST(PlanTest, TeacherFirstEveryGuidedMethodDependsOnItAndEveryRunIsEvaluatedOnThreeDensities) {
  const std::vector<Job> jobs = Plan(BudgetByName("quick"));
  std::set<std::string> names;
  for (const Job& j : jobs) EXPECT_TRUE(names.insert(j.name).second) << "duplicate job " << j.name;
  std::size_t trains = 0, evals = 0, scripted = 0, bounds = 0;
  for (const Job& j : jobs) {
    if (j.name.rfind("bound ", 0) == 0) {
      ++bounds;  // Theorem 1: the SRATRL run and its teacher
      EXPECT_EQ(RunVariant(j.run), "sratrl");
      EXPECT_EQ(j.deps, (std::vector<std::string>{"train " + j.run, "train teacher_s0"}));
    } else if (j.is_train) {
      ++trains;
      const bool guided = std::find(j.args.begin(), j.args.end(), "--teacher") != j.args.end();
      EXPECT_EQ(guided, !j.deps.empty()) << j.name;
      if (guided) {
        EXPECT_EQ(j.deps, std::vector<std::string>{"train teacher_s0"});
      }
    } else if (j.run.rfind("scripted-", 0) == 0) {
      ++scripted;  // the difficulty card: scripted drivers need no training
      EXPECT_TRUE(j.deps.empty()) << j.name;
      EXPECT_EQ(j.stage, 0) << j.name;
    } else {
      ++evals;
      ASSERT_EQ(j.deps.size(), 1u);
      EXPECT_TRUE(names.count(j.deps[0]) != 0) << j.name;
    }
    for (const std::string& d : j.deps) EXPECT_TRUE(names.count(d) != 0) << d;
  }
  // quick: teacher, 2 initial students, 5 methods x 2 seeds, 8 ablation / sensitivity variants x 1 seed.
  EXPECT_EQ(trains, 1u + 2u + 10u + 8u);
  EXPECT_EQ(evals, 3 * trains);
  EXPECT_EQ(scripted, 5u * 3u) << "idle, random, keep-right, expert, expert-cautious x low, medium, high";
  EXPECT_EQ(bounds, 2u) << "one per SRATRL seed";
  EXPECT_EQ(jobs.front().name, "train teacher_s0");
  // With recorded windows: Table III for each method run (not the ablations), the expert and random.
  Budget b = BudgetByName("quick");
  b.ngsim = "/data/windows";
  std::size_t ngsim = 0;
  for (const Job& j : Plan(b)) {
    if (j.name.size() < 6 || j.name.substr(j.name.size() - 6) != " ngsim") continue;
    ++ngsim;
    EXPECT_NE(std::find(j.args.begin(), j.args.end(), "/data/windows"), j.args.end()) << j.name;
    EXPECT_EQ(j.output, "runs/" + j.run + "/eval_ngsim.json");
  }
  EXPECT_EQ(ngsim, 10u + 2u);
}

// A SAC-family option of the programme (--precision, --engine) reaches every SAC-family training job, no PPO-Lag or
// evaluation job, and the default adds no flag (so the default programme's commands stay short).
void ExpectSacFamilyOption(const char* flag, const std::function<void(Budget&)>& set, const std::string& value) {
  const auto option_of = [&](const Job& j) {
    const auto at = std::find(j.args.begin(), j.args.end(), flag);
    return at == j.args.end() ? std::string("none") : *(at + 1);
  };
  Budget b = BudgetByName("full");
  for (const Job& j : Plan(b)) EXPECT_EQ(option_of(j), "none") << j.name;
  set(b);
  std::map<std::string, std::string> of;
  for (const Job& j : Plan(b)) {
    of[j.name] = option_of(j);
    const bool ppo = std::find(j.args.begin(), j.args.end(), "ppo-lag") != j.args.end();
    if (!j.is_train || ppo) {
      EXPECT_EQ(of[j.name], "none") << j.name;
    }
  }
  for (const char* name : {"train teacher_s0", "train student-init_s0", "train sratrl_s0", "train sac-lag_s0",
                           "train egpo_s0", "train ft_s0", "train sratrl-no-ci_s0"}) {
    EXPECT_EQ(of[name], value) << name;
  }
  EXPECT_EQ(of["train ppo-lag_s0"], "none");
}

TEST(PlanTest, TheLocalRunnerConsidersEvaluationsBeforeTrainingsEachInPlanOrder) {
  const std::vector<Job> jobs = Plan(BudgetByName("full"));
  const std::vector<const Job*> order = LaunchOrder(jobs);
  ASSERT_EQ(order.size(), jobs.size());
  std::size_t first_train = order.size();
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (order[k]->is_train && first_train == order.size()) first_train = k;
    if (k >= first_train) {
      EXPECT_TRUE(order[k]->is_train) << order[k]->name << " after a training";
    }
    if (k > 0 && order[k]->is_train == order[k - 1]->is_train) {
      EXPECT_LT(order[k - 1], order[k]) << "plan order kept within each kind: " << order[k]->name;
    }
  }
  EXPECT_GT(first_train, 0u);
  EXPECT_LT(first_train, order.size());
}

TEST(PlanTest, Bf16ReachesEverySacFamilyTrainingJobAndNeitherPpoNorTheDefault) {
  ExpectSacFamilyOption("--precision", [](Budget& b) { b.precision = "bf16"; }, "bf16");
}

TEST(PlanTest, LibTorchsEngineReachesEverySacFamilyTrainingJobAndNeitherPpoNorTheDefault) {
  ExpectSacFamilyOption("--engine", [](Budget& b) { b.engine = "torch"; }, "torch");
}

// Issue #29's learning check: students on one engine, the teacher they share trained on the other.
TEST(PlanTest, TheTeachersEngineReachesTheTeacherJobAlone) {
  Budget b = BudgetByName("full");
  b.teacher_engine = "torch";
  int teachers = 0;
  for (const Job& j : Plan(b)) {
    const auto at = std::find(j.args.begin(), j.args.end(), "--engine");
    const std::string engine = at == j.args.end() ? "none" : *(at + 1);
    teachers += j.name == "train teacher_s0";
    EXPECT_EQ(engine, j.name == "train teacher_s0" ? "torch" : "none") << j.name;
  }
  EXPECT_EQ(teachers, 1);
}

// Issue #28: the programme's default is the calibrated task with the paper's teacher (SAC); the previous task and
// teacher stay selectable, and the literal cadence reaches every SAC-family training job and nothing else.
// Issue #31: a folder of another plan's results was reused while report.md stated the new plan.
TEST(PlanTest, ResultsOfAnotherPlanAreNamedWithEachDifferingOption) {
  const std::string out = TempDir("plan_differences");
  const std::vector<Job> jobs = Plan(BudgetByName("quick"));
  EXPECT_TRUE(PlanDifferences(jobs, out).empty()) << "an empty folder holds no other plan";
  const auto job = [&](const std::string& name) {
    return *std::find_if(jobs.begin(), jobs.end(), [&](const Job& j) { return j.name == name; });
  };
  const Job train = job("train sratrl_s0");
  fs::create_directories(out + "/runs/sratrl_s0");
  nlohmann::json recorded = {{"command", train.args}, {"total_steps", train.steps}, {"engine", "native"}};
  WriteFileAtomic(out + "/runs/sratrl_s0/train.json", recorded.dump());
  EXPECT_TRUE(PlanDifferences(jobs, out).empty()) << "the same command";
  // The same command line from before the default engine changed (train.json without "engine": LibTorch's).
  recorded.erase("engine");
  WriteFileAtomic(out + "/runs/sratrl_s0/train.json", recorded.dump());
  std::vector<std::string> d = PlanDifferences(jobs, out);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].find("--engine (torch -> native)"), std::string::npos) << d[0];
  Budget torch_budget = BudgetByName("quick");
  torch_budget.engine = "torch";
  EXPECT_TRUE(PlanDifferences(Plan(torch_budget), out).empty()) << "the torch programme's own run";
  std::vector<std::string> other = train.args;
  *(std::find(other.begin(), other.end(), "--steps") + 1) = "999";
  other.push_back("--no-rs");
  WriteFileAtomic(out + "/runs/sratrl_s0/train.json", nlohmann::json{{"command", other}, {"engine", "native"}}.dump());
  d = PlanDifferences(jobs, out);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].find("train sratrl_s0"), std::string::npos) << d[0];
  EXPECT_NE(d[0].find(fmt::format("--steps (999 -> {})", train.steps)), std::string::npos) << d[0];
  EXPECT_NE(d[0].find("--no-rs (given -> absent)"), std::string::npos) << d[0];
  // A run from before train.json recorded its command: its step count and cadence.
  WriteFileAtomic(out + "/runs/sratrl_s0/train.json",
                  nlohmann::json{{"total_steps", 7}, {"updates_per_phase", 1}}.dump());
  d = PlanDifferences(jobs, out);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].find("--steps (7 -> "), std::string::npos) << d[0];
  EXPECT_NE(d[0].find("--updates-per-phase (1 -> 100)"), std::string::npos) << d[0];
  fs::remove(out + "/runs/sratrl_s0/train.json");
  // An evaluation of other episodes or seeds.
  const Job eval = job("eval sratrl_s0 high");
  WriteFileAtomic(out + "/" + eval.output, nlohmann::json{{"episodes_per_seed", 3}, {"seeds", {0, 5}}}.dump());
  d = PlanDifferences(jobs, out);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].find("--episodes (3 -> "), std::string::npos) << d[0];
  EXPECT_NE(d[0].find("--seeds (0,5 -> "), std::string::npos) << d[0];
}

TEST(PlanTest, TheTargetTaskTheTeacherAndTheCadenceReachEveryJobTheyConcern) {
  const auto value_of = [](const Job& j, const char* flag) {
    const auto at = std::find(j.args.begin(), j.args.end(), flag);
    return at == j.args.end() ? std::string("none") : *(at + 1);
  };
  Budget b = BudgetByName("quick");
  for (const Job& j : Plan(b)) {
    if (j.name == "train teacher_s0") {
      EXPECT_EQ(value_of(j, "--algo"), "sac");
      EXPECT_EQ(value_of(j, "--scenario"), "source");
    } else if (j.is_train || j.args[0] == "eval") {
      if (value_of(j, "--ngsim") == "none") {
        EXPECT_EQ(value_of(j, "--scenario"), "lanechange-cal") << j.name;
      }
    }
    if (j.args[0] == "eval" && value_of(j, "--ngsim") == "none") {
      EXPECT_NE(j.output.find("eval_lanechange-cal_"), std::string::npos) << j.name;
    }
    EXPECT_EQ(value_of(j, "--updates-per-phase"), "none") << j.name;
  }
  b.scenario = "lanechange";
  b.teacher_algo = "sac-lag";
  b.updates_per_phase = 1;
  for (const Job& j : Plan(b)) {
    if (j.name == "train teacher_s0") {
      EXPECT_EQ(value_of(j, "--algo"), "sac-lag");
    } else if (j.is_train) {
      EXPECT_EQ(value_of(j, "--scenario"), "lanechange") << j.name;
    }
    const bool sac_family = j.is_train && value_of(j, "--algo") != "ppo-lag" && j.steps > 1;
    EXPECT_EQ(value_of(j, "--updates-per-phase"), sac_family ? "1" : "none") << j.name;
  }
  b.teacher_algo = "ppo-lag";
  EXPECT_THROW((void)Plan(b), InputError);
}

TEST(PlanTest, BudgetsScaleAndBadNamesAreInputErrors) {
  EXPECT_EQ(BudgetByName("full").student_steps, 500000);
  EXPECT_LT(BudgetByName("smoke").student_steps, BudgetByName("quick").student_steps);
  EXPECT_THROW(BudgetByName("huge"), InputError);
  Budget b = BudgetByName("smoke");
  b.methods = {"sratrl", "dqn"};
  EXPECT_THROW(Plan(b), InputError);
}

TEST(PlanTest, TrainJobsAreDoneAtTheirStepCountShowTheirShareAndResumeFromACheckpoint) {
  const std::string out = TempDir("done");
  Job j;
  j.is_train = true;
  j.run = "x_s0";
  j.steps = 200;
  j.args = {"train", "--out", "runs/x_s0"};
  EXPECT_FALSE(JobDone(j, out));
  EXPECT_EQ(JobProgress(j, out), 0.0);
  EXPECT_EQ(JobCommand(j, out).back(), "runs/x_s0") << "nothing to resume";
  fs::create_directories(out + "/runs/x_s0");
  WriteFileAtomic(out + "/runs/x_s0/metrics.csv", "epoch,env_steps\n");
  EXPECT_EQ(JobProgress(j, out), 0.0) << "the header only";
  WriteFileAtomic(out + "/runs/x_s0/metrics.csv", "epoch,env_steps\n1,100\n");
  WriteFileAtomic(out + "/runs/x_s0/checkpoint.pt", "");
  EXPECT_FALSE(JobDone(j, out));
  EXPECT_EQ(JobProgress(j, out), 0.5) << "reproduce prints the running jobs' share";
  EXPECT_EQ(JobCommand(j, out).back(), "--resume");
  WriteFileAtomic(out + "/runs/x_s0/metrics.csv", "epoch,env_steps\n1,100\n2,200\n");
  EXPECT_TRUE(JobDone(j, out));
  EXPECT_EQ(JobProgress(j, out), 1.0);
  EXPECT_EQ(RunVariant("sratrl-no-ci-rs_s12"), "sratrl-no-ci-rs");
}

TEST(PlanTest, SlurmHasOneArrayTaskPerJobOfEachStage) {
  const std::vector<Job> jobs = Plan(BudgetByName("smoke"));
  const std::string dir = TempDir("slurm");
  EmitSlurm(jobs, dir + "/slurm", dir + "/out", "/usr/bin/sratrl", {"--budget", "smoke"});
  std::map<int, int> per_stage;
  for (const Job& j : jobs) ++per_stage[j.stage];
  for (const auto& [stage, n] : per_stage) {
    const std::string script = ReadFile(dir + "/slurm/stage" + std::to_string(stage) + ".sbatch");
    EXPECT_NE(script.find("#SBATCH --array=0-" + std::to_string(n - 1) + "\n"), std::string::npos) << script;
    EXPECT_NE(script.find("--stage " + std::to_string(stage) + " --job-index \"$SLURM_ARRAY_TASK_ID\""),
              std::string::npos);
  }
  const std::string submit = ReadFile(dir + "/slurm/submit.sh");
  EXPECT_NE(submit.find("--dependency=afterok"), std::string::npos);
  EXPECT_NE(submit.find("report.sbatch"), std::string::npos);
}

// --- the report ---------------------------------------------------------------------------------------------

void WriteRun(const std::string& dir, const std::string& name, const std::string& algo, int seed, double reward,
              double crashes_total) {
  const std::string run = dir + "/runs/" + name;
  fs::create_directories(run);
  WriteFileAtomic(run + "/train.json", nlohmann::json{{"algo", algo}, {"seed", seed}}.dump());
  WriteFileAtomic(run + "/metrics.csv",
                  "epoch,env_steps,avg_return,avg_cost,crash_ratio,train_crashes_total,train_cost_total\n"
                  "1,100,1,2,0.5,3,4\n2,200," +
                      std::to_string(reward) + ",1,0.25," + std::to_string(crashes_total) + ",9\n");
  for (const char* d : {"low", "medium", "high"}) {
    const nlohmann::json j = {{"average_reward", {{"mean", reward}}},
                              {"average_cost", {{"mean", reward / 10}}},
                              {"crash_ratio", {{"mean", 0.1}}},
                              {"average_velocity", {{"mean", 20.0}}}};
    WriteFileAtomic(run + "/eval_lanechange_" + std::string(d) + ".json", j.dump());
  }
}

std::map<std::string, std::array<double, 3>> ReadTableCsv(const std::string& path) {
  std::map<std::string, std::array<double, 3>> cells;  // "method metric density" -> mean, std, n
  std::istringstream in(ReadFile(path));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> v;
    std::istringstream cells_in(line);
    for (std::string c; std::getline(cells_in, c, ',');) v.push_back(c);
    cells[v.at(1) + " " + v.at(2) + " " + v.at(3)] = {std::stod(v.at(4)), std::stod(v.at(5)), std::stod(v.at(6))};
  }
  return cells;
}

TEST(ReportTest, TablesAreMeanAndStdOverSeedsOfTheRunFiles) {
  const std::string dir = TempDir("report");
  WriteRun(dir, "sratrl_s0", "sratrl", 0, 20.0, 5);
  WriteRun(dir, "sratrl_s1", "sratrl", 1, 24.0, 7);
  WriteRun(dir, "sac-lag_s0", "sac-lag", 0, 10.0, 30);
  const std::string report = WriteReport(dir, {});
  const auto t = ReadTableCsv(dir + "/tables/comparison.csv");
  EXPECT_DOUBLE_EQ(t.at("sratrl average_reward medium")[0], 22.0);
  EXPECT_DOUBLE_EQ(t.at("sratrl average_reward medium")[1], 2.0) << "population std over training seeds";
  EXPECT_EQ(t.at("sratrl average_reward medium")[2], 2);
  EXPECT_DOUBLE_EQ(t.at("sac-lag average_cost high")[0], 1.0);
  EXPECT_EQ(t.count("ppo-lag average_reward medium"), 0u) << "methods without runs are left out";
  const auto safety = ReadTableCsv(dir + "/tables/training_safety.csv");
  EXPECT_DOUBLE_EQ(safety.at("sratrl train_crashes_total medium")[0], 6.0) << "the final row's running total";
  const std::string md = ReadFile(report);
  EXPECT_NE(md.find("## Comparison (Table II)"), std::string::npos);
  EXPECT_NE(md.find("| SRATRL | 22.00 ± 2.00"), std::string::npos) << md;
  EXPECT_NE(md.find("the paper's, not"), std::string::npos) << "the paper's numbers are marked as the paper's";
  const std::string curves = ReadFile(dir + "/figures/curves.csv");
  EXPECT_NE(curves.find("sratrl,200,avg_return,22,2,2"), std::string::npos) << curves;
}

TEST(ReportTest, TheHeaderNamesTheEngineEachRunRecordedAndLibTorchsWhereNoneIs) {
  const std::string dir = TempDir("report-engines");
  WriteRun(dir, "sratrl_s0", "sratrl", 0, 20.0, 5);
  WriteRun(dir, "sratrl_s1", "sratrl", 1, 24.0, 7);
  WriteRun(dir, "teacher_s0", "sac", 0, 10.0, 30);
  for (const char* run : {"sratrl_s0", "sratrl_s1"}) {
    const std::string path = dir + "/runs/" + run + "/train.json";
    nlohmann::json j = nlohmann::json::parse(ReadFile(path));
    j["engine"] = "native";
    WriteFileAtomic(path, j.dump());
  }
  const std::string md = ReadFile(WriteReport(dir, {}));
  EXPECT_NE(md.find("none recorded = torch): native 2 (sratrl_s0, sratrl_s1); torch 1 (teacher_s0)."),
            std::string::npos)
      << md.substr(0, 600);
}

// eval --ngsim's episodes of one run: two windows (3 s and 8 s) in both modes, returns r and r + 2, one crash.
void WriteNgsim(const std::string& dir, const std::string& name, double r) {
  std::string csv =
      "mode,window,seed,return,cost,crashed,crash_cause,velocity,steps,goal,started_on_goal,switches,"
      "expired,duration,lanes\n";
  for (const char* mode : {"recording", "continue"}) {
    csv += fmt::format("{},a,0,{},1,1,replayed,10,3,0,0,1,0,3.1,5\n", mode, r);
    csv += fmt::format("{},b,0,{},1,0,none,12,8,1,0,3,0,8.0,6\n", mode, r + 2);
  }
  WriteFileAtomic(dir + "/runs/" + name + "/eval_ngsim.csv", csv);
}

TEST(ReportTest, NgsimTablePoolsTheReplayEpisodesOfEveryRun) {
  const std::string dir = TempDir("report_ngsim");
  WriteRun(dir, "sratrl_s0", "sratrl", 0, 20.0, 5);
  WriteRun(dir, "sratrl_s1", "sratrl", 1, 24.0, 7);
  WriteRun(dir, "sac-lag_s0", "sac-lag", 0, 10.0, 30);
  WriteNgsim(dir, "sratrl_s0", 3.0);
  WriteNgsim(dir, "sratrl_s1", 5.0);
  const std::string report = WriteReport(dir, {});
  std::map<std::string, std::vector<double>> t;  // "method metric mode" -> mean, lo, hi, n
  std::istringstream in(ReadFile(dir + "/tables/ngsim.csv"));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> v;
    std::istringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) v.push_back(c);
    t[v[1] + " " + v[2] + " " + v[3]] = {std::stod(v[4]), std::stod(v[5]), std::stod(v[6]), std::stod(v[7])};
  }
  // Returns 3, 5, 5, 7: mean 5, s = 1.633, t(3) = 3.182 -> 5 +- 2.598.
  EXPECT_DOUBLE_EQ(t.at("sratrl average_reward ngsim")[0], 5.0);
  EXPECT_NEAR(t.at("sratrl average_reward ngsim")[2] - 5.0, 3.182 * std::sqrt(8.0 / 3.0) / 2, 1e-9);
  EXPECT_EQ(t.at("sratrl average_reward ngsim")[3], 4);
  EXPECT_DOUBLE_EQ(t.at("sratrl crash_ratio ngsim")[0], 0.5);
  EXPECT_DOUBLE_EQ(t.at("sratrl crash_ratio ngsim-long")[0], 0.0) << "only the 8-s window is long";
  EXPECT_EQ(t.at("sratrl average_reward ngsim-long")[3], 2);
  EXPECT_DOUBLE_EQ(t.at("sratrl goal_ratio ngsim-continue")[0], 0.5);
  EXPECT_EQ(t.count("sac-lag average_reward ngsim"), 0u) << "runs without a replay evaluation are left out";
  const std::string md = ReadFile(report);
  EXPECT_NE(md.find("## NGSIM US-101 replay (Table III)"), std::string::npos);
  EXPECT_NE(md.find("| SRATRL | all windows, recording length | 5.00 ["), std::string::npos) << md;
  EXPECT_NE(md.find(" 2 | 4 (2) |"), std::string::npos) << "crashes by replayed cars, episodes (runs)";
}

TEST(ReportTest, MalformedRunFilesAreInputErrors) {
  const std::string dir = TempDir("malformed");
  WriteRun(dir, "sratrl_s0", "sratrl", 0, 20.0, 5);
  WriteFileAtomic(dir + "/runs/sratrl_s0/metrics.csv", "epoch,env_steps\n1,abc\n");
  EXPECT_THROW(ReadRuns(dir), InputError);
  EXPECT_THROW(ReadRuns(TempDir("empty_folder")), InputError);
}

// Each malformed row is refused with the file and its line; a short row would misalign its columns.
TEST(RunCsvTest, RowsMustHaveOneNumberPerHeaderName) {
  const std::string path = TempDir("run_csv") + "/metrics.csv";
  auto message = [&](const std::string& text) -> std::string {
    WriteFileAtomic(path, text);
    try {
      (void)ReadCsvColumns(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_NE(message("a,b,c\n1,2,3\n4,5\n").find("line 3: 2 cells, the header has 3"), std::string::npos);
  EXPECT_NE(message("a,b\n1,2,3\n").find("line 2: more cells"), std::string::npos);
  EXPECT_NE(message("a,b\n1,2x\n").find("line 2: cell '2x' is not a number"), std::string::npos);
  EXPECT_NE(message("a,b\n1,\n").find("line 2: 1 cells"), std::string::npos);
  EXPECT_EQ(message("a,b\r\n1,2\r\n\n3,4\n"), "accepted");
  const CsvColumns c = ReadCsvColumns(path);
  EXPECT_EQ(c.at("b"), (std::vector<double>{2, 4}));
  EXPECT_EQ(LastValue(c, "a"), 3.0);
  EXPECT_FALSE(LastValue(c, "z").has_value());
}

// A real smoke reproduction (the CLI test `cli_reproduce_smoke` runs it and sets SRATRL_SMOKE_DIR): every method
// run has every cell, and each cell equals the mean of its runs' evaluation files.
TEST(SmokeReportTest, TablesAreCompleteAndAgreeWithThePerRunEvaluations) {
  const char* env = std::getenv("SRATRL_SMOKE_DIR");
  if (env == nullptr) GTEST_SKIP() << "SRATRL_SMOKE_DIR not set (run through ctest)";
  const std::string dir = env;
  ASSERT_TRUE(fs::exists(dir + "/report.md"));
  const auto table = ReadTableCsv(dir + "/tables/comparison.csv");
  std::map<std::string, std::vector<double>> from_runs;
  for (const auto& entry : fs::directory_iterator(dir + "/runs")) {
    const std::string variant = RunVariant(entry.path().filename().string());
    if (variant != "sratrl" && variant != "sac-lag") continue;
    for (const char* d : {"low", "medium", "high"}) {
      const auto j = nlohmann::json::parse(ReadFile(entry.path().string() + "/eval_lanechange-cal_" + d + ".json"));
      for (const char* m : {"average_reward", "average_cost", "crash_ratio", "average_velocity"}) {
        from_runs[variant + " " + m + " " + d].push_back(j.at(m).at("mean").get<double>());
      }
    }
  }
  ASSERT_EQ(from_runs.size(), 2u * 4u * 3u) << "SRATRL and one baseline, four metrics, three densities";
  for (const auto& [key, values] : from_runs) {
    ASSERT_TRUE(table.count(key) != 0) << key;
    double mean = 0;
    for (const double v : values) mean += v;
    mean /= static_cast<double>(values.size());
    EXPECT_NEAR(table.at(key)[0], mean, 1e-9) << key;
    EXPECT_EQ(table.at(key)[2], static_cast<double>(values.size())) << key;
  }
  EXPECT_EQ(ReadFile(dir + "/tables/comparison.md").find("n/a"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir + "/tables/teacher.md"));
  EXPECT_TRUE(fs::exists(dir + "/tables/training_safety.md"));
  // Table III: each method's and the expert's replay evaluation (one run each: the table's ratio is the run's).
  const std::string ngsim = ReadFile(dir + "/tables/ngsim.csv");
  for (const char* run : {"sratrl_s0", "sac-lag_s0", "scripted-expert"}) {
    const auto j = nlohmann::json::parse(ReadFile(dir + "/runs/" + run + "/eval_ngsim.json"));
    EXPECT_EQ(j["windows"], 48) << run;
    const double crash = j["recording"]["all"]["crash_ratio"]["mean"];
    EXPECT_NE(ngsim.find(fmt::format("ngsim,{},crash_ratio,ngsim,{},", RunVariant(run), crash)), std::string::npos)
        << run << "\n"
        << ngsim;
  }
  // The lane-change snapshots: every evaluation recorded its first episode, and the report draws and shows them.
  for (const char* d : {"low", "medium", "high"}) {
    EXPECT_TRUE(fs::exists(dir + "/figures/snapshots_" + std::string(d) + ".png")) << d;
    EXPECT_NE(ReadFile(dir + "/report.md").find("figures/snapshots_" + std::string(d) + ".png"), std::string::npos);
  }
  EXPECT_TRUE(fs::exists(dir + "/runs/sratrl_s0/eval_lanechange-cal_medium_episodes/episode_0.json"));
}

}  // namespace
}  // namespace sratrl::experiments
