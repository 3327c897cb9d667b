// The request handler without sockets: a real ledger in a temp directory, a fake runner that
// answers with a real engine result (collisions run as given, depositions from one small real run).
#include "server/http/handler.hpp"
#include "server/jobs/job_manager.hpp"
#include "server/config/limits.hpp"
#include "server/http/problem.hpp"
#include "server/http/query.hpp"
#include "server/http/result_json.hpp"

#include "common/api/job_spec.hpp"
#include "common/api/schema.hpp"
#include "common/scene/fidelity.hpp"
#include "common/scene/runner.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <stdexcept>
#include <thread>
#include "eos/eos.hpp"

#include <chrono>
#include <functional>
#include <cmath>

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// How long a test waits for a job of the fake runner to succeed, in 10 ms ticks: the first one runs the real
// deposition below, a fraction of a second alone, several seconds under AddressSanitizer on a loaded machine.
constexpr int kSucceedWaitTicks = 6000;

// The result of a real deposition (ten 1 µm spheres at draft, a fraction of a second), as the ledger
// stores it: the fake runners below start from it rather than from an object typed by hand, so
// the handler is tested on the members and shapes the engine writes (schemas/v1/result.schema.json).
const json& real_deposition_result() {
  static const json result = [] {
    const json spec = adh::api::normalize_job_spec({{"scene", "deposition"},
                                                    {"seed", 2},
                                                    {"particles", {{"count", 10}, {"radius_um", 1}}},
                                                    {"deposition", {{"adhesion_number", 10}}},
                                                    {"fidelity", {{"preset", "draft"}}}});
    const adh::scene::RunOutcome out = adh::scene::run_job(spec, {});
    if (out.status != adh::scene::RunStatus::succeeded) throw std::runtime_error("the real deposition failed: " + out.error);
    return json::parse(out.result.dump());
  }();
  return result;
}

// The real result as a run of `spec` that measured φ and Z: the spec's Ad, size, material, seed and
// preset (with the preset's bounds, as the engine writes them), a measured bed.
json deposition_result_for(const json& spec, double phi, double z) {
  json r = real_deposition_result();
  r["ad"] = spec["deposition"]["adhesion_number"];
  r["radius_um"] = spec["particles"]["radius_um"];
  r["work_of_adhesion_mJ_m2"] = spec["material"]["work_of_adhesion_mJ_m2"];
  r["provenance"]["seed"] = spec["seed"];
  r["phi"] = phi;
  r["z_mean"] = z;
  r["analysis_valid"] = true;
  r["analysis_reason"] = "";
  const std::string preset = spec["fidelity"]["preset"];
  const adh::scene::ErrorBound bound = adh::scene::preset_error_bound(preset);
  r["model"]["fidelity"]["preset"] = preset;
  r["uncertainty"]["fidelity"]["preset"] = preset;
  r["uncertainty"]["fidelity"]["phi"] = r["phi_fidelity_bound"] = bound.phi;
  r["uncertainty"]["fidelity"]["z_mean"] = r["z_fidelity_bound"] = bound.z_mean;
  return r;
}

// The violations of a served result document against the daemon's own result schema.
std::string result_violations(const adh::http::SchemaSet& schemas, const json& result) {
  std::string out;
  for (const auto& e : schemas.validate("result", result)) out += e.pointer + ": " + e.message + "\n";
  return out;
}

struct Harness {
  fs::path dir;
  std::unique_ptr<adh::store::Store> store;
  std::unique_ptr<adh::jobs::JobManager> jobs;
  adh::http::SchemaSet schemas;
  std::unique_ptr<adh::http::AppContext> ctx;

  using Runner = std::function<adh::scene::RunOutcome(const json&, const adh::scene::RunControl&)>;
  // φ and Z differ by seed, so a sweep's replicas have a spread (0.01 in φ per seed); a collision
  // or a pull-off is run for real (milliseconds).
  static adh::scene::RunOutcome by_seed(const json& spec, const adh::scene::RunControl& control) {
    if (spec["scene"] != "deposition") return adh::scene::run_job(spec, control);
    adh::scene::RunOutcome o;
    o.status = adh::scene::RunStatus::succeeded;
    const double seed = spec.value("seed", 0.0);
    o.result = deposition_result_for(spec, 0.5 + 0.01 * seed, 4.0 + 0.1 * seed);
    return o;
  }

  explicit Harness(std::optional<std::string> token = std::nullopt, std::size_t max_queue = 100, Runner runner = by_seed) {
    dir = fs::temp_directory_path() / ("adh-handler-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir);
    store = std::make_unique<adh::store::Store>(dir / "adhpack.sqlite");
    jobs = std::make_unique<adh::jobs::JobManager>(
        *store, dir / "snapshots", 1, max_queue, std::move(runner));
    const std::string version(adh::api::code_version());
    ctx.reset(new adh::http::AppContext{*store, *jobs, schemas, token,
                                        [](const json& raw) { return adh::api::normalize_job_spec(raw); },
                                        [version](const json& s) { return adh::api::spec_hash(s, version); },
                                        version, [](const json& s) { return adh::scene::dry_run(s, 1); },
                                        {false}, {0}, {}});
  }
  ~Harness() {
    jobs.reset();
    store.reset();
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  // As a client library sends it: a body comes with Content-Type: application/json unless told.
  adh::http::Response call(const std::string& method, const std::string& target, const std::string& body = "",
                           std::map<std::string, std::string> headers = {}) {
    if (!body.empty()) headers.emplace("content-type", "application/json");
    return call_bare(method, target, body, std::move(headers));
  }
  // Exactly these headers.
  adh::http::Response call_bare(const std::string& method, const std::string& target, const std::string& body,
                                std::map<std::string, std::string> headers) {
    adh::http::Request r{method, target, std::move(headers), body};
    return adh::http::handle(r, *ctx);
  }
};

json collision() { return {{"scene", "collision"}, {"collision", {{"velocity_m_s", 0.5}}}}; }

bool has_pointer(const adh::http::Response& r, const std::string& pointer) {
  auto j = json::parse(r.body);
  for (const auto& e : j["errors"])
    if (e["pointer"] == pointer) return true;
  return false;
}

}  // namespace

TEST(Cursor, RoundTripsAndRejectsTampering) {
  using namespace adh::http;
  const auto c = encode_cursor("jobs", 42, "state=queued");
  EXPECT_EQ(decode_cursor(c, "jobs", "state=queued"), 42);
  EXPECT_FALSE(decode_cursor(c, "results", "state=queued"));  // another listing
  EXPECT_FALSE(decode_cursor(c, "jobs", "state=running"));    // other filters
  std::string bad = c;
  bad[bad.size() / 2] = bad[bad.size() / 2] == 'A' ? 'B' : 'A';
  EXPECT_FALSE(decode_cursor(bad, "jobs", "state=queued"));
  EXPECT_FALSE(decode_cursor("!!!", "jobs", ""));
  EXPECT_FALSE(decode_cursor("", "jobs", ""));
}

TEST(Target, SplitsPathAndDecodesQuery) {
  auto t = adh::http::parse_target("/v1/results?ad_min=1.5&fidelity=dr%61ft&x=a+b");
  ASSERT_TRUE(t.ok);
  EXPECT_EQ(t.segments, (std::vector<std::string>{"v1", "results"}));
  EXPECT_EQ(t.params.find("fidelity")->second, "draft");
  EXPECT_EQ(t.params.find("x")->second, "a b");
  EXPECT_FALSE(adh::http::parse_target("/v1/jobs?cursor=%zz").ok);
  EXPECT_FALSE(adh::http::parse_target("/v1/jobs?cursor=%4").ok);
}

TEST(Schemas, QueryParametersAreTypedAndChecked) {
  adh::http::SchemaSet s;
  std::vector<adh::http::FieldError> errs;
  std::multimap<std::string, std::string> p{{"limit", "10"}, {"state", "queued"}};
  auto q = s.query_object("jobs_query", p, errs);
  EXPECT_TRUE(errs.empty());
  EXPECT_EQ(q["limit"], 10);
  errs.clear();
  s.query_object("jobs_query", {{"limit", "0"}}, errs);
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].pointer, "/query/limit");
  errs.clear();
  s.query_object("jobs_query", {{"what", "1"}}, errs);
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].pointer, "/query/what");
}

