// Which environment a name or a path means (environment_source.h): the installed maps by stem,
// the built-in one, files, and errors that name the value and list what there is. No GL.
#include "dextwin/render/environment_source.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace dextwin::render {
namespace {

class EnvironmentSourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ =
        std::filesystem::temp_directory_path() /
        ("dextwin-env-source-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(root_);
    std::filesystem::create_directories(root_ / "a");
    std::filesystem::create_directories(root_ / "b");
  }
  void TearDown() override { std::filesystem::remove_all(root_); }
  std::filesystem::path touch(const std::filesystem::path& relative) {
    const std::filesystem::path p = root_ / relative;
    std::ofstream(p) << "not an image: only the names are read here";
    return p;
  }
  std::filesystem::path root_;
};

TEST_F(EnvironmentSourceTest, ListsTheBuiltInOneThenEveryMapByStemTheFirstDirectoryWinning) {
  const std::filesystem::path city_a = touch("a/city.exr");
  touch("a/notes.txt");
  touch("a/procedural.exr");  // cannot take the built-in one's name
  touch("b/city.exr");
  const std::filesystem::path dusk = touch("b/dusk.hdr");
  const std::vector<std::filesystem::path> dirs{root_ / "a", root_ / "missing", root_ / "b"};
  const std::vector<EnvironmentSource> list = installedEnvironments(dirs);
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0], (EnvironmentSource{"procedural", {}}));
  EXPECT_TRUE(list[0].procedural());
  EXPECT_EQ(list[1], (EnvironmentSource{"city", city_a}));
  EXPECT_EQ(list[2], (EnvironmentSource{"dusk", dusk}));
}

TEST_F(EnvironmentSourceTest, ResolvesNamesAndFilesAndNamesWhatItCannot) {
  const std::filesystem::path interior = touch("a/interior.exr");
  const std::filesystem::path loose = touch("b/loose.exr");
  const std::vector<std::filesystem::path> dirs{root_ / "a"};

  Result<EnvironmentSource> named = resolveEnvironment("interior", dirs);
  ASSERT_TRUE(named.ok()) << named.error().message;
  EXPECT_EQ(named->file, interior);
  Result<EnvironmentSource> built_in = resolveEnvironment("procedural", dirs);
  ASSERT_TRUE(built_in.ok());
  EXPECT_TRUE(built_in->procedural());
  Result<EnvironmentSource> file = resolveEnvironment(loose.string(), dirs);
  ASSERT_TRUE(file.ok()) << file.error().message;
  EXPECT_EQ(file->file, loose);
  EXPECT_EQ(file->name, loose.string());

  Result<EnvironmentSource> unknown = resolveEnvironment("indoor", dirs);
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().message,
            "environment \"indoor\": no such environment; installed: procedural, interior (or "
            "give the path of an equirectangular .exr or .hdr)");
  Result<EnvironmentSource> missing = resolveEnvironment((root_ / "gone.exr").string(), dirs);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message,
            "environment \"" + (root_ / "gone.exr").string() + "\": no such image file");
  EXPECT_FALSE(resolveEnvironment("", dirs).ok());
}

TEST_F(EnvironmentSourceTest, TheDefaultIsInteriorWhereInstalledElseTheBuiltInOne) {
  const std::vector<std::filesystem::path> dirs{root_ / "a"};
  touch("a/city.exr");
  EXPECT_TRUE(defaultEnvironment(dirs).procedural());
  const std::filesystem::path interior = touch("a/interior.exr");
  EXPECT_EQ(defaultEnvironment(dirs), (EnvironmentSource{"interior", interior}));
  EXPECT_EQ(defaultEnvironmentDirectories(),
            std::vector<std::filesystem::path>{"/usr/share/blender/datafiles/studiolights/world"});
}

}  // namespace
}  // namespace dextwin::render
