// deploy/quickstart.sh end to end, on binaries already built (SKIP_DEPS=1 SKIP_BUILD=1), with a
// small sweep in place of the demo's: its preferred port is held by another server (one that is
// not adhpackd, on a free port of this test's choosing, never 8080 itself), so it must take a free
// port, put the jobs in its own data directory, say where that is and that it stopped its
// daemon, and end with hints that work -- the test runs them. A PORT that is named and busy stops
// it before anything is submitted.
#include "tests/client/cli/cli_helpers.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <regex>
#include <sstream>

#ifndef ADH_BINARY_DIR
#error "ADH_BINARY_DIR must name the build tree"
#endif

namespace adh::cli_test {
namespace {
using nlohmann::json;

std::string read_file(const fs::path& p) {
  std::ifstream f(p);
  return {std::istreambuf_iterator<char>(f), {}};
}

// Three depositions that settle in seconds with a bed ~20 r_p tall, so each reports φ and Z.
json small_sweep() {
  return {{"label", "quickstart test"},
          {"base",
           {{"scene", "deposition"},
            {"seed", 1},
            {"particles", {{"count", 60}, {"radius_um", 5}}},
            {"deposition", {{"box_side_radii", 5}, {"insertion", "column"}, {"initial_volume_fraction", 0.2}}},
            {"fidelity", {{"preset", "draft"}}}}},
          {"axes", {{"adhesion_number", {5.0, 20.0, 50.0}}}}};
}

struct Quickstart {
  fs::path dir = temp_dir("quickstart");
  fs::path data = dir / "data";
  std::string sweep;
  Quickstart() {
    sweep = (dir / "sweep.json").string();
    std::ofstream(sweep) << small_sweep().dump(2);
  }
  ~Quickstart() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  RunResult run_script(std::map<std::string, std::string> env) const {
    env.insert({{"SKIP_DEPS", "1"}, {"SKIP_BUILD", "1"}, {"BUILD_DIR", ADH_BINARY_DIR}, {"ADHPACK_DATA", data.string()},
                {"SWEEP", sweep}, {"HOME", dir.string()}, {"XDG_CONFIG_HOME", (dir / "xdg").string()}});
    return run("/bin/bash", {std::string(ADH_SOURCE_DIR) + "/deploy/quickstart.sh"}, env, 600);
  }
};

const char* const kOtherServer =
    "HTTP/1.1 200 OK\r\nServer: nginx\r\nContent-Type: text/html\r\nContent-Length: 20\r\nConnection: close\r\n\r\n"
    "<html>welcome</html>";

TEST(Quickstart, TakesAFreePortBesideABusyOneAndEndsWithHintsThatWork) {
  Quickstart q;
  FakeServer busy(kOtherServer);  // holds the preferred port
  const std::string busy_port = busy.url().substr(busy.url().rfind(':') + 1);
  const auto r = q.run_script({{"PREFERRED_PORT", busy_port}});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("127.0.0.1:" + busy_port + " is already in use; the demo daemon takes a free port instead"),
            std::string::npos) << r.err;
  // Its own database holds the sweep: 3 results, each with φ and Z.
  ASSERT_TRUE(fs::exists(q.data / "adhpack.sqlite"));
  EXPECT_NE(r.out.find("== phi and Z of the stored deposition runs"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("quickstart test"), std::string::npos) << "the label in the results table:\n" << r.out;
  // It ends with a summary a person reads: phi and Z per Ad, and that it is a smoke test.
  const auto summary = r.out.find("== in short ==");
  ASSERT_NE(summary, std::string::npos) << r.out;
  EXPECT_TRUE(std::regex_search(r.out.substr(summary), std::regex(R"(Ad \S+\s+phi 0\.\d{3} \+- \S+\s+Z \d\.\d\d)"))) << r.out.substr(summary);
  EXPECT_NE(r.out.find("smoke test", summary), std::string::npos);
  // It says that it stopped its daemon and where the data is.
  EXPECT_NE(r.err.find("stopped the demo adhpackd"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Its data stays in " + fs::canonical(q.data).string()), std::string::npos) << r.err;
  for (const char* plot : {"phi_z_vs_ad.svg", "eos.svg", "phase.svg"}) {
    const auto svg = read_file(q.data / "plots" / plot);
    EXPECT_NE(svg.find("<svg"), std::string::npos) << plot;
    EXPECT_NO_THROW(XmlReader(svg).parse()) << plot;
  }
  // The hints: start the daemon again as printed, then list the results as printed.
  std::smatch serve, results;
  ASSERT_TRUE(std::regex_search(r.err, serve, std::regex(R"(\n  (\S+/adhpackd) serve --data (\S+) --listen 127\.0\.0\.1:(\d+) &)")))
      << r.err;
  ASSERT_TRUE(std::regex_search(r.err, results, std::regex(R"(\n  ADHPACK_URL=(\S+) (\S+/adhpack) results --scene deposition)")))
      << r.err;
  EXPECT_NE(serve[3].str(), busy_port);
  const auto log = q.dir / "again.log";
  pid_t pid = spawn_logged({serve[1].str(), "serve", "--data", serve[2].str(), "--listen", "127.0.0.1:" + serve[3].str()}, log);
  wait_until_ready(pid, log, [&] { return run(results[2].str(), {"--url", results[1].str(), "health"}).code == 0; },
                   std::chrono::milliseconds(100));
  const auto listed = run(results[2].str(), {"--json", "results", "--scene", "deposition"}, {{"ADHPACK_URL", results[1].str()}});
  adh::test::stop_process(pid, SIGTERM);
  ASSERT_EQ(listed.code, 0) << listed.err;
  const json items = json::parse(listed.out);
  ASSERT_EQ(items.size(), 3u) << listed.out;
  for (const auto& it : items) {
    EXPECT_TRUE(it["phi"].is_number()) << it.dump();
    EXPECT_TRUE(it["z_mean"].is_number()) << it.dump();
    EXPECT_EQ(it["label"], "quickstart test");
  }
}

TEST(Quickstart, ANamedBusyPortStopsItBeforeAnythingIsSubmitted) {
  Quickstart q;
  FakeServer busy(kOtherServer);
  const std::string busy_port = busy.url().substr(busy.url().rfind(':') + 1);
  const auto r = q.run_script({{"PORT", busy_port}});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("127.0.0.1:" + busy_port + " is already in use"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(q.data / "adhpack.sqlite"));
}

}  // namespace
}  // namespace adh::cli_test
