// Restart files with real processes (docs/lab-admin.md, Restart files): `adhpackd run --checkpoint`
// killed with SIGKILL and run again with --resume ends as the run never interrupted; a run stopped
// at its cap continues with a larger cap; a damaged file is refused by name. And the daemon: a job
// running when `adhpackd serve` is killed with SIGKILL is taken up by the next daemon on the same
// data directory from its last checkpoint (the result says from which step: the checkpoint's),
// ends as the same job run without interruption, and its restart file is gone once it has a verdict.
// And the Slurm executor's batch script: a run killed mid-way (a node lost, a time limit) and the
// job run again by a new batch (the executor's resubmission) resumes from the job's restart file.
#include "tests/server/daemon/daemon_fixture.hpp"

#include "server/jobs/slurm.hpp"
#include "server/jobs/spool.hpp"
#include "snapshot/checkpoint.hpp"

#include <fstream>

namespace adh::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// Sticky 1 µm spheres through the inlet, the draft preset: seconds on one core.
json bed(int count) {
  return {{"scene", "deposition"},
          {"seed", 5},
          {"particles", {{"count", count}, {"radius_um", 1}}},
          {"deposition", {{"adhesion_number", 20}, {"box_side_radii", 6}}},
          {"fidelity", {{"preset", "draft"}}}};
}

// The members the physics decides (not the wall time, rates, the regime's timing or the restart's own).
json physics_of(json result) {
  for (const char* key : {"wall_time_s", "particle_steps_per_s", "resumed", "checkpoints_written", "snapshot", "provenance"})
    result.erase(key);
  return result;
}

json parse_result(const RunResult& r) {
  EXPECT_EQ(r.code, 0) << r.err;
  return json::parse(r.out);
}

