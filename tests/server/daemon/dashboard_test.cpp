// The dashboard's static files through the real handler (same request policy as the API), and
// the packing encoder of GET /v1/results/{id}/packing against the layout it documents.
#include "server/http/dashboard.hpp"
#include "server/http/handler.hpp"
#include "server/jobs/job_manager.hpp"
#include "server/http/packing.hpp"

#include "common/api/job_spec.hpp"
#include "common/scene/runner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include "tests/support/scratch.hpp"

#include <filesystem>
#include <fstream>

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct Dir : adh::test::TempDir {
  Dir() : TempDir("dashboard") {}
  void write(const std::string& name, const std::string& text) const { std::ofstream(path / name, std::ios::binary) << text; }
};

struct Harness {
  Dir dir;
  adh::store::Store store{dir.path / "adhpack.sqlite"};
  adh::jobs::JobManager jobs{store, dir.path / "snapshots", 1, 10,
                             [](const json&, const adh::scene::RunControl&) { return adh::scene::RunOutcome{}; }};
  adh::http::SchemaSet schemas;
  adh::http::AppContext ctx{store, jobs, schemas, std::string("secret"),
                            [](const json& raw) { return adh::api::normalize_job_spec(raw); },
                            [](const json& s) { return adh::api::spec_hash(s, "test"); }, "test", nullptr,
                            {false}, {0}, {}};
  adh::http::Response get(const std::string& target, std::map<std::string, std::string> headers = {}) {
    return adh::http::handle({"GET", target, std::move(headers), ""}, ctx);
  }
};

std::string header(const adh::http::Response& r, const std::string& name) {
  for (const auto& [k, v] : r.headers)
    if (k == name) return v;
  return {};
}

TEST(Dashboard, ServesItsPageAndAssetsWithAPolicyThatKeepsOtherOriginsOut) {
  Dir bundle;
  bundle.write("index.html", "<!doctype html><title>x</title>");
  bundle.write("app.js", "export {};");
  bundle.write("app.css", "body{}");
  fs::create_directories(bundle.path / "sub");
  bundle.write("sub/secret.js", "no");
  const auto assets = adh::http::load_dashboard(bundle.path);
  ASSERT_TRUE(assets);
  Harness hs;
  hs.ctx.dashboard = &*assets;

  const auto page = hs.get("/");
  ASSERT_EQ(page.status, 200);
  EXPECT_EQ(page.content_type, "text/html; charset=utf-8");
  EXPECT_EQ(page.body, "<!doctype html><title>x</title>");
  const std::string csp = header(page, "Content-Security-Policy");
  EXPECT_NE(csp.find("script-src 'self'"), std::string::npos) << csp;
  EXPECT_NE(csp.find("frame-ancestors 'none'"), std::string::npos) << csp;
  EXPECT_EQ(header(page, "X-Content-Type-Options"), "nosniff");

  const auto js = hs.get("/dashboard/app.js");
  ASSERT_EQ(js.status, 200);
  EXPECT_EQ(js.content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(js.body, "export {};");
  EXPECT_EQ(hs.get("/dashboard/app.css").content_type, "text/css; charset=utf-8");

  // Only the flat bundle: no sub-folder, no path out of it, however it is spelled.
  for (const char* bad : {"/dashboard/sub/secret.js", "/dashboard/../adhpack.sqlite", "/dashboard/%2e%2e/adhpack.sqlite",
                          "/dashboard/", "/dashboard/nothing.js"})
    EXPECT_EQ(hs.get(bad).status, 404) << bad;

  // The request policy holds for the page as for the API: a rebinding name gets nothing.
  EXPECT_EQ(hs.get("/", {{"host", "evil.example:8080"}}).status, 421);
  EXPECT_EQ(hs.get("/", {{"host", "127.0.0.1:8080"}}).status, 200);
  // The page is read-only: no write reaches it, and the API's token rule is untouched.
  EXPECT_EQ(adh::http::handle({"POST", "/", {{"authorization", "Bearer secret"}}, ""}, hs.ctx).status, 405);
  EXPECT_EQ(adh::http::handle({"POST", "/v1/jobs", {{"content-type", "application/json"}}, "{}"}, hs.ctx).status, 401);
}

TEST(Dashboard, WithoutItsFilesTheRootSaysHowToGetThem) {
  Harness hs;
  const auto r = hs.get("/");
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.content_type, "application/problem+json");
  EXPECT_NE(json::parse(r.body)["detail"].get<std::string>().find("--dashboard-dir"), std::string::npos);
  EXPECT_EQ(hs.get("/healthz").status, 200);  // the API is unaffected
}