// One reader of valijson's errors (api::CompiledSchema): a bad job spec gets the same pointer and
// message whether it is normalised (POST /v1/jobs, `adhpackd run`) or checked as a sweep's base
// against the daemon's schema set (POST /v1/sweeps, under /base).
TEST(Schemas, AJobSpecAndASweepBaseReportTheSameErrors) {
  struct Case {
    std::string what;
    json spec;
    std::string pointer, word;  // the field, and a word its message must hold
  };
  const std::vector<Case> cases{
      {"missing required property", {{"scene", "collision"}, {"collision", json::object()}},
       "/collision/velocity_m_s", "required field is missing"},
      {"out of range", {{"scene", "collision"}, {"collision", {{"velocity_m_s", 1}}}, {"particles", {{"radius_um", 5000}}}},
       "/particles/radius_um", "1000]"},
      {"wrong type", {{"scene", "collision"}, {"collision", {{"velocity_m_s", "fast"}}}}, "/collision/velocity_m_s",
       "(number)"},
      {"unknown property", {{"scene", "collision"}, {"collision", {{"velocity_m_s", 1}}}, {"material", {{"bogus", 1}}}},
       "/material/bogus", "allowed here: "}};
  Harness h;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    std::vector<adh::http::FieldError> normalised;
    try {
      adh::api::normalize_job_spec(c.spec);
    } catch (const adh::api::SpecError& e) {
      normalised = e.errors();
    }
    ASSERT_EQ(normalised.size(), 1u);
    EXPECT_EQ(normalised[0].pointer, c.pointer);
    EXPECT_NE(normalised[0].message.find(c.word), std::string::npos) << normalised[0].message;
    const auto base = h.schemas.validate("job_spec", c.spec, "/base");
    ASSERT_EQ(base.size(), 1u);
    EXPECT_EQ(base[0].pointer, "/base" + c.pointer);
    EXPECT_EQ(base[0].message, normalised[0].message);

    const auto job = h.call("POST", "/v1/jobs", c.spec.dump());
    const auto sweep = h.call("POST", "/v1/sweeps", json{{"base", c.spec}}.dump());
    ASSERT_EQ(job.status, 422);
    ASSERT_EQ(sweep.status, 422);
    const json job_errors = json::parse(job.body)["errors"], sweep_errors = json::parse(sweep.body)["errors"];
    ASSERT_EQ(job_errors.size(), 1u) << job.body;
    ASSERT_EQ(sweep_errors.size(), 1u) << sweep.body;
    EXPECT_EQ(job_errors[0]["pointer"], c.pointer);
    EXPECT_EQ(sweep_errors[0]["pointer"], "/base" + c.pointer);
    EXPECT_EQ(job_errors[0]["message"], normalised[0].message);
    EXPECT_EQ(sweep_errors[0]["message"], normalised[0].message);
  }
}

TEST(Handler, SubmitDedupForceAndFetch) {
  Harness h;
  auto a = h.call("POST", "/v1/jobs", collision().dump());
  ASSERT_EQ(a.status, 202) << a.body;
  const auto ja = json::parse(a.body);
  EXPECT_EQ(ja["state"], "queued");
  const auto loc = std::find_if(a.headers.begin(), a.headers.end(), [](auto& kv) { return kv.first == "Location"; });
  ASSERT_NE(loc, a.headers.end());
  EXPECT_EQ(loc->second, "/v1/jobs/" + std::to_string(ja["id"].get<int>()));

  auto b = h.call("POST", "/v1/jobs", collision().dump());
  EXPECT_EQ(b.status, 200);
  EXPECT_EQ(json::parse(b.body)["id"], ja["id"]);
  auto c = h.call("POST", "/v1/jobs?force=true", collision().dump());
  EXPECT_EQ(c.status, 202);
  EXPECT_NE(json::parse(c.body)["id"], ja["id"]);

  auto g = h.call("GET", "/v1/jobs/" + std::to_string(ja["id"].get<int>()));
  EXPECT_EQ(g.status, 200);
  EXPECT_EQ(json::parse(g.body)["spec_hash"], ja["spec_hash"]);
}

// The admin's limit on expected wall time (--max-expected-wall-s): a spec above it is refused with
// 422 naming the estimate and the limit; a sweep with one point above it queues nothing; a dry run
// of it still answers (with its long-run warning when it is over a day).
TEST(Handler, ExpectedWallTimeOverTheAdminLimitIsRefused) {
  Harness h;
  h.ctx->max_expected_wall_s = 60;
  const json big = {{"scene", "deposition"}, {"particles", {{"count", 200000}}}, {"fidelity", {{"preset", "reference"}}},
                    {"deposition", {{"adhesion_number", 10}}}};
  auto r = h.call("POST", "/v1/jobs", big.dump());
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_NE(r.body.find("expected-wall-time-over-limit"), std::string::npos) << r.body;
  EXPECT_NE(r.body.find("max_expected_wall_s = 60"), std::string::npos) << r.body;
  EXPECT_EQ(h.call("POST", "/v1/jobs", collision().dump()).status, 202);  // a fast job passes
  const json sweep = {{"base", {{"scene", "deposition"}, {"particles", {{"count", 200000}}}}},
                      {"axes", {{"adhesion_number", {1, 10}}}}};
  auto s = h.call("POST", "/v1/sweeps", sweep.dump());
  EXPECT_EQ(s.status, 422) << s.body;
  EXPECT_NE(s.body.find("/points/0"), std::string::npos) << s.body;
  auto d = h.call("POST", "/v1/jobs?dry_run=true", big.dump());
  ASSERT_EQ(d.status, 200) << d.body;
  EXPECT_NE(d.body.find("expected to take"), std::string::npos) << "the dry run warns of a run of days";
}

// A cursor is the client's text. Its check was an unkeyed FNV-1a anyone could compute, and one
// forged with a field of another type ("v": "1") answered 500 (type_error.302) on every listing.
// Now it is signed with the daemon's key (HMAC-SHA256): the forged cursor, and one of the old
// scheme, are 400 naming the cursor.
TEST(Handler, AForgedCursorWithAWrongTypeIs400NotA500) {
  Harness h;
  auto fnv1a = [](std::string_view bytes) {
    std::uint64_t x = 1469598103934665603ull;
    for (unsigned char c : bytes) x = (x ^ c) * 1099511628211ull;
    return x;
  };
  for (const char* listing : {"jobs", "sweeps", "results-stored"}) {
    json c{{"v", "1"}, {"l", listing}, {"a", 1}, {"f", fnv1a("")}};
    c["s"] = fnv1a(c.dump() + "adhpack-cursor");
    const std::string cursor = adh::http::base64url_encode(c.dump());
    const std::string route = std::string(listing) == "jobs" ? "/v1/jobs" : std::string(listing) == "sweeps" ? "/v1/sweeps" : "/v1/results";
    const auto r = h.call("GET", route + "?cursor=" + cursor);
    EXPECT_EQ(r.status, 400) << route << ": " << r.body;
    EXPECT_NE(r.body.find("/query/cursor"), std::string::npos) << r.body;
  }
}

