// Restart files (scene/checkpoint.hpp, docs/lab-admin.md "Restart files"): a deposition checkpointed
// at three points of its course and resumed from each ends bit-identical to the run that was never
// interrupted (every position and velocity compared with ==, and φ, Z, the step count and the
// tallies of the result), writing checkpoints does not perturb a run, and a corrupt, truncated or
// foreign file is refused with an error that names the file and the cause.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "api/job_spec.hpp"
#include "scene/runner.hpp"
#include "snapshot/snapshot.hpp"

namespace adh::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// 80 sticky 1 µm spheres through the inlet (the default protocol) under gravity, the draft preset
// (adaptive step, coasting): a few seconds, with insertion, coasting, the structure watch and the
// step's ladder all carrying state across a checkpoint.
json restart_spec(int seed = 5) {
  return api::normalize_job_spec({{"scene", "deposition"},
                                  {"seed", seed},
                                  {"particles", {{"count", 80}, {"radius_um", 1}}},
                                  {"deposition", {{"adhesion_number", 20}, {"box_side_radii", 6}}},
                                  {"fidelity", {{"preset", "draft"}}}});
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("adh_restart_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

struct Record {
  scene::RunOutcome outcome;
  snapshot::Snapshot bed;
};

Record run_to_end(const json& spec, scene::RunControl control, const std::string& name) {
  control.snapshot_path = scratch(name + ".h5").string();
  Record r{scene::run_job(spec, control), {}};
  if (r.outcome.status == scene::RunStatus::succeeded) r.bed = snapshot::read_h5md(control.snapshot_path);
  return r;
}

// Everything the physics decides: the bed sphere by sphere, and the result's numbers (wall time,
// rates and the restart's own members aside).
void expect_identical(const Record& a, const Record& b, const std::string& what) {
  ASSERT_EQ(a.outcome.status, scene::RunStatus::succeeded) << a.outcome.error;
  ASSERT_EQ(b.outcome.status, scene::RunStatus::succeeded) << what << ": " << b.outcome.error;
  ASSERT_EQ(a.bed.position_m.size(), b.bed.position_m.size()) << what;
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.bed.position_m.size(); ++i) {
    differing += !(a.bed.position_m[i] == b.bed.position_m[i]) || !(a.bed.velocity_m_s[i] == b.bed.velocity_m_s[i]);
  }
  EXPECT_EQ(differing, 0u) << what << ": spheres whose position or velocity differ";
  EXPECT_EQ(a.bed.contacts, b.bed.contacts) << what;
  json ra = a.outcome.result, rb = b.outcome.result;
  for (json* r : {&ra, &rb}) {
    for (const char* volatile_key : {"wall_time_s", "particle_steps_per_s", "snapshot", "resumed", "checkpoints_written"}) r->erase(volatile_key);
  }
  EXPECT_EQ(ra["phi"], rb["phi"]) << what;
  EXPECT_EQ(ra["z_mean"], rb["z_mean"]) << what;
  EXPECT_EQ(ra["steps"], rb["steps"]) << what;
  EXPECT_EQ(ra, rb) << what << ": the results differ at " << json::diff(ra, rb).dump();
}

std::string refusal(const json& spec, const std::string& path) {
  scene::RunControl control;
  control.resume_path = path;
  const scene::RunOutcome out = scene::run_job(spec, control);
  EXPECT_EQ(out.status, scene::RunStatus::failed);
  return out.error;
}

class Restart : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    spec_ = new json(restart_spec());
    plain_ = new Record(run_to_end(*spec_, {}, "plain"));
    ASSERT_EQ(plain_->outcome.status, scene::RunStatus::succeeded) << plain_->outcome.error;
    // Three checkpoints: while spheres still enter, mid-way, and in the last tenth (settling).
    const auto steps = plain_->outcome.result["steps"].get<std::uint64_t>();
    const std::vector<std::uint64_t> at = {steps / 5, steps / 2, steps * 9 / 10};
    scene::RunControl control;
    control.checkpoint.path = scratch("live.ckpt").string();
    std::size_t next = 0;
    control.checkpoint.due = [&](std::uint64_t s) { return next < at.size() && s >= at[next]; };
    control.checkpoint.written = [&](const std::string& path, std::uint64_t s, double t) {
      if (next >= at.size() || s < at[next]) return;  // the one at the cap or the end
      const fs::path copy = scratch("at_" + std::to_string(next) + ".ckpt");
      fs::copy_file(path, copy, fs::copy_options::overwrite_existing);
      checkpoints_->push_back(copy.string());
      std::printf("checkpoint %zu at step %llu of %llu, t = %.6g s\n", next, static_cast<unsigned long long>(s),
                  static_cast<unsigned long long>(steps), t);
      ++next;
    };
    checkpoints_ = new std::vector<std::string>;
    checkpointed_ = new Record(run_to_end(*spec_, control, "checkpointed"));
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    if (!::testing::Test::HasFailure()) fs::remove_all(scratch("x").parent_path(), ignored);
  }
  static json* spec_;
  static Record* plain_;
  static Record* checkpointed_;
  static std::vector<std::string>* checkpoints_;
};
json* Restart::spec_ = nullptr;
Record* Restart::plain_ = nullptr;
Record* Restart::checkpointed_ = nullptr;
std::vector<std::string>* Restart::checkpoints_ = nullptr;

