// Crash consistency of real processes (issue #15): `sratrl train` is started as a child and SIGKILLed at random
// moments (mid-epoch, mid-checkpoint-write, between the run files), then started again (`--resume` once a checkpoint
// exists) until it finishes by itself. Its final checkpoint and actor.pt must hold the same tensors and its
// metrics.csv and episodes.csv the same bytes as an uninterrupted run's, and timing.csv one row per epoch.
// Checkpoint files are compared tensor by tensor, not byte by byte: LibTorch's archive names its modules by memory
// address.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cctype>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sratrl/core/atomic_file.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Starts the CLI with ARGS (stdout to /dev/null, stderr to `stderr_path` if given, files limited to
// `file_size_limit` bytes if > 0, with SIGXFSZ ignored so that a write past it fails with EFBIG as on a full disk).
pid_t StartCli(const std::vector<std::string>& args, const std::string& stderr_path = "", rlim_t file_size_limit = 0) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    static const std::string cli = SRATRL_CLI;
    argv.push_back(const_cast<char*>(cli.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (!freopen("/dev/null", "w", stdout)) _exit(126);
    if (!stderr_path.empty() && !freopen(stderr_path.c_str(), "w", stderr)) _exit(126);
    if (file_size_limit > 0) {
      signal(SIGXFSZ, SIG_IGN);
      const rlimit limit{file_size_limit, file_size_limit};
      if (setrlimit(RLIMIT_FSIZE, &limit) != 0) _exit(126);
    }
    execv(cli.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

// Runs the CLI with ARGS; with kill_after_ms >= 0 it is SIGKILLed after that long unless it ended first.
// Returns true when the process ended by itself with status 0.
bool RunCli(const std::vector<std::string>& args, int kill_after_ms) {
  const pid_t pid = StartCli(args);
  int status = 0;
  if (kill_after_ms >= 0) {
    const auto deadline = Clock::now() + std::chrono::milliseconds(kill_after_ms);
    while (Clock::now() < deadline) {
      if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) && WEXITSTATUS(status) == 0;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    kill(pid, SIGKILL);
  }
  waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

bool IsAddress(const std::string& s) { return s.rfind("0x", 0) == 0; }

std::string Printed(const c10::IValue& v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

// Every address value under an archive, with its key path.
void CollectAddresses(torch::serialize::InputArchive& a, const std::string& at,
                      std::vector<std::pair<std::string, std::string>>& out) {
  for (const std::string& k : a.keys()) {
    torch::Tensor t;
    torch::serialize::InputArchive sub;
    c10::IValue v;
    if (a.try_read(k, t)) continue;
    if (a.try_read(k, sub)) {
      CollectAddresses(sub, at + k + "/", out);
    } else if (a.try_read(k, v) && v.isString() && IsAddress(v.toStringRef())) {
      out.emplace_back(at + k, v.toStringRef());
    }
  }
}

// Key paths in natural order: "0/params/10" after "0/params/9".
bool NaturalLess(const std::string& x, const std::string& y) {
  std::size_t i = 0, j = 0;
  while (i < x.size() && j < y.size()) {
    if (std::isdigit(static_cast<unsigned char>(x[i])) && std::isdigit(static_cast<unsigned char>(y[j]))) {
      std::size_t ie = i, je = j;
      while (ie < x.size() && std::isdigit(static_cast<unsigned char>(x[ie]))) ++ie;
      while (je < y.size() && std::isdigit(static_cast<unsigned char>(y[je]))) ++je;
      const long a = std::stol(x.substr(i, ie - i)), b = std::stol(y.substr(j, je - j));
      if (a != b) return a < b;
      i = ie;
      j = je;
    } else {
      if (x[i] != y[j]) return x[i] < y[j];
      ++i;
      ++j;
    }
  }
  return x.size() - i < y.size() - j;
}

// LibTorch names an optimizer's per-parameter state by the parameter's address, which differs between processes.
// The position of each address in param_groups' params lists (in group and list order) names it instead.
std::map<std::string, std::string> ParameterNames(torch::serialize::InputArchive& optimizer) {
  std::map<std::string, std::string> names;
  torch::serialize::InputArchive groups;
  if (!optimizer.try_read("param_groups", groups)) return names;
  std::vector<std::pair<std::string, std::string>> found;
  CollectAddresses(groups, "", found);
  std::sort(found.begin(), found.end(), [](const auto& p, const auto& q) { return NaturalLess(p.first, q.first); });
  for (const auto& [path, address] : found) names[address] = "param" + std::to_string(names.size());
  return names;
}

// Every tensor, sub-archive and value of A and B alike; address keys are renamed by `names` (of A's and B's
// optimizer), address values (the params lists) are not compared.
void ExpectSameArchive(torch::serialize::InputArchive& a, torch::serialize::InputArchive& b, const std::string& at,
                       const std::map<std::string, std::string>& names_a = {},
                       const std::map<std::string, std::string>& names_b = {}) {
  if (a.keys().size() != b.keys().size()) {
    ADD_FAILURE() << at << ": " << a.keys().size() << " keys against " << b.keys().size();
    return;
  }
  auto renamed = [](const std::vector<std::string>& keys, const std::map<std::string, std::string>& names) {
    std::map<std::string, std::string> m;  // name -> key
    for (const std::string& k : keys) m[names.count(k) ? names.at(k) : k] = k;
    return m;
  };
  const auto ka = renamed(a.keys(), names_a), kb = renamed(b.keys(), names_b);
  const auto na = ParameterNames(a), nb = ParameterNames(b);  // non-empty for an optimizer's archive
  for (const auto& [name, key] : ka) {
    const std::string where = at + name;
    if (!kb.count(name)) {
      ADD_FAILURE() << where << ": only in one checkpoint";
      continue;
    }
    const std::string& key_b = kb.at(name);
    torch::Tensor ta, tb;
    torch::serialize::InputArchive sa, sb;
    c10::IValue va, vb;
    if (a.try_read(key, ta)) {
      ASSERT_TRUE(b.try_read(key_b, tb)) << where;
      // Exactly equal, NaN to NaN (an unused state entry is NaN).
      const bool same = ta.dtype() == tb.dtype() && ta.sizes() == tb.sizes() &&
                        (ta.is_floating_point() ? torch::allclose(ta, tb, 0.0, 0.0, true) : torch::equal(ta, tb));
      EXPECT_TRUE(same) << where << ":\n" << ta << "\nagainst\n" << tb;
    } else if (a.try_read(key, sa)) {
      ASSERT_TRUE(b.try_read(key_b, sb)) << where;
      ExpectSameArchive(sa, sb, where + "/", na.empty() ? names_a : na, nb.empty() ? names_b : nb);
    } else {
      ASSERT_TRUE(a.try_read(key, va) && b.try_read(key_b, vb)) << where;
      const std::string pa = Printed(va), pb = Printed(vb);
      if (!(IsAddress(pa) && IsAddress(pb))) {
        EXPECT_EQ(pa, pb) << where;
      }
    }
  }
}

void ExpectSameCheckpoint(const std::string& a_path, const std::string& b_path) {
  torch::serialize::InputArchive a, b;
  a.load_from(a_path);
  b.load_from(b_path);
  ExpectSameArchive(a, b, "checkpoint:");
}

long MetricsRows(const std::string& path) {
  const std::string text = sratrl::ReadFile(path);
  return static_cast<long>(std::count(text.begin(), text.end(), '\n')) - 1;
}

long CheckpointEpochs(const std::string& path) {
  torch::serialize::InputArchive a;
  a.load_from(path);
  c10::IValue rows;
  a.read("rows", rows);
  const std::string& text = rows.toStringRef();
  return static_cast<long>(std::count(text.begin(), text.end(), '\n'));
}

std::string Dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sratrl_kill_resume_" + name);
  fs::remove_all(d);
  return d.string();
}

std::vector<std::string> TinyRun(const std::string& algo, const std::string& out) {
  return {"train", "--algo", algo, "--steps", "500", "--epoch-steps", "100", "--update-after", "50",
          "--hidden", "16", "--batch", "16", "--eval-episodes", "1", "--buffer", "1000", "--set", "duration=8",
          "--seed", "5", "--out", out};
}

// Kills a run of ARGS `kills` times at moments drawn (seeded) over the uninterrupted run's duration, restarting it
// each time; then lets it finish and compares it with the uninterrupted run in REFERENCE.
void KillResumeAndCompare(std::vector<std::string> args, const std::string& out, const std::string& reference,
                          double reference_ms, int kills, std::uint32_t seed) {
  std::mt19937 rng(seed);
  // Over the first 70 %: a resumed start has less left to do than the whole run.
  std::uniform_real_distribution<double> when(0.0, 0.7 * reference_ms);
  int killed = 0, finished_early = 0;
  auto resume_args = [&] {
    std::vector<std::string> a = args;
    // Killed before its first checkpoint, a run starts afresh (it holds no run yet); after it, it resumes.
    if (fs::exists(out + "/checkpoint.pt")) a.push_back("--resume");
    return a;
  };
  for (int k = 0; k < kills; ++k) {
    if (RunCli(resume_args(), static_cast<int>(when(rng)))) {
      ++finished_early;  // finished before the kill: later rounds resume a finished run (a no-op), which must hold
    } else {
      ++killed;
    }
    // The commit order: whatever the moment of the kill, metrics.csv is never ahead of the checkpoint.
    if (fs::exists(out + "/metrics.csv")) {
      ASSERT_TRUE(fs::exists(out + "/checkpoint.pt")) << "metrics.csv without a checkpoint after kill " << k;
      EXPECT_LE(MetricsRows(out + "/metrics.csv"), CheckpointEpochs(out + "/checkpoint.pt")) << "after kill " << k;
    }
  }
  ASSERT_TRUE(RunCli(resume_args(), -1)) << "the last, uninterrupted start failed";
  EXPECT_GE(killed, kills / 2) << "too few starts were killed to test anything (" << finished_early << " finished)";
  EXPECT_EQ(sratrl::ReadFile(out + "/metrics.csv"), sratrl::ReadFile(reference + "/metrics.csv"));
  EXPECT_EQ(sratrl::ReadFile(out + "/episodes.csv"), sratrl::ReadFile(reference + "/episodes.csv"));
  ExpectSameCheckpoint(out + "/checkpoint.pt", reference + "/checkpoint.pt");
  ExpectSameCheckpoint(out + "/actor.pt", reference + "/actor.pt");  // what eval and teachers load
  const std::string timing = sratrl::ReadFile(out + "/timing.csv");
  EXPECT_EQ(std::count(timing.begin(), timing.end(), '\n'), 6) << "header + one row per epoch:\n" << timing;
}

double TimedRun(const std::vector<std::string>& args) {
  const auto t0 = Clock::now();
  EXPECT_TRUE(RunCli(args, -1));
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

TEST(KillResumeTest, SacLagKilledAtRandomMomentsEndsLikeTheUninterruptedRun) {
  const std::string ref = Dir("sac_ref"), out = Dir("sac_killed");
  const double ms = TimedRun(TinyRun("sac-lag", ref));
  KillResumeAndCompare(TinyRun("sac-lag", out), out, ref, ms, 12, 1);
}

TEST(KillResumeTest, SratrlWithItsTeacherKilledAtRandomMomentsEndsLikeTheUninterruptedRun) {
  const std::string teacher = Dir("teacher"), ref = Dir("sratrl_ref"), out = Dir("sratrl_killed");
  ASSERT_TRUE(RunCli(TinyRun("sac-lag", teacher), -1));
  auto args = [&](const std::string& o) {
    std::vector<std::string> a = TinyRun("sratrl", o);
    a.insert(a.end(), {"--teacher", teacher});
    return a;
  };
  const double ms = TimedRun(args(ref));
  KillResumeAndCompare(args(out), out, ref, ms, 12, 2);
}

TEST(KillResumeTest, PpoLagKilledAtRandomMomentsEndsLikeTheUninterruptedRun) {
  const std::string ref = Dir("ppo_ref"), out = Dir("ppo_killed");
  const double ms = TimedRun(TinyRun("ppo-lag", ref));
  KillResumeAndCompare(TinyRun("ppo-lag", out), out, ref, ms, 12, 3);
}

// Two processes training into one folder: the second is refused while the first holds the run's lock, and the
// lock goes with the first process however it ends (here: SIGKILL), so the run then resumes.
TEST(KillResumeTest, ASecondProcessCannotTrainIntoARunThatIsBeingTrained) {
  const std::string out = Dir("locked"), err = out + "_stderr.txt";
  std::vector<std::string> args = TinyRun("sac-lag", out);
  args[4] = "100000";  // --steps: far longer than this test
  const pid_t first = StartCli(args);
  for (int k = 0; k < 3000 && !fs::exists(out + "/checkpoint.pt"); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(fs::exists(out + "/checkpoint.pt")) << "the first process did not commit an epoch";
  args.push_back("--resume");
  int status = 0;
  waitpid(StartCli(args, err), &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2);
  EXPECT_EQ(sratrl::ReadFile(err), "error: '" + out + "' is being trained by another process (it holds '" + out +
                                       "/.lock'): wait for it to end, or train into another --out\n");
  kill(first, SIGKILL);
  waitpid(first, &status, 0);
  // The steps it has trained (epochs of 100): a resume to there only rewrites the run's files (fewer is refused).
  args[4] = std::to_string(100 * CheckpointEpochs(out + "/checkpoint.pt"));
  EXPECT_TRUE(RunCli(args, -1)) << "the lock must be released by the killed process";
}

// A full disk (here: a file-size limit below the checkpoint's size) fails the epoch commit with one line naming the
// file and the cause; the previous checkpoint and run files stay as they were, no temporary file is left, and the
// run resumes from them once there is room.
TEST(KillResumeTest, AFullDiskFailsTheCommitCleanlyAndLeavesThePreviousFilesIntact) {
  const std::string out = Dir("full_disk"), err = out + "_stderr.txt";
  std::vector<std::string> args = TinyRun("sac-lag", out);
  args[4] = "200";  // --steps
  ASSERT_TRUE(RunCli(args, -1));
  const std::string checkpoint = sratrl::ReadFile(out + "/checkpoint.pt"), metrics = sratrl::ReadFile(out + "/metrics.csv");
  ASSERT_GT(checkpoint.size(), 100000u) << "the limit below must be smaller than a checkpoint";
  args[4] = "400";
  args.push_back("--resume");
  int status = 0;
  waitpid(StartCli(args, err, 100000), &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string message = sratrl::ReadFile(err);
  EXPECT_EQ(message, "error: cannot write '" + out + "/checkpoint.pt': File too large\n");
  EXPECT_EQ(sratrl::ReadFile(out + "/checkpoint.pt"), checkpoint);
  EXPECT_EQ(sratrl::ReadFile(out + "/metrics.csv"), metrics);
  EXPECT_FALSE(fs::exists(out + "/checkpoint.pt.tmp"));
  ASSERT_TRUE(RunCli(args, -1));
  EXPECT_EQ(MetricsRows(out + "/metrics.csv"), 4);
}

}  // namespace
