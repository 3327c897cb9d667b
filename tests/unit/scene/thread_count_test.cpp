// threads "auto" (core/thread_count.hpp): the cores the machine's other work leaves free, shared
// by the jobs that may run at once, never below one thread nor above the machine's cores.
#include <gtest/gtest.h>

#include <limits>

#include "core/thread_count.hpp"

namespace adh {
namespace {

TEST(AutoThreads, AOneShotRunTakesTheCoresTheLoadLeavesFree) {
  EXPECT_EQ(auto_threads(16, 1, 0.0), 16);   // an idle machine: every core
  EXPECT_EQ(auto_threads(16, 1, 2.3), 14);   // a daemon's two workers busy: the other fourteen (13.7, rounded)
  EXPECT_EQ(auto_threads(2, 1, 0.2), 2);     // noise in the load does not cost a core
  EXPECT_EQ(auto_threads(2, 1, 1.0), 1);     // a campaign's worker on one of two cores
  EXPECT_EQ(auto_threads(2, 1, 9.0), 1);     // an overloaded machine: still one thread
}

TEST(AutoThreads, TheDaemonsWorkersShareTheCoresEvenly) {
  EXPECT_EQ(auto_threads(16, 16, 0.0), 1);  // the default: a worker per core, one thread each (as before)
  EXPECT_EQ(auto_threads(16, 4, 0.0), 4);   // four workers: four cores each
  EXPECT_EQ(auto_threads(16, 3, 0.0), 5);   // never more than the cores between them
  EXPECT_EQ(auto_threads(2, 8, 0.0), 1);    // more workers than cores: one each
}

// A team of threads pays for its barriers only on a large bed: auto gives a paper-scale deposition
// (1000 spheres) and the two-sphere scenes one thread whatever is free, and a thread per 20 000 spheres.
TEST(AutoThreads, ABedTooSmallForATeamRunsOnOneThread) {
  EXPECT_EQ(threads_worth_using(2, 1000), 1);
  EXPECT_EQ(threads_worth_using(16, 2), 1);
  EXPECT_EQ(threads_worth_using(16, 19999), 1);
  EXPECT_EQ(threads_worth_using(16, 40000), 2);
  EXPECT_EQ(threads_worth_using(2, 200000), 2) << "never more than the free cores";
  EXPECT_EQ(threads_worth_using(16, 200000), 10);
  EXPECT_EQ(threads_worth_using(0, 200000), 1);
  EXPECT_EQ(threads_worth_using(4, std::numeric_limits<double>::quiet_NaN()), 1);
}

TEST(AutoThreads, NonsenseInputsStillGiveOneThreadOrMore) {
  EXPECT_EQ(auto_threads(0, 1, 0.0), 1);  // hardware_concurrency() may answer 0
  EXPECT_EQ(auto_threads(4, 0, 0.0), 4);
  EXPECT_EQ(auto_threads(4, 1, -3.0), 4);
  EXPECT_EQ(auto_threads(4, 1, std::numeric_limits<double>::quiet_NaN()), 4);
}

}  // namespace
}  // namespace adh
