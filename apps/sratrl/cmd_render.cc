// `sratrl render EPISODE.json --out ep.mp4|ep.gif|DIR/`: an episode recording drawn frame by frame (viz layer);
// videos through ffmpeg, frames as PNG files.
#include <fmt/format.h>

#include <csignal>
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/env/episode_json.h"
#include "sratrl/viz/render.h"

namespace sratrl::cli {
namespace {

struct RenderCmdOptions {
  std::string episode;
  std::string out;
  viz::RenderOptions view;
  int substeps = 4;
};

/// Pipes raw RGB frames into ffmpeg, which writes `path` (via a temporary name, renamed when ffmpeg succeeds).
class FfmpegSink {
 public:
  FfmpegSink(const std::string& path, int width, int height, double fps)
      : path_(OutputFileTarget(path)), tmp_(path_ + ".tmp") {
    if (std::system("command -v ffmpeg >/dev/null 2>&1") != 0) {
      throw InputError("ffmpeg not found: it writes the videos (Debian: apt-get install ffmpeg), or pass --out DIR/ for PNG frames");
    }
    CreateParentFolder(path_);
    const bool gif = path.ends_with(".gif");
    if (!gif && (width % 2 != 0 || height % 2 != 0)) throw InputError("an MP4 needs an even --width and --height");
    const std::string codec = gif ? "-vf 'split[a][b];[a]palettegen[p];[b][p]paletteuse' -f gif"
                                  : "-c:v libx264 -pix_fmt yuv420p -movflags +faststart -f mp4";
    const std::string cmd = fmt::format(
        "ffmpeg -y -loglevel error -f rawvideo -pix_fmt rgb24 -s {}x{} -r {} -i - {} '{}'", width, height, fps, codec,
        tmp_);
    std::signal(SIGPIPE, SIG_IGN);  // a failing ffmpeg shows as a write error and its exit status, not a signal
    pipe_ = popen(cmd.c_str(), "w");
    if (pipe_ == nullptr) throw InputError("cannot start ffmpeg");
  }
  ~FfmpegSink() {
    if (pipe_ != nullptr) pclose(pipe_);
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
  void Add(const viz::Image& img) {
    if (std::fwrite(img.rgb.data(), 1, img.rgb.size(), pipe_) != img.rgb.size()) failed_ = true;
  }
  void Finish() {
    const int status = pclose(pipe_);
    pipe_ = nullptr;
    if (failed_ || status != 0) throw InputError(fmt::format("ffmpeg failed writing {} (exit status {})", path_, status));
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec) throw InputError(fmt::format("cannot write {}: {}", path_, ec.message()));
  }

 private:
  std::string path_, tmp_;
  FILE* pipe_ = nullptr;
  bool failed_ = false;
};

int Run(const RenderCmdOptions& o) {
  const env::RecordedEpisode ep = env::ParseEpisodeJson(ReadFile(o.episode), o.episode);
  const bool video = o.out.ends_with(".mp4") || o.out.ends_with(".gif");
  const double fps = ep.config.policy_frequency * o.substeps;  // real time
  std::unique_ptr<FfmpegSink> sink;
  if (video) {
    sink = std::make_unique<FfmpegSink>(o.out, o.view.width, o.view.height, fps);
  } else {
    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    if (ec) throw InputError(fmt::format("cannot create the frame folder '{}': {}", o.out, ec.message()));
  }
  int frames = 0;
  for (std::size_t k = 0; k < ep.steps.size(); ++k) {
    const int sub = k + 1 < ep.steps.size() ? o.substeps : 1;  // the last recorded state once
    for (int j = 0; j < sub; ++j) {
      const viz::Image img = viz::Render(viz::SceneOf(ep, k, static_cast<double>(j) / o.substeps), o.view);
      if (sink) {
        sink->Add(img);
      } else {
        viz::WritePng(img, fmt::format("{}/frame_{:05d}.png", o.out, frames));
      }
      ++frames;
    }
  }
  if (sink) sink->Finish();
  fmt::print("wrote {} frames ({} steps, {:g} frames/s) to {}\n", frames, ep.steps.size(), fps, o.out);
  return 0;
}

struct SnapshotOptions {
  std::vector<std::string> episodes, labels;
  std::string out;
};

int RunSnapshots(const SnapshotOptions& o) {
  const auto eps = LoadLabelledEpisodes(o.episodes, o.labels);
  viz::WritePng(viz::SnapshotStrip(eps), o.out);
  fmt::print("wrote {} ({} episodes x initial / lane change / final)\n", o.out, eps.size());
  return 0;
}

}  // namespace

std::vector<std::pair<std::string, env::RecordedEpisode>> LoadLabelledEpisodes(const std::vector<std::string>& files,
                                                                                const std::vector<std::string>& labels) {
  if (!labels.empty() && labels.size() != files.size()) {
    throw InputError(fmt::format("{} --label for {} episodes", labels.size(), files.size()));
  }
  std::vector<std::pair<std::string, env::RecordedEpisode>> eps;
  for (std::size_t i = 0; i < files.size(); ++i) {
    eps.emplace_back(labels.empty() ? std::filesystem::path(files[i]).stem().string() : labels[i],
                     env::ParseEpisodeJson(ReadFile(files[i]), files[i]));
  }
  return eps;
}

Command AddSnapshots(CLI::App& app) {
  auto o = std::make_shared<SnapshotOptions>();
  CLI::App* cmd = app.add_subcommand("snapshots", "the paper's lane-change snapshots of recorded episodes as one PNG");
  cmd->add_option("episodes", o->episodes, "episode JSON files, one row each")->required();
  cmd->add_option("--label", o->labels, "a name per episode (default: the file names without .json)");
  cmd->add_option("--out", o->out, "output .png")->required();
  return {cmd, [o] { return RunSnapshots(*o); }};
}

Command AddRender(CLI::App& app) {
  auto o = std::make_shared<RenderCmdOptions>();
  CLI::App* cmd = app.add_subcommand("render", "draw a recorded episode (rollout/eval --record) as MP4, GIF or PNG frames");
  cmd->add_option("episode", o->episode, "episode JSON (docs/cli.md)")->required();
  cmd->add_option("--out", o->out, "ep.mp4 | ep.gif (ffmpeg) | a folder for frame_NNNNN.png")->required();
  cmd->add_option("--width", o->view.width, "pixels")->check(Range(16, 8192))->capture_default_str();
  cmd->add_option("--height", o->view.height, "pixels")->check(Range(16, 8192))->capture_default_str();
  cmd->add_option("--scale", o->view.scale, "pixels per metre")->check(Range(0.1, 100.0))->capture_default_str();
  cmd->add_option("--substeps", o->substeps, "frames per policy step (positions interpolated between steps)")
      ->check(Range(1, 60))
      ->capture_default_str();
  return {cmd, [o] { return Run(*o); }};
}

}  // namespace sratrl::cli