TEST(Dashboard, FindsAGivenFolderTheInstalledCopyOrTheBuildTree) {
  Dir prefix, build;
  fs::create_directories(prefix.path / "bin");
  fs::create_directories(prefix.path / "share/adhpack/dashboard");
  const auto exe = prefix.path / "bin/adhpackd";
  EXPECT_TRUE(adh::http::find_dashboard_dir({}, exe, build.path).empty());  // no index.html anywhere
  build.write("index.html", "b");
  EXPECT_EQ(adh::http::find_dashboard_dir({}, exe, build.path), build.path);
  std::ofstream(prefix.path / "share/adhpack/dashboard/index.html") << "i";
  EXPECT_EQ(adh::http::find_dashboard_dir({}, exe, build.path), prefix.path / "share/adhpack/dashboard");
  EXPECT_EQ(adh::http::find_dashboard_dir(build.path, exe, {}), build.path);
  EXPECT_TRUE(adh::http::find_dashboard_dir(prefix.path / "bin", exe, build.path).empty());  // given, but no page
}

float f32_at(const std::string& b, std::size_t at) {
  float f;
  std::memcpy(&f, b.data() + at, 4);
  return f;
}
std::uint32_t u32_at(const std::string& b, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

TEST(Packing, LayoutHoldsPositionsRadiiContactNumbersAndTheSlab) {
  adh::snapshot::Snapshot s;
  s.box_side_m = 1e-4;
  s.box_height_m = 2.5e-4;
  s.position_m = {{1e-5, 2e-5, 3e-5}, {4e-5, 5e-5, 6e-5}, {7e-5, 8e-5, 9e-5}, {1.5e-5, 1.5e-5, 1e-4}};
  s.radius_m = {5e-6, 5e-6, 5.5e-6, 4.5e-6};
  s.contacts = {{0, 1}, {0, 2}, {1, 2}};  // a triangle; sphere 3 touches nothing (a rattler)
  const auto b = adh::http::encode_packing(s, adh::http::MeasurementSlab{2e-5, 1.2e-4});
  const std::size_t n = 4;
  ASSERT_EQ(b.size(), 32 + 17 * n);
  EXPECT_EQ(b.substr(0, 8), "ADHPACK1");
  EXPECT_EQ(u32_at(b, 8), n);
  EXPECT_EQ(u32_at(b, 12), 32u);
  EXPECT_FLOAT_EQ(f32_at(b, 16), 1e-4f);
  EXPECT_FLOAT_EQ(f32_at(b, 20), 2.5e-4f);
  EXPECT_FLOAT_EQ(f32_at(b, 24), 2e-5f);
  EXPECT_FLOAT_EQ(f32_at(b, 28), 1.2e-4f);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(f32_at(b, 32 + 12 * i + 4 * k), static_cast<float>(s.position_m[i][k]));
    EXPECT_FLOAT_EQ(f32_at(b, 32 + 12 * n + 4 * i), static_cast<float>(s.radius_m[i]));
  }
  const std::uint8_t z[] = {2, 2, 2, 0};
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(static_cast<std::uint8_t>(b[32 + 16 * n + i]), z[i]) << i;

  const auto no_slab = adh::http::encode_packing(s, std::nullopt);
  EXPECT_TRUE(std::isnan(f32_at(no_slab, 24)) && std::isnan(f32_at(no_slab, 28)));
}

TEST(Packing, AMalformedContactListIsAnErrorNotAWrongPicture) {
  adh::snapshot::Snapshot s;
  s.position_m = {{0, 0, 0}, {1, 0, 0}};
  s.radius_m = {0.5, 0.5};
  s.contacts = {{0, 7}};
  EXPECT_THROW(adh::http::encode_packing(s, std::nullopt), std::runtime_error);
  s.contacts = {{0, 1}, {0, 1}};
  EXPECT_THROW(adh::http::encode_packing(s, std::nullopt), std::runtime_error);
  s.contacts = {};
  s.radius_m = {0.5};
  EXPECT_THROW(adh::http::encode_packing(s, std::nullopt), std::runtime_error);
}

}  // namespace
