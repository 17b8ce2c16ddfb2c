// The checkpoint loaders refuse archives whose TorchScript code is not of the kind this program writes, before
// LibTorch 1.13's importer (which crashes on some such code, fuzz/checkpoint.cc) sees them.
#include <caffe2/serialize/inline_container.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>

#include "sratrl/core/check.h"
#include "sratrl/env/registry.h"
#include "sratrl/rl/policy_io.h"
#include "sratrl/rl/trainer.h"

namespace sratrl::rl {
namespace {

using Records = std::map<std::string, std::string>;

// A tiny trained run (its actor.pt is the archive under test).
const std::string& RunDir() {
  static const std::string dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("sratrl_archive_check_test_" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    TrainConfig c;
    c.total_steps = c.epoch_steps = 20;
    c.update_after = 100;
    c.eval_episodes = 1;
    c.buffer_capacity = 32;
    c.sac.hidden = {8};
    env::EnvConfig e = env::ScenarioDefaults("lanechange");
    e.duration = 4;
    Trainer(e, c, d.string()).Run(false);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(
          std::filesystem::temp_directory_path() / ("sratrl_archive_check_test_" + std::to_string(::getpid())), ec);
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

}  // namespace
}  // namespace sratrl::rl
