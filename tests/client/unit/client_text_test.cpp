// The client's pure functions (client/bars.hpp, cost.hpp, stats.hpp, csv_filter.hpp): what
// `adhpack wait` draws on a terminal, the question before a costly submission, a sweep's
// expansion as the daemon makes it, a plotted point's mean and standard error, `results --sweep
// --csv`'s row filter.
#include "client/bars.hpp"
#include "client/cost.hpp"
#include "client/csv_filter.hpp"
#include "client/stats.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>

namespace adh::client {
namespace {
using nlohmann::json;

TEST(ClientDuration, ReadsAsSecondsMinutesHoursDays) {
  EXPECT_EQ(duration(0), "0s");
  EXPECT_EQ(duration(42), "42s");
  EXPECT_EQ(duration(59.7), "1m00s");  // rounded, never "60s"
  EXPECT_EQ(duration(187), "3m07s");
  EXPECT_EQ(duration(7500), "2h05m");
  EXPECT_EQ(duration(90000), "1d01h");  // it read 25h00m
  EXPECT_EQ(duration(-1), "?");
  EXPECT_EQ(duration(std::nan("")), "?");
  EXPECT_EQ(duration(INFINITY), "?");
}

TEST(ClientProgressBar, FillsItsFractionOfTheCells) {
  EXPECT_EQ(progress_bar(0, 10), "[----------]");
  EXPECT_EQ(progress_bar(0.5, 10), "[#####-----]");
  EXPECT_EQ(progress_bar(1, 10), "[##########]");
  EXPECT_EQ(progress_bar(0.04, 10), "[----------]");  // nearest cell
  EXPECT_EQ(progress_bar(0.06, 10), "[#---------]");
  EXPECT_EQ(progress_bar(1.7, 4), "[####]");  // clamped
  EXPECT_EQ(progress_bar(-1, 4), "[----]");
  EXPECT_EQ(progress_bar(std::nan(""), 4), "[----]");
  EXPECT_EQ(progress_bar(0.5, 24).size(), 26u);
}

TEST(ClientBarLine, ShowsTheFractionAndEtaAndFitsTheTerminal) {
  const BarState half{12, "running", true, 0.5, 187.0, 1.2e-3};
  const std::string wide = bar_line(half, 100);
  EXPECT_EQ(wide, "job 12 running [####################--------------------]  50%  ETA 3m07s  t_sim 0.0012 s");
  // The bar keeps its length while the figures after it change.
  EXPECT_EQ(bar_line({12, "running", true, 0.98, 5.0, 4.21e-5}, 100).find(']'), wide.find(']'));
  EXPECT_EQ(bar_line({12, "running", true, 1.0, std::nullopt, 12.5}, 100).find(']'), wide.find(']'));
  EXPECT_LT(wide.size(), 100u);
  // Narrower: the bar shrinks first, then t_sim goes, then the bar.
  const std::string mid = bar_line(half, 70);
  EXPECT_LT(mid.size(), 70u) << mid;
  EXPECT_NE(mid.find("[#"), std::string::npos) << mid;
  EXPECT_NE(mid.find("t_sim"), std::string::npos) << mid;
  const std::string narrow = bar_line(half, 44);
  EXPECT_LT(narrow.size(), 44u) << narrow;
  EXPECT_NE(narrow.find("[#####-----]"), std::string::npos) << narrow;  // the smallest bar, 10 cells
  EXPECT_EQ(narrow.find("t_sim"), std::string::npos) << narrow;
  const std::string tiny = bar_line(half, 32);
  EXPECT_EQ(tiny.find('['), std::string::npos) << tiny;
  EXPECT_NE(tiny.find("50%"), std::string::npos) << tiny;
  for (int columns = 20; columns <= 200; ++columns) EXPECT_LT(bar_line(half, columns).size(), static_cast<std::size_t>(columns));
  // Fraction 0 and 1.
  const std::string start = bar_line({7, "running", true, 0.0, 3600.0, 0.0}, 80);
  EXPECT_NE(start.find("[" + std::string(10, '-')), std::string::npos) << start;
  EXPECT_EQ(start.find('#'), std::string::npos) << start;
  EXPECT_NE(start.find("  0%  ETA 1h00m"), std::string::npos) << start;
  const std::string end = bar_line({7, "running", true, 1.0, 0.0, 0.0}, 80);
  EXPECT_EQ(end.find("-]"), std::string::npos) << end;
  EXPECT_NE(end.find("100%  ETA 0s"), std::string::npos) << end;
  // No ETA yet; no progress yet.
  EXPECT_NE(bar_line({7, "running", true, 0.25, std::nullopt, 0.0}, 80).find("ETA ?"), std::string::npos);
  const std::string starting = bar_line({7, "running", false, 0, std::nullopt, 0}, 80);
  EXPECT_EQ(starting.rfind("job 7 starting [---", 0), 0u) << starting;
  EXPECT_EQ(starting.back(), ']') << starting;
  EXPECT_EQ(starting.find('%'), std::string::npos) << starting;
}

TEST(ClientRedraw, ReplacesTheBlockInPlace) {
  EXPECT_EQ(redraw(0, {"a", "b"}), "a\nb");                  // nothing drawn yet: draw only
  EXPECT_EQ(redraw(2, {"c", "d", "e"}), "\r\033[1A\033[Jc\nd\ne");  // up to the block's first line, clear, draw
  EXPECT_EQ(redraw(1, {"f"}), "\r\033[Jf");
  EXPECT_EQ(redraw(3, {}), "\r\033[2A\033[J");  // clear only
  EXPECT_EQ(redraw(0, {}), "");
}

TEST(ClientHumanDuration, SaysTheUnits) {
  EXPECT_EQ(human_duration(45), "45 s");
  EXPECT_EQ(human_duration(750), "12 min 30 s");
  EXPECT_EQ(human_duration(3600), "1 h 00 min");
  EXPECT_EQ(human_duration(7500), "2 h 05 min");
  EXPECT_EQ(human_duration(3 * 86400), "3.0 days");
  EXPECT_EQ(human_duration(-5), "an unknown time");
}

TEST(ClientCostText, OneJobAndASweep) {
  EXPECT_EQ(cost_text({1, 7500, 22200, 7500}), "expected to take 2 h 05 min of wall time (at most 6 h 10 min)");
  EXPECT_EQ(cost_text({1, 600, 600, 600}), "expected to take 10 min 00 s of wall time");
  EXPECT_EQ(cost_text({12, 11400, 32400, 1200}),
            "12 jobs, expected to take 3 h 10 min of run time in all (the longest 20 min 00 s; at most 9 h 00 min)");
}

Decision ask(const Cost& c, bool yes, bool interactive, const std::string& typed, std::string* shown = nullptr) {
  std::istringstream in(typed);
  std::ostringstream out;
  const Decision d = decide(c, kConfirmAboveS, yes, interactive, in, out);
  if (shown) *shown = out.str();
  return d;
}

TEST(ClientDecide, AsksAboveTheThresholdOnlyAndRefusesWithoutATerminal) {
  const Cost small{1, 600, 1800, 600}, big{1, 7500, 22200, 7500};
  std::string shown;
  EXPECT_EQ(ask(small, false, true, "", &shown), Decision::submit);
  EXPECT_TRUE(shown.empty()) << "a small job asks nothing: " << shown;
  EXPECT_EQ(ask(small, false, false, ""), Decision::submit);
  EXPECT_EQ(ask({1, kConfirmAboveS, kConfirmAboveS, kConfirmAboveS}, false, false, ""), Decision::submit);  // at it: no question
  EXPECT_EQ(ask(big, true, false, "", &shown), Decision::submit);  // --yes
  EXPECT_TRUE(shown.empty());
  EXPECT_EQ(ask(big, false, false, "y\n", &shown), Decision::refused);  // no terminal: refused, nothing read
  EXPECT_TRUE(shown.empty());
  EXPECT_EQ(ask(big, false, true, "y\n", &shown), Decision::submit);
  EXPECT_NE(shown.find("This job is expected to take 2 h 05 min of wall time (at most 6 h 10 min), above the 1 h 00 min"),
            std::string::npos) << shown;
  EXPECT_NE(shown.find("Submit it? [y/N] "), std::string::npos) << shown;
  EXPECT_EQ(ask(big, false, true, " YES \n"), Decision::submit);
  EXPECT_EQ(ask(big, false, true, "n\n"), Decision::declined);
  EXPECT_EQ(ask(big, false, true, "\n"), Decision::declined);  // the default is no
  EXPECT_EQ(ask(big, false, true, "yep\n"), Decision::declined);
  EXPECT_EQ(ask(big, false, true, ""), Decision::declined);  // end of input
  EXPECT_EQ(ask({8, 4000, 4000, 500}, false, true, "n\n", &shown), Decision::declined);
  EXPECT_NE(shown.find("This sweep: 8 jobs, expected to take 1 h 06 min of run time in all"), std::string::npos) << shown;
}

TEST(ClientCostKey, ReplicasOfAPointCostTheSame) {
  const json a = {{"scene", "deposition"}, {"seed", 5}, {"label", "x"}, {"deposition", {{"adhesion_number", 3}}}};
  json b = a, c = a;
  b["seed"] = 6;
  b["label"] = "y";
  c["deposition"]["adhesion_number"] = 10;
  EXPECT_EQ(cost_key(a), cost_key(b)) << "replicas cost the same";
  EXPECT_NE(cost_key(a), cost_key(c));
}

TEST(ClientMeanError, StandardErrorOfTheMeanAndNoneForOneRun) {
  const MeanError none = mean_error({});
  EXPECT_EQ(none.n, 0u);
  EXPECT_TRUE(std::isnan(none.mean));
  const MeanError one = mean_error({0.5});
  EXPECT_EQ(one.n, 1u);
  EXPECT_DOUBLE_EQ(one.mean, 0.5);
  EXPECT_TRUE(std::isnan(one.standard_error)) << "n = 1 has no standard error";
  const MeanError three = mean_error({0.50, 0.52, 0.54});
  EXPECT_EQ(three.n, 3u);
  EXPECT_NEAR(three.mean, 0.52, 1e-15);
  EXPECT_NEAR(three.standard_error, 0.02 / std::sqrt(3.0), 1e-15);  // sample sd 0.02
}

TEST(ClientKeepCsvRows, KeepsTheRowsOfTheJobsAskedForByteForByte) {
  const std::string csv =
      "job_id,scene,label\r\n"
      "1,deposition,plain\r\n"
      "2,deposition,\"a, quoted\r\nlabel with \"\"quotes\"\"\"\r\n"
      "3,collision,x\r\n"
      "4,deposition,y\r\n";
  EXPECT_EQ(keep_csv_rows(csv, {2, 4}), "job_id,scene,label\r\n2,deposition,\"a, quoted\r\nlabel with \"\"quotes\"\"\"\r\n4,deposition,y\r\n");
  EXPECT_EQ(keep_csv_rows(csv, {}), "job_id,scene,label\r\n");
  bool more = false;
  EXPECT_EQ(keep_csv_rows(csv, {1, 3, 4}, 2, &more), "job_id,scene,label\r\n1,deposition,plain\r\n3,collision,x\r\n");
  EXPECT_TRUE(more);
  keep_csv_rows(csv, {1, 3}, 2, &more);
  EXPECT_FALSE(more);
  EXPECT_EQ(keep_csv_rows("job_id\n7\n", {7}), "job_id\n7\n");  // LF only, no trailing quote games
}

}  // namespace
}  // namespace adh::client
