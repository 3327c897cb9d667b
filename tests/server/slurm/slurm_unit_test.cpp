// What the Slurm executor says to Slurm and reads back, without a cluster: resources from the
// spec and the estimate, sbatch's arguments, squeue's lines, the state mapping, the batch script
// (run here by bash with the real adhpackd), the spool's atomic files and the executor's options.
// The executor against a real Slurm is slurm_executor_test.py.
#include "server/config/serve_options.hpp"
#include "server/jobs/slurm.hpp"
#include "server/jobs/spool.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>

using namespace adh::jobs;
using adh::server::SlurmOptions;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {
fs::path temp_dir(const char* tag) {
  auto d = fs::temp_directory_path() / (std::string(tag) + std::to_string(std::random_device{}()));
  fs::create_directories(d);
  return d;
}
bool has(const std::vector<std::string>& v, const std::string& x) { return std::find(v.begin(), v.end(), x) != v.end(); }
}  // namespace

TEST(SlurmResources, TimeLimitFromTheEstimateAtTheCapWithMargin) {
  SlurmOptions o;
  o.time_limit_factor = 2.0;
  const json spec{{"particles", {{"count", 1000}}}};
  // 1800 s at the cap: 2 x 1800 + 120 s = 3720 s -> 62 min.
  auto r = slurm::resources_for(spec, {{"max_wall_time_s", 1800.0}}, o);
  EXPECT_EQ(r.time_limit_min, 62);
  EXPECT_EQ(r.cpus, 1);
  // A tiny job still gets the floor; a missing or broken estimate too.
  EXPECT_EQ(slurm::resources_for(spec, {{"max_wall_time_s", 3.0}}, o).time_limit_min, slurm::kMinTimeLimitMin);
  EXPECT_EQ(slurm::resources_for(spec, json::object(), o).time_limit_min, slurm::kMinTimeLimitMin);
  o.cpus_per_job = 4;
  EXPECT_EQ(slurm::resources_for(spec, json::object(), o).cpus, 4);
}

TEST(SlurmResources, MemoryGrowsWithTheSphereCountUnlessSet) {
  SlurmOptions o;
  const auto small = slurm::resources_for({{"particles", {{"count", 40}}}}, json::object(), o);
  const auto big = slurm::resources_for({{"particles", {{"count", 100000}}}}, json::object(), o);
  EXPECT_EQ(small.memory_mb, slurm::kBaseMemoryMb + 1);
  // 100 000 spheres x 16 KiB = 1563 MB above the base (rounded up).
  EXPECT_EQ(big.memory_mb, slurm::kBaseMemoryMb + 1563);
  EXPECT_EQ(slurm::resources_for({{"scene", "collision"}}, json::object(), o).memory_mb, slurm::kBaseMemoryMb + 1);
  o.memory_mb = 4000;
  EXPECT_EQ(slurm::resources_for({{"particles", {{"count", 100000}}}}, json::object(), o).memory_mb, 4000);
}

TEST(SlurmSbatch, ArgumentsCarryResourcesAndTheSitesOptions) {
  SlurmOptions o;
  o.partition = "short";
  o.account = "lab42";
  o.qos = "normal";
  o.sbatch_args = {"--constraint=avx2"};
  slurm::Resources r{2, 62, 300};
  const auto a = slurm::sbatch_args(o, "adhpack-b1", 4, r, "/spool/batches/b1.sh", "/spool/batches/b1.log-%a");
  for (const char* x : {"--parsable", "--job-name=adhpack-b1", "--array=0-3", "--cpus-per-task=2", "--time=62",
                        "--mem=300M", "--partition=short", "--account=lab42", "--qos=normal", "--constraint=avx2",
                        "--output=/spool/batches/b1.log-%a"})
    EXPECT_TRUE(has(a, x)) << x;
  EXPECT_EQ(a.back(), "/spool/batches/b1.sh");
  // No partition, account or QOS unless configured: the cluster's defaults.
  const auto plain = slurm::sbatch_args(SlurmOptions{}, "adhpack-b2", 1, r, "s.sh", "l");
  EXPECT_TRUE(std::none_of(plain.begin(), plain.end(), [](const std::string& x) {
    return x.rfind("--partition", 0) == 0 || x.rfind("--account", 0) == 0 || x.rfind("--qos", 0) == 0;
  }));
  EXPECT_TRUE(has(plain, "--array=0-0"));
}

