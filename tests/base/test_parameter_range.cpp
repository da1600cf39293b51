#include "dsem/base/InputError.h"
#include "dsem/base/ParameterRange.h"

#include <gtest/gtest.h>

#include <cmath>

using dsem::InputError;
using dsem::ParameterRange;

TEST(ParameterRange, OpenAndClosedBounds)
{
  EXPECT_FALSE(ParameterRange::positive().contains(0.0));
  EXPECT_TRUE(ParameterRange::positive().contains(1e-300));
  EXPECT_TRUE(ParameterRange::non_negative().contains(0.0));
  EXPECT_FALSE(ParameterRange::open(-1, 0.5).contains(0.5));
  EXPECT_TRUE(ParameterRange::open(-1, 0.5).contains(0.49));
  EXPECT_TRUE(ParameterRange::closed(0, 1).contains(1.0));
  EXPECT_FALSE(ParameterRange::half_open(0, 1).contains(1.0));
  EXPECT_FALSE(ParameterRange::positive().contains(std::nan("")));
  EXPECT_FALSE(ParameterRange::positive().contains(INFINITY));
}

TEST(ParameterRange, DescribesItself)
{
  EXPECT_EQ(ParameterRange::positive().describe(), "(0, inf)");
  EXPECT_EQ(ParameterRange::open(-1, 0.5).describe(), "(-1, 0.5)");
  EXPECT_EQ(ParameterRange::half_open(0, 1).describe(), "[0, 1)");
}

TEST(ParameterRange, CheckNamesParameterValueAndRange)
{
  try
    {
      ParameterRange::positive().check("Material/Young modulus", -2.5);
      FAIL() << "no exception";
    }
  catch (const InputError &e)
    {
      EXPECT_EQ(e.parameter(), "Material/Young modulus");
      EXPECT_EQ(e.value(), "-2.5");
      EXPECT_EQ(e.allowed(), "(0, inf)");
      const std::string message = e.what();
      EXPECT_NE(message.find("Material/Young modulus"), std::string::npos);
      EXPECT_NE(message.find("-2.5"), std::string::npos);
      EXPECT_NE(message.find("(0, inf)"), std::string::npos);
    }
  EXPECT_NO_THROW(ParameterRange::positive().check("x", 1.0));
}