void wait_for_file(const fs::path& path, pid_t pid) {
  while (!fs::exists(path)) {
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the run ended before it wrote " << path;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::uint64_t checkpoint_steps(const fs::path& path) {
  return snapshot::read_checkpoint(path.string()).integers.at("steps").at(0);
}

class ResumeTest : public DaemonFixture {};

TEST_F(ResumeTest, AKilledRunResumesFromItsCheckpointAsIfNeverInterrupted) {
  const fs::path spec = dir_ / "bed.json", ckpt = dir_ / "bed.ckpt";
  std::ofstream(spec) << bed(80).dump();
  const json plain = parse_result(run(ADHPACKD_PATH, {"run", spec.string(), "--threads", "1"}));

  pid_t pid = spawn_logged({ADHPACKD_PATH, "run", spec.string(), "--threads", "1", "--checkpoint", ckpt.string(),
                            "--checkpoint-interval", "1"},
                           dir_ / "killed.log");
  wait_for_file(ckpt, pid);
  stop_process(pid, SIGKILL);
  const std::uint64_t saved_steps = checkpoint_steps(ckpt);
  const json resumed = parse_result(run(ADHPACKD_PATH, {"run", spec.string(), "--resume", ckpt.string()}));
  EXPECT_EQ(resumed["resumed"]["steps"].get<std::uint64_t>(), saved_steps);
  EXPECT_GT(saved_steps, 0u);
  EXPECT_EQ(resumed["threads"], 1) << "a resumed run takes the thread count of its checkpoint";
  EXPECT_EQ(resumed["phi"], plain["phi"]);
  EXPECT_EQ(resumed["z_mean"], plain["z_mean"]);
  EXPECT_EQ(physics_of(resumed), physics_of(plain)) << json::diff(physics_of(plain), physics_of(resumed)).dump();

  // Stopped at a cap, continued with a larger one (the spec differs in max_sim_time_s alone).
  json capped = bed(80), larger = bed(80);
  capped["deposition"]["max_sim_time_s"] = 0.3 * plain["sim_time_s"].get<double>();
  larger["deposition"]["max_sim_time_s"] = 10.0 * plain["sim_time_s"].get<double>();
  std::ofstream(dir_ / "capped.json") << capped.dump();
  std::ofstream(dir_ / "larger.json") << larger.dump();
  const fs::path cap_ckpt = dir_ / "cap.ckpt";
  const json stopped = parse_result(
      run(ADHPACKD_PATH, {"run", (dir_ / "capped.json").string(), "--threads", "1", "--checkpoint", cap_ckpt.string()}));
  EXPECT_FALSE(stopped["settled"].get<bool>());
  const json continued = parse_result(run(ADHPACKD_PATH, {"run", (dir_ / "larger.json").string(), "--resume", cap_ckpt.string()}));
  EXPECT_TRUE(continued["resumed"]["cap_changed"].get<bool>());
  EXPECT_EQ(continued["phi"], plain["phi"]) << "the larger cap is never reached: the bed settles as the plain run's";
  EXPECT_EQ(continued["steps"], plain["steps"]);

  // A damaged file: refused, naming it; the run does not start from zero behind the user's back.
  fs::resize_file(cap_ckpt, fs::file_size(cap_ckpt) / 3);
  const RunResult refused = run(ADHPACKD_PATH, {"run", spec.string(), "--resume", cap_ckpt.string()});
  EXPECT_EQ(refused.code, 3) << refused.err;
  EXPECT_NE(refused.err.find("checkpoint '" + cap_ckpt.string() + "' refused"), std::string::npos) << refused.err;
  const RunResult missing = run(ADHPACKD_PATH, {"run", spec.string(), "--resume", (dir_ / "none.ckpt").string()});
  EXPECT_EQ(missing.code, 2) << missing.err;
  EXPECT_NE(missing.err.find("no such file"), std::string::npos) << missing.err;
}

TEST_F(ResumeTest, AJobOfADaemonKilledMidRunResumesFromItsLastCheckpoint) {
  // Two workers on this machine's cores: one engine thread a job, in both daemons alike.
  const std::vector<std::string> flags{"--checkpoint-interval-s", "1"};
  auto& first = start_on(dir_, 2, flags);
  const json spec = bed(150);
  const auto id = submit_to(first, spec);
  const fs::path ckpt = dir_ / "checkpoints" / (std::to_string(id) + ".ckpt");
  first.wait_state(id, "running");
  while (!fs::exists(ckpt)) {
    ASSERT_EQ(first.get_json("/v1/jobs/" + std::to_string(id))["state"], "running") << "the job ended before a checkpoint";
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  first.stop(SIGKILL);
  const std::uint64_t saved_steps = checkpoint_steps(ckpt);
  ASSERT_GT(saved_steps, 0u);

  auto& second = start_on(dir_, 2, flags);
  const json job = second.wait_job(id, std::chrono::seconds(120));
  ASSERT_EQ(job["state"], "succeeded") << job.dump();
  EXPECT_EQ(job["attempts"], 2);
  const json result = second.get_json("/v1/results/" + std::to_string(id));
  ASSERT_TRUE(result["result"].contains("resumed")) << result.dump();
  // Taken up at the last checkpoint written before the kill, at most one interval of stepping back.
  EXPECT_EQ(result["result"]["resumed"]["steps"].get<std::uint64_t>(), saved_steps);
  EXPECT_FALSE(fs::exists(ckpt)) << "the restart file of a finished job is deleted";

  // The same spec run again, never interrupted: the same bed.
  const auto again = submit_to(second, spec, {202}, "?force=true");
  ASSERT_EQ(second.wait_job(again, std::chrono::seconds(120))["state"], "succeeded");
  const json plain = second.get_json("/v1/results/" + std::to_string(again));
  EXPECT_EQ(result["result"]["phi"], plain["result"]["phi"]);
  EXPECT_EQ(result["result"]["z_mean"], plain["result"]["z_mean"]);
  EXPECT_EQ(result["result"]["steps"], plain["result"]["steps"]);
  EXPECT_FALSE(plain["result"].contains("resumed"));
  second.stop(SIGTERM);
}

// The batch script the Slurm executor submits, run as a compute node runs it (no cluster needed):
// its run is killed with SIGKILL after a checkpoint, as a lost node or a preemption leaves it; the
// job then runs again in a new batch, as the executor resubmits an attempt Slurm stopped, and that
// attempt resumes from SPOOL/jobs/<id>/restart.ckpt at its step and ends as the plain run.
TEST_F(ResumeTest, ABatchJobRunAgainAfterItsRunWasKilledResumesFromItsRestartFile) {
  const fs::path spool_dir = dir_ / "spool";
  const std::int64_t id = 4;
  const json spec = bed(80);
  auto prepare = [&](const std::string& batch) {
    fs::create_directories(spool_dir / "jobs" / std::to_string(id) / batch);
    std::ofstream(spool_dir / "jobs" / std::to_string(id) / batch / jobs::spool::kSpecFile) << spec.dump();
    const fs::path script = spool_dir / (batch + ".sh");
    std::ofstream(script) << jobs::slurm::batch_script(spool_dir, batch, {id}, ADHPACKD_PATH, 1, 1.0);
    return script;
  };
  const fs::path restart = spool_dir / "jobs" / std::to_string(id) / jobs::slurm::kRestartFile;
  pid_t script = spawn_logged({"/bin/bash", prepare("b1").string()}, dir_ / "b1.log");
  wait_for_file(restart, script);
  const fs::path pid_file = spool_dir / "jobs" / std::to_string(id) / "b1" / jobs::spool::kPidFile;
  while (!fs::exists(pid_file)) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const pid_t run_pid = static_cast<pid_t>(std::stol(jobs::spool::read_file(pid_file).value_or("0")));
  ASSERT_GT(run_pid, 0);
  ::kill(run_pid, SIGKILL);
  stop_process(script, 0);
  const std::uint64_t saved_steps = checkpoint_steps(restart);
  ASSERT_GT(saved_steps, 0u);

  const RunResult again = run("/bin/bash", {prepare("b2").string()});
  EXPECT_EQ(again.code, 0) << again.err;
  const fs::path b2 = spool_dir / "jobs" / std::to_string(id) / "b2";
  const json envelope = json::parse(jobs::spool::read_file(b2 / jobs::spool::kResultFile).value_or("null"));
  ASSERT_TRUE(envelope.is_object()) << jobs::spool::read_file(b2 / "run.log").value_or("");
  ASSERT_EQ(envelope["status"], "succeeded") << envelope.dump();
  EXPECT_EQ(envelope["result"]["resumed"]["steps"].get<std::uint64_t>(), saved_steps);
  std::ofstream(dir_ / "bed.json") << spec.dump();
  const json plain = parse_result(run(ADHPACKD_PATH, {"run", (dir_ / "bed.json").string(), "--threads", "1"}));
  EXPECT_EQ(physics_of(envelope["result"]), physics_of(plain));
}

}  // namespace
}  // namespace adh::test
