// The checkpoint loaders refuse archives whose TorchScript code is not of the kind this program writes, before
// LibTorch 1.13's importer (which crashes on some such code, fuzz/checkpoint.cc) sees them.
#include <caffe2/serialize/inline_container.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <filesystem>
#include <functional>
#include <map>

#include "sratrl/core/atomic_file.h"
#include "sratrl/core/check.h"
#include "sratrl/env/registry.h"
#include "sratrl/rl/policy_io.h"
#include "sratrl/rl/trainer.h"

namespace sratrl::rl {
namespace {

using Records = std::map<std::string, std::string>;

TrainConfig TinyConfig() {
  TrainConfig c;
  c.total_steps = c.epoch_steps = 20;
  c.update_after = 100;
  c.eval_episodes = 1;
  c.buffer_capacity = 32;
  c.sac.hidden = {8};
  return c;
}

env::EnvConfig TinyEnv() {
  env::EnvConfig e = env::ScenarioDefaults("lanechange");
  e.duration = 4;
  return e;
}

std::filesystem::path TempDir(const std::string& what) {
  return std::filesystem::temp_directory_path() / ("sratrl_archive_check_test_" + what + std::to_string(::getpid()));
}

// A tiny trained run (its actor.pt is the archive under test).
const std::string& RunDir() {
  static const std::string dir = [] {
    const auto d = TempDir("");
    std::filesystem::remove_all(d);
    OffPolicyTrainer(TinyEnv(), TinyConfig(), d.string()).Run(false);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(TempDir(""), ec);
      std::filesystem::remove_all(TempDir("resume_"), ec);
    });
    return d.string();
  }();
  return dir;
}

Records Read(const std::string& path) {
  caffe2::serialize::PyTorchStreamReader reader(path);
  Records r;
  for (const std::string& name : reader.getAllRecords()) {
    auto [data, size] = reader.getRecord(name);
    r[name] = std::string(static_cast<const char*>(data.get()), size);
  }
  return r;
}

void Write(const Records& records, const std::string& path) {
  caffe2::serialize::PyTorchStreamWriter writer(path);
  for (const auto& [name, data] : records) {
    if (name != "version") writer.writeRecord(name, data.data(), data.size());  // the writer adds its own
  }
  writer.writeEndOfFile();
}

// Loads the run's actor after `edit` has changed its archive's records; returns the error ("" when it loaded).
std::string LoadEdited(const std::function<void(Records&)>& edit) {
  const std::string actor = RunDir() + "/actor.pt", saved = RunDir() + "/actor.pt.orig";
  if (!std::filesystem::exists(saved)) std::filesystem::copy_file(actor, saved);
  Records r = Read(saved);
  edit(r);
  Write(r, actor);
  try {
    FrozenPolicy p(RunDir());
    return "";
  } catch (const InputError& e) {
    return e.what();
  }
}

TEST(ArchiveCheckTest, ArchivesThisProgramWritesLoadAfterARewriteOfTheirRecords) {
  EXPECT_EQ(LoadEdited([](Records&) {}), "");
}

TEST(ArchiveCheckTest, CodeThatIsNotADeclarationIsRefusedNamingTheRecordAndLine) {
  // The fuzzer's finding: this line made LibTorch's ScriptTypeParser::parseClassConstant crash (SEGV).
  const std::string error = LoadEdited([](Records& r) {
    std::string& code = r.at("code/__torch__/___torch_mangle_2.py");
    code.replace(code.find("__buffers__"), 11, "__buffErs__");
  });
  EXPECT_NE(error.find("'code/__torch__/___torch_mangle_2.py' line 3 is not a declaration"), std::string::npos)
      << error;
  EXPECT_NE(LoadEdited([](Records& r) {
              r.at("code/__torch__.py") += "  def forward(self):\n    pass\n";
            }).find("is not a declaration"),
            std::string::npos);
}

TEST(ArchiveCheckTest, ClassesThatContainThemselvesOrAreNotDefinedAreRefused) {
  EXPECT_NE(LoadEdited([](Records& r) {
              r.at("code/__torch__/___torch_mangle_2.py") += "  loop : __torch__.___torch_mangle_2.Module\n";
            }).find("___torch_mangle_2 contains itself"),
            std::string::npos);
  EXPECT_NE(LoadEdited([](Records& r) {
              r.at("code/__torch__/___torch_mangle_2.py") += "  gone : __torch__.___torch_mangle_99.Module\n";
            }).find("names ___torch_mangle_99, which is not defined"),
            std::string::npos);
}

