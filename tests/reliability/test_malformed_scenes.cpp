// The catalogue of malformed scenes (tests/data/malformed): every file must be refused with exit
// code 2, a message naming the expected parameter (first line '# expect: NAME' of a .prm, or the
// .expect file beside a .json) and the file, and no run folder left behind.
#include "../scene/CommandRunner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace
{
  std::vector<std::string> catalogue()
  {
    std::vector<std::string> files;
    for (const auto &entry : fs::directory_iterator(std::string(DSEMFEM_SOURCE_DIR) + "/tests/data/malformed"))
      if (entry.path().extension() == ".prm" || entry.path().extension() == ".json")
        files.push_back(entry.path().string());
    std::sort(files.begin(), files.end());
    return files;
  }

  std::string expectation(const std::string &file)
  {
    std::string line;
    if (fs::path(file).extension() == ".json")
      {
        std::ifstream in(fs::path(file).replace_extension(".expect"));
        std::getline(in, line);
        return line;
      }
    std::ifstream in(file);
    std::getline(in, line);
    const std::string marker = "# expect: ";
    return line.rfind(marker, 0) == 0 ? line.substr(marker.size()) : "";
  }

  class MalformedScene : public testing::TestWithParam<std::string>
  {};
} // namespace

TEST(MalformedSceneCatalogue, HasAtLeastThirtyScenes)
{
  EXPECT_GE(catalogue().size(), 30u);
}

TEST_P(MalformedScene, IsRefusedWithCode2NamingTheParameter)
{
  const std::string file = GetParam();
  const std::string expected = expectation(file);
  ASSERT_FALSE(expected.empty()) << file << " has no expectation";
  const fs::path out = fs::temp_directory_path() / ("dsemfem_malformed_" + fs::path(file).stem().string());
  fs::remove_all(out);
  const auto r = dsemfem_test::run_dsemfem("run " + file + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(expected), std::string::npos) << "expected '" << expected << "' in: " << r.output;
  EXPECT_NE(r.output.find(fs::path(file).filename().string()), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out)) << "a run folder was left behind";
}

INSTANTIATE_TEST_SUITE_P(Catalogue, MalformedScene, testing::ValuesIn(catalogue()),
                         [](const testing::TestParamInfo<std::string> &info) {
                           std::string name = fs::path(info.param).stem().string();
                           std::replace_if(name.begin(), name.end(), [](char c) { return !std::isalnum(c); }, '_');
                           return name + "_" + fs::path(info.param).extension().string().substr(1);
                         });
