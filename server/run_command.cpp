#include "server/run_command.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "api/job_spec.hpp"
#include "scene/runner.hpp"
#include "scene/scenes.hpp"

namespace adh::server {

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 2;
constexpr int kExitRunFailed = 3;

struct RunOptions {
  std::string spec_path;
  std::string snapshot_path;
  int threads = 1;
  bool progress = false;
  bool estimate = false;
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

int run(const RunOptions& opt) {
  nlohmann::json spec;
  try {
    spec = api::normalize_job_spec(nlohmann::json::parse(read_text(opt.spec_path)));
    const nlohmann::json before = scene::dry_run(spec, opt.threads);  // refuses what cannot run
    if (opt.estimate) {
      std::cout << before.dump(2) << std::endl;
      return kExitOk;
    }
  } catch (const nlohmann::json::parse_error& e) {
    std::cerr << "adhpackd run: " << opt.spec_path << " is not valid JSON: " << e.what() << "\n";
    return kExitUsage;
  } catch (const api::SpecError& e) {
    print_spec_errors(e);
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "adhpackd run: " << e.what() << "\n";
    return kExitUsage;
  }
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  scene::RunControl control;
  control.cancel = &g_cancel;
  control.threads = opt.threads;
  control.snapshot_path = opt.snapshot_path;
  if (opt.progress) {
    control.on_progress = [](const scene::Progress& p) {
      std::fprintf(stderr, "progress %.3f sim_time_s %.4g steps %llu kinetic_energy_J %.3g wall_s %.1f\n", p.fraction,
                   p.sim_time_s, static_cast<unsigned long long>(p.steps), p.kinetic_energy_J, p.wall_time_s);
    };
  }
  const scene::RunOutcome out = scene::run_job(spec, control);
  std::cout << out.result.dump(2) << std::endl;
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
  cmd->footer("Example:\n  adhpackd run examples/collision.json --threads 1 > result.json");
  cmd->add_option("spec", opt->spec_path, "job spec JSON file ('-' for stdin)")->required();
  cmd->add_option("--snapshot", opt->snapshot_path, "write the final packing as an H5MD file (deposition)");
  cmd->add_option("--threads", opt->threads, "worker threads for this job")->check(CLI::Range(1, 256));
  cmd->add_flag("--progress", opt->progress, "print progress lines on stderr");
  cmd->add_flag("--estimate", opt->estimate, "print the time step, the derived model and the expected steps and wall time; run nothing");
  cmd->callback([opt, &exit_code] { exit_code = run(*opt); });
}

}  // namespace adh::server