TEST(SlurmSbatch, ParsesTheJobIdOfParsableOutput) {
  EXPECT_EQ(slurm::parse_sbatch_id("1234\n"), "1234");
  EXPECT_EQ(slurm::parse_sbatch_id("77;cluster2\n"), "77");
  EXPECT_THROW(slurm::parse_sbatch_id("sbatch: error: Batch job submission failed\n"), std::runtime_error);
  EXPECT_THROW(slurm::parse_sbatch_id(""), std::runtime_error);
}

TEST(SlurmSqueue, ReadsArrayTasksOfOurJobsOnly) {
  const std::string out =
      "41|0|adhpack-b17-1|RUNNING|None\n"
      "41|3|adhpack-b17-1|PENDING|Resources\n"
      "  52|N/A|someone-else|RUNNING|None\n"
      "60|2|adhpack-b18-2|PENDING|QOSMaxJobsPerUserLimit\n"
      "garbage line\n"
      "61|0|adhpack-b19-3|COMPLETED|None\n";
  const auto v = slurm::parse_squeue(out, "adhpack-");
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[0].slurm_id(), "41_0");
  EXPECT_EQ(v[1].slurm_id(), "41_3");
  EXPECT_EQ(v[1].state, "PENDING");
  EXPECT_EQ(v[1].reason, "Resources");
  EXPECT_EQ(v[2].name, "adhpack-b18-2");
  EXPECT_EQ(v[2].reason, "QOSMaxJobsPerUserLimit");
  EXPECT_EQ(v[3].state, "COMPLETED");
}

TEST(SlurmStates, MapToPendingRunningOrFinished) {
  for (const char* s : {"PENDING", "REQUEUED", "REQUEUE_HOLD"}) EXPECT_EQ(slurm::phase_of(s), slurm::Phase::pending) << s;
  // COMPLETING is running: a job Slurm requeues passes through it before PENDING.
  for (const char* s : {"RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED"})
    EXPECT_EQ(slurm::phase_of(s), slurm::Phase::running) << s;
  for (const char* s : {"COMPLETED", "FAILED", "TIMEOUT", "NODE_FAIL", "PREEMPTED", "CANCELLED", "OUT_OF_MEMORY", "BOOT_FAIL"})
    EXPECT_EQ(slurm::phase_of(s), slurm::Phase::finished) << s;
}

TEST(SlurmProgram, CapturesOutputExitStatusAndTimeout) {
  auto r = slurm::run_program({"sh", "-c", "echo out; echo err >&2; exit 3"}, {});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.out, "out\n");
  EXPECT_EQ(r.err, "err\n");
  auto missing = slurm::run_program({"no-such-program-adhpack"}, {});
  EXPECT_NE(missing.exit_code, 0);
  const auto t0 = std::chrono::steady_clock::now();
  auto slow = slurm::run_program({"sleep", "30"}, {}, std::chrono::milliseconds(300));
  EXPECT_EQ(slow.exit_code, -1);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));  // killed, not waited for
  auto in_dir = slurm::run_program({"true"}, "/bin");
  EXPECT_EQ(in_dir.exit_code, 0);
}

TEST(SlurmSpool, AtomicWriteReplacesWholeFiles) {
  const auto dir = temp_dir("adh-spool-");
  spool::write_atomically(dir / "a.json", "{\"x\":1}");
  spool::write_atomically(dir / "a.json", "{\"x\":2}");
  EXPECT_EQ(spool::read_file(dir / "a.json").value(), "{\"x\":2}");
  EXPECT_FALSE(spool::read_file(dir / "missing").has_value());
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);  // no temporary left behind
  EXPECT_THROW(spool::write_atomically(dir / "no" / "such" / "dir", "x"), std::runtime_error);
  fs::remove_all(dir);
}

