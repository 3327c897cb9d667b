// serve options: listen addresses, token file, JSON config file (flags win).
#include "server/config/serve_options.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include <nlohmann/json.hpp>

using namespace adh::server;
namespace fs = std::filesystem;

TEST(ServeOptions, ParsesListenAddresses) {
  auto a = parse_listen("127.0.0.1:8080");
  EXPECT_EQ(a.host, "127.0.0.1");
  EXPECT_EQ(a.port, 8080);
  EXPECT_EQ(parse_listen("[::1]:0").host, "::1");
  EXPECT_EQ(parse_listen("localhost:9").host, "127.0.0.1");
  for (const char* bad : {"8080", ":80", "host:", "host:99999", "host:8x", "[::1]80"})
    EXPECT_THROW(parse_listen(bad), std::invalid_argument) << bad;
}

TEST(ServeOptions, ConfigFileAppliesWhereNoFlagWasGiven) {
  const auto dir = fs::temp_directory_path() / ("adh-config-" + std::to_string(std::random_device{}()));
  fs::create_directories(dir);
  std::ofstream(dir / "c.json") << R"({"listen": "0.0.0.0:9000", "workers": 3, "log_level": "debug"})";
  ServeOptions o;
  o.workers = 8;
  apply_config_file(dir / "c.json", o, ",workers,");
  EXPECT_EQ(o.listen, "0.0.0.0:9000");
  EXPECT_EQ(o.workers, 8);  // given on the command line
  EXPECT_EQ(o.log_level, "debug");
  std::ofstream(dir / "bad.json") << R"({"listen": "x:1", "colour": "red"})";
  try {
    apply_config_file(dir / "bad.json", o, ",");
    ADD_FAILURE() << "an unknown key was accepted";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("unknown key 'colour'"), std::string::npos) << what;
    EXPECT_NE(what.find("the keys it may hold: listen, data, workers"), std::string::npos) << what;
  }
  std::ofstream(dir / "token") << "  abc123 \n";
  EXPECT_EQ(read_token_file(dir / "token"), "abc123");
  std::ofstream(dir / "empty") << "\n";
  EXPECT_THROW(read_token_file(dir / "empty"), std::runtime_error);
  fs::remove_all(dir);
}

TEST(ServeOptions, ExampleConfigOfDeployIsAccepted) {
  ServeOptions o;
  apply_config_file(fs::path(ADH_SOURCE_DIR) / "deploy" / "adhpackd.example.json", o, ",");
  EXPECT_EQ(o.listen, "127.0.0.1:8080");
  EXPECT_EQ(o.data, "/var/lib/adhpack");
}

TEST(ServeOptions, ExposureWithoutTokenIsFlaggedBeyondLoopbackOnly) {
  EXPECT_FALSE(exposed_without_token(parse_listen("127.0.0.1:8080"), false));
  EXPECT_FALSE(exposed_without_token(parse_listen("127.0.0.2:8080"), false));  // all of 127/8 is loopback
  EXPECT_FALSE(exposed_without_token(parse_listen("[::1]:8080"), false));
  EXPECT_TRUE(exposed_without_token(parse_listen("0.0.0.0:8080"), false));
  EXPECT_TRUE(exposed_without_token(parse_listen("[::]:8080"), false));
  EXPECT_TRUE(exposed_without_token(parse_listen("10.0.0.5:8080"), false));
  EXPECT_FALSE(exposed_without_token(parse_listen("0.0.0.0:8080"), true));
}

TEST(ServeOptions, ConfigFileListsAllowedHostsAndOrigins) {
  const auto dir = fs::temp_directory_path() / ("adh-config-" + std::to_string(std::random_device{}()));
  fs::create_directories(dir);
  std::ofstream(dir / "c.json") << R"({"allowed_hosts": ["lab-server", "lab-server.example.org"],
                                      "allowed_origins": ["http://notebook:8888"]})";
  ServeOptions o;
  apply_config_file(dir / "c.json", o, ",");
  EXPECT_EQ(o.allowed_hosts, (std::vector<std::string>{"lab-server", "lab-server.example.org"}));
  EXPECT_EQ(o.allowed_origins, (std::vector<std::string>{"http://notebook:8888"}));
  std::ofstream(dir / "bad.json") << R"({"allowed_hosts": "lab-server"})";
  EXPECT_THROW(apply_config_file(dir / "bad.json", o, ","), std::runtime_error) << "a list, not a string";
  fs::remove_all(dir);
}

