// The real `adhpackd serve` on a loopback port with a real SQLite file.
#include "tests/server/daemon/daemon_fixture.hpp"

#include "server/config/limits.hpp"
#include "tests/support/fidelity_study.hpp"
#include "tests/support/small_tmpfs.hpp"
#include "tests/support/sqlite_query.hpp"

#include "eos/eos.hpp"
#include "scene/fidelity.hpp"
#include "snapshot/snapshot.hpp"

#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cstring>

#include <fstream>
#include <functional>
#include <set>
#include <sstream>

using nlohmann::json;
using namespace adh::test;

namespace {

class DaemonTest : public DaemonFixture {
 protected:
  Daemon& start(int workers = 2, std::vector<std::string> extra = {}) { return start_on(dir_, workers, std::move(extra)); }
  std::int64_t submit(const json& spec, int expect = 202, const std::string& query = "") {
    return submit_to(*daemons_.back(), spec, {expect}, query);
  }
};

}  // namespace

TEST_F(DaemonTest, JobFollowedToSucceededWithResultAndCsvRow) {
  auto& d = start();
  const auto id = submit(collision_spec());
  const auto job = d.wait_job(id);
  ASSERT_EQ(job["state"], "succeeded") << job.dump();
  EXPECT_EQ(job["attempts"], 1);
  EXPECT_FALSE(job["code_version"].get<std::string>().empty());

  auto r = d.get("/v1/results/" + std::to_string(id));
  ASSERT_EQ(r.status, 200) << r.body;
  auto res = json::parse(r.body);
  EXPECT_EQ(res["job_id"], id);
  EXPECT_EQ(res["scene"], "collision");
  EXPECT_TRUE(res["result"].is_object());

  auto csv = d.get("/v1/results?format=csv");
  ASSERT_EQ(csv.status, 200);
  EXPECT_NE(csv.header("content-type").find("text/csv"), std::string::npos);
  std::istringstream lines(csv.body);
  std::string header, row, extra;
  std::getline(lines, header);
  std::getline(lines, row);
  EXPECT_EQ(header.rfind("job_id,scene,ad,radius_um", 0), 0u) << header;
  EXPECT_EQ(row.rfind(std::to_string(id) + ",collision,", 0), 0u) << row;
  EXPECT_FALSE(std::getline(lines, extra) && !extra.empty());
}

// The read routes answer from a cache (the same page is not built twice), and it never serves a
// page older than what the daemon has said: while four jobs run on two workers the results page
// is read over and over, and as soon as a job reads as succeeded the next page holds it.
TEST_F(DaemonTest, AResultIsOnTheFirstPageAsSoonAsItsJobReadsAsSucceeded) {
  auto& d = start(2);
  // The empty page, computed once and then answered from the cache: the page the first result
  // must replace.
  const auto empty = d.get("/v1/results?limit=100");
  EXPECT_EQ(d.get("/v1/results?limit=100").body, empty.body);
  const auto primed = d.get("/metrics").body;
  EXPECT_NE(primed.find("adhpack_response_cache_hits_total 1\n"), std::string::npos) << primed;
  std::set<std::int64_t> pending;
  for (int seed = 81; seed <= 84; ++seed) pending.insert(submit(collision_spec(seed)));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  int pages = 0;
  while (!pending.empty() && std::chrono::steady_clock::now() < deadline) {
    for (auto it = pending.begin(); it != pending.end();) {
      const auto state = d.get_json("/v1/jobs/" + std::to_string(*it)).at("state").get<std::string>();
      std::set<std::int64_t> listed;
      const json page = d.get_json("/v1/results?limit=100");
      for (const auto& item : page.at("items")) listed.insert(item.at("job_id").get<std::int64_t>());
      ++pages;
      if (state == "succeeded") {
        EXPECT_TRUE(listed.count(*it)) << "job " << *it << " succeeded but the next page lacks it";
        it = pending.erase(it);
      } else {
        ASSERT_TRUE(state == "queued" || state == "running") << state;
        ++it;
      }
    }
  }
  EXPECT_TRUE(pending.empty()) << pages << " pages read";
}

// A cached answer (sent by the I/O thread from the cache's own bytes) is byte for byte the
// computed one, headers included, and a HEAD of it says the same length with no body; a daemon
// without the cache answers the same bytes. A token the daemon does not know is refused even for
// a page the cache holds.
TEST_F(DaemonTest, CachedAnswersAreByteIdenticalToComputedOnes) {
  auto& d = start(1);
  const auto id = submit(collision_spec(7));
  ASSERT_EQ(d.wait_job(id)["state"], "succeeded");
  for (const std::string target : {"/v1/results?limit=100", "/v1/eos"}) {
    SCOPED_TRACE(target);
    const auto computed = d.get(target);
    ASSERT_EQ(computed.status, 200) << computed.body;
    for (int i = 0; i < 3; ++i) {
      const auto hit = d.get(target);
      EXPECT_EQ(hit.status, 200);
      EXPECT_EQ(hit.headers, computed.headers);
      EXPECT_EQ(hit.body, computed.body);
    }
    const auto head = http_request(d.port(), "HEAD", target);
    EXPECT_EQ(head.status, 200);
    EXPECT_EQ(head.header("content-length"), std::to_string(computed.body.size()));
    EXPECT_TRUE(head.body.empty());
    EXPECT_EQ(http_request(d.port(), "GET", target, "", {{"Authorization", "Bearer not-a-token"}}).status, 401);
  }
  const auto metrics = d.get("/metrics").body;
  EXPECT_NE(metrics.find("adhpack_response_cache_hits_total 8\n"), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("adhpack_response_cache_misses_total 2\n"), std::string::npos) << metrics;

  const auto page = d.get("/v1/results?limit=100"), eos = d.get("/v1/eos");
  d.stop();
  auto& uncached = start_on(dir_, 1, {"--no-response-cache"});
  EXPECT_EQ(uncached.get("/v1/results?limit=100").body, page.body);
  EXPECT_EQ(uncached.get("/v1/eos").body, eos.body);
}

