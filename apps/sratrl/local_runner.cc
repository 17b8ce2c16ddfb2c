#include "local_runner.h"

#include <fmt/format.h>
#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>
#include <thread>

namespace sratrl::cli {
namespace {

namespace fs = std::filesystem;
using experiments::Job;
using Clock = std::chrono::steady_clock;

/// Starts `sratrl ARGS` in out_dir with stdout and stderr appended to `log`; returns the pid.
pid_t Spawn(const std::vector<std::string>& args, const std::string& out_dir, const std::string& log) {
  fs::create_directories(fs::path(out_dir + "/" + log).parent_path());
  const std::string self = SelfPath();
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    // A job dies with its parent (killed or not) instead of training on as an orphan; its run resumes from its last
    // commit when reproduce is started again. (getppid: the parent may have died before prctl.)
    if (prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || getppid() != parent) _exit(125);
    if (chdir(out_dir.c_str()) != 0) _exit(126);
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(self.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(self.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

std::string LogPath(const Job& j) {
  return j.is_train ? "runs/" + j.run + "/train.log" : "runs/" + j.run + "/" + j.name.substr(j.name.rfind(' ') + 1) + "_eval.log";
}

// The state of one RunAll: which jobs are done, failed (or skipped) and running, and how much of the programme's
// weight this process has done, for the ETA.
class Runner {
 public:
  Runner(const std::vector<Job>& jobs, std::string out, int parallel)
      : out_(std::move(out)), parallel_(parallel), order_(experiments::LaunchOrder(jobs)),
        tty_(isatty(fileno(stdout)) != 0) {
    for (const Job& j : jobs) {
      if (experiments::JobDone(j, out_)) {
        done_.insert(j.name);
      } else {
        pending_weight_ += j.weight;
      }
    }
    fmt::print("# {} jobs, {} already done; {} in parallel; logs in {}/runs/*/\n", jobs.size(), done_.size(),
               parallel_, out_);
  }

  int Run(double progress_seconds) {
    auto last_report = Clock::now();
    while (true) {
      LaunchReady();
      if (running_.empty()) break;
      int status = 0;
      const pid_t pid = waitpid(-1, &status, WNOHANG);
      if (pid < 0) break;
      if (pid == 0) {  // nothing finished: the running jobs' progress now and then
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        if (std::chrono::duration<double>(Clock::now() - last_report).count() >= progress_seconds) {
          Progress("");
          last_report = Clock::now();
        }
        continue;
      }
      if (Reap(pid, status)) last_report = Clock::now();
    }
    if (failed_.empty()) return 0;
    fmt::print("# {} jobs failed or were skipped:", failed_.size());
    for (const std::string& f : failed_) fmt::print(" [{}]", f);
    fmt::print("\n");
    return 1;
  }

 private:
  // Starts ready jobs in launch order while fewer than `parallel` run; a job whose dependency failed is skipped.
  void LaunchReady() {
    for (const Job* job : order_) {
      const Job& j = *job;
      if (static_cast<int>(running_.size()) >= parallel_) break;
      if (done_.count(j.name) != 0 || failed_.count(j.name) != 0) continue;
      if (std::any_of(running_.begin(), running_.end(), [&](const auto& r) { return r.second == &j; })) continue;
      bool blocked = false, ready = true;
      for (const std::string& d : j.deps) {
        if (failed_.count(d) != 0) blocked = true;
        if (done_.count(d) == 0) ready = false;
      }
      if (blocked) {
        failed_.insert(j.name);
        pending_weight_ -= j.weight;
        Progress("skipped " + j.name + " (a dependency failed)");
        continue;
      }
      if (!ready) continue;
      start_share_[&j] = experiments::JobProgress(j, out_);
      running_[Spawn(experiments::JobCommand(j, out_), out_, LogPath(j))] = &j;
    }
  }

  // Records how a child ended; false when it was not one of the jobs.
  bool Reap(pid_t pid, int status) {
    const auto it = running_.find(pid);
    if (it == running_.end()) return false;
    const Job* j = it->second;
    running_.erase(it);
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && experiments::JobDone(*j, out_);
    pending_weight_ -= j->weight;
    if (ok) {
      done_.insert(j->name);
      work_ += j->weight * (1 - start_share_[j]);
      Progress("finished " + j->name);
    } else {
      failed_.insert(j->name);
      Progress(fmt::format("FAILED {} (see {}/{})", j->name, out_, LogPath(*j)));
    }
    return true;
  }

  // Running jobs count with the share they have done (a train job's env steps), so the ETA moves between events;
  // the share they started with (a resumed run) is not this process's work. A periodic line (no event) that would
  // repeat the last one is not printed.
  void Progress(const std::string& event) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    double partial = 0, remaining = pending_weight_;
    std::string names;
    for (const auto& [pid, j] : running_) {
      const double share = experiments::JobProgress(*j, out_);
      partial += j->weight * (share - start_share_[j]);
      remaining -= j->weight * share;
      names += (names.empty() ? "" : ", ") + j->run;
      if (j->is_train) names += fmt::format(" {:.0f}%", 100 * share);
    }
    if (event.empty() && names == last_running_) return;
    last_running_ = names;
    const double rate = (work_ + partial) / std::max(elapsed, 1e-9);
    const double eta = rate > 0 ? remaining / rate : 0;
    fmt::print("{}[{}/{} done, {:.0f} min elapsed, ETA {}] {}{}{}\n", tty_ ? "\r" : "", done_.size(),
               order_.size(), elapsed / 60, rate > 0 ? fmt::format("{:.0f} min", eta / 60) : "?", event,
               names.empty() ? "" : (event.empty() ? "running: " : "; running: "), names);
    std::fflush(stdout);
  }

  const std::string out_;
  const int parallel_;
  const std::vector<const Job*> order_;
  const bool tty_;
  const Clock::time_point start_ = Clock::now();
  std::set<std::string> done_, failed_;
  double pending_weight_ = 0;  // jobs not done yet
  double work_ = 0;            // this process's finished work, in weight
  std::map<pid_t, const Job*> running_;
  std::map<const Job*, double> start_share_;
  std::string last_running_;
};

}  // namespace

std::string SelfPath() { return fs::read_symlink("/proc/self/exe").string(); }

int RunOne(const Job& job, const std::string& out) {
  if (experiments::JobDone(job, out)) {
    fmt::print("{}: already done\n", job.name);
    return 0;
  }
  const pid_t pid = Spawn(experiments::JobCommand(job, out), out, LogPath(job));
  int status = 0;
  waitpid(pid, &status, 0);
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  fmt::print("{}: exit {}\n", job.name, rc);
  return rc;
}

int RunAll(const std::vector<Job>& jobs, const std::string& out, int parallel, double progress_seconds) {
  return Runner(jobs, out, parallel).Run(progress_seconds);
}

}  // namespace sratrl::cli
