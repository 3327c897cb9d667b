#include "server/run_command.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "api/job_spec.hpp"
#include "core/thread_count.hpp"
#include "bundle/bundle.hpp"
#include "json/strict_json.hpp"
#include "scene/checkpoint.hpp"
#include "scene/runner.hpp"
#include "scene/scenes.hpp"
#include "server/jobs/spool.hpp"
#include "server/signing_key.hpp"

#include <chrono>

namespace adh::server {

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 2;
constexpr int kExitRunFailed = 3;

// A progress file is rewritten at most this often: on a shared filesystem each rewrite costs
// the file server a create and a rename.
constexpr std::chrono::seconds kProgressFileInterval{1};
// Wall time between two restart files by default: a crash costs at most this much stepping, and a
// checkpoint of a 200 000-sphere bed (about 0.75 kB a sphere, some 150 MB) every few minutes is a
// small share of its run.
constexpr double kDefaultCheckpointInterval_s = 300.0;

struct RunOptions {
  std::string spec_path;
  std::string snapshot_path;
  std::string result_path;    // {status, error, result}, written atomically at the end
  std::string progress_path;  // the latest progress as JSON, rewritten atomically
  std::string threads = "auto";  // a count, or "auto": the cores the machine's load leaves free
  bool progress = false;
  bool estimate = false;
  std::string out_dir;  // a results bundle of this run, for `adhpack import` / `adhpackd import`
  std::string data_dir;  // a data directory whose signing key (`adhpackd key generate`) signs the bundle
  std::string checkpoint_path;  // restart files of a deposition (docs/lab-admin.md, Restart files)
  double checkpoint_interval_s = kDefaultCheckpointInterval_s;
  std::string resume_path;      // continue the run saved here
  bool resume_if_present = false;  // --resume names a file that may not exist yet (a requeued batch job)
};

std::atomic<bool> g_cancel{false};
extern "C" void on_interrupt(int) { g_cancel.store(true); }

std::string read_text(const std::string& path) {
  if (path == "-") {
    std::ostringstream s;
    s << std::cin.rdbuf();
    return s.str();
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void print_spec_errors(const api::SpecError& e) {
  std::cerr << "adhpackd run: invalid job spec\n";
  for (const auto& f : e.errors()) std::cerr << "  " << (f.pointer.empty() ? "/" : f.pointer) << ": " << f.message << "\n";
}

std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The bundle of one finished run: its record and, for a deposition, its snapshot.
void write_run_bundle(const RunOptions& opt, const nlohmann::json& raw, const nlohmann::json& spec,
                      const nlohmann::json& result, double started, const std::string& snapshot_path,
                      const bundle::SigningKey* key) {
  const std::string version(api::code_version());
  nlohmann::json record{{"spec", spec},
                        {"spec_hash", api::spec_hash(spec, version)},
                        {"code_version", version},
                        {"seed", spec.value("seed", std::int64_t{0})},
                        {"scene", spec.value("scene", std::string())},
                        {"label", raw.contains("label") && raw["label"].is_string() ? raw["label"] : nlohmann::json()},
                        {"host", bundle::host_name()},
                        {"created_at", bundle::rfc3339(started)},
                        {"finished_at", bundle::rfc3339(static_cast<double>(std::time(nullptr)))},
                        {"origin_job_id", nullptr},
                        {"result", result},
                        {"snapshot", nullptr}};
  std::map<std::string, std::string> snapshots;
  if (!snapshot_path.empty() && std::filesystem::exists(snapshot_path)) {
    const std::string in_bundle = std::string(bundle::kSnapshotDir) + "/1.h5";
    record["snapshot"] = in_bundle;
    snapshots[in_bundle] = read_bytes(snapshot_path);
  }
  bundle::write_bundle(opt.out_dir, {"adhpackd run " + version, "adhpackd run"}, {record}, snapshots, key);
}

const char* status_name(scene::RunStatus s) {
  switch (s) {
    case scene::RunStatus::succeeded: return "succeeded";
    case scene::RunStatus::cancelled: return "cancelled";
    case scene::RunStatus::failed: break;
  }
  return "failed";
}

// The envelope a scheduler-run job leaves for the daemon (docs/cluster.md). A failure to write
// it is reported; the exit status still tells the batch script what happened.
void write_result_file(const RunOptions& opt, const char* status, const std::string& error,
                       const nlohmann::json& result) {
  if (opt.result_path.empty()) return;
  using namespace std::chrono;
  const nlohmann::json doc{{"status", status},
                           {"error", error},
                           {"result", result},
                           {"finished_at", duration<double>(system_clock::now().time_since_epoch()).count()}};
  try {
    jobs::spool::write_atomically(opt.result_path, doc.dump());
  } catch (const std::exception& e) {
    std::cerr << "adhpackd run: " << e.what() << "\n";
  }
}

void write_progress_file(const std::string& path, const scene::Progress& p) {
  const nlohmann::json doc{{"fraction", p.fraction},         {"sim_time_s", p.sim_time_s},
                           {"steps", p.steps},               {"kinetic_energy_J", p.kinetic_energy_J},
                           {"wall_time_s", p.wall_time_s},   {"work_fraction", p.work_fraction},
                           {"particle_steps", p.particle_steps}};
  try {
    jobs::spool::write_atomically(path, doc.dump());
  } catch (const std::exception&) {
    // Progress is advisory: a full or flaky spool must not end the run.
  }
}

// The 1-minute load average: the cores other processes keep busy (a daemon's workers beside this
// run, a campaign); 0 where /proc/loadavg cannot be read.
double load_average() {
  std::ifstream in("/proc/loadavg");
  double load = 0.0;
  return in >> load ? load : 0.0;
}

// --threads as a count: "auto" is auto_threads for one job beside the machine's load, as many as
// the job's size is worth (threads_worth_using: a deposition's particles.count, two spheres otherwise).
int thread_count(const std::string& threads, const nlohmann::json& spec) {
  if (threads != "auto") return std::stoi(threads);
  const nlohmann::json::json_pointer count("/particles/count");
  const double spheres = spec.value("scene", "") == "deposition" && spec.contains(count) && spec.at(count).is_number()
                             ? spec.at(count).get<double>()
                             : 2.0;
  return threads_worth_using(auto_threads(static_cast<int>(std::thread::hardware_concurrency()), 1, load_average()), spheres);
}

std::string check_thread_count(const std::string& value) {
  if (value == "auto") return {};
  try {
    std::size_t used = 0;
    const int n = std::stoi(value, &used);
    if (used == value.size() && n >= 1 && n <= 256) return {};
  } catch (const std::exception&) {
  }
  return "--threads must be auto or a whole number from 1 to 256, not '" + value + "'";
}

int run(const RunOptions& opt) {
  nlohmann::json spec, raw;
  int threads = 1;
  bool restart_files = !opt.checkpoint_path.empty() || !opt.resume_path.empty();
  std::optional<bundle::SigningKey> key;
  try {
    if (!opt.resume_path.empty() && !opt.resume_if_present && !std::filesystem::exists(opt.resume_path))
      throw std::runtime_error("--resume " + opt.resume_path + ": no such file");
    // The key is read before the run: a key that cannot sign must not cost a finished run its bundle.
    if (!opt.data_dir.empty()) {
      key = load_signing_key(opt.data_dir);
      if (!key)
        std::cerr << "adhpackd run: " << opt.data_dir << " has no signing key (`adhpackd key generate --data " << opt.data_dir
                  << "`): the bundle is written unsigned\n";
    }
    raw = json_io::read_json(read_text(opt.spec_path), opt.spec_path);
    spec = api::normalize_job_spec(raw);
    threads = thread_count(opt.threads, spec);
    if (!opt.out_dir.empty() && std::filesystem::exists(opt.out_dir) &&
        !(std::filesystem::is_directory(opt.out_dir) && std::filesystem::is_empty(opt.out_dir)))
      throw std::runtime_error("--out " + opt.out_dir + " exists and is not an empty directory");
    const nlohmann::json before = scene::dry_run(spec, threads);  // refuses what cannot run
    if (restart_files) {
      if (const std::string why = scene::checkpoint_refusal(spec); !why.empty()) {
        // A batch script passes the flags for every job; a job that cannot be checkpointed runs without.
        if (!opt.resume_if_present) throw std::runtime_error(why);
        std::cerr << "adhpackd run: no restart files: " << why << "\n";
        restart_files = false;
      }
    }
    if (opt.estimate) {
      std::cout << before.dump(2) << std::endl;
      return kExitOk;
    }
  } catch (const json_io::JsonReadError& e) {
    std::cerr << "adhpackd run: the job spec is not valid JSON: " << e.what() << "\n";
    write_result_file(opt, "failed", std::string("the job spec is not valid JSON: ") + e.what(), nullptr);
    return kExitUsage;
  } catch (const api::SpecError& e) {
    print_spec_errors(e);
    std::string why = "invalid job spec:";
    for (const auto& f : e.errors()) why += " " + (f.pointer.empty() ? std::string("/") : f.pointer) + ": " + f.message + ";";
    write_result_file(opt, "failed", why, nullptr);
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "adhpackd run: " << e.what() << "\n";
    write_result_file(opt, "failed", e.what(), nullptr);
    return kExitUsage;
  }
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  scene::RunControl control;
  control.cancel = &g_cancel;
  control.threads = threads;
  control.snapshot_path = opt.snapshot_path;
  // --resume alone keeps checkpointing to the file it resumed from, so a run killed again resumes again.
  if (restart_files) control.checkpoint.path = opt.checkpoint_path.empty() ? opt.resume_path : opt.checkpoint_path;
  control.checkpoint.interval_s = opt.checkpoint_interval_s;
  control.checkpoint.written = [&opt](const std::string& path, std::uint64_t steps, double sim_time_s) {
    if (opt.progress)
      std::fprintf(stderr, "checkpoint %s steps %llu sim_time_s %.6g\n", path.c_str(), static_cast<unsigned long long>(steps),
                   sim_time_s);
  };
  const bool resume = restart_files && !opt.resume_path.empty() &&
                      (!opt.resume_if_present || std::filesystem::exists(opt.resume_path));
  if (resume) control.resume_path = opt.resume_path;
  // A deposition's bundle carries its snapshot: written beside the bundle when --snapshot names none.
  std::string bundle_snapshot;
  if (!opt.out_dir.empty() && spec.value("scene", std::string()) == "deposition" && opt.snapshot_path.empty()) {
    bundle_snapshot = opt.out_dir + ".snapshot.h5";
    control.snapshot_path = bundle_snapshot;
  }
  const double started = static_cast<double>(std::time(nullptr));
  auto last_file_write = std::chrono::steady_clock::time_point{};
  if (opt.progress || !opt.progress_path.empty()) {
    control.on_progress = [&opt, &last_file_write](const scene::Progress& p) {
      if (opt.progress)
        std::fprintf(stderr, "progress %.3f sim_time_s %.4g steps %llu kinetic_energy_J %.3g wall_s %.1f\n", p.fraction,
                     p.sim_time_s, static_cast<unsigned long long>(p.steps), p.kinetic_energy_J, p.wall_time_s);
      const auto now = std::chrono::steady_clock::now();
      if (!opt.progress_path.empty() && now - last_file_write >= kProgressFileInterval) {
        last_file_write = now;
        write_progress_file(opt.progress_path, p);
      }
    };
  }
  const scene::RunOutcome out = scene::run_job(spec, control);
  std::cout << out.result.dump(2) << std::endl;
  write_result_file(opt, status_name(out.status), out.error, out.result);
  if (out.status == scene::RunStatus::succeeded && !opt.out_dir.empty()) {
    std::string failure;
    try {
      write_run_bundle(opt, raw, spec, out.result, started, control.snapshot_path, key ? &*key : nullptr);
      std::cerr << "adhpackd run: wrote the bundle " << opt.out_dir
                << (key ? ", signed by key " + bundle::key_fingerprint(key->public_key_raw()) : std::string())
                << " (import it with `adhpack import " << opt.out_dir << "`)\n";
    } catch (const std::exception& e) {
      failure = e.what();
    }
    std::error_code ec;
    if (!bundle_snapshot.empty()) std::filesystem::remove(bundle_snapshot, ec);
    if (!failure.empty()) {
      std::cerr << "adhpackd run: cannot write the bundle " << opt.out_dir << ": " << failure << "\n";
      return kExitRunFailed;
    }
  }
  if (out.status != scene::RunStatus::succeeded) {
    std::cerr << "adhpackd run: " << (out.status == scene::RunStatus::cancelled ? "cancelled" : "failed") << ": "
              << out.error << "\n";
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Run one job spec here and print its Result JSON on stdout");
  cmd->footer("Example:\n  adhpackd run examples/collision.json --threads 1 > result.json\n"
              "  adhpackd run bed.json --checkpoint bed.ckpt --checkpoint-interval 600   # killed? then:\n"
              "  adhpackd run bed.json --resume bed.ckpt\n"
              "  adhpackd run bed_larger_cap.json --resume bed.ckpt   # only deposition.max_sim_time_s changed");
  cmd->add_option("spec", opt->spec_path, "job spec JSON file ('-' for stdin)")->required();
  cmd->add_option("--snapshot", opt->snapshot_path, "write the final packing as an H5MD file (deposition)");
  cmd->add_option("--result", opt->result_path,
                  "also write {status, error, result} as JSON to this file, atomically (what a Slurm job leaves for the daemon)");
  cmd->add_option("--progress-file", opt->progress_path, "rewrite this file atomically with the latest progress as JSON (at most once a second)");
  cmd->add_option("--threads", opt->threads,
                  "engine threads for this job: a count (1-256), or auto (the default): the cores the machine's "
                  "load (its 1-minute average: a daemon's workers, a campaign) leaves free, one for every 20 000 "
                  "spheres at most (below that the team's barriers cost more than they share); the result records the count")
      ->check(CLI::Validator(check_thread_count, "auto|1-256"));
  cmd->add_flag("--progress", opt->progress, "print progress lines on stderr");
  auto* out = cmd->add_option("--out", opt->out_dir, "also write the run as a results bundle (a new directory) for adhpack import");
  cmd->add_option("--data", opt->data_dir,
                  "sign the --out bundle with this data directory's key (adhpackd key generate); unsigned if it has none")
      ->needs(out);
  cmd->add_option("--checkpoint", opt->checkpoint_path,
                  "write a restart file of the deposition here (HDF5, renamed into place whole) every "
                  "--checkpoint-interval of wall time and when the simulated-time cap stops the run");
  cmd->add_option("--checkpoint-interval", opt->checkpoint_interval_s, "wall-clock seconds between two checkpoints (default 300)")
      ->check(CLI::Range(1.0, 86400.0 * 30));
  cmd->add_option("--resume", opt->resume_path,
                  "continue the run saved in this restart file (the same spec; it keeps checkpointing to this file "
                  "unless --checkpoint names another): the result is bit-identical to the run never interrupted, on "
                  "the thread count that wrote the file. A run stopped at its cap continues with a larger cap: "
                  "resume it with a spec that differs only in deposition.max_sim_time_s. A file of another spec, "
                  "code version or format, or a corrupt one, is refused");
  cmd->add_flag("--resume-if-present", opt->resume_if_present,
                "with --resume: start from the beginning when the file does not exist yet, and run a spec that "
                "cannot be checkpointed without restart files (a batch job that may be requeued)");
  cmd->add_flag("--estimate", opt->estimate, "print the time step, the derived model and the expected steps and wall time; run nothing");
  cmd->callback([opt, &exit_code] { exit_code = run(*opt); });
}

}  // namespace adh::server