TEST_F(Restart, WritingCheckpointsLeavesTheRunUnchanged) {
  ASSERT_EQ(checkpoints_->size(), 3u);
  expect_identical(*plain_, *checkpointed_, "the run that wrote checkpoints");
  EXPECT_GE(checkpointed_->outcome.result["checkpoints_written"].get<int>(), 3);
}

TEST_F(Restart, ResumedFromEachOfThreeCheckpointsTheRunIsBitIdentical) {
  ASSERT_EQ(checkpoints_->size(), 3u);
  std::uint64_t previous = 0;
  for (std::size_t k = 0; k < checkpoints_->size(); ++k) {
    scene::RunControl control;
    control.resume_path = (*checkpoints_)[k];
    const Record resumed = run_to_end(*spec_, control, "resumed_" + std::to_string(k));
    expect_identical(*plain_, resumed, "resumed from checkpoint " + std::to_string(k));
    const json& from = resumed.outcome.result["resumed"];
    ASSERT_TRUE(from.is_object()) << "the result says it resumed";
    EXPECT_GT(from["steps"].get<std::uint64_t>(), previous);
    EXPECT_GT(from["sim_time_s"].get<double>(), 0.0);
    EXPECT_FALSE(from["cap_changed"].get<bool>());
    previous = from["steps"].get<std::uint64_t>();
  }
}

// On two threads (the members' private force buffers summed in member order) a run resumed from
// a third of the way ends bit-identical to the two-thread run that wrote the checkpoint and went on
// (writing one does not perturb a run: WritingCheckpointsLeavesTheRunUnchanged), and takes the
// checkpoint's thread count even when asked for another. A 40-sphere bed to a cap of 0.4 ms (about
// 230 000 steps): two threads on a shared machine step slowly.
TEST_F(Restart, OnTwoThreadsTheResumedRunIsBitIdenticalAndKeepsTheCount) {
  json small = *spec_;
  small["particles"]["count"] = 40;
  small["deposition"]["max_sim_time_s"] = 4e-4;
  scene::RunControl checkpointed;
  checkpointed.threads = 2;
  checkpointed.checkpoint.path = scratch("two.ckpt").string();
  const std::uint64_t at_step = 80000;  // during the insertion
  bool taken = false;
  checkpointed.checkpoint.due = [&](std::uint64_t s) { return !taken && s >= at_step; };
  checkpointed.checkpoint.written = [&](const std::string& path, std::uint64_t s, double) {
    if (taken || s < at_step) return;
    fs::copy_file(path, scratch("two_early.ckpt"), fs::copy_options::overwrite_existing);
    taken = true;
  };
  const Record uninterrupted = run_to_end(small, checkpointed, "checkpointed_two");
  ASSERT_TRUE(taken);
  EXPECT_EQ(uninterrupted.outcome.result["threads"], 2);
  scene::RunControl resume;  // asks for one thread: the checkpoint's two are taken
  resume.resume_path = scratch("two_early.ckpt").string();
  const Record resumed = run_to_end(small, resume, "resumed_two");
  expect_identical(uninterrupted, resumed, "resumed on two threads");
  EXPECT_EQ(resumed.outcome.result["threads"], 2);
}

