// Every writer goes through WriteFileAtomic: what sits at an output path that is not a regular file is refused by
// name and left as it was; a symbolic link is written through and stays a link.
#include "sratrl/core/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <unistd.h>

#include <filesystem>

#include "sratrl/core/check.h"

namespace sratrl {
namespace {

namespace fs = std::filesystem;

class OutputPathTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sratrl_output_path_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  [[nodiscard]] std::string At(const std::string& name) const { return (dir_ / name).string(); }

  // The refusal's message, or "" when the write went through.
  static std::string RefusalOf(const std::string& path) {
    try {
      WriteFileAtomic(path, "new");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

TEST_F(OutputPathTest, AFolderAtTheOutputPathIsRefusedByNameAndKept) {
  fs::create_directories(At("out.json"));
  const std::string why = RefusalOf(At("out.json"));
  EXPECT_NE(why.find("out.json"), std::string::npos) << why;
  EXPECT_NE(why.find("a folder"), std::string::npos) << why;
  EXPECT_TRUE(fs::is_directory(At("out.json")));
  EXPECT_FALSE(fs::exists(At("out.json.tmp")));
}

TEST_F(OutputPathTest, AFifoAtTheOutputPathIsRefusedAndStaysAFifo) {
  ASSERT_EQ(::mkfifo(At("pipe").c_str(), 0600), 0);
  const std::string why = RefusalOf(At("pipe"));
  EXPECT_NE(why.find("a FIFO"), std::string::npos) << why;
  EXPECT_TRUE(fs::is_fifo(At("pipe")));
}

TEST_F(OutputPathTest, ADeviceIsRefusedAndStaysADevice) {
  ASSERT_TRUE(fs::is_character_file("/dev/null"));
  const std::string why = RefusalOf("/dev/null");
  EXPECT_NE(why.find("'/dev/null'"), std::string::npos) << why;
  EXPECT_NE(why.find("a device"), std::string::npos) << why;
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_FALSE(fs::exists("/dev/null.tmp"));
}

TEST_F(OutputPathTest, ALinkIsWrittenThroughAndStaysALink) {
  WriteFileAtomic(At("real.json"), "old");
  fs::create_symlink("real.json", At("link.json"));  // relative, as `ln -s` makes them
  WriteFileAtomic(At("link.json"), "new");
  EXPECT_TRUE(fs::is_symlink(At("link.json")));
  EXPECT_EQ(ReadFile(At("real.json")), "new");
}

TEST_F(OutputPathTest, ADanglingLinkCreatesItsTarget) {
  fs::create_directories(At("sub"));
  fs::create_symlink(At("sub/target.json"), At("dangling.json"));
  WriteFileAtomic(At("dangling.json"), "new");
  EXPECT_TRUE(fs::is_symlink(At("dangling.json")));
  EXPECT_EQ(ReadFile(At("sub/target.json")), "new");
}

TEST_F(OutputPathTest, ALinkToAFolderIsRefusedNamingBoth) {
  fs::create_directories(At("folder"));
  fs::create_symlink(At("folder"), At("link"));
  const std::string why = RefusalOf(At("link"));
  EXPECT_NE(why.find("symbolic link's target"), std::string::npos) << why;
  EXPECT_TRUE(fs::is_symlink(At("link")));
}

TEST_F(OutputPathTest, ALinkLoopIsRefused) {
  fs::create_symlink(At("b"), At("a"));
  fs::create_symlink(At("a"), At("b"));
  EXPECT_NE(RefusalOf(At("a")).find("symbolic links"), std::string::npos);
}

}  // namespace
}  // namespace sratrl
