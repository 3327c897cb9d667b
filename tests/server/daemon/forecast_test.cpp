// The queue's forecast (server/jobs/forecast.hpp): a list schedule of the estimates over the
// workers. Every figure here is exact arithmetic on the inputs.
#include "server/jobs/forecast.hpp"

#include "server/config/limits.hpp"

#include <cmath>

#include <gtest/gtest.h>

using adh::jobs::forecast_queue;
using adh::jobs::remaining_wall_s;

TEST(Forecast, OneWorkerTakesTheQueueInOrderAfterTheRunningJob) {
  const auto f = forecast_queue(1, {30}, {10, 20, 5});
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0].start_in_s, 30);
  EXPECT_EQ(f[0].finish_in_s, 40);
  EXPECT_EQ(f[1].start_in_s, 40);
  EXPECT_EQ(f[1].finish_in_s, 60);
  EXPECT_EQ(f[2].start_in_s, 60);
  EXPECT_EQ(f[2].finish_in_s, 65);
}

TEST(Forecast, EachJobGoesToTheWorkerThatComesFreeFirst) {
  // Two workers, one busy for 100 s and one idle: the first job starts now, the second when the
  // first ends (10 s, before the busy one), the third when the second does, the fourth at 100 s.
  const auto f = forecast_queue(2, {100}, {10, 50, 60, 1});
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[0].start_in_s, 0);
  EXPECT_EQ(f[1].start_in_s, 10);
  EXPECT_EQ(f[2].start_in_s, 60);
  EXPECT_EQ(f[3].start_in_s, 100);
  EXPECT_EQ(f[3].finish_in_s, 101);
}

TEST(Forecast, OverdueRunningJobsAndMissingEstimatesCountAsZero) {
  // A running job past its estimate is taken to end now; more running jobs than workers (a limit
  // lowered under them) each keep their slot; a worker count below 1 is taken as 1.
  const auto f = forecast_queue(1, {-5}, {0, 7});
  EXPECT_EQ(f[0].start_in_s, 0);
  EXPECT_EQ(f[1].start_in_s, 0);
  EXPECT_EQ(f[1].finish_in_s, 7);
  const auto g = forecast_queue(1, {20, 30}, {5});
  EXPECT_EQ(g[0].start_in_s, 20);
  EXPECT_EQ(forecast_queue(0, {}, {3})[0].finish_in_s, 3);
  EXPECT_TRUE(forecast_queue(2, {1}, {}).empty());
}

TEST(Forecast, RemainingTimeIsTheLiveEtaElseTheEstimateLessTheTimeRun) {
  EXPECT_EQ(remaining_wall_s(12.5, 100, 10), 12.5);
  EXPECT_EQ(remaining_wall_s(std::nullopt, 100, 10), 90);
  EXPECT_EQ(remaining_wall_s(std::nullopt, 100, 150), 0);
  EXPECT_EQ(remaining_wall_s(-1.0, 100, 10), 0);
}

// An estimate of 1e299 s (a spec the schema let through) or NaN: the forecast saturates at the
// horizon instead of overflowing into the year -219 246 529, and the jobs behind it start there.
TEST(Forecast, AbsurdEstimatesSaturateAtTheHorizon) {
  const double horizon = adh::server::limits::kForecastHorizon_s;
  const auto f = forecast_queue(1, {1e300}, {1e299, std::nan(""), 10});
  ASSERT_EQ(f.size(), 3u);
  for (const auto& e : f) {
    EXPECT_LE(e.start_in_s, horizon);
    EXPECT_LE(e.finish_in_s, horizon);
    EXPECT_GE(e.start_in_s, 0.0);
  }
  EXPECT_DOUBLE_EQ(f[2].start_in_s, horizon);
  const auto normal = forecast_queue(1, {30}, {10});
  EXPECT_DOUBLE_EQ(normal[0].finish_in_s, 40.0);  // an ordinary queue is unchanged
}