TEST(Handler, ListPagesWithCursor) {
  Harness h;
  for (int seed = 1; seed <= 5; ++seed) {
    auto s = collision();
    s["seed"] = seed;
    ASSERT_EQ(h.call("POST", "/v1/jobs", s.dump()).status, 202);
  }
  std::vector<int> ids;
  std::string target = "/v1/jobs?limit=2";
  for (int page = 0; page < 5; ++page) {
    auto r = h.call("GET", target);
    ASSERT_EQ(r.status, 200) << r.body;
    auto j = json::parse(r.body);
    for (auto& it : j["items"]) ids.push_back(it["id"]);
    if (j["next_cursor"].is_null()) break;
    target = "/v1/jobs?limit=2&cursor=" + j["next_cursor"].get<std::string>();
  }
  EXPECT_EQ(ids, (std::vector<int>{1, 2, 3, 4, 5}));
  auto bad = h.call("GET", "/v1/jobs?cursor=AAAA");
  EXPECT_EQ(bad.status, 400);
  EXPECT_TRUE(has_pointer(bad, "/query/cursor"));
}

TEST(Handler, ErrorsAreProblemJsonWithPointers) {
  Harness h;
  auto r = h.call("POST", "/v1/jobs", "{");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.content_type, "application/problem+json");
  auto j = json::parse(r.body);
  for (const char* k : {"type", "title", "status", "detail", "errors"}) EXPECT_TRUE(j.contains(k)) << k;

  auto s = collision();
  s["particles"] = {{"radius_um", -1}};
  r = h.call("POST", "/v1/jobs", s.dump());
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_TRUE(has_pointer(r, "/particles/radius_um")) << r.body;
  r = h.call("GET", "/v1/results?radius_um=-1");
  EXPECT_EQ(r.status, 400);
  EXPECT_TRUE(has_pointer(r, "/query/radius_um")) << r.body;

  EXPECT_EQ(h.call("GET", "/v1/nothing").status, 404);
  auto m = h.call("PUT", "/v1/jobs");
  EXPECT_EQ(m.status, 405);
  EXPECT_EQ(h.call("POST", "/v1/jobs", collision().dump(), {{"content-type", "text/plain"}}).status, 415);
}

TEST(Handler, QueueLimitAnswers503) {
  Harness h(std::nullopt, 3);  // workers never started: nothing drains the queue
  int accepted = 0, refused = 0;
  for (int seed = 1; seed <= 5; ++seed) {
    auto s = collision();
    s["seed"] = seed;
    const auto r = h.call("POST", "/v1/jobs", s.dump());
    accepted += r.status == 202;
    refused += r.status == 503;
    if (r.status == 503) {
      EXPECT_EQ(r.content_type, "application/problem+json");
      EXPECT_NE(std::find(r.headers.begin(), r.headers.end(), std::make_pair(std::string("Retry-After"), std::string("30"))),
                r.headers.end());
    }
  }
  EXPECT_EQ(accepted, 3);
  EXPECT_EQ(refused, 2);
}

TEST(Handler, WritesNeedTheTokenReadsDoNot) {
  Harness h(std::string("s3cret"));
  EXPECT_EQ(h.call("POST", "/v1/jobs", collision().dump()).status, 401);
  EXPECT_EQ(h.call("POST", "/v1/jobs", collision().dump(), {{"authorization", "Bearer wrong"}}).status, 401);
  EXPECT_EQ(h.call("POST", "/v1/jobs", collision().dump(), {{"authorization", "Bearer s3cret"}}).status, 202);
  EXPECT_EQ(h.call("DELETE", "/v1/jobs/1").status, 401);
  EXPECT_EQ(h.call("GET", "/v1/jobs").status, 200);
}