TEST(ArchiveCheckTest, RecordsOfOtherKindsAreRefused) {
  EXPECT_NE(LoadEdited([](Records& r) {
              r["code/__torch__/evil.py"] = "import os\n";
            }).find("unexpected record 'code/__torch__/evil.py'"),
            std::string::npos);
  EXPECT_NE(LoadEdited([](Records& r) {
              r.at("constants.pkl") = "\x80\x02(K\x01t.";
            }).find("unexpected contents of 'constants.pkl'"),
            std::string::npos);
}

// LibTorch's reader skips the zip's CRC-32 checks: a flipped bit in a weight loaded as if the file were whole.
TEST(ArchiveCheckTest, AFlippedBitFailsTheRecordsCrcAndNamesTheFile) {
  const std::string actor = RunDir() + "/actor.pt", saved = RunDir() + "/actor.pt.orig";
  if (!std::filesystem::exists(saved)) std::filesystem::copy_file(actor, saved);
  std::string bytes = ReadFile(saved);
  std::size_t offset = 0;
  {
    caffe2::serialize::PyTorchStreamReader reader(saved);
    const auto records = reader.getAllRecords();
    const auto data = std::find_if(records.begin(), records.end(), [](const std::string& n) { return n.find("data/") != std::string::npos; });
    ASSERT_NE(data, records.end());
    offset = reader.getRecordOffset(*data);
  }
  bytes[offset + 2] = static_cast<char>(bytes[offset + 2] ^ 0x10);
  WriteFileAtomic(actor, bytes);
  std::string error = "(loaded)";
  try {
    FrozenPolicy p(RunDir());
  } catch (const InputError& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("corrupt checkpoint '" + actor + "': record '"), std::string::npos) << error;
  EXPECT_NE(error.find("fails its CRC-32 check (the file is damaged)"), std::string::npos) << error;
  std::filesystem::copy_file(saved, actor, std::filesystem::copy_options::overwrite_existing);
  EXPECT_EQ(LoadEdited([](Records&) {}), "") << "the unflipped file loads";
}

// Sets the first float of every record of `bytes` bytes to NaN. A network's parameters are one flat storage, and
// the actor and the reward critics (25 -> 8 -> 5) have the same size, 253 floats.
constexpr std::size_t kNetworkBytes = (25 * 8 + 8 + 8 * 5 + 5) * 4;
void NanRecordsOfSize(Records& r, std::size_t bytes) {
  int edited = 0;
  for (auto& [name, data] : r) {
    if (name.find("data/") == std::string::npos || data.size() != bytes) continue;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(data.data(), &nan, 4);
    ++edited;
  }
  ASSERT_GT(edited, 0);
}

TEST(ArchiveCheckTest, APolicyWithNanWeightsIsRefusedNamingTheParameter) {
  const std::string error = LoadEdited([](Records& r) { NanRecordsOfSize(r, kNetworkBytes); });
  EXPECT_NE(error.find("corrupt checkpoint '" + RunDir() + "/actor.pt': the actor network's parameter"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("holds NaN or infinite values"), std::string::npos) << error;
  EXPECT_EQ(LoadEdited([](Records&) {}), "");
}

TEST(ArchiveCheckTest, AResumeFromACheckpointWithNanWeightsIsRefusedBeforeTraining) {
  const std::filesystem::path copy = TempDir("resume_");
  std::filesystem::remove_all(copy);
  std::filesystem::copy(RunDir(), copy);
  Records r = Read(RunDir() + "/checkpoint.pt");
  NanRecordsOfSize(r, kNetworkBytes);
  Write(r, (copy / "checkpoint.pt").string());
  TrainConfig c = TinyConfig();
  c.total_steps = 40;
  std::string error = "(resumed)";
  try {
    OffPolicyTrainer(TinyEnv(), c, copy.string()).Run(true);
  } catch (const InputError& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("corrupt checkpoint '" + (copy / "checkpoint.pt").string() + "': the actor network's parameter"),
            std::string::npos)
      << error;
}

}  // namespace
}  // namespace sratrl::rl