// dashboard_dir is a config key like the others (the flag --dashboard-dir wins over it); a value
// that is not a directory is refused at start with the key's name.
TEST(ServeOptions, ConfigFileNamesTheDashboardDir) {
  const auto dir = fs::temp_directory_path() / ("adh-config-" + std::to_string(std::random_device{}()));
  fs::create_directories(dir / "bundle");
  std::ofstream(dir / "c.json") << nlohmann::json{{"dashboard_dir", (dir / "bundle").string()}}.dump();
  ServeOptions o;
  apply_config_file(dir / "c.json", o, ",");
  EXPECT_EQ(o.dashboard_dir, dir / "bundle");
  EXPECT_NO_THROW(validate_dashboard_dir(o));
  ServeOptions flagged;
  flagged.dashboard_dir = "/from/the/flag";
  apply_config_file(dir / "c.json", flagged, ",dashboard_dir,");
  EXPECT_EQ(flagged.dashboard_dir, "/from/the/flag") << "a flag wins over the file";
  std::ofstream(dir / "missing.json") << nlohmann::json{{"dashboard_dir", (dir / "nowhere").string()}}.dump();
  apply_config_file(dir / "missing.json", o, ",");
  try {
    validate_dashboard_dir(o);
    ADD_FAILURE() << "a dashboard_dir that does not exist was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("dashboard_dir '" + (dir / "nowhere").string() + "' is not a directory"), std::string::npos)
        << e.what();
  }
  std::ofstream(dir / "bad.json") << R"({"dashboard_dir": 7})";
  EXPECT_THROW(apply_config_file(dir / "bad.json", o, ","), std::runtime_error) << "a number, not a path";
  fs::remove_all(dir);
}

// docs/lab-admin.md's table of config keys lists exactly the keys the daemon accepts, each with
// its flag; the example config of deploy/ uses only those keys.
TEST(ServeOptions, LabAdminDocumentsEveryConfigKey) {
  std::ifstream doc(fs::path(ADH_SOURCE_DIR) / "docs" / "lab-admin.md");
  ASSERT_TRUE(doc) << "docs/lab-admin.md";
  std::set<std::string> documented;
  bool in_section = false;
  for (std::string line; std::getline(doc, line);) {
    if (line.rfind("## ", 0) == 0) in_section = line == "## Configuration keys";
    if (!in_section || line.rfind("| `", 0) != 0) continue;
    const auto end = line.find('`', 3);
    ASSERT_NE(end, std::string::npos) << line;
    documented.insert(line.substr(3, end - 3));
    EXPECT_NE(line.find("| `--"), std::string::npos) << "no flag for " << line;
  }
  const auto& keys = config_file_keys();
  const std::set<std::string> accepted(keys.begin(), keys.end());
  EXPECT_EQ(documented, accepted) << "docs/lab-admin.md, section 'Configuration keys', against config_file_keys()";
  std::ifstream example(fs::path(ADH_SOURCE_DIR) / "deploy" / "adhpackd.example.json");
  const auto j = nlohmann::json::parse(example);
  for (const auto& [k, v] : j.items()) EXPECT_TRUE(accepted.count(k)) << k;
}

// max_connections and max_connections_per_client come from the file where no flag set them, and
// a value outside its range is refused naming the key, its flag and the range.
TEST(ServeOptions, ConnectionLimitsAreConfigKeysCheckedAgainstTheirRanges) {
  const auto dir = fs::temp_directory_path() / ("adh-config-" + std::to_string(std::random_device{}()));
  fs::create_directories(dir);
  std::ofstream(dir / "c.json") << R"({"max_connections": 2000, "max_connections_per_client": 300})";
  ServeOptions o;
  EXPECT_EQ(o.max_connections, 512);
  EXPECT_EQ(o.max_connections_per_client, 32);
  apply_config_file(dir / "c.json", o, ",");
  EXPECT_EQ(o.max_connections, 2000);
  EXPECT_EQ(o.max_connections_per_client, 300);
  EXPECT_NO_THROW(validate_connection_limits(o));
  auto refusal = [](ServeOptions x) {
    try {
      validate_connection_limits(x);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  ServeOptions none = o;
  none.max_connections = 0;
  EXPECT_NE(refusal(none).find("max_connections (--max-connections) = 0 is outside [1, 65536]"), std::string::npos)
      << refusal(none);
  ServeOptions wide = o;
  wide.max_connections_per_client = 2001;  // more than the total
  EXPECT_NE(refusal(wide).find("max_connections_per_client (--max-connections-per-client) = 2001 is outside [1, "
                               "max_connections = 2000]"),
            std::string::npos)
      << refusal(wide);
  fs::remove_all(dir);
}

// worker_nice comes from the file where no flag set it (default kDefaultWorkerNice), and a value
// outside 0 to 19 is refused naming the key, its flag and the range.
TEST(ServeOptions, WorkerNiceIsAConfigKeyCheckedAgainstItsRange) {
  const auto dir = fs::temp_directory_path() / ("adh-config-" + std::to_string(std::random_device{}()));
  fs::create_directories(dir);
  std::ofstream(dir / "c.json") << R"({"worker_nice": 19})";
  ServeOptions o;
  EXPECT_EQ(o.worker_nice, adh::server::limits::kDefaultWorkerNice);
  apply_config_file(dir / "c.json", o, ",");
  EXPECT_EQ(o.worker_nice, 19);
  EXPECT_NO_THROW(validate_worker_nice(o));
  for (int bad : {-1, 20}) {
    ServeOptions x = o;
    x.worker_nice = bad;
    std::string what = "accepted";
    try {
      validate_worker_nice(x);
    } catch (const std::invalid_argument& e) {
      what = e.what();
    }
    EXPECT_NE(what.find("worker_nice (--worker-nice) = " + std::to_string(bad) + " is outside [0, 19]"), std::string::npos)
        << what;
  }
  fs::remove_all(dir);
}