// Each thread of a process, by name, with its niceness (/proc/PID/task/TID/stat: the name in
// parentheses, then the fields from the third on; the niceness is the 19th).
static std::vector<std::pair<std::string, int>> thread_niceness(pid_t pid) {
  std::vector<std::pair<std::string, int>> out;
  for (const auto& task : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task")) {
    std::ifstream in(task.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto open = stat.find('('), close = stat.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;  // the thread ended meanwhile
    std::istringstream rest(stat.substr(close + 2));
    std::string field;
    for (int i = 3; i < 19 && rest >> field; ++i) {
    }
    int nice = 0;
    if (rest >> nice) out.emplace_back(stat.substr(open + 1, close - open - 1), nice);
  }
  return out;
}

// The simulation workers run --worker-nice above the daemon's niceness (default
// kDefaultWorkerNice), so a request's thread takes a core from them at once; the I/O and handler
// threads keep the daemon's own. --worker-nice 0 leaves the workers there too.
TEST_F(DaemonTest, WorkerThreadsRunNicedBelowTheHttpThreads) {
  for (const int wanted : {adh::server::limits::kDefaultWorkerNice, 0, 19}) {
    SCOPED_TRACE("--worker-nice " + std::to_string(wanted));
    auto& d = wanted == adh::server::limits::kDefaultWorkerNice
                  ? start_on(dir_ / "default", 2)
                  : start_on(dir_ / std::to_string(wanted), 2, {"--worker-nice", std::to_string(wanted)});
    errno = 0;
    const int base = getpriority(PRIO_PROCESS, static_cast<id_t>(d.pid()));
    ASSERT_EQ(errno, 0);
    const int expected = std::min(19, base + wanted);
    // The workers set their own niceness as they start, which may be just after /readyz answers.
    std::vector<std::pair<std::string, int>> threads;
    for (int tries = 0; tries < 200; ++tries) {
      threads = thread_niceness(d.pid());
      int niced = 0;
      for (const auto& [name, nice] : threads) niced += name.rfind("adh-worker-", 0) == 0 && nice == expected;
      if (niced == 2) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    int workers = 0, http = 0;
    for (const auto& [name, nice] : threads) {
      if (name.rfind("adh-worker-", 0) == 0) {
        ++workers;
        EXPECT_EQ(nice, expected) << name;
      } else if (name.rfind("adh-io-", 0) == 0 || name.rfind("adh-http-", 0) == 0) {
        ++http;
        EXPECT_EQ(nice, base) << name;
      }
    }
    EXPECT_EQ(workers, 2);
    EXPECT_EQ(http, adh::server::limits::kHandlerThreads + 1);  // two I/O threads, the first of them main's
    d.stop();
  }
}

// A small deposition (100 spheres, draft, capped simulated time so it ends in seconds): its
// result, CSV row, H5MD snapshot and measured-vs-theory P(c).
TEST_F(DaemonTest, SmallDepositionResultSnapshotAndVoronoi) {
  auto& d = start(1);
  const json spec{{"scene", "deposition"},
                  {"seed", 5},
                  {"particles", {{"count", 100}}},
                  {"fidelity", {{"preset", "draft"}}},
                  {"deposition",
                   {{"adhesion_number", 10}, {"box_side_radii", 5}, {"insertion", "column"}, {"initial_volume_fraction", 0.3},
                    {"max_sim_time_s", 0.0015}}}};
  const auto id = submit(spec);
  const auto job = d.wait_job(id, std::chrono::seconds(120));
  ASSERT_EQ(job["state"], "succeeded") << job.dump();
  EXPECT_TRUE(job["links"].contains("snapshot"));

  const auto res = d.get_json("/v1/results/" + std::to_string(id));
  EXPECT_EQ(res["scene"], "deposition");
  EXPECT_DOUBLE_EQ(res["ad"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(res["radius_um"].get<double>(), 5.0);
  EXPECT_EQ(res["fidelity"], "draft");
  ASSERT_TRUE(res["phi"].is_number()) << res.dump();
  ASSERT_TRUE(res["z_mean"].is_number()) << res.dump();
  EXPECT_TRUE(res["result"].contains("voronoi_cdf"));
  // The preset's measured fidelity bound travels with the result; one run has no statistical error.
  EXPECT_EQ(res["result"]["uncertainty"]["fidelity"]["preset"], "draft");
  EXPECT_EQ(res["result"]["preset_revision"], adh::scene::kPresetRevision);  // which definition of "draft"
  const StudyBound draft = study_bounds(ADH_SOURCE_DIR).at("draft");  // docs/data/fidelity/study.jsonl
  EXPECT_NEAR(res["result"]["uncertainty"]["fidelity"]["phi"].get<double>(), draft.phi, 1e-12);
  EXPECT_NEAR(res["result"]["uncertainty"]["fidelity"]["z_mean"].get<double>(), draft.z_mean, 1e-12);
  EXPECT_NEAR(res["result"]["phi_fidelity_bound"].get<double>(), draft.phi, 1e-12);
  EXPECT_TRUE(res["result"]["uncertainty"]["statistical"]["phi"].is_null());
  // The snapshot is named by the route that serves it, never by the file's path on the server.
  const std::string route = "/v1/results/" + std::to_string(id) + "/snapshot";
  EXPECT_EQ(res["result"]["snapshot"], route);
  EXPECT_EQ(res["links"]["snapshot"], route);
  EXPECT_EQ(res.dump().find(d.data().string()), std::string::npos) << "a server path in the result";

  auto csv = d.get("/v1/results?format=csv&scene=deposition&ad_min=9&ad_max=11");
  ASSERT_EQ(csv.status, 200);
  std::istringstream lines(csv.body);
  std::string header, row;
  std::getline(lines, header);
  std::getline(lines, row);
  EXPECT_EQ(row.rfind(std::to_string(id) + ",deposition,10.0,5.0,30.0,draft,", 0), 0u) << row;
  EXPECT_TRUE(d.get_json("/v1/results?ad_min=11")["items"].empty());

  auto snap = d.get("/v1/results/" + std::to_string(id) + "/snapshot");
  ASSERT_EQ(snap.status, 200);
  EXPECT_EQ(snap.header("content-type"), "application/x-hdf5");
  ASSERT_GE(snap.body.size(), 8u);
  EXPECT_EQ(snap.body.substr(0, 8), std::string("\x89HDF\r\n\x1a\n", 8));
  const auto copy = dir_ / "downloaded.h5";
  std::ofstream(copy, std::ios::binary) << snap.body;
  const auto h5 = adh::snapshot::read_h5md(copy.string());
  EXPECT_EQ(h5.position_m.size(), 100u);

  // The packing the dashboard draws is the stored snapshot: the same spheres at the same places
  // (to float32 rounding), each sphere's Z its count of bonded contacts in the file, and the
  // result's measurement slab (docs/api.md, the packing layout).
  auto pk = d.get("/v1/results/" + std::to_string(id) + "/packing");
  ASSERT_EQ(pk.status, 200) << pk.body;
  EXPECT_EQ(pk.header("content-type"), "application/vnd.adhpack.packing");
  const std::size_t n = h5.position_m.size();
  ASSERT_EQ(pk.body.size(), 32 + 17 * n);
  EXPECT_EQ(pk.body.substr(0, 8), "ADHPACK1");
  auto f32 = [&](std::size_t at) {
    float f;
    std::memcpy(&f, pk.body.data() + at, 4);
    return static_cast<double>(f);
  };
  std::uint32_t n_read;
  std::memcpy(&n_read, pk.body.data() + 8, 4);
  EXPECT_EQ(n_read, n);
  EXPECT_NEAR(f32(16), h5.box_side_m, 1e-7 * h5.box_side_m);
  EXPECT_NEAR(f32(24), res["result"]["slab_z_min_m"].get<double>(), 1e-7 * h5.box_height_m);
  EXPECT_NEAR(f32(28), res["result"]["slab_z_max_m"].get<double>(), 1e-7 * h5.box_height_m);
  std::vector<int> contacts_of(n, 0);
  for (const auto& c : h5.contacts) ++contacts_of[c[0]], ++contacts_of[c[1]];
  const double slab_lo = res["result"]["slab_z_min_m"], slab_hi = res["result"]["slab_z_max_m"];
  double z_slab = 0;
  int in_slab = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(f32(32 + 12 * i + 4 * k), h5.position_m[i][k], 1e-7 * h5.box_height_m) << i;
    ASSERT_NEAR(f32(32 + 12 * n + 4 * i), h5.radius_m[i], 1e-7 * h5.radius_m[i]) << i;
    const int zi = static_cast<unsigned char>(pk.body[32 + 16 * n + i]);
    ASSERT_EQ(zi, contacts_of[i]) << i;
    if (h5.position_m[i].z() >= slab_lo && h5.position_m[i].z() <= slab_hi) z_slab += zi, ++in_slab;
  }
  // What the viewer colours is what the result measured: Z averaged over the slab's spheres.
  ASSERT_EQ(in_slab, res["result"]["n_in_slab"].get<int>());
  EXPECT_NEAR(z_slab / in_slab, res["z_mean"].get<double>(), 1e-12);
  EXPECT_EQ(job["links"]["packing"], "/v1/results/" + std::to_string(id) + "/packing");

  auto v = d.get("/v1/results/" + std::to_string(id) + "/voronoi");
  ASSERT_EQ(v.status, 200) << v.body;
  const auto vj = json::parse(v.body);
  const auto c = vj["measured"]["c"].get<std::vector<double>>();
  ASSERT_FALSE(c.empty());
  const auto th = adh::eos::theory_cdf(res["z_mean"].get<double>(), c);
  ASSERT_EQ(vj["theory"]["p"].size(), th.points.size());
  for (std::size_t i = 0; i < th.points.size(); ++i)
    EXPECT_DOUBLE_EQ(vj["theory"]["p"][i].get<double>(), th.points[i].p);
  EXPECT_DOUBLE_EQ(vj["theory"]["phi"].get<double>(), th.phi);

  // The stored point shows up in the phase diagram; the MLP check uses it exactly when the result
  // says it may (settled, Ad > 1, gravity effect below 3 %, Z in [2, 6]) and otherwise names it
  // under one reason.
  const auto pd = d.get_json("/v1/phase-diagram");
  ASSERT_EQ(pd["stored"].size(), 1u);
  EXPECT_EQ(pd["stored"][0]["job_id"], id);
  const auto mlp = d.get_json("/v1/mlp");
  const json& rr = res["result"];
  const double z = rr["z_mean"].get<double>();
  const bool eligible = rr["settled"].get<bool>() && rr["analysis_valid"].get<bool>() &&
                        rr["gravity_effect"].get<double>() < 0.03 && z >= 2 && z <= 6;
  EXPECT_EQ(mlp["n_points"], eligible ? 1 : 0) << rr["settled"] << " " << rr["gravity_effect"] << " " << z;
  EXPECT_EQ(mlp["n_excluded"], eligible ? 0 : 1);
  if (eligible) {
    EXPECT_EQ(mlp["runs"]["used"], json::array({id}));
    EXPECT_EQ(mlp["runs"]["fidelity"], "draft");
  } else {
    ASSERT_EQ(mlp["runs"]["excluded"].size(), 1u) << mlp["runs"].dump();
    const std::string reason = mlp["runs"]["excluded"].begin().key();
    EXPECT_EQ(mlp["runs"]["excluded_examples"][reason], json::array({id})) << reason;
  }
}

// Labels are free text for the lab: kept with the job (outside the spec and its hash), returned
// on jobs and results, and a filter of both listings; a sweep's jobs carry the sweep's label.
TEST_F(DaemonTest, LabelsAreStoredReturnedAndFilterJobsAndResults) {
  auto& d = start(2);
  json spec = collision_spec(31);
  spec["label"] = "silica, batch 7";
  const auto id = submit(spec);
  const auto job = d.wait_job(id);
  ASSERT_EQ(job["state"], "succeeded") << job.dump();
  EXPECT_EQ(job["label"], "silica, batch 7");
  EXPECT_FALSE(job["spec"].contains("label"));
  const auto unlabelled = submit(collision_spec(32));
  d.wait_job(unlabelled);
  EXPECT_TRUE(d.get_json("/v1/jobs/" + std::to_string(unlabelled))["label"].is_null());
  const json sweep{{"label", "sweep over Ad"},
                   {"base", {{"scene", "collision"}, {"seed", 40}, {"collision", {{"velocity_m_s", 0.5}}}}},
                   {"axes", {{"radius_um", {2.0, 3.0}}}}};
  const auto sw = d.post("/v1/sweeps", sweep);
  ASSERT_EQ(sw.status, 202) << sw.body;
  const json swept = json::parse(sw.body);
  for (const auto& j : swept["jobs"]) ASSERT_EQ(d.wait_job(j["id"].get<std::int64_t>())["state"], "succeeded");

  const auto labelled = d.get_json("/v1/jobs?label=silica%2C%20batch%207");
  ASSERT_EQ(labelled["items"].size(), 1u) << labelled.dump();
  EXPECT_EQ(labelled["items"][0]["id"], id);
  EXPECT_EQ(d.get_json("/v1/jobs?label=sweep%20over%20Ad")["items"].size(), 2u);
  const auto results = d.get_json("/v1/results?label=sweep%20over%20Ad");
  ASSERT_EQ(results["items"].size(), 2u) << results.dump();
  for (const auto& r : results["items"]) EXPECT_EQ(r["label"], "sweep over Ad");
  EXPECT_EQ(d.get_json("/v1/results/" + std::to_string(id))["label"], "silica, batch 7");
  EXPECT_TRUE(d.get_json("/v1/results?label=nobody")["items"].empty());
  auto csv = d.get("/v1/results?format=csv&label=silica%2C%20batch%207");
  ASSERT_EQ(csv.status, 200);
  // The label (quoted: it holds a comma), then the submitter, the CSV's last column.
  EXPECT_NE(csv.body.find(",\"silica, batch 7\",anonymous\r\n"), std::string::npos) << csv.body;
  // A label longer than the schema's 200 characters is refused at its pointer.
  json long_label = collision_spec(33);
  long_label["label"] = std::string(201, 'x');
  const auto refused = d.post("/v1/jobs", long_label);
  EXPECT_EQ(refused.status, 422);
  EXPECT_NE(refused.body.find("/label"), std::string::npos) << refused.body;
}

// A queued job reports how many queued jobs a worker takes before it, and the number falls as
// the queue moves.
TEST_F(DaemonTest, QueuedJobsReportTheirQueuePosition) {
  auto& d = start(1);
  const auto running = submit(long_spec(61));
  d.wait_state(running, "running");
  const auto first = submit(long_spec(62)), second = submit(long_spec(63));
  EXPECT_EQ(d.get_json("/v1/jobs/" + std::to_string(first))["queue_position"], 0);
  EXPECT_EQ(d.get_json("/v1/jobs/" + std::to_string(second))["queue_position"], 1);
  EXPECT_FALSE(d.get_json("/v1/jobs/" + std::to_string(running)).contains("queue_position"));
  ASSERT_EQ(d.del("/v1/jobs/" + std::to_string(first)).status, 200);
  EXPECT_EQ(d.get_json("/v1/jobs/" + std::to_string(second))["queue_position"], 0);
  d.del("/v1/jobs/" + std::to_string(second));
  d.del("/v1/jobs/" + std::to_string(running));
}

// Each queued job carries a forecast: one worker takes the queue in order, so the first queued job
// starts when the running job is expected to end (its live ETA, or its estimate less the time it
// has run) and each next one when the one before it is expected to end; a job's expected run is
// the wall time of its own dry-run estimate.
TEST_F(DaemonTest, QueuedJobsCarryTheirExpectedStartAndFinish) {
  auto& d = start(1);
  const auto running = submit(long_spec(81));
  d.wait_state(running, "running");
  const json first_spec = long_spec(82), second_spec = medium_spec(83);
  const auto first = submit(first_spec), second = submit(second_spec);
  auto estimate = [&](const json& spec) {
    const auto r = d.post("/v1/jobs?dry_run=true", spec);
    EXPECT_EQ(r.status, 200) << r.body;
    return json::parse(r.body)["estimate"]["wall_time_s"].get<double>();
  };
  const double first_wall = estimate(first_spec), second_wall = estimate(second_spec), running_wall = estimate(long_spec(81));
  const json before = d.get_json("/v1/jobs/" + std::to_string(running));
  const json page = d.get_json("/v1/jobs?state=queued");
  const json live = d.get_json("/v1/jobs/" + std::to_string(running));
  ASSERT_EQ(page["items"].size(), 2u) << page.dump();
  const json f1 = page["items"][0]["forecast"], f2 = page["items"][1]["forecast"];
  ASSERT_EQ(page["items"][0]["id"], first);
  ASSERT_TRUE(f1.is_object() && f2.is_object()) << page.dump();
  EXPECT_DOUBLE_EQ(f1["wall_time_s"].get<double>(), first_wall);
  EXPECT_DOUBLE_EQ(f2["wall_time_s"].get<double>(), second_wall);
  EXPECT_NEAR(f1["finish_in_s"].get<double>() - f1["start_in_s"].get<double>(), first_wall, 1e-9 * first_wall);
  EXPECT_DOUBLE_EQ(f2["start_in_s"].get<double>(), f1["finish_in_s"].get<double>()) << "one worker: the second waits for the first";
  EXPECT_NEAR(f2["finish_in_s"].get<double>() - f2["start_in_s"].get<double>(), second_wall, 1e-9 * f2["finish_in_s"].get<double>());
  // The first starts when the running job ends: its live ETA when it reports one (read just
  // before and just after the listing: between the two, within 10 % or 2 s), else at most its
  // whole estimate.
  const double start1 = f1["start_in_s"].get<double>();
  EXPECT_GE(start1, 0.0);
  auto eta = [](const json& j) {
    return j["progress"].is_object() && j["progress"]["eta_s"].is_number() ? std::optional<double>(j["progress"]["eta_s"].get<double>())
                                                                            : std::nullopt;
  };
  if (eta(before) && eta(live)) {
    const double lo = std::min(*eta(before), *eta(live)), hi = std::max(*eta(before), *eta(live));
    EXPECT_GE(start1, 0.9 * lo - 2.0) << before.dump() << live.dump();
    EXPECT_LE(start1, 1.1 * hi + 2.0) << before.dump() << live.dump();
  } else if (!eta(before) && !eta(live)) {
    EXPECT_LE(start1, running_wall);
  }  // else the ETA appeared between the reads: either figure may have been used
  EXPECT_TRUE(f1["start_at"].is_string() && f1["finish_at"].is_string());
  // A single job's read carries the same forecast.
  const json one = d.get_json("/v1/jobs/" + std::to_string(second));
  ASSERT_TRUE(one["forecast"].is_object()) << one.dump();
  EXPECT_DOUBLE_EQ(one["forecast"]["wall_time_s"].get<double>(), second_wall);
  EXPECT_FALSE(live.contains("forecast")) << "only queued jobs have one";
  for (auto id : {second, first, running}) d.del("/v1/jobs/" + std::to_string(id));
}

// GET /v1/sweeps lists past sweeps beside active ones, with their jobs by state and their points'
// progress (a point: the replicas of one axis value), filtered and paged like the other listings.
TEST_F(DaemonTest, SweepsAreListedActiveAndPastWithTheirPoints) {
  auto& d = start(1);
  const json past{{"label", "past sweep"}, {"base", collision_spec(91)}, {"axes", {{"radius_um", {2.0, 3.0}}, {"replicas", 2}}}};
  auto r = d.post("/v1/sweeps", past);
  ASSERT_EQ(r.status, 202) << r.body;
  const json a = json::parse(r.body);
  for (const auto& j : a["jobs"]) ASSERT_EQ(d.wait_job(j["id"].get<std::int64_t>())["state"], "succeeded");
  const auto running = submit(long_spec(92));  // holds the one worker: the next sweep waits
  d.wait_state(running, "running");
  const json waiting{{"label", "waiting sweep"}, {"base", collision_spec(93)}, {"axes", {{"radius_um", {2.0, 3.0, 4.0}}}}};
  r = d.post("/v1/sweeps", waiting);
  ASSERT_EQ(r.status, 202) << r.body;
  const json b = json::parse(r.body);

  const json all = d.get_json("/v1/sweeps");
  ASSERT_EQ(all["items"].size(), 2u) << all.dump();
  const json pa = all["items"][0], pb = all["items"][1];
  EXPECT_EQ(pa["id"], a["id"]);
  EXPECT_EQ(pa["state"], "finished");
  EXPECT_EQ(pa["label"], "past sweep");
  EXPECT_EQ(pa["submitter"], "anonymous");
  EXPECT_EQ(pa["jobs"], 4);
  EXPECT_EQ(pa["counts"]["succeeded"], 4);
  EXPECT_EQ(pa["points"], (json{{"total", 2}, {"finished", 2}, {"succeeded", 2}})) << "2 radii x 2 replicas";
  EXPECT_EQ(pa["links"]["self"], "/v1/sweeps/" + std::to_string(a["id"].get<int>()));
  EXPECT_EQ(pb["state"], "active");
  EXPECT_EQ(pb["counts"]["queued"], 3);
  EXPECT_EQ(pb["points"], (json{{"total", 3}, {"finished", 0}, {"succeeded", 0}}));

  auto ids_of = [&](const std::string& q) {
    std::vector<int> out;
    const json page = d.get_json("/v1/sweeps" + q);  // kept: a range-for over a temporary's member dangles
    for (const auto& s : page["items"]) out.push_back(s["id"].get<int>());
    return out;
  };
  const int ia = a["id"].get<int>(), ib = b["id"].get<int>();
  EXPECT_EQ(ids_of("?state=active"), std::vector<int>{ib});
  EXPECT_EQ(ids_of("?state=finished"), std::vector<int>{ia});
  EXPECT_EQ(ids_of("?label=waiting%20sweep"), std::vector<int>{ib});
  EXPECT_EQ(ids_of("?submitter=anonymous"), (std::vector<int>{ia, ib}));
  EXPECT_TRUE(ids_of("?submitter=nobody").empty());
  // Pages: oldest first by default, newest first on request; a cursor holds to its filters.
  const json p1 = d.get_json("/v1/sweeps?limit=1");
  ASSERT_EQ(p1["items"].size(), 1u);
  EXPECT_EQ(p1["items"][0]["id"], ia);
  ASSERT_TRUE(p1["next_cursor"].is_string());
  const json p2 = d.get_json("/v1/sweeps?limit=1&cursor=" + p1["next_cursor"].get<std::string>());
  EXPECT_EQ(p2["items"][0]["id"], ib);
  EXPECT_TRUE(p2["next_cursor"].is_null());
  const json n1 = d.get_json("/v1/sweeps?order=newest_first&limit=1");
  EXPECT_EQ(n1["items"][0]["id"], ib);
  const json n2 = d.get_json("/v1/sweeps?order=newest_first&limit=1&cursor=" + n1["next_cursor"].get<std::string>());
  EXPECT_EQ(n2["items"][0]["id"], ia);
  EXPECT_EQ(d.get("/v1/sweeps?limit=1&state=active&cursor=" + p1["next_cursor"].get<std::string>()).status, 400);
  const auto bad = d.get("/v1/sweeps?state=done");
  EXPECT_EQ(bad.status, 400);
  EXPECT_NE(bad.body.find("/query/state"), std::string::npos) << bad.body;
  for (const auto& j : b["jobs"]) d.del("/v1/jobs/" + std::to_string(j["id"].get<std::int64_t>()));
  d.del("/v1/jobs/" + std::to_string(running));
}

namespace {
// Reads GET /v1/jobs/{id}/events frame by frame, handing each frame's event name and data to
// `on_frame`, until the daemon closes the stream or `limit` has passed (the stream sends a
// keep-alive comment every 15 s, so the limit is checked at least that often). Returns the
// response head.
std::string read_job_events(unsigned short port, std::int64_t id, std::chrono::seconds limit,
                            const std::function<void(const std::string&, const json&)>& on_frame) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval timeout{60, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  const std::string request = "GET /v1/jobs/" + std::to_string(id) + "/events HTTP/1.1\r\nHost: localhost\r\n\r\n";
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::send(fd, request.data(), request.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(request.size())) {
    ::close(fd);
    return "";
  }
  std::string pending, head;
  char chunk[4096];
  for (ssize_t n; std::chrono::steady_clock::now() < deadline && (n = ::recv(fd, chunk, sizeof chunk, 0)) > 0;) {
    pending.append(chunk, static_cast<std::size_t>(n));
    if (head.empty()) {
      const auto end = pending.find("\r\n\r\n");
      if (end == std::string::npos) continue;
      head = pending.substr(0, end);
      pending.erase(0, end + 4);
    }
    for (auto end = pending.find("\n\n"); end != std::string::npos; end = pending.find("\n\n")) {
      std::istringstream frame(pending.substr(0, end));
      pending.erase(0, end + 2);
      std::string event, data;
      for (std::string line; std::getline(frame, line);) {
        if (line.rfind("event: ", 0) == 0) event = line.substr(7);
        if (line.rfind("data: ", 0) == 0) data += line.substr(6);
      }
      if (!event.empty()) on_frame(event, json::parse(data));  // ": keep-alive" comments carry no event
    }
  }
  ::close(fd);
  return head;
}
}  // namespace

// A long job's stream: a frame arrives each time its progress changes, steps, simulated time and
// wall time rising frame to frame; cancelled after four such frames, the stream's last frame is the
// terminal state and the daemon closes it.
TEST_F(DaemonTest, ProgressStreamsAsServerSentEvents) {
  auto& d = start(1);
  const auto id = submit(long_spec(7));
  constexpr std::size_t kFrames = 4;
  std::vector<json> progress;
  std::string last_event;
  json last;
  bool cancelled = false;
  const std::string head = read_job_events(d.port(), id, std::chrono::seconds(120), [&](const std::string& event, const json& data) {
    if (event == "progress" && data["progress"].is_object()) progress.push_back(data["progress"]);
    if (progress.size() == kFrames && !cancelled) cancelled = d.del("/v1/jobs/" + std::to_string(id)).status == 202;
    last_event = event;
    last = data;
  });
  EXPECT_NE(head.find("Content-Type: text/event-stream"), std::string::npos) << head;
  ASSERT_GE(progress.size(), kFrames);
  EXPECT_TRUE(cancelled);
  for (std::size_t k = 1; k < progress.size(); ++k) {
    SCOPED_TRACE(progress[k].dump());
    EXPECT_GT(progress[k]["steps"].get<std::uint64_t>(), progress[k - 1]["steps"].get<std::uint64_t>());
    EXPECT_GT(progress[k]["sim_time_s"].get<double>(), progress[k - 1]["sim_time_s"].get<double>());
    EXPECT_GT(progress[k]["wall_time_s"].get<double>(), progress[k - 1]["wall_time_s"].get<double>());
    EXPECT_GE(progress[k]["fraction"].get<double>(), 0.0);
    EXPECT_LE(progress[k]["fraction"].get<double>(), 1.0);
  }
  EXPECT_EQ(last_event, "state");
  EXPECT_EQ(last["state"], "cancelled") << last.dump();
}

namespace {
// The steps of a running job's latest progress report, once they exceed `after` (polled).
std::uint64_t wait_progress(const Daemon& d, std::int64_t id, std::uint64_t after) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    const json j = d.get_json("/v1/jobs/" + std::to_string(id));
    if (j["progress"].is_object() && j["progress"]["steps"].get<std::uint64_t>() > after)
      return j["progress"]["steps"].get<std::uint64_t>();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ADD_FAILURE() << "job " << id << " reported no progress beyond " << after << " steps";
  return after;
}

// A gauge's value in the /metrics text, -1 when it is absent.
double metric(const std::string& text, const std::string& name) {
  const auto at = text.find("\n" + name + " ");
  return at == std::string::npos ? -1.0 : std::stod(text.substr(at + name.size() + 2));
}
}  // namespace

// One worker: the first long job runs (its progress advances, the rate gauge shows it), the second
// waits. Cancelling the queued one ends it at once without it ever starting; cancelling the running
// one stops it, which frees the only worker: the next job runs and succeeds.
TEST_F(DaemonTest, CancelQueuedAndRunningJobs) {
  auto& d = start(1);
  const auto running = submit(long_spec(1));
  const auto queued = submit(long_spec(2));
  d.wait_state(running, "running");
  const std::uint64_t first = wait_progress(d, running, 0);
  EXPECT_GT(wait_progress(d, running, first), first);
  const auto m = d.get("/metrics").body;
  EXPECT_GT(metric(m, "adhpack_particle_steps_per_second"), 0.0) << m;
  EXPECT_EQ(metric(m, "adhpack_queue_depth"), 1.0) << m;
  EXPECT_EQ(d.get_json("/v1/jobs/" + std::to_string(queued))["state"], "queued");

  auto cq = d.del("/v1/jobs/" + std::to_string(queued));
  EXPECT_EQ(cq.status, 200) << cq.body;
  EXPECT_EQ(json::parse(cq.body)["state"], "cancelled");
  const json q = d.get_json("/v1/jobs/" + std::to_string(queued));
  EXPECT_EQ(q["state"], "cancelled");
  EXPECT_TRUE(q["started_at"].is_null()) << q.dump();  // it never ran

  auto cr = d.del("/v1/jobs/" + std::to_string(running));
  EXPECT_EQ(cr.status, 202) << cr.body;
  const json r = d.wait_job(running, std::chrono::seconds(30));
  EXPECT_EQ(r["state"], "cancelled");
  EXPECT_TRUE(r["progress"].is_null()) << r.dump();
  EXPECT_FALSE(r["finished_at"].is_null()) << r.dump();
  EXPECT_EQ(d.del("/v1/jobs/" + std::to_string(running)).status, 409);
  // The cancelled job let go of the only worker: a new job starts and finishes.
  EXPECT_EQ(d.wait_job(submit(collision_spec(5)), std::chrono::seconds(60))["state"], "succeeded");
  EXPECT_EQ(metric(d.get("/metrics").body, "adhpack_queue_depth"), 0.0);
}

TEST_F(DaemonTest, SweepOfFourJobsOnTwoWorkers) {
  auto& d = start(2);
  json sweep{{"base", collision_spec(3)}, {"axes", {{"radius_um", {5.0, 10.0}}, {"replicas", 2}}}};
  auto r = d.post("/v1/sweeps", sweep);
  ASSERT_EQ(r.status, 202) << r.body;
  auto s = json::parse(r.body);
  ASSERT_EQ(s["jobs"].size(), 4u);
  EXPECT_EQ(s["created"], 4);
  std::set<std::int64_t> ids;
  for (const auto& j : s["jobs"]) ids.insert(j["id"].get<std::int64_t>());
  EXPECT_EQ(ids.size(), 4u);
  for (auto id : ids) EXPECT_EQ(d.wait_job(id)["state"], "succeeded");
  auto g = d.get_json("/v1/sweeps/" + std::to_string(s["id"].get<int>()));
  EXPECT_EQ(g["counts"]["succeeded"], 4);
  auto listed = d.get_json("/v1/jobs?sweep_id=" + std::to_string(s["id"].get<int>()));
  EXPECT_EQ(listed["items"].size(), 4u);
  EXPECT_EQ(d.get_json("/v1/results?radius_um=10")["items"].size(), 2u);
}

TEST_F(DaemonTest, IdenticalSpecGivesOneJobUnlessForced) {
  auto& d = start();
  const auto a = submit(collision_spec(11));
  const auto b = submit(collision_spec(11), 200);
  EXPECT_EQ(a, b);
  const auto c = submit(collision_spec(11), 202, "?force=true");
  EXPECT_NE(a, c);
  auto all = d.get_json("/v1/jobs");
  EXPECT_EQ(all["items"].size(), 2u);
}

TEST_F(DaemonTest, KillNineWhileTwoJobsRunThenRestart) {
  auto& d = start(2);
  const auto done = submit(collision_spec(21));
  ASSERT_EQ(d.wait_job(done)["state"], "succeeded");
  const auto before = d.get("/v1/results/" + std::to_string(done)).body;

  const json medium = medium_spec(31), medium2 = medium_spec(32);
  const auto a = submit(medium);
  const auto b = submit(medium2);
  d.wait_state(a, "running");
  d.wait_state(b, "running");
  d.stop(SIGKILL);

  EXPECT_EQ(sql_one(dir_ / "adhpack.sqlite", "SELECT COUNT(*) FROM jobs WHERE state='running'"), "2");
  auto& d2 = start(2);
  const auto ja = d2.wait_job(a, std::chrono::seconds(150));
  const auto jb = d2.wait_job(b, std::chrono::seconds(150));
  EXPECT_EQ(ja["state"], "succeeded") << ja.dump();
  EXPECT_EQ(jb["state"], "succeeded") << jb.dump();
  EXPECT_EQ(ja["attempts"], 2);
  EXPECT_EQ(jb["attempts"], 2);
  EXPECT_EQ(d2.get("/v1/results/" + std::to_string(done)).body, before);
  d2.stop(SIGTERM);

  const auto db = dir_ / "adhpack.sqlite";
  EXPECT_EQ(sql_one(db, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(sql_one(db, "SELECT COUNT(*) FROM jobs"), "3");
  EXPECT_EQ(sql_one(db, "SELECT COUNT(*) FROM results"), "3");
  EXPECT_EQ(sql_one(db, "SELECT COUNT(DISTINCT spec_hash) FROM jobs"), "3");
}

TEST_F(DaemonTest, SigtermDrainsAndRequeuesRunningJob) {
  auto& d = start(1);
  const auto id = submit(long_spec(41));
  d.wait_state(id, "running");
  const int st = d.stop(SIGTERM);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << st;
  EXPECT_EQ(sql_one(dir_ / "adhpack.sqlite", "SELECT state FROM jobs WHERE id=" + std::to_string(id)), "queued");
  EXPECT_EQ(sql_one(dir_ / "adhpack.sqlite", "PRAGMA integrity_check"), "ok");
}

TEST_F(DaemonTest, SecondDaemonOnTheSameDataDirectoryIsRefused) {
  auto& d = start(1);
  Daemon second(dir_);
  EXPECT_THROW(second.start(1), std::runtime_error);
  std::ifstream log(dir_ / "daemon.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("is locked"), std::string::npos) << text;
  EXPECT_EQ(d.get("/readyz").status, 200);
}

// The lock used to be a file's existence: delete it and a second daemon served the same
// database. Now it is the directory's own lock, so deleting the file changes nothing.
TEST_F(DaemonTest, SecondDaemonIsRefusedEvenAfterTheLockFileIsDeleted) {
  auto& d = start(1);
  std::error_code ec;
  std::filesystem::remove(dir_ / "adhpackd.lock", ec);
  ASSERT_FALSE(std::filesystem::exists(dir_ / "adhpackd.lock"));
  Daemon second(dir_);
  EXPECT_THROW(second.start(1), std::runtime_error) << "a second daemon started on a served data directory";
  std::ifstream log(dir_ / "daemon.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("is locked"), std::string::npos) << text;
  EXPECT_EQ(d.get("/readyz").status, 200);
  // Once the first one has stopped, the directory is free again.
  d.stop();
  Daemon third(dir_);
  EXPECT_NO_THROW(third.start(1));
}

TEST_F(DaemonTest, TokenGuardsWritesOnly) {
  const auto token = dir_ / "token";
  std::ofstream(token) << "t0ken-abc\n";
  auto& d = start(1, {"--token-file", token.string()});
  auto no = d.post("/v1/jobs", collision_spec());
  EXPECT_EQ(no.status, 401);
  EXPECT_EQ(no.header("content-type"), "application/problem+json");
  auto yes = http_request(d.port(), "POST", "/v1/jobs", collision_spec().dump(),
                          {{"Authorization", "Bearer t0ken-abc"}});
  EXPECT_EQ(yes.status, 202) << yes.body;
  EXPECT_EQ(d.get("/v1/jobs").status, 200);
  EXPECT_EQ(d.del("/v1/jobs/1").status, 401);
}

TEST_F(DaemonTest, OperationalEndpoints) {
  auto& d = start(1);
  EXPECT_EQ(d.get("/healthz").status, 200);
  EXPECT_EQ(d.get("/readyz").status, 200);
  submit(collision_spec(51));
  auto m = d.get("/metrics");
  ASSERT_EQ(m.status, 200);
  for (const char* k : {"adhpack_queue_depth", "adhpack_jobs{state=\"queued\"}", "adhpack_job_duration_seconds_bucket",
                        "adhpack_particle_steps_per_second"})
    EXPECT_NE(m.body.find(k), std::string::npos) << k;
  auto o = d.get("/openapi.json");
  ASSERT_EQ(o.status, 200);
  auto spec = json::parse(o.body);
  EXPECT_TRUE(spec["paths"].contains("/v1/jobs"));
  EXPECT_EQ(o.header("content-location"), "/schemas/openapi.json");
  // Every $ref of the document resolves against /schemas/ on the daemon itself.
  std::function<void(const json&)> refs = [&](const json& j) {
    if (j.is_object()) {
      for (auto it = j.begin(); it != j.end(); ++it) {
        if (it.key() == "$ref" && it.value().is_string() && it.value().get<std::string>()[0] != '#') {
          const auto file = it.value().get<std::string>().substr(0, it.value().get<std::string>().find('#'));
          EXPECT_EQ(d.get("/schemas/" + file).status, 200) << file;
        } else {
          refs(it.value());
        }
      }
    } else if (j.is_array()) {
      for (const auto& x : j) refs(x);
    }
  };
  refs(spec);
  EXPECT_EQ(d.get("/v1/jobs").headers.count("content-type"), 1u);
  EXPECT_EQ(http_request(d.port(), "HEAD", "/healthz").status, 200);
}

TEST_F(DaemonTest, EosPhaseDiagramAndMlpAgreeWithTheLibrary) {
  auto& d = start(1);
  auto e = d.get_json("/v1/eos?branch=adhesive&z_min=2&z_max=6&points=9&c3=1.5");
  ASSERT_EQ(e["points"].size(), 9u) << e.dump();
  adh::eos::AdhesiveBranchParams p;
  p.c3 = 1.5;
  const auto curve = adh::eos::adhesive_curve(p, 9, 2.0, 6.0);
  for (std::size_t i = 0; i < 9; ++i) {
    EXPECT_DOUBLE_EQ(e["points"][i]["z"].get<double>(), curve.points[i].z);
    EXPECT_DOUBLE_EQ(e["points"][i]["phi"].get<double>(), curve.points[i].phi);
    EXPECT_DOUBLE_EQ(e["points"][i]["b"].get<double>(), curve.points[i].b);
  }
  EXPECT_DOUBLE_EQ(e["parameters"]["c3"].get<double>(), 1.5);

  auto f = d.get_json("/v1/eos?branch=frictional&points=3");
  ASSERT_EQ(f["points"].size(), 3u);
  EXPECT_DOUBLE_EQ(f["points"][0]["z"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(f["points"][2]["z"].get<double>(), 6.0);
  EXPECT_DOUBLE_EQ(f["points"][1]["phi"].get<double>(), adh::eos::frictional_phi(5.0));

  auto pd = d.get_json("/v1/phase-diagram?points=5");
  const auto lib = adh::eos::phase_diagram({}, 5, 51, 0.125);
  ASSERT_EQ(pd["branches"]["adhesive"].size(), 5u);
  EXPECT_DOUBLE_EQ(pd["branches"]["adhesive"][3]["phi"].get<double>(), lib.adhesive[3].phi);
  EXPECT_DOUBLE_EQ(pd["landmarks"]["rlp"]["phi"].get<double>(), lib.rlp.phi);
  EXPECT_DOUBLE_EQ(pd["landmarks"]["mlp"]["phi"].get<double>(), lib.mlp.phi);
  EXPECT_TRUE(pd["stored"].is_array());

  auto mlp = d.get("/v1/mlp");
  ASSERT_EQ(mlp.status, 200) << mlp.body;
  const auto m = json::parse(mlp.body);
  const auto lm = adh::eos::check_mlp({});
  EXPECT_DOUBLE_EQ(m["theory_phi_at_z2"].get<double>(), lm.theory_phi_at_z2);
  EXPECT_DOUBLE_EQ(m["b_mlp_exact"].get<double>(), lm.b_mlp_exact);
  EXPECT_EQ(m["n_points"], 0);
}

// ---- malformed requests: each gets the right 4xx problem+json, and the daemon keeps serving ----
struct Bad {
  std::string name, method, target, body;
  int status;
  std::string pointer;  // expected among errors[].pointer ("-" = do not check)
  std::map<std::string, std::string> headers = {};
};

TEST_F(DaemonTest, MalformedRequestsGetProblemJson) {
  auto& d = start(1);
  const auto done = submit(collision_spec(61));
  ASSERT_EQ(d.wait_job(done)["state"], "succeeded");
  const std::string jobs_cursor = [&] {
    submit(collision_spec(62));
    return d.get_json("/v1/jobs?limit=1")["next_cursor"].get<std::string>();
  }();
  auto spec_with = [](const std::string& pointer, const json& v) {
    json s = collision_spec(99);
    s[json::json_pointer(pointer)] = v;
    return s.dump();
  };
  json big_sweep{{"base", collision_spec()},
                 {"axes", {{"radius_um", json::array()}, {"replicas", 1000}}}};
  big_sweep["axes"]["radius_um"] = {1.0, 2.0};
  const std::vector<Bad> cases{
      {"truncated json", "POST", "/v1/jobs", "{", 400, ""},
      {"not json", "POST", "/v1/jobs", "scene=collision", 400, ""},
      {"NaN literal", "POST", "/v1/jobs", R"({"scene":"collision","seed":NaN})", 400, ""},
      {"trailing garbage", "POST", "/v1/jobs", R"({"scene":"collision"} x)", 400, ""},
      {"array body", "POST", "/v1/jobs", "[]", 422, "-"},
      {"empty object", "POST", "/v1/jobs", "{}", 422, "-"},
      {"scene wrong type", "POST", "/v1/jobs", R"({"scene":5})", 422, "/scene"},
      {"scene unknown", "POST", "/v1/jobs", R"({"scene":"explode"})", 422, "/scene"},
      {"seed negative", "POST", "/v1/jobs", spec_with("/seed", -1), 422, "/seed"},
      {"seed string", "POST", "/v1/jobs", spec_with("/seed", "abc"), 422, "/seed"},
      {"seed fractional", "POST", "/v1/jobs", spec_with("/seed", 1.5), 422, "/seed"},
      {"unknown field", "POST", "/v1/jobs", spec_with("/bogus", 1), 422, "/bogus"},
      {"unknown nested field", "POST", "/v1/jobs", spec_with("/material/colour", "red"), 422, "/material/colour"},
      {"unknown sweep field", "POST", "/v1/sweeps", json{{"base", collision_spec()}, {"colour", 1}}.dump(), 422, "/colour"},
      {"radius zero", "POST", "/v1/jobs", spec_with("/particles/radius_um", 0), 422, "/particles/radius_um"},
      {"count too large", "POST", "/v1/jobs", spec_with("/particles/count", 1000000000), 422, "/particles/count"},
      {"poisson out of range", "POST", "/v1/jobs", spec_with("/material/poisson_ratio", 0.7), 422, "/material/poisson_ratio"},
      {"preset unknown", "POST", "/v1/jobs", spec_with("/fidelity/preset", "ultra"), 422, "/fidelity/preset"},
      {"velocity wrong type", "POST", "/v1/jobs", spec_with("/collision/velocity_m_s", "fast"), 422, "/collision/velocity_m_s"},
      {"text/plain body", "POST", "/v1/jobs", collision_spec().dump(), 415, "-", {{"Content-Type", "text/plain"}}},
      {"empty body", "POST", "/v1/jobs", "", 400, ""},
      {"force not boolean", "POST", "/v1/jobs?force=maybe", collision_spec().dump(), 400, "/query/force"},
      {"unknown submit param", "POST", "/v1/jobs?priority=1", collision_spec().dump(), 400, "/query/priority"},
      {"unknown route", "GET", "/v1/nope", "", 404, "-"},
      {"unknown top route", "GET", "/admin", "", 404, "-"},
      {"method on jobs", "PUT", "/v1/jobs", "", 405, "-"},
      {"method on results", "DELETE", "/v1/results", "", 405, "-"},
      {"method on healthz", "POST", "/healthz", "", 405, "-"},
      {"job id not a number", "GET", "/v1/jobs/abc", "", 404, "-"},
      {"job id missing", "GET", "/v1/jobs/99999", "", 404, "-"},
      {"result missing", "GET", "/v1/results/99999", "", 404, "-"},
      {"snapshot of a collision", "GET", "/v1/results/" + std::to_string(done) + "/snapshot", "", 404, "-"},
      {"cancel finished", "DELETE", "/v1/jobs/" + std::to_string(done), "", 409, "-"},
      {"bad cursor", "GET", "/v1/jobs?cursor=garbage", "", 400, "/query/cursor"},
      {"cursor of other listing", "GET", "/v1/results?cursor=" + jobs_cursor, "", 400, "/query/cursor"},
      {"cursor with other filter", "GET", "/v1/jobs?state=queued&cursor=" + jobs_cursor, "", 400, "/query/cursor"},
      {"limit zero", "GET", "/v1/jobs?limit=0", "", 400, "/query/limit"},
      {"limit too big", "GET", "/v1/jobs?limit=5000", "", 400, "/query/limit"},
      {"limit not a number", "GET", "/v1/jobs?limit=ten", "", 400, "/query/limit"},
      {"state unknown", "GET", "/v1/jobs?state=done", "", 400, "/query/state"},
      {"unknown list param", "GET", "/v1/jobs?colour=red", "", 400, "/query/colour"},
      {"bad percent escape", "GET", "/v1/jobs?state=%zz", "", 400, "-"},
      {"ad_min not a number", "GET", "/v1/results?ad_min=abc", "", 400, "/query/ad_min"},
      {"ad_min nan", "GET", "/v1/results?ad_min=nan", "", 400, "/query/ad_min"},
      {"ad_min > ad_max", "GET", "/v1/results?ad_min=5&ad_max=1", "", 400, "/query/ad_min"},
      {"format unknown", "GET", "/v1/results?format=xml", "", 400, "/query/format"},
      {"fidelity unknown", "GET", "/v1/results?fidelity=best", "", 400, "/query/fidelity"},
      {"eos one point", "GET", "/v1/eos?points=1", "", 400, "/query/points"},
      {"eos z below 2", "GET", "/v1/eos?z_min=1", "", 400, "/query/z_min"},
      {"eos reversed range", "GET", "/v1/eos?z_min=5&z_max=3", "", 400, "/query/z_max"},
      {"eos frictional below 4", "GET", "/v1/eos?branch=frictional&z_min=2", "", 400, "/query/z_min"},
      {"eos unknown branch", "GET", "/v1/eos?branch=sticky", "", 400, "/query/branch"},
      {"eos c3 zero", "GET", "/v1/eos?c3=0", "", 400, "/query/c3"},
      {"mlp unknown param", "GET", "/v1/mlp?x=1", "", 400, "/query/x"},
      {"sweep without base", "POST", "/v1/sweeps", "{}", 422, "/base"},
      {"sweep replicas zero", "POST", "/v1/sweeps",
       json{{"base", collision_spec()}, {"axes", {{"replicas", 0}}}}.dump(), 422, "/axes/replicas"},
      {"sweep too large", "POST", "/v1/sweeps", big_sweep.dump(), 422, "/axes"},
      {"sweep base invalid", "POST", "/v1/sweeps", json{{"base", {{"scene", "nope"}}}}.dump(), 422, "/base/scene"},
  };
  ASSERT_GE(cases.size(), 30u);
  for (const auto& c : cases) {
    auto r = http_request(d.port(), c.method, c.target, c.body, c.headers);
    EXPECT_EQ(r.status, c.status) << c.name << ": " << r.body;
    EXPECT_EQ(r.header("content-type"), "application/problem+json") << c.name;
    auto j = json::parse(r.body, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << c.name << ": " << r.body;
    EXPECT_EQ(j.value("status", 0), c.status) << c.name;
    for (const char* k : {"type", "title", "detail", "errors"}) EXPECT_TRUE(j.contains(k)) << c.name << " lacks " << k;
    if (c.pointer != "-") {
      bool found = false;
      for (const auto& e : j["errors"]) found = found || e.value("pointer", "?") == c.pointer;
      EXPECT_TRUE(found) << c.name << ": no error at '" << c.pointer << "' in " << r.body;
    }
  }
  // Transport-level abuse.
  const std::string huge(2u << 20, 'x');
  auto big = http_request(d.port(), "POST", "/v1/jobs", "{\"scene\":\"" + huge + "\"}");
  EXPECT_EQ(big.status, 413);
  EXPECT_EQ(big.header("content-type"), "application/problem+json");
  auto hdr = raw_request(d.port(), "GET /healthz HTTP/1.1\r\nHost: localhost\r\nX-Big: " + std::string(32u << 10, 'a') + "\r\n\r\n");
  EXPECT_EQ(hdr.rfind("HTTP/1.1 431", 0), 0u) << hdr.substr(0, 200);
  auto junk = raw_request(d.port(), "GARBAGE\r\n\r\n");
  EXPECT_EQ(junk.rfind("HTTP/1.1 400", 0), 0u) << junk.substr(0, 200);
  auto longurl = http_request(d.port(), "GET", "/v1/jobs?cursor=" + std::string(5000, 'A'));
  EXPECT_EQ(longurl.status, 414);

  EXPECT_EQ(d.get("/healthz").status, 200);
  EXPECT_EQ(d.get_json("/v1/jobs/" + std::to_string(done))["state"], "succeeded");
}

TEST_F(DaemonTest, DryRunEstimatesAndEngineRefusalsAreCaughtAtSubmission) {
  auto& d = start(1);
  const json spec{{"scene", "deposition"}, {"particles", {{"count", 100}, {"radius_um", 1}}},
                  {"deposition", {{"adhesion_number", 3}}}};
  auto r = d.post("/v1/jobs?dry_run=true", spec);
  ASSERT_EQ(r.status, 200) << r.body;
  const auto est = json::parse(r.body);
  EXPECT_GT(est["estimate"]["steps"].get<double>(), 1e4);
  EXPECT_GE(est["estimate"]["max_wall_time_s"].get<double>(), est["estimate"]["wall_time_s"].get<double>());
  EXPECT_TRUE(d.get_json("/v1/jobs")["items"].empty());
  // δ_C / (U0 Δt) < 5: refused with the knob named, nothing queued.
  json coarse = spec;
  coarse["fidelity"] = {{"time_step_s", 1e-8}};
  auto refused = d.post("/v1/jobs", coarse);
  EXPECT_EQ(refused.status, 422) << refused.body;
  EXPECT_NE(refused.body.find("/fidelity/time_step_s"), std::string::npos) << refused.body;
  EXPECT_TRUE(d.get_json("/v1/jobs")["items"].empty());
}

// ---- Hardening (issue 15): attacks a real daemon must survive ----

// A 70 KB body nested 35 000 levels deep used to overflow the stack (SIGSEGV) with no token
// needed. The daemon must answer 400 naming the depth limit on both write routes and live on.
TEST_F(DaemonTest, DeeplyNestedBodyIsRefusedAndTheDaemonLives) {
  auto& d = start(1);
  const std::string deep = std::string(35000, '[') + std::string(35000, ']');
  for (const char* route : {"/v1/jobs", "/v1/sweeps"}) {
    const auto r = http_request(d.port(), "POST", route, deep);
    EXPECT_EQ(r.status, 400) << route << ": " << r.body;
    EXPECT_EQ(r.header("content-type"), "application/problem+json");
    EXPECT_NE(json::parse(r.body)["detail"].get<std::string>().find(std::to_string(adh::server::limits::kMaxJsonDepth)),
              std::string::npos)
        << r.body;
  }
  EXPECT_EQ(d.get("/healthz").status, 200);
  EXPECT_GT(submit(collision_spec(3501)), 0);  // and still takes work
}

// HTTP/1.1 makes Host mandatory (and single); without this a client could skip the Host
// allow-list by leaving the header out.
TEST_F(DaemonTest, HostIsRequiredOnHttp11AndMustBeOneWeServe) {
  auto& d = start(1, {"--allowed-host", "lab-server"});
  auto status_of = [](const std::string& reply) { return reply.substr(0, 12); };
  EXPECT_EQ(status_of(raw_request(d.port(), "GET /healthz HTTP/1.1\r\nConnection: close\r\n\r\n")), "HTTP/1.1 400");
  EXPECT_EQ(status_of(raw_request(d.port(), "GET /healthz HTTP/1.1\r\nHost: localhost\r\nHost: localhost\r\n"
                                            "Connection: close\r\n\r\n")),
            "HTTP/1.1 400");
  EXPECT_EQ(status_of(raw_request(d.port(), "GET /healthz HTTP/1.0\r\n\r\n")), "HTTP/1.1 200");  // 1.0 has no Host
  EXPECT_EQ(http_request(d.port(), "GET", "/healthz", "", {{"Host", "evil.example:80"}}).status, 421);
  EXPECT_EQ(http_request(d.port(), "GET", "/healthz", "", {{"Host", "lab-server:80"}}).status, 200);
  // A page on another origin cannot submit, even to a tokenless daemon.
  EXPECT_EQ(http_request(d.port(), "POST", "/v1/jobs", collision_spec().dump(), {{"Origin", "http://evil.example"}}).status,
            403);
  EXPECT_EQ(http_request(d.port(), "POST", "/v1/jobs", collision_spec().dump(), {{"Content-Type", "text/plain"}}).status,
            415);
}

// ---- a full disk (a real one: the data directory on a small tmpfs, filled up) ----

// The issue: the ledger write threw after the job had left the in-memory queue, so the running
// job stayed `running`, the queued ones `queued`, and none ran again without a restart, while
// /readyz said 200 and submissions got a generic 500. Now: 507 for submissions, /readyz 503 while
// the disk is full, and once space returns every job finishes without a restart.
TEST_F(DaemonTest, FullDiskStrandsNoJobAndSaysSo) {
  SmallTmpfs disk(dir_ / "disk", 16u << 20);
  if (!disk.ok()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root/CAP_SYS_ADMIN)";
  auto& d = start_on(dir_ / "disk", 1);
  const auto running = submit(long_spec(71));
  d.wait_state(running, "running");
  const auto queued = submit(collision_spec(72));  // the one worker is busy: it waits
  EXPECT_EQ(d.get_json("/v1/jobs/" + std::to_string(queued))["state"], "queued");

  const auto filler = disk.fill();
  const auto refused = d.post("/v1/jobs", collision_spec(73));
  EXPECT_EQ(refused.status, 507) << refused.body;
  EXPECT_EQ(refused.header("content-type"), "application/problem+json");
  EXPECT_NE(refused.body.find("full"), std::string::npos) << refused.body;
  EXPECT_EQ(d.get("/readyz").status, 503);
  // Cancelling the running job needs no write to be accepted; recording it must wait.
  EXPECT_EQ(d.del("/v1/jobs/" + std::to_string(running)).status, 202);
  EXPECT_EQ(d.get("/readyz").status, 503);
  EXPECT_EQ(d.get("/healthz").status, 200);  // alive, just not ready

  std::filesystem::remove(filler);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (d.get("/readyz").status != 200 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(d.get("/readyz").status, 200) << "space is back, the daemon must be ready again";
  EXPECT_EQ(d.wait_job(running, std::chrono::seconds(60))["state"], "cancelled");
  EXPECT_EQ(d.wait_job(queued, std::chrono::seconds(60))["state"], "succeeded");
  const auto again = submit(collision_spec(73));
  EXPECT_EQ(d.wait_job(again)["state"], "succeeded");
  d.stop();
  EXPECT_EQ(sql_one(dir_ / "disk" / "adhpack.sqlite", "PRAGMA integrity_check"), "ok");
}

// A deposition finishing while the snapshot disk is full (issue 37 item 10) ended `failed` for good
// while /readyz said ready. Now it goes back to the queue, /readyz says the snapshot directory
// cannot be written, and once space returns the job runs again and succeeds, with its snapshot.
TEST_F(DaemonTest, ADepositionMeetingAFullSnapshotDiskIsHeldNotFailed) {
  // The snapshots on a disk of their own (a 1 MiB tmpfs), the ledger beside them on another.
  SmallTmpfs disk(dir_ / "data" / "snapshots", 1u << 20);
  if (!disk.ok()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root/CAP_SYS_ADMIN)";
  auto& d = start_on(dir_ / "data", 1);
  const auto filler = disk.fill();
  const auto id = submit(small_deposition(82));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool held = false;
  while (!held && std::chrono::steady_clock::now() < deadline) {
    const auto j = d.get_json("/v1/jobs/" + std::to_string(id));
    ASSERT_NE(j.value("state", ""), "failed") << j.dump();
    held = j.value("state", "") == "queued" && j.value("error", json()).is_string();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(held) << "the job was never put back";
  const auto ready = d.get("/readyz");
  EXPECT_EQ(ready.status, 503);
  EXPECT_NE(ready.body.find("snapshot directory"), std::string::npos) << ready.body;
  std::filesystem::remove(filler);
  const auto done = d.wait_job(id, std::chrono::seconds(90));
  EXPECT_EQ(done["state"], "succeeded") << done.dump();
  EXPECT_EQ(d.get("/readyz").status, 200);
  EXPECT_EQ(d.get("/v1/results/" + std::to_string(id) + "/snapshot").status, 200);
}

// ---- lock-outs: slow or idle sockets, and running out of file descriptors ----
namespace {
// Sockets connected to the daemon that never send a request (or only the start of one).
std::vector<std::unique_ptr<boost::asio::ip::tcp::socket>> idle_sockets(boost::asio::io_context& ioc,
                                                                       unsigned short port, int n,
                                                                       const std::string& first_bytes = "") {
  namespace net = boost::asio;
  std::vector<std::unique_ptr<net::ip::tcp::socket>> out;
  for (int i = 0; i < n; ++i) {
    auto s = std::make_unique<net::ip::tcp::socket>(ioc);
    boost::system::error_code ec;
    s->connect(net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), port), ec);
    if (ec) continue;
    if (!first_bytes.empty()) net::write(*s, net::buffer(first_bytes), ec);
    out.push_back(std::move(s));
  }
  return out;
}

// utime + stime of a process, in seconds.
double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  std::getline(in, line);
  std::istringstream rest(line.substr(line.rfind(')') + 2));
  std::string field;
  double ticks = 0;
  for (int i = 3; rest >> field; ++i)
    if (i == 14 || i == 15) ticks += std::stod(field);
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}
}  // namespace

// The issue: 512 idle sockets from one client filled the connection limit and every new client
// was closed at accept. Now one client holds at most kMaxConnectionsPerClient, so another client
// is served while 600 idle sockets (some with half a request) are open; the surplus is refused
// and counted, and an idle socket is closed by the header deadline.
TEST_F(DaemonTest, SlowlorisFromOneClientLocksNobodyOut) {
  rlimit fds{};
  getrlimit(RLIMIT_NOFILE, &fds);
  if (fds.rlim_cur < 2000) {
    fds.rlim_cur = std::min<rlim_t>(fds.rlim_max, 2000);
    setrlimit(RLIMIT_NOFILE, &fds);
  }
  if (fds.rlim_cur < 700) GTEST_SKIP() << "this test needs 700 file descriptors";
  auto& d = start(1);
  boost::asio::io_context ioc;
  auto idle = idle_sockets(ioc, d.port(), 300);
  auto slow = idle_sockets(ioc, d.port(), 300, "GET /healthz HTTP/1.1\r\nHost: localhost\r\n");
  ASSERT_GE(idle.size() + slow.size(), 600u);

  EXPECT_EQ(http_get_from("127.0.0.2", d.port(), "/healthz").status, 200) << "a second client is locked out";
  // The surplus of the first client was refused at accept, and counted as such.
  const auto m = http_get_from("127.0.0.3", d.port(), "/metrics");
  ASSERT_EQ(m.status, 200);
  EXPECT_GE(metric(m.body, "adhpack_connections_refused_total{reason=\"per_client\"}"),
            600.0 - adh::server::limits::kMaxConnectionsPerClient)
      << m.body;

  // A socket that never completes its headers is closed by the daemon (EOF), not held forever.
  idle.clear();
  slow.clear();
  auto one = idle_sockets(ioc, d.port(), 1);
  ASSERT_EQ(one.size(), 1u);
  one[0]->non_blocking(false);
  struct timeval cap{3 * static_cast<int>(adh::server::limits::kHeaderTimeout.count()), 0};
  setsockopt(one[0]->native_handle(), SOL_SOCKET, SO_RCVTIMEO, &cap, sizeof cap);
  char byte = 0;
  const auto n = ::recv(one[0]->native_handle(), &byte, 1, 0);
  EXPECT_EQ(n, 0) << "expected the daemon to close an idle socket (EOF); recv gave " << n << " errno " << errno;
  EXPECT_EQ(d.get("/healthz").status, 200);
}

// The issue: out of file descriptors, the accept loop retried at once, forever (5 CPU-seconds in
// 5 s, nothing logged, health unreachable). Now each failed accept is counted, logged (throttled)
// and followed by a kAcceptBackoff pause; once descriptors are free the daemon serves again.
TEST_F(DaemonTest, OutOfFileDescriptorsTheAcceptLoopBacksOffAndRecovers) {
  auto& d = start(1);
  // Leave the daemon a few descriptors beyond those it holds now.
  const auto open_fds = std::distance(std::filesystem::directory_iterator("/proc/" + std::to_string(d.pid()) + "/fd"),
                                      std::filesystem::directory_iterator());
  rlimit normal{};
  ASSERT_EQ(prlimit(d.pid(), RLIMIT_NOFILE, nullptr, &normal), 0) << std::strerror(errno);
  const rlimit low{static_cast<rlim_t>(open_fds + 6), normal.rlim_max};  // soft only: it can be raised back
  ASSERT_EQ(prlimit(d.pid(), RLIMIT_NOFILE, &low, nullptr), 0) << std::strerror(errno);
  boost::asio::io_context ioc;
  auto held = idle_sockets(ioc, d.port(), 20);  // the first few take the descriptors, the rest wait in the backlog
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let it reach EMFILE

  // Over a one-second window of EMFILE the accept loop must mostly sleep: a spinning loop burns
  // the whole second; the backoff leaves it under a quarter of that even on a loaded machine.
  const double cpu0 = cpu_seconds(d.pid());
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const double cpu = cpu_seconds(d.pid()) - cpu0;
  EXPECT_LT(cpu, 0.25) << "the accept loop spins while out of file descriptors";

  held.clear();  // descriptors come back as the daemon sees these close
  ASSERT_EQ(prlimit(d.pid(), RLIMIT_NOFILE, &normal, nullptr), 0) << std::strerror(errno);
  const auto m = d.get("/metrics");
  ASSERT_EQ(m.status, 200) << "the daemon must serve again once descriptors are free";
  EXPECT_GT(metric(m.body, "adhpack_accept_errors_total"), 0.0) << m.body;
  std::ifstream log(dir_ / "daemon.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("accept failed"), std::string::npos) << text;
}
