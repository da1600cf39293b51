// The dsemfem program end to end: exit codes, messages on bad input, no run folder left behind.
#include "CommandRunner.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace
{
  using Result = dsemfem_test::CommandResult;
  Result run(const std::string &arguments) { return dsemfem_test::run_dsemfem(arguments); }

  std::string write_scene(const std::string &name, const std::string &text)
  {
    const fs::path p = fs::temp_directory_path() / ("dsemfem_cli_" + name);
    std::ofstream(p) << text;
    return p.string();
  }
} // namespace

TEST(CommandLine, HelpAndPrintParameters)
{
  const Result help = run("--help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char *command : {"run", "report", "study", "check", "bench"})
    EXPECT_NE(help.output.find(command), std::string::npos);
  const Result listing = run("run --print-parameters");
  EXPECT_EQ(listing.exit_code, 0);
  EXPECT_NE(listing.output.find("subsection Material"), std::string::npos);
  EXPECT_NE(listing.output.find("# default:"), std::string::npos);
  const Result json = run("run --print-parameters --format json");
  EXPECT_EQ(json.exit_code, 0);
  EXPECT_NE(json.output.find("\"default_value\""), std::string::npos);
  EXPECT_EQ(run("run --print-parameters --format yaml").exit_code, 2);
  EXPECT_EQ(run("frobnicate").exit_code, 2);
  EXPECT_EQ(run("run --no-such-option").exit_code, 2);
}

TEST(CommandLine, BadSceneExitsWithCode2AndLeavesNoRunFolder)
{
  const fs::path out = fs::temp_directory_path() / "dsemfem_cli_out";
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
    {"subsection Material\n  set Young modulas = 1\nend\n", {"Material/Young modulas", "line 2"}},
    {"subsection Material\n  set Young modulus = -1\nend\n", {"Material/Young modulus", "-1", "(0, inf)"}},
    {"subsection Material\n  set Poisson ratio = half\nend\n", {"Material/Poisson ratio", "half", "(-1, 0.5)"}},
    {"subsection Material\n  set density = 1\n", {"subsection"}},
    {"this is not a scene\n", {"line 1"}},
  };
  int index = 0;
  for (const auto &[text, words] : cases)
    {
      fs::remove_all(out);
      const std::string file = write_scene("bad" + std::to_string(index++) + ".prm", text);
      const Result r = run("run " + file + " --out " + out.string());
      EXPECT_EQ(r.exit_code, 2) << r.output;
      EXPECT_NE(r.output.find(file), std::string::npos) << r.output;
      for (const std::string &w : words)
        EXPECT_NE(r.output.find(w), std::string::npos) << "'" << w << "' missing in: " << r.output;
      EXPECT_FALSE(fs::exists(out)) << "a rejected scene must not create its run folder";
    }
  const Result missing = run("run /no/such/scene.prm --out " + out.string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("/no/such/scene.prm"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
}
