// reproduce's local runner: the programme's jobs as child processes of this one, `parallel` at a time, each started
// when its dependencies are done, with one progress line per event.
#pragma once

#include <string>
#include <vector>

#include "sratrl/experiments/plan.h"

namespace sratrl::cli {

/// This binary's path: the jobs and the Slurm scripts run it.
std::string SelfPath();

/// Runs one job unless it is done (a Slurm array task); returns its exit status.
int RunOne(const experiments::Job& job, const std::string& out);

/// Runs every job not done yet; a job whose dependency failed is skipped. Returns 0 when every job finished, 1
/// otherwise (the failed and skipped jobs are named on stdout).
int RunAll(const std::vector<experiments::Job>& jobs, const std::string& out, int parallel, double progress_seconds);

}  // namespace sratrl::cli