// The batch script as a compute node runs it: array task 1 runs the second job, in its own
// folder, and leaves the result envelope and the exit status there.
TEST(SlurmBatchScript, RunsTheTasksJobAndLeavesResultAndExitStatus) {
  const auto spool_dir = temp_dir("adh-batch-");
  const std::vector<std::int64_t> ids{7, 9};
  for (auto id : ids) fs::create_directories(spool_dir / "jobs" / std::to_string(id) / "b1");
  std::ofstream(spool_dir / "jobs" / "9" / "b1" / spool::kSpecFile) << R"({"scene": "collision", "collision": {"velocity_m_s": 0.5}})";
  std::ofstream(spool_dir / "jobs" / "9" / "b1" / spool::kExitFile) << "137\n";  // a stale file from a requeued run
  const auto script = spool_dir / "b1.sh";
  std::ofstream(script) << slurm::batch_script(spool_dir, "b1", ids, ADHPACKD_PATH, 1);
  const auto r = slurm::run_program({"env", "SLURM_ARRAY_TASK_ID=1", "bash", script.string()}, {}, std::chrono::seconds(60));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto dir = spool_dir / "jobs" / "9" / "b1";
  EXPECT_EQ(spool::read_file(dir / spool::kExitFile).value_or(""), "0\n");
  const auto env = json::parse(spool::read_file(dir / spool::kResultFile).value_or("null"));
  ASSERT_TRUE(env.is_object());
  EXPECT_EQ(env["status"], "succeeded");
  EXPECT_EQ(env["result"]["scene"], "collision");
  // Restitution of the default collision: a number in (0, 1].
  const double e = env["result"].value("restitution", env["result"].value("coefficient_of_restitution", -1.0));
  EXPECT_TRUE(e > 0 && e <= 1) << env["result"].dump();
  EXPECT_TRUE(fs::exists(dir / spool::kPidFile));
  EXPECT_TRUE(fs::exists(dir / "run.log"));
  EXPECT_FALSE(fs::exists(spool_dir / "jobs" / "7" / "b1" / spool::kExitFile));  // task 0's job did not run
  // A spec the engine refuses: exit status 2 and a failed envelope naming the field.
  std::ofstream(spool_dir / "jobs" / "7" / "b1" / spool::kSpecFile) << R"({"scene": "collision", "collision": {"velocity_m_s": -1}})";
  const auto bad = slurm::run_program({"env", "SLURM_ARRAY_TASK_ID=0", "bash", script.string()}, {}, std::chrono::seconds(60));
  EXPECT_EQ(bad.exit_code, 2);
  const auto fail = json::parse(spool::read_file(spool_dir / "jobs" / "7" / "b1" / spool::kResultFile).value_or("null"));
  ASSERT_TRUE(fail.is_object());
  EXPECT_EQ(fail["status"], "failed");
  EXPECT_NE(fail["error"].get<std::string>().find("/collision/velocity_m_s"), std::string::npos) << fail.dump();
  fs::remove_all(spool_dir);
}

TEST(SlurmOptionsConfig, ReadsTheSlurmObjectAndRefusesWhatCannotWork) {
  adh::server::ServeOptions o;
  o.executor = "slurm";
  EXPECT_THROW(adh::server::validate_executor(o), std::invalid_argument);  // no spool
  adh::server::apply_slurm_config({{"spool", "/shared/adhpack"}, {"partition", "short"}, {"cpus_per_job", 4},
                                   {"sbatch_args", {"--constraint=avx2"}}, {"poll_interval_s", 30}},
                                  o.slurm, ",slurm.partition,");
  EXPECT_EQ(o.slurm.spool, "/shared/adhpack");
  EXPECT_EQ(o.slurm.partition, "");  // given by a flag: the flag wins
  EXPECT_EQ(o.slurm.cpus_per_job, 4);
  EXPECT_EQ(o.slurm.poll_interval_s, 30);
  EXPECT_NO_THROW(adh::server::validate_executor(o));
  EXPECT_THROW(adh::server::apply_slurm_config({{"partiton", "x"}}, o.slurm, ","), std::runtime_error);
  o.slurm.poll_interval_s = 0.01;
  try {
    adh::server::validate_executor(o);
    ADD_FAILURE() << "a 10 ms poll interval was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("slurm.poll_interval_s"), std::string::npos) << e.what();
  }
  o.slurm.poll_interval_s = 10;
  o.executor = "kubernetes";
  EXPECT_THROW(adh::server::validate_executor(o), std::invalid_argument);
}

TEST(SlurmOptionsConfig, TheShippedSlurmExampleConfigLoadsAndValidates) {
  adh::server::ServeOptions o;
  adh::server::apply_config_file(fs::path(ADH_SOURCE_DIR) / "deploy" / "adhpackd.slurm.example.json", o, ",");
  EXPECT_EQ(o.executor, "slurm");
  EXPECT_EQ(o.slurm.spool, "/shared/adhpack/spool");
  EXPECT_EQ(o.slurm.partition, "short");
  EXPECT_NO_THROW(adh::server::validate_executor(o));
}
