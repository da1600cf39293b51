// Field times: each chosen time gives one snapshot, at the first step that reaches it, also when
// the step's time was summed step by step and lands a rounding error short of it.
#include "dsem/model/OutputSettings.h"

#include <gtest/gtest.h>

using dsem::OutputSettings;

TEST(OutputSettings, EachFieldTimeIsReachedByExactlyOneStep)
{
  OutputSettings out;
  out.field_times = {0.35, 0.7, 3e-3 * 1000};
  // Steps of 0.1 summed (0.30000000000000004 at step 3, 0.7 at 7, 0.7999999999999999 at 8).
  int reached = 0, reached_at_035 = -1, reached_at_07 = -1;
  double t = 0;
  for (int k = 1; k <= 40; ++k)
    {
      const double before = t;
      t += 0.1;
      if (out.reaches_field_time(before, t))
        {
          ++reached;
          if (reached == 1)
            reached_at_035 = k;
          if (reached == 2)
            reached_at_07 = k;
        }
    }
  EXPECT_EQ(reached, 3);
  EXPECT_EQ(reached_at_035, 4); // 0.35 lies inside the step to 0.4
  EXPECT_EQ(reached_at_07, 7);  // 0.7 is the 7th step's end, and is not reached again at the 8th
}

TEST(OutputSettings, AFieldTimeARoundingErrorAfterAStepEndCountsForThatStepOnly)
{
  // The tube run's case: t = k dt summed over 77 792 steps ends 1e-14 s short of the field time
  // 3 ms, which the step after then reached again (two snapshots one step apart).
  OutputSettings out;
  out.field_times = {3e-3};
  const double dt = 3.856e-8;
  const double short_of_it = 3e-3 - 1e-14;
  EXPECT_TRUE(out.reaches_field_time(short_of_it - dt, short_of_it));
  EXPECT_FALSE(out.reaches_field_time(short_of_it, short_of_it + dt));
  // A field time half a step after a step's end is that step's next, as before.
  EXPECT_FALSE(out.reaches_field_time(3e-3 - 1.5 * dt, 3e-3 - 0.5 * dt));
  EXPECT_TRUE(out.reaches_field_time(3e-3 - 0.5 * dt, 3e-3 + 0.5 * dt));
}
