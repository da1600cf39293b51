#include "dsem/model/Region.h"
#include "dsem/model/SceneText.h"

#include <gtest/gtest.h>

using dsem::Region;

TEST(Region, ParsesFacesBoxesPointsAll)
{
  const Region f = Region::parse(" z+ ");
  EXPECT_EQ(f.kind, Region::Kind::face);
  EXPECT_EQ(f.axis, 2);
  EXPECT_EQ(f.side, 1);
  const Region b = Region::parse("box(0, 0, 0, 1, 2, 3)");
  EXPECT_EQ(b.kind, Region::Kind::box);
  EXPECT_TRUE(b.box_contains({1.0, 2.0, 3.0}, 0.0));
  EXPECT_FALSE(b.box_contains({1.1, 2.0, 3.0}, 0.01));
  const Region p = Region::parse("point(0.5,0.5,0)");
  EXPECT_EQ(p.kind, Region::Kind::point);
  EXPECT_DOUBLE_EQ(p.lower[0], 0.5);
  EXPECT_EQ(Region::parse("all").kind, Region::Kind::all);
}

TEST(Region, RejectsMalformed)
{
  EXPECT_THROW(Region::parse("w+"), std::invalid_argument);
  EXPECT_THROW(Region::parse("box(0,0,0,1,1)"), std::invalid_argument);
  EXPECT_THROW(Region::parse("box(1,0,0,0,1,1)"), std::invalid_argument);
  EXPECT_THROW(Region::parse("point(a,b,c)"), std::invalid_argument);
}

TEST(SceneText, SplitsOutsideParentheses)
{
  const auto parts = dsem::SceneText::split_top_level("x = min(t, 1), y = 0", ',');
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[0], "x = min(t, 1)");
  EXPECT_EQ(parts[1], "y = 0");
  EXPECT_THROW(dsem::SceneText::split_top_level("min(t, 1", ','), std::invalid_argument);
  EXPECT_THROW(dsem::SceneText::to_double("1.5x"), std::invalid_argument);
}