// A run stopped at its cap continues with a larger cap from its last state: it ends as the run
// given the larger cap from the start.
TEST_F(Restart, ARunStoppedAtItsCapContinuesWithALargerCap) {
  const double full_s = plain_->outcome.result["sim_time_s"].get<double>();
  json capped = *spec_, larger = *spec_;
  capped["deposition"]["max_sim_time_s"] = 0.4 * full_s;
  larger["deposition"]["max_sim_time_s"] = 10.0 * full_s;  // the plain run settles long before
  scene::RunControl control;
  control.checkpoint.path = scratch("cap.ckpt").string();
  const Record stopped = run_to_end(capped, control, "capped");
  ASSERT_EQ(stopped.outcome.status, scene::RunStatus::succeeded) << stopped.outcome.error;
  EXPECT_FALSE(stopped.outcome.result["settled"].get<bool>());
  scene::RunControl resume;
  resume.resume_path = control.checkpoint.path;
  const Record continued = run_to_end(larger, resume, "continued");
  const Record reference = run_to_end(larger, {}, "larger_cap");
  expect_identical(reference, continued, "continued past the cap");
  EXPECT_TRUE(continued.outcome.result["resumed"]["cap_changed"].get<bool>());
}

TEST_F(Restart, ATruncatedOrCorruptFileIsRefusedNamingTheFile) {
  ASSERT_FALSE(checkpoints_->empty());
  const std::string good = checkpoints_->back();
  const auto size = fs::file_size(good);
  const std::string truncated = scratch("truncated.ckpt").string();
  fs::copy_file(good, truncated, fs::copy_options::overwrite_existing);
  fs::resize_file(truncated, size / 2);
  const std::string why_truncated = refusal(*spec_, truncated);
  EXPECT_NE(why_truncated.find("checkpoint '" + truncated + "' refused"), std::string::npos) << why_truncated;

  // A few bytes changed in the middle of the file (array data or HDF5's own structures): refused,
  // by HDF5 or by the checksum of the arrays.
  const std::string corrupt = scratch("corrupt.ckpt").string();
  fs::copy_file(good, corrupt, fs::copy_options::overwrite_existing);
  {
    std::fstream f(corrupt, std::ios::in | std::ios::out | std::ios::binary);
    for (std::uint64_t at : {size / 2, size / 2 + 1000, size * 3 / 4}) {
      f.seekp(static_cast<std::streamoff>(at));
      f.write("\x5a\xa5\x5a\xa5", 4);
    }
  }
  const std::string why_corrupt = refusal(*spec_, corrupt);
  EXPECT_NE(why_corrupt.find("checkpoint '" + corrupt + "' refused"), std::string::npos) << why_corrupt;

  const std::string not_hdf5 = scratch("text.ckpt").string();
  std::ofstream(not_hdf5) << "{\"not\": \"a checkpoint\"}\n";
  EXPECT_NE(refusal(*spec_, not_hdf5).find("refused"), std::string::npos);
  std::printf("truncated: %s\ncorrupt: %s\n", why_truncated.c_str(), why_corrupt.c_str());
}

// A checkpoint of another job (another seed, another Ad) is refused, naming the fields that
// differ; so is resuming a run with sleeping islands, whose state a checkpoint does not hold.
TEST_F(Restart, AForeignFileIsRefusedNamingWhatDiffers) {
  ASSERT_FALSE(checkpoints_->empty());
  json other = *spec_;
  other["seed"] = 6;
  other["deposition"]["adhesion_number"] = 30;
  const std::string why = refusal(other, checkpoints_->front());
  EXPECT_NE(why.find("belongs to another job"), std::string::npos) << why;
  EXPECT_NE(why.find("/seed"), std::string::npos) << why;
  EXPECT_NE(why.find("/deposition/adhesion_number"), std::string::npos) << why;
  std::printf("foreign: %s\n", why.c_str());

  json sleepy = *spec_;
  sleepy["fidelity"]["sleep_bound"] = 0.01;
  const std::string why_sleep = refusal(api::normalize_job_spec(sleepy), checkpoints_->front());
  EXPECT_NE(why_sleep.find("sleeping islands"), std::string::npos) << why_sleep;
}

}  // namespace
}  // namespace adh::test
