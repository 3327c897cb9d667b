// serve options: listen addresses, token file, JSON config file (flags win).
#include "server/config/serve_options.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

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
  EXPECT_THROW(apply_config_file(dir / "bad.json", o, ","), std::runtime_error);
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