TEST(Handler, EosPointsAreEvenlySpacedInclusive) {
  Harness h;
  auto r = h.call("GET", "/v1/eos?z_min=2&z_max=6&points=5");
  ASSERT_EQ(r.status, 200) << r.body;
  auto j = json::parse(r.body);
  EXPECT_EQ(j["branch"], "adhesive");
  ASSERT_EQ(j["points"].size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(j["points"][i]["z"].get<double>(), 2.0 + i, 1e-12);
}

TEST(Handler, SweepExpandsAdRadiusAndReplicas) {
  Harness h;
  json base{{"scene", "deposition"}, {"seed", 7}, {"particles", {{"count", 100}}},
            {"deposition", {{"velocity_m_s", 1.0}}}};
  json sweep{{"base", base}, {"axes", {{"adhesion_number", {1.0, 10.0}}, {"radius_um", {5.0}}, {"replicas", 2}}}};
  auto r = h.call("POST", "/v1/sweeps", sweep.dump());
  ASSERT_EQ(r.status, 202) << r.body;
  auto j = json::parse(r.body);
  ASSERT_EQ(j["jobs"].size(), 4u);
  std::vector<std::pair<double, std::int64_t>> seen;
  for (const auto& item : j["jobs"]) {
    auto job = h.store->job(item["id"].get<std::int64_t>());
    ASSERT_TRUE(job);
    EXPECT_FALSE(job->spec["deposition"].contains("velocity_m_s")) << job->spec.dump();
    EXPECT_EQ(job->spec["particles"]["radius_um"], 5.0);
    seen.emplace_back(job->spec["deposition"]["adhesion_number"].get<double>(), job->seed);
  }
  EXPECT_EQ(seen, (std::vector<std::pair<double, std::int64_t>>{{1.0, 7}, {1.0, 8}, {10.0, 7}, {10.0, 8}}));
  // The same sweep again creates nothing new.
  auto again = json::parse(h.call("POST", "/v1/sweeps", sweep.dump()).body);
  EXPECT_EQ(again["created"], 0);
  EXPECT_EQ(again["existing"], 4);
  auto g = h.call("GET", "/v1/sweeps/" + std::to_string(again["id"].get<int>()));
  EXPECT_EQ(json::parse(g.body)["jobs"].size(), 4u);
}

TEST(Handler, DryRunEstimatesAndQueuesNothing) {
  Harness h;
  auto r = h.call("POST", "/v1/jobs?dry_run=true", collision().dump());
  ASSERT_EQ(r.status, 200) << r.body;
  const auto j = json::parse(r.body);
  EXPECT_TRUE(j["dry_run"].get<bool>());
  EXPECT_GT(j["time_step"]["time_step_s"].get<double>(), 0.0);
  EXPECT_GT(j["estimate"]["steps"].get<double>(), 10.0);  // ten steps of approach, then the contact
  EXPECT_GT(j["estimate"]["wall_time_s"].get<double>(), 0.0);
  EXPECT_TRUE(j["spec_hash"].is_string());
  EXPECT_TRUE(json::parse(h.call("GET", "/v1/jobs").body)["items"].empty());  // nothing queued
  EXPECT_EQ(h.call("POST", "/v1/jobs?dry_run=perhaps", collision().dump()).status, 400);
  // A sweep's dry run: the daemon's own expansion, one estimate a point (replicas cost the same),
  // the totals over every job, and nothing queued.
  const json base{{"scene", "deposition"}, {"particles", {{"count", 100}}}, {"deposition", {{"velocity_m_s", 1.0}}}};
  const json sweep{{"base", base}, {"axes", {{"adhesion_number", {1.0, 10.0}}, {"replicas", 3}}}};
  r = h.call("POST", "/v1/sweeps?dry_run=true", sweep.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  const auto d = json::parse(r.body);
  EXPECT_EQ(d["jobs"], 6);
  ASSERT_EQ(d["points"].size(), 2u);
  double sum = 0, longest = 0;
  for (const auto& p : d["points"]) {
    EXPECT_EQ(p["replicas"], 3);
    EXPECT_GT(p["wall_time_s"].get<double>(), 0.0);
    EXPECT_EQ(p["prediction"]["available"], false) << "no stored runs, no prediction";
    sum += 3 * p["wall_time_s"].get<double>();
    longest = std::max(longest, p["wall_time_s"].get<double>());
  }
  EXPECT_NEAR(d["estimate"]["wall_time_s"].get<double>(), sum, 1e-9 * sum);
  EXPECT_DOUBLE_EQ(d["estimate"]["longest_job_wall_time_s"].get<double>(), longest);
  EXPECT_TRUE(json::parse(h.call("GET", "/v1/jobs").body)["items"].empty()) << "a sweep's dry run queues nothing";
  EXPECT_EQ(h.call("POST", "/v1/sweeps?dry_run=true", json::object().dump()).status, 422) << "an invalid sweep as without dry_run";
}

TEST(Handler, DryRunRefusesAnUnderResolvedTimeStepNamingTheKnob) {
  Harness h;
  json spec = collision();
  spec["fidelity"] = {{"time_step_s", 1e-6}};
  auto r = h.call("POST", "/v1/jobs?dry_run=true", spec.dump());
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_TRUE(has_pointer(r, "/fidelity/time_step_s")) << r.body;
}

TEST(Handler, SweepPointsCarryMeanStatisticalErrorAndFidelityBound) {
  Harness h;
  h.jobs->start();  // the fake runner answers at once
  json base{{"scene", "deposition"}, {"seed", 1}, {"particles", {{"count", 100}}},
            {"deposition", {{"adhesion_number", 3.0}}}};
  json sweep{{"base", base}, {"axes", {{"adhesion_number", {3.0}}, {"replicas", 3}}}};
  auto r = h.call("POST", "/v1/sweeps", sweep.dump());
  ASSERT_EQ(r.status, 202) << r.body;
  const auto s = json::parse(r.body);
  for (const auto& item : s["jobs"]) {
    const auto id = item["id"].get<std::int64_t>();
    for (int k = 0; k < kSucceedWaitTicks && h.store->job(id)->state != "succeeded"; ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_EQ(h.store->job(id)->state, "succeeded");
  }
  const auto g = json::parse(h.call("GET", "/v1/sweeps/" + std::to_string(s["id"].get<int>())).body);
  ASSERT_EQ(g["points"].size(), 1u) << g.dump();
  const auto& p = g["points"][0];
  EXPECT_EQ(p["replicas"], 3);
  EXPECT_EQ(p["unsettled"], 0);
  EXPECT_DOUBLE_EQ(p["ad"].get<double>(), 3.0);
  // Seeds 1, 2, 3: φ 0.51, 0.52, 0.53, so mean 0.52 and standard error 0.01 / √3.
  EXPECT_NEAR(p["phi"]["mean"].get<double>(), 0.52, 1e-12);
  EXPECT_NEAR(p["phi"]["statistical_error"].get<double>(), 0.01 / std::sqrt(3.0), 1e-12);
  const double bound = adh::scene::preset_error_bound("standard").phi;  // the deposition's default preset
  EXPECT_DOUBLE_EQ(p["phi"]["fidelity_bound"].get<double>(), bound);
  EXPECT_NEAR(p["phi"]["combined_error"].get<double>(), std::hypot(0.01 / std::sqrt(3.0), bound), 1e-12);
  EXPECT_NEAR(p["z_mean"]["statistical_error"].get<double>(), 0.1 / std::sqrt(3.0), 1e-12);
  // What GET /v1/results/{id} serves of them is a result document of the contract.
  for (const auto& item : s["jobs"]) {
    const auto one = json::parse(h.call("GET", "/v1/results/" + std::to_string(item["id"].get<std::int64_t>())).body);
    EXPECT_EQ(result_violations(h.schemas, one["result"]), "") << one["job_id"];
  }
}

// The result contract is served by name beside the request schemas, and a real collision's result
// is a document of it.
TEST(Handler, ServesTheResultSchemaByName) {
  Harness h;
  const auto r = h.call("GET", "/schemas/v1/result.schema.json");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.content_type, "application/schema+json");
  const adh::api::CompiledSchema served(json::parse(r.body));
  EXPECT_EQ(served.document()["title"], "adhpack Result v1");
  const auto out = adh::scene::run_job(adh::api::normalize_job_spec(collision()), {});
  ASSERT_EQ(out.status, adh::scene::RunStatus::succeeded) << out.error;
  EXPECT_TRUE(served.validate(json::parse(out.result.dump())).empty());
  json unknown = json::parse(out.result.dump());
  unknown["bounce"] = 1;
  EXPECT_FALSE(served.validate(unknown).empty());
}

// The MLP check fits only settled adhesive-regime runs of one preset whose measured gravity effect
// is below 3 %, and names the others with their reason: seeds 1-5 are eligible (on the theory's
// curve, Z from 2.4 to 3.2), seed 6 did not settle, seed 7 fell with a 10 % gravity effect, seed 8
// ran at the draft preset, the Ad = 0.5 point is below the adhesive regime, and seed 9 is a
// `standard` run stored before results recorded their preset table's revision (another definition).
TEST(Handler, MlpCheckUsesOnlySettledAdhesiveRunsOfOnePresetAndSaysWhy) {
  Harness h(std::nullopt, 100, [](const json& spec, const adh::scene::RunControl&) {
    adh::scene::RunOutcome o;
    o.status = adh::scene::RunStatus::succeeded;
    const int seed = spec["seed"].get<int>();
    const double z = 2.2 + 0.2 * std::min(seed, 5);
    o.result = deposition_result_for(spec, adh::eos::adhesive_point(z).phi, z);
    o.result["gravity_effect"] = seed == 7 ? 0.10 : 0.002;
    if (seed == 6) {  // as the engine words a run its cap ended
      o.result["settled"] = false;
      o.result["settled_by"] = nullptr;
      o.result["settled_reason"] = "simulated-time cap reached before the bed came to rest (by its kinetic energy or its "
                                   "structure); phi and Z are of an unsettled bed";
    }
    if (seed == 9) o.result.erase("preset_revision");  // 9: stored before revisions
    return o;
  });
  h.jobs->start();
  std::vector<std::int64_t> ids;
  auto sweep = [&](double ad, int seed, int replicas, const char* preset) {
    json base{{"scene", "deposition"}, {"seed", seed}, {"fidelity", {{"preset", preset}}}, {"deposition", {{"adhesion_number", ad}}}};
    const auto r = h.call("POST", "/v1/sweeps", json{{"base", base}, {"axes", {{"replicas", replicas}}}}.dump());
    ASSERT_EQ(r.status, 202) << r.body;
    const json created = json::parse(r.body);
    for (const auto& item : created["jobs"]) ids.push_back(item["id"].get<std::int64_t>());
  };
  sweep(20.0, 1, 7, "standard");  // seeds 1-7
  sweep(20.0, 8, 1, "draft");
  sweep(0.5, 1, 1, "standard");
  sweep(20.0, 9, 1, "standard");  // a `standard` of the presets before today's table
  ASSERT_EQ(ids.size(), 10u);
  for (auto id : ids) {
    for (int k = 0; k < kSucceedWaitTicks && h.store->job(id)->state != "succeeded"; ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_EQ(h.store->job(id)->state, "succeeded") << h.store->job(id)->error.value_or("");
  }
  const auto m = json::parse(h.call("GET", "/v1/mlp").body);
  EXPECT_EQ(m["runs"]["fidelity"], "standard");
  EXPECT_EQ(m["runs"]["used"], json(std::vector<std::int64_t>(ids.begin(), ids.begin() + 5)));
  EXPECT_EQ(m["n_points"], 5);
  const json& ex = m["runs"]["excluded"];
  EXPECT_EQ(ex["not settled (phi and Z of a bed not at rest)"], 1) << ex.dump();
  EXPECT_EQ(ex["gravity effect above 3 %"], 1);
  EXPECT_EQ(ex["another fidelity preset (draft)"], 1);
  EXPECT_EQ(ex["Ad at or below ad_min (not the adhesive regime)"], 1);
  // Stored before revisions: named by the φ bound it carries (0.02 here), which told the tables apart.
  EXPECT_EQ(ex["another fidelity preset (standard, presets before revisions were recorded (phi bound 0.02))"], 1) << ex.dump();
  EXPECT_EQ(m["n_excluded"], 5);
  // Points on the b(2) = 1.47 curve extrapolate to φ(2) = 0.1249, inside 1/8's tolerance.
  ASSERT_TRUE(m["extrapolation"].is_object()) << m.dump();
  EXPECT_NEAR(m["extrapolation"]["b_mlp"].get<double>(), 1.47, 1e-3);
  EXPECT_TRUE(m["established"]["extrapolation_contains_mlp"].get<bool>());
  // The stored documents are results of the contract, but for seed 9's older shape, which the
  // schema tells apart by the member it lacks.
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const auto one = json::parse(h.call("GET", "/v1/results/" + std::to_string(ids[k])).body);
    const std::string violations = result_violations(h.schemas, one["result"]);
    if (k == 9) EXPECT_NE(violations.find("/preset_revision"), std::string::npos) << violations;
    else EXPECT_EQ(violations, "") << "job " << ids[k];
  }
}

// ---- Hardening (issue 15) ----

namespace {
// Every refusal must be a problem+json document a client can parse.
json problem_body(const adh::http::Response& r) {
  EXPECT_EQ(r.content_type, "application/problem+json") << r.body;
  return json::parse(r.body);
}

std::string nested_arrays(std::size_t depth) { return std::string(depth, '[') + std::string(depth, ']'); }
}  // namespace

TEST(HandlerHardening, DeepJsonIsRefusedWhileParsingOnBothWriteRoutes) {
  Harness h;
  // 35 000 levels overflowed the stack of the old recursive walk (SIGSEGV); the parser must stop
  // at the limit and answer 400 naming it.
  for (const char* route : {"/v1/jobs", "/v1/sweeps"}) {
    const auto r = h.call("POST", route, nested_arrays(35000));
    EXPECT_EQ(r.status, 400) << route;
    const auto j = problem_body(r);
    EXPECT_NE(j["detail"].get<std::string>().find(std::to_string(adh::server::limits::kMaxJsonDepth)), std::string::npos)
        << j.dump();
    ASSERT_EQ(j["errors"].size(), 1u);
    EXPECT_EQ(j["errors"][0]["pointer"].get<std::string>().size(), 2u * adh::server::limits::kMaxJsonDepth)
        << "the pointer names the array element that opens the level past the limit";
  }
  // Exactly at the limit is still parsed (then refused by the schema, not by the parser).
  const auto at = h.call("POST", "/v1/jobs", nested_arrays(adh::server::limits::kMaxJsonDepth));
  EXPECT_EQ(at.status, 422) << at.body;
  // Objects count as levels too, and the pointer names their keys.
  std::string deep_obj;
  for (std::size_t i = 0; i < 100; ++i) deep_obj += "{\"k\":";
  deep_obj += "1" + std::string(100, '}');
  const auto o = problem_body(h.call("POST", "/v1/jobs", deep_obj));
  EXPECT_EQ(o["status"], 400);
  std::string want;
  for (std::size_t i = 0; i < adh::server::limits::kMaxJsonDepth; ++i) want += "/k";
  EXPECT_EQ(o["errors"][0]["pointer"], want);
}

TEST(HandlerHardening, NumbersBeyondADoubleAre400NamingTheField) {
  Harness h;
  const auto r = h.call("POST", "/v1/jobs", R"({"scene":"collision","collision":{"velocity_m_s":1e400}})");
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_TRUE(has_pointer(r, "/collision/velocity_m_s")) << r.body;
  const auto s = h.call("POST", "/v1/sweeps",
                        R"({"base":{"scene":"deposition"},"axes":{"adhesion_number":[1,-1e999]}})");
  EXPECT_EQ(s.status, 400) << s.body;
  EXPECT_TRUE(has_pointer(s, "/axes/adhesion_number/1")) << s.body;
  // An integer literal too long for any integer type is read as a double: same answer.
  const auto i = h.call("POST", "/v1/jobs", R"({"scene":"collision","seed":)" + std::string(400, '9') + "}");
  EXPECT_EQ(i.status, 400) << i.body;
  EXPECT_TRUE(has_pointer(i, "/seed")) << i.body;
}

TEST(HandlerHardening, DuplicateKeysAre400NamingTheKey) {
  Harness h;
  const auto r = h.call("POST", "/v1/jobs", R"({"scene":"collision","collision":{"velocity_m_s":1,"velocity_m_s":2}})");
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_TRUE(has_pointer(r, "/collision/velocity_m_s")) << r.body;
  EXPECT_NE(problem_body(r)["title"].get<std::string>().find("Duplicate"), std::string::npos);
  // The same key in two different objects is not a duplicate.
  EXPECT_EQ(h.call("POST", "/v1/jobs", R"({"scene":"collision","collision":{"velocity_m_s":1},"seed":3})").status, 202);
}

TEST(HandlerHardening, InvalidUtf8AnywhereIsA4xxWithValidJson) {
  Harness h;
  const std::string bad = "\xff\xfe\xc3";
  struct Case {
    std::string method, target, body;
    std::map<std::string, std::string> headers;
  };
  const std::vector<Case> cases{
      {"GET", "/v1/jobs?" + bad + "=1", "", {}},                       // query name
      {"GET", "/v1/jobs?state=" + bad, "", {}},                        // query value
      {"GET", "/v1/jobs?state=%FF%FE", "", {}},                        // percent-encoded
      {"GET", "/v1/results?fidelity=" + bad, "", {}},
      {"GET", "/v1/" + bad, "", {}},                                   // path
      {"GET", "/v1/jobs/" + bad, "", {}},
      {"POST", "/v1/jobs", collision().dump(), {{"content-type", "text/" + bad}}},  // header echoed
      {"POST", "/v1/jobs", "{\"scene\":\"" + bad + "\"}", {}},         // body string
      {"POST", "/v1/jobs", "{\"" + bad + "\":1}", {}},                  // body key
      {"POST", "/v1/jobs", bad, {}},                                   // body garbage
  };
  for (const auto& c : cases) {
    const auto r = h.call(c.method, c.target, c.body, c.headers);
    EXPECT_GE(r.status, 400) << c.target << " " << c.body;
    EXPECT_LT(r.status, 500) << c.target << " " << c.body << " -> " << r.body;
    EXPECT_TRUE(json::accept(r.body)) << r.body;
  }
}

TEST(HandlerHardening, SweepBaseWithWrongTypesIs422NamingTheField) {
  Harness h;
  const std::vector<std::pair<json, std::string>> cases{
      {{{"scene", "deposition"}, {"deposition", "fast"}}, "/base/deposition"},
      {{{"scene", "deposition"}, {"particles", 5}}, "/base/particles"},
      {{{"scene", "deposition"}, {"seed", "one"}}, "/base/seed"},
      {{{"scene", "deposition"}, {"seed", 1.5}}, "/base/seed"},
  };
  for (const auto& [base, pointer] : cases) {
    const json sweep{{"base", base}, {"axes", {{"adhesion_number", {1.0}}, {"radius_um", {5.0}}}}};
    const auto r = h.call("POST", "/v1/sweeps", sweep.dump());
    EXPECT_EQ(r.status, 422) << base.dump() << " -> " << r.body;
    EXPECT_TRUE(has_pointer(r, pointer)) << r.body;
  }
}

TEST(HandlerHardening, OnlyJsonMediaTypesAreReadAndABodyNeedsOne) {
  Harness h;
  int seed = 100;
  auto post = [&](std::optional<std::string> ct) {
    auto spec = collision();
    spec["seed"] = ++seed;  // a new job each time, so success is 202
    std::map<std::string, std::string> hd;
    if (ct) hd["content-type"] = *ct;
    return h.call_bare("POST", "/v1/jobs", spec.dump(), hd).status;
  };
  for (const char* ok : {"application/json", "application/json; charset=utf-8", "Application/JSON",
                         "application/merge-patch+json", " application/json ;charset=UTF-8"})
    EXPECT_EQ(post(std::string(ok)), 202) << ok;
  // The old substring test let these through; a browser can send the first ones cross-site
  // without a preflight.
  for (const char* bad : {"text/plain", "text/plain; a=application/json", "application/x-www-form-urlencoded",
                          "multipart/form-data; boundary=+json", "application/jsonx", "text/json",
                          "application/+json", "application/json/x", "json", ""})
    EXPECT_EQ(post(std::string(bad)), 415) << "'" << bad << "'";
  EXPECT_EQ(post(std::nullopt), 415) << "a body without Content-Type";
  EXPECT_EQ(h.call_bare("POST", "/v1/jobs", "", {}).status, 400) << "no body at all: the JSON body is missing";
}

TEST(HandlerHardening, HostMustBeLoopbackAnIpLiteralOrListed) {
  Harness h;
  auto get = [&](const std::string& host) { return h.call_bare("GET", "/healthz", "", {{"host", host}}).status; };
  for (const char* ok : {"localhost", "localhost:8080", "LocalHost:1", "localhost.", "127.0.0.1", "127.0.0.1:8080",
                         "[::1]:8080", "[::1]", "10.1.2.3:8080"})
    EXPECT_EQ(get(ok), 200) << ok;
  // A DNS-rebinding page reaches the daemon under its own name.
  for (const char* bad : {"evil.example", "evil.example:8080", "localhost.evil.example", "lab-server:8080", "",
                          "localhost:http", "[::1", "a b", "localhost:8080:1"})
    EXPECT_EQ(get(bad), 421) << "'" << bad << "'";
  const auto r = h.call_bare("GET", "/healthz", "", {{"host", "evil.example"}});
  EXPECT_NE(problem_body(r)["detail"].get<std::string>().find("evil.example"), std::string::npos);
  // What the admin lists is served, case-insensitively; "*" serves any name.
  h.ctx->hosts.names.push_back("lab-server");
  EXPECT_EQ(get("Lab-Server:8080"), 200);
  EXPECT_EQ(get("evil.example"), 421);
  h.ctx->hosts.names.push_back("*");
  EXPECT_EQ(get("evil.example"), 200);
}

TEST(HandlerHardening, WritesFromAnotherOriginAreRefused) {
  Harness h;
  int seed = 200;
  auto post = [&](const std::string& origin, const std::string& host = "localhost:8080") {
    auto spec = collision();
    spec["seed"] = ++seed;
    return h.call("POST", "/v1/jobs", spec.dump(), {{"origin", origin}, {"host", host}}).status;
  };
  EXPECT_EQ(post("http://evil.example"), 403);
  EXPECT_EQ(post("https://evil.example:8080"), 403);
  EXPECT_EQ(post("null"), 403);                       // sandboxed iframe, file: page
  EXPECT_EQ(post("http://localhost:3000"), 403);      // another local web app is another origin
  EXPECT_EQ(post("http://localhost:8080"), 202);      // the daemon's own origin
  EXPECT_EQ(post("HTTP://LOCALHOST:8080"), 202);
  EXPECT_EQ(h.call_bare("DELETE", "/v1/jobs/1", "", {{"origin", "http://evil.example"}}).status, 403);
  h.ctx->hosts.origins.push_back("http://notebook.lab:8888");
  EXPECT_EQ(post("http://notebook.lab:8888"), 202);
  // Reads are not writes (the Host check guards them; no CORS header lets a page read them).
  EXPECT_EQ(h.call_bare("GET", "/v1/jobs", "", {{"origin", "http://evil.example"}}).status, 200);
  // Without Origin it is not a browser: curl, the CLI.
  EXPECT_EQ(h.call("POST", "/v1/jobs", collision().dump()).status, 202);
  // Under --tls-cert the dashboard's own origin is https (it was refused with 403), and http is not.
  h.ctx->hosts.tls = true;
  EXPECT_EQ(post("https://localhost:8080"), 202);
  EXPECT_EQ(post("http://localhost:8080"), 403);
}

TEST(HandlerHardening, BearerSchemeIsCaseInsensitive) {
  Harness h(std::string("s3cret"));
  int seed = 300;
  auto post = [&](const std::string& auth) {
    auto spec = collision();
    spec["seed"] = ++seed;
    return h.call("POST", "/v1/jobs", spec.dump(), {{"authorization", auth}}).status;
  };
  EXPECT_EQ(post("bearer s3cret"), 202);
  EXPECT_EQ(post("BEARER s3cret"), 202);
  EXPECT_EQ(post("Bearer   s3cret"), 202);  // 1*SP
  EXPECT_EQ(post("Bearers3cret"), 401);
  EXPECT_EQ(post("Basic s3cret"), 401);
  EXPECT_EQ(post("Bearer "), 401);
  EXPECT_EQ(post("Bearer s3cre"), 401);
}

TEST(HandlerHardening, PhaseDiagramAndMlpRefuseTheSameTheoryParameters) {
  Harness h;
  // phi_mlp outside what φ(2) can reach (about [0.062, 0.366]) has no b_mlp: both routes say so
  // at the parameter's pointer; inside it both answer.
  for (const char* q : {"phi_mlp=0.001", "phi_mlp=0.5", "phi_mlp=0.999", "phi_mlp=0", "c3=0", "b_mlp=4", "c3=x"}) {
    for (const char* route : {"/v1/mlp?", "/v1/phase-diagram?"}) {
      const auto r = h.call("GET", std::string(route) + q);
      EXPECT_EQ(r.status, 400) << route << q << " -> " << r.body;
      const std::string name = std::string(q).substr(0, std::string(q).find('='));
      EXPECT_TRUE(has_pointer(r, "/query/" + name)) << route << q << " -> " << r.body;
    }
  }
  for (const char* q : {"phi_mlp=0.1", "phi_mlp=0.3", "b_mlp=0", "c3=10"})
    for (const char* route : {"/v1/mlp?", "/v1/phase-diagram?"})
      EXPECT_EQ(h.call("GET", std::string(route) + q).status, 200) << route << q;
}

// Found by fuzz_query: percent-decoded query text can be any bytes, and valijson's maxLength
// check (the cursor's) read past its UTF-8 table on malformed input (UBSan: index 20 out of
// bounds). Malformed UTF-8 in a query name or value is refused before validation, at its pointer.
TEST(HandlerHardening, QueryTextMustBeUtf8BeforeValidation) {
  Harness h;
  for (const char* target : {"/v1/jobs?cursor=%A4%86J2", "/v1/results?cursor=%FF", "/v1/jobs?state=%C0%80",
                             "/v1/jobs?state=%ED%A0%80", "/v1/jobs?state=%F4%90%80%80", "/v1/jobs?state=%E2%82"}) {
    const auto r = h.call("GET", target);
    EXPECT_EQ(r.status, 400) << target << " -> " << r.body;
    const std::string name = std::string(target).substr(std::string(target).find('?') + 1,
                                                        std::string(target).find('=') - std::string(target).find('?') - 1);
    EXPECT_TRUE(has_pointer(r, "/query/" + name)) << target << " -> " << r.body;
  }
  EXPECT_EQ(h.call("GET", "/v1/results?fidelity=%E2%82%AC").status, 400) << "valid UTF-8 (EUR sign) reaches the enum check";
  EXPECT_TRUE(has_pointer(h.call("GET", "/v1/results?fidelity=%E2%82%AC"), "/query/fidelity"));
}

TEST(Utf8, AcceptsRfc3629AndNothingElse) {
  using adh::http::is_valid_utf8;
  for (const char* ok : {"", "abc", "\xC3\xA9", "\xE2\x82\xAC", "\xF0\x9F\x98\x80", "\xF4\x8F\xBF\xBF", "\xED\x9F\xBF"})
    EXPECT_TRUE(is_valid_utf8(ok)) << ok;
  for (const char* bad : {"\x80", "\xC0\x80", "\xC1\xBF", "\xE0\x80\x80", "\xED\xA0\x80", "\xF4\x90\x80\x80",
                          "\xF5\x80\x80\x80", "\xFF", "\xE2\x82", "\xC3", "a\xC3", "\xC3\x28"})
    EXPECT_FALSE(is_valid_utf8(bad)) << bad;
}

namespace {
adh::store::NewJob stored_job(const std::string& hash, const std::string& scene) {
  adh::store::NewJob nj;
  nj.spec = json{{"scene", scene}};
  nj.spec_hash = hash;
  nj.seed = 1;
  nj.code_version = "v";
  nj.scene = scene;
  return nj;
}

// Rows of every shape a listing shows: labels with quotes, backslashes, control characters and
// non-ASCII text; no label; several submitters; null index fields; a snapshot link; summaries
// with integers, doubles of every magnitude, booleans, nulls and unicode strings.
void store_varied_results(adh::store::Store& store) {
  struct Row {
    std::optional<std::string> label;
    std::string submitter;
    json result;
    std::optional<std::string> snapshot;
  };
  const std::vector<Row> rows = {
      {"silica \"5 µm\" \\ tab\there", "alice",
       json{{"phi", 0.1234567890123}, {"z_mean", 4.5}, {"ad", 12.0}, {"steps", 1000000}, {"settled", true},
            {"note", "Ωφ — 測試 🙂"}, {"time_step_s", 1.25e-9}, {"gravity_effect", nullptr}, {"big", 6.02e23},
            {"neg", -0.0}, {"curve", json::array({1, 2})}},
       "1.h5"},
      {std::nullopt, "bob", json{{"restitution", 0.5}, {"scene", "collision"}}, std::nullopt},
      {"日本語ラベル", "anonymous", json::object(), std::nullopt},
      {"ctl\x01\x1f", "shared-token", json{{"phi", 1e-300}, {"x", 123456789012345678LL}}, std::nullopt},
  };
  for (std::size_t i = 0; i < rows.size(); ++i) {
    adh::store::NewJob nj = stored_job("splice-" + std::to_string(i), "deposition");
    nj.label = rows[i].label;
    nj.submitter = rows[i].submitter;
    const auto id = store.submit({nj}, false).second.front().id;
    ASSERT_TRUE(store.mark_running(id));
    adh::store::ResultIndex ix = adh::store::index_of(nj.spec, rows[i].result);
    if (i == 0) ix.radius_um = 5.0, ix.fidelity = "draft", ix.work_of_adhesion_mJ_m2 = 30.0;
    store.finish_succeeded(id, rows[i].result, ix, rows[i].snapshot);
  }
}
}  // namespace

// A listing page is written from each row's stored summary text, never parsed: the bytes are
// those of the tree the handler built before (result_json dumped by safe_dump), for every row
// shape and with or without a next cursor; and GET /v1/results answers exactly them.
TEST(Handler, ListingPagesSpliceStoredSummariesByteForByte) {
  Harness h;
  store_varied_results(*h.store);
  adh::store::ResultFilter f;
  f.limit = 100;
  const auto rows = h.store->results(f);  // summary parsed too: the old way needs the tree
  ASSERT_EQ(rows.size(), 4u);
  auto tree_page = [&](std::size_t n, const std::optional<std::string>& next) {
    json items = json::array();
    for (std::size_t i = 0; i < n; ++i) items.push_back(adh::http::result_json(rows[i], false));
    return adh::http::safe_dump({{"items", items}, {"next_cursor", next ? json(*next) : json(nullptr)}});
  };
  for (std::size_t n = 0; n <= rows.size(); ++n) {
    EXPECT_EQ(adh::http::result_page(rows, n, std::nullopt), tree_page(n, std::nullopt)) << n;
    EXPECT_EQ(adh::http::result_page(rows, n, std::string("abc")), tree_page(n, std::string("abc"))) << n;
  }
  const auto r = h.call("GET", "/v1/results?limit=3");
  ASSERT_EQ(r.status, 200) << r.body;
  const auto next = json::parse(r.body).at("next_cursor").get<std::string>();
  EXPECT_EQ(r.body, tree_page(3, next));
  EXPECT_NE(r.body.find("測試"), std::string::npos);
  EXPECT_NE(r.body.find(R"("label":null)"), std::string::npos);
}

// The pages of GET /v1/results come from the response cache until a result is stored or
// imported: each time, the next request's first page holds the new result.
TEST(Handler, CachedResultPagesNeverOutliveAStoredOrImportedResult) {
  Harness h;
  store_varied_results(*h.store);
  auto first_page_ids = [&] {
    const auto r = h.call("GET", "/v1/results?limit=1000");
    EXPECT_EQ(r.status, 200) << r.body;
    std::vector<std::int64_t> ids;
    const json page = json::parse(r.body);
    for (const auto& it : page.at("items")) ids.push_back(it.at("job_id").get<std::int64_t>());
    return ids;
  };
  const auto before = first_page_ids();
  const auto hits0 = h.ctx->response_cache.stats().hits;
  EXPECT_EQ(first_page_ids(), before);
  EXPECT_EQ(h.ctx->response_cache.stats().hits, hits0 + 1);  // served from the cache

  // A result stored (as a worker stores one).
  const adh::store::NewJob nj = stored_job("fresh", "collision");
  const auto id = h.store->submit({nj}, false).second.front().id;
  ASSERT_TRUE(h.store->mark_running(id));
  h.store->finish_succeeded(id, json{{"restitution", 0.4}}, {}, std::nullopt);
  auto ids = first_page_ids();
  EXPECT_EQ(ids.size(), before.size() + 1);
  EXPECT_EQ(ids.back(), id);

  // A result imported (POST /v1/import and `adhpackd import` store it this way).
  adh::store::ImportedRun run;
  run.job = stored_job("imported", "collision");
  run.result = json{{"restitution", 0.6}};
  run.origin = json{{"host", "elsewhere"}};
  const auto imported = h.store->import_runs({run}, h.dir / "snapshots").front().id;
  ids = first_page_ids();
  EXPECT_EQ(ids.size(), before.size() + 2);
  EXPECT_EQ(ids.back(), imported);
}

// The I/O thread's answer from the cache (cached_answer) is the handler's own, shared: the same
// bytes and headers handle() gave, the same object for every hit (no copy), gone once a result
// is stored (the EOS curve, which reads no result, stays). Anything the handler must check
// first (a token, the Host, a write) is left to it: no cached answer then.
TEST(Handler, CachedAnswersAreTheHandlersOwnSharedAndNeverStale) {
  Harness h;
  store_varied_results(*h.store);
  auto req = [](const std::string& target, std::map<std::string, std::string> headers = {},
                const std::string& method = "GET") { return adh::http::Request{method, target, std::move(headers), ""}; };
  const auto page = req("/v1/results?limit=100"), eos = req("/v1/eos");
  EXPECT_EQ(adh::http::cached_answer(page, *h.ctx), nullptr);  // nothing computed yet
  const auto misses0 = h.ctx->response_cache.stats().misses;
  const auto computed = h.call("GET", "/v1/results?limit=100");
  ASSERT_EQ(computed.status, 200) << computed.body;
  EXPECT_EQ(h.ctx->response_cache.stats().misses, misses0 + 1);  // the probe above counted none
  const auto hit = adh::http::cached_answer(page, *h.ctx);
  ASSERT_NE(hit, nullptr);
  EXPECT_EQ(hit->body, computed.body);
  EXPECT_EQ(hit->content_type, computed.content_type);
  EXPECT_EQ(hit->headers, computed.headers);
  EXPECT_EQ(hit->status, 200);
  EXPECT_EQ(adh::http::cached_answer(page, *h.ctx), hit);  // one object, shared
  EXPECT_EQ(adh::http::cached_answer(req("/v1/results?limit=100", {}, "HEAD"), *h.ctx), hit);
  EXPECT_EQ(h.call("GET", "/v1/results?limit=100").body, hit->body);  // the pool's hit: the same bytes

  ASSERT_EQ(h.call("GET", "/v1/eos").status, 200);
  const auto eos_hit = adh::http::cached_answer(eos, *h.ctx);
  ASSERT_NE(eos_hit, nullptr);

  // Left to the handler: a token (checked against the ledger), a Host it refuses, a write.
  EXPECT_EQ(adh::http::cached_answer(req("/v1/results?limit=100", {{"authorization", "Bearer nope"}}), *h.ctx), nullptr);
  EXPECT_EQ(h.call("GET", "/v1/results?limit=100", "", {{"authorization", "Bearer nope"}}).status, 401);
  EXPECT_EQ(adh::http::cached_answer(req("/v1/results?limit=100", {{"host", "evil.example"}}), *h.ctx), nullptr);
  EXPECT_EQ(adh::http::cached_answer(req("/v1/results?limit=100", {}, "POST"), *h.ctx), nullptr);

  // A result stored: the page is stale (never served again), the EOS curve is not.
  const adh::store::NewJob nj = stored_job("fresh", "collision");
  const auto id = h.store->submit({nj}, false).second.front().id;
  ASSERT_TRUE(h.store->mark_running(id));
  h.store->finish_succeeded(id, json{{"restitution", 0.4}}, {}, std::nullopt);
  EXPECT_EQ(adh::http::cached_answer(page, *h.ctx), nullptr);
  EXPECT_EQ(adh::http::cached_answer(eos, *h.ctx), eos_hit);
  const auto fresh = h.call("GET", "/v1/results?limit=100");
  EXPECT_NE(fresh.body, computed.body);
  const auto fresh_hit = adh::http::cached_answer(page, *h.ctx);
  ASSERT_NE(fresh_hit, nullptr);
  EXPECT_EQ(fresh_hit->body, fresh.body);
}

// --read-token-required: every read carries a token, which only the handler checks.
TEST(Handler, NoCachedAnswerWhereReadsNeedAToken) {
  Harness h;
  store_varied_results(*h.store);
  ASSERT_EQ(h.call("GET", "/v1/eos").status, 200);
  const adh::http::Request eos{"GET", "/v1/eos", {}, ""};
  ASSERT_NE(adh::http::cached_answer(eos, *h.ctx), nullptr);
  h.ctx->read_token_required = true;
  EXPECT_EQ(adh::http::cached_answer(eos, *h.ctx), nullptr);
  EXPECT_EQ(h.call("GET", "/v1/eos").status, 401);
}

// Old cursors of GET /v1/results (by job id, before results were paged in stored order) are a
// 400 naming the cursor and saying why, not a page that starts somewhere else.
TEST(Handler, AResultCursorOfTheJobIdOrderIsRefusedNamingTheField) {
  Harness h;
  store_varied_results(*h.store);
  // As the daemon of schema 3 wrote it: listing "results", after job id 2, no filters.
  const std::string old = adh::http::encode_cursor("results", 2, "nullnullnull-1-1||\"\"|");
  const auto r = h.call("GET", "/v1/results?cursor=" + old);
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_TRUE(has_pointer(r, "/query/cursor"));
  EXPECT_NE(r.body.find("stored order"), std::string::npos) << r.body;
  // Today's cursors page through every row once.
  std::vector<std::int64_t> ids;
  std::string target = "/v1/results?limit=1";
  for (int i = 0; i < 10; ++i) {
    const auto page = json::parse(h.call("GET", target).body);
    for (const auto& it : page.at("items")) ids.push_back(it.at("job_id").get<std::int64_t>());
    if (page.at("next_cursor").is_null()) break;
    target = "/v1/results?limit=1&cursor=" + page.at("next_cursor").get<std::string>();
  }
  EXPECT_EQ(ids, (std::vector<std::int64_t>{1, 2, 3, 4}));
}
