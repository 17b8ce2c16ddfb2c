// `sratrl view EPISODE.json [SECOND.json] --out ep.html`: one self-contained HTML page that plays recorded episodes
// (the template is apps/sratrl/viewer/viewer.html, compiled in; the episodes are embedded as JSON).
#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/env/episode_json.h"
#include "sratrl/env/highway_env.h"
#include "viewer_html.h"

namespace sratrl::cli {
namespace {

struct ViewOptions {
  std::vector<std::string> episodes;
  std::vector<std::string> labels;
  std::string out;
};

/// What the page draws: geometry from the config, then every step.
nlohmann::json ViewerEpisode(const env::RecordedEpisode& ep, const std::string& label) {
  const auto& c = ep.config;
  const auto body = env::MakeSimParams(c).body;
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : ep.steps) {
    nlohmann::json vehicles = nlohmann::json::array();
    for (const auto& v : s.vehicles) {
      vehicles.push_back({v.x, v.y, v.heading, v.speed, v.lane, v.target_lane, v.crashed});
    }
    steps.push_back({{"t", s.t}, {"time", s.time}, {"action", s.action}, {"reward", s.reward}, {"cost", s.cost},
                     {"terminated", s.terminated}, {"truncated", s.truncated}, {"driver", s.driver},
                     {"vehicles", std::move(vehicles)}});
  }
  return {{"label", label},
          {"lanes", c.lanes},
          {"lane_width", c.lane_width},
          {"goal_lane", c.has_goal_lane() ? c.goal_lane_index() : -1},
          {"t_safe", c.t_safe},
          {"length", body.length},
          {"width", body.width},
          {"policy_frequency", c.policy_frequency},
          {"steps", std::move(steps)}};
}

int Run(const ViewOptions& o) {
  if (o.episodes.empty() || o.episodes.size() > 2) throw InputError("give one or two episode files");
  nlohmann::json all = nlohmann::json::array();
  for (const auto& [label, ep] : LoadLabelledEpisodes(o.episodes, o.labels)) all.push_back(ViewerEpisode(ep, label));
  // Inside <script>, "</" could close the element early: JSON allows writing it as "<\/".
  std::string data = all.dump();
  for (std::size_t p = 0; (p = data.find("</", p)) != std::string::npos; p += 3) data.replace(p, 2, "<\\/");
  std::string html = kViewerHtml;
  const std::string marker = "/*SRATRL_EPISODES*/";
  const auto at = html.find(marker);
  SRATRL_CHECK(at != std::string::npos, "viewer template without its data marker");
  html.replace(at, marker.size(), data);
  WriteFileAtomic(o.out, html);
  fmt::print("wrote {} ({} episode{}, {} KB)\n", o.out, o.episodes.size(), o.episodes.size() > 1 ? "s" : "",
             html.size() / 1024);
  return 0;
}

}  // namespace

Command AddView(CLI::App& app) {
  auto o = std::make_shared<ViewOptions>();
  CLI::App* cmd = app.add_subcommand("view", "write a self-contained HTML player of one or two recorded episodes");
  cmd->add_option("episodes", o->episodes, "episode JSON files (rollout/eval --record); a second one plays alongside")
      ->required()
      ->expected(1, 2);
  cmd->add_option("--label", o->labels, "a name per episode (default: the file names without .json)");
  cmd->add_option("--out", o->out, "output .html")->required();
  return {cmd, [o] { return Run(*o); }};
}

}  // namespace sratrl::cli
