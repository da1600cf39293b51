#include "dsem/io/ProgressLine.h"

#include <gtest/gtest.h>

#include <sstream>

TEST(ProgressLine, FormatsStepTimeRateEtaAndBalance)
{
  std::ostringstream out;
  dsem::ProgressLine line("dsem", 2.0, out, true);
  const std::string text = line.format(100, 0.5, "E_kin+E_strain-W = 1e-9");
  EXPECT_NE(text.find("step 100"), std::string::npos);
  EXPECT_NE(text.find("5.0000e-01 / 2.0000e+00"), std::string::npos);
  EXPECT_NE(text.find("steps/s"), std::string::npos);
  EXPECT_NE(text.find("ETA"), std::string::npos);
  EXPECT_NE(text.find("E_kin+E_strain-W = 1e-9"), std::string::npos);
  line.update(100, 0.5, "");
  line.finish(200, 2.0, "");
  EXPECT_NE(out.str().find("step 200"), std::string::npos);
  EXPECT_EQ(out.str().back(), '\n');
}

TEST(ProgressLine, SilentWhenDisabled)
{
  std::ostringstream out;
  {
    dsem::ProgressLine line("dsem", 1.0, out, false);
    line.update(1, 0.1);
    line.finish(2, 1.0);
  }
  EXPECT_TRUE(out.str().empty());
}
