#include "server/jobs/slurm.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace adh::jobs::slurm {
namespace {

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> parts;
  std::string cur;
  std::istringstream in(line);
  while (std::getline(in, cur, sep)) parts.push_back(cur);
  if (!line.empty() && line.back() == sep) parts.emplace_back();
  return parts;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

}  // namespace

Resources resources_for(const nlohmann::json& spec, const nlohmann::json& estimate, const server::SlurmOptions& o) {
  Resources r;
  r.cpus = o.cpus_per_job;
  double cap_s = estimate.is_object() ? estimate.value("max_wall_time_s", 0.0) : 0.0;
  if (!std::isfinite(cap_s) || cap_s < 0) cap_s = 0;
  const double limit_s = cap_s * o.time_limit_factor + kTimeLimitMarginS;
  r.time_limit_min = std::max(kMinTimeLimitMin, static_cast<int>(std::ceil(std::min(limit_s, 1e8) / 60.0)));
  if (o.memory_mb > 0) {
    r.memory_mb = o.memory_mb;
  } else {
    const nlohmann::json::json_pointer count("/particles/count");
    const double n = spec.contains(count) && spec.at(count).is_number() ? spec.at(count).get<double>() : 2.0;
    r.memory_mb = kBaseMemoryMb + static_cast<int>(std::ceil(n * kMemoryPerSphereBytes / (1024.0 * 1024.0)));
  }
  return r;
}

std::string batch_script(const std::filesystem::path& spool, const std::string& batch,
                         const std::vector<std::int64_t>& ids, const std::filesystem::path& adhpackd, int threads,
                         double checkpoint_interval_s) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
       "# adhpack batch " << batch << ", written by adhpackd: array task i runs ledger job ids[i].\n"
       "ids=(";
  for (std::size_t i = 0; i < ids.size(); ++i) s << (i ? " " : "") << ids[i];
  s << ")\n"
       "id=${ids[${SLURM_ARRAY_TASK_ID:-0}]}\n"
       "dir=" << shell_quote((spool / "jobs").string()) << "/$id/" << shell_quote(batch) << "\n"
       "cd \"$dir\" || { echo \"adhpack: cannot enter $dir\" >&2; exit 97; }\n"
       "# A job Slurm requeues runs this script again: start from a clean folder.\n"
       "rm -f result.json progress.json snapshot.h5 exit\n"
       "exec >>run.log 2>&1\n"
       "echo \"adhpack job $id: Slurm job ${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID:-?}}_${SLURM_ARRAY_TASK_ID:-0} on "
       "$(hostname), restart ${SLURM_RESTART_COUNT:-0}, $(date -u +%FT%TZ)\"\n"
    << shell_quote(adhpackd.string()) << " run spec.json --threads " << threads
    << " --snapshot snapshot.h5 --result result.json --progress-file progress.json";
  if (checkpoint_interval_s > 0) {
    // The job's restart file sits beside its attempts' folders: the next attempt takes it up.
    const std::string restart = std::string("../") + kRestartFile;
    s << " --checkpoint " << restart << " --resume " << restart << " --resume-if-present --checkpoint-interval "
      << std::max(1.0, std::round(checkpoint_interval_s));
  }
  s << " &\n"
       "child=$!\n"
       "echo \"$child $(hostname) ${SLURM_RESTART_COUNT:-0}\" > pid.tmp && mv -f pid.tmp pid\n"
       "# scancel, the time limit and preemption signal the run, which then ends with a cancelled result.\n"
       "trap 'kill -TERM $child 2>/dev/null' TERM INT USR1\n"
       "wait $child; rc=$?\n"
       "while kill -0 $child 2>/dev/null; do wait $child; rc=$?; done\n"
       "echo $rc > exit.tmp && mv -f exit.tmp exit\n"
       "exit $rc\n";
  return s.str();
}

std::vector<std::string> sbatch_args(const server::SlurmOptions& o, const std::string& job_name, std::size_t n,
                                     const Resources& r, const std::filesystem::path& script,
                                     const std::filesystem::path& log_pattern) {
  std::vector<std::string> a{"--parsable",
                             "--job-name=" + job_name,
                             "--array=0-" + std::to_string(n == 0 ? 0 : n - 1),
                             "--ntasks=1",
                             "--cpus-per-task=" + std::to_string(r.cpus),
                             "--time=" + std::to_string(r.time_limit_min),
                             "--mem=" + std::to_string(r.memory_mb) + "M",
                             "--output=" + log_pattern.string(),
                             "--open-mode=append"};
  if (!o.partition.empty()) a.push_back("--partition=" + o.partition);
  if (!o.account.empty()) a.push_back("--account=" + o.account);
  if (!o.qos.empty()) a.push_back("--qos=" + o.qos);
  for (const auto& x : o.sbatch_args) a.push_back(x);
  a.push_back(script.string());
  return a;
}

std::string parse_sbatch_id(const std::string& out) {
  const std::string line = trim(out.substr(0, out.find('\n')));
  const std::string id = line.substr(0, line.find(';'));
  if (id.empty() || !std::all_of(id.begin(), id.end(), [](unsigned char c) { return std::isdigit(c); }))
    throw std::runtime_error("sbatch did not print a job id: '" + line + "'");
  return id;
}

std::vector<QueueEntry> parse_squeue(const std::string& out, const std::string& name_prefix) {
  std::vector<QueueEntry> v;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    const auto f = split(trim(line), '|');
    if (f.size() < 5 || f[2].rfind(name_prefix, 0) != 0) continue;
    QueueEntry e;
    e.array_job_id = trim(f[0]);
    const std::string task = trim(f[1]);
    e.task = task.empty() || !std::isdigit(static_cast<unsigned char>(task[0])) ? 0 : std::stoi(task);
    e.name = trim(f[2]);
    e.state = trim(f[3]);
    // A reason may itself hold '|' in theory: keep the rest of the line.
    std::string reason = f[4];
    for (std::size_t i = 5; i < f.size(); ++i) reason += "|" + f[i];
    e.reason = trim(reason);
    v.push_back(std::move(e));
  }
  return v;
}

Phase phase_of(const std::string& state) {
  static const char* pending[] = {"PENDING", "REQUEUED", "REQUEUE_FED", "REQUEUE_HOLD", "RESV_DEL_HOLD", "SPECIAL_EXIT"};
  static const char* running[] = {"RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED", "RESIZING",
                                  "SIGNALING", "STAGE_OUT", "STOPPED"};
  for (const char* s : pending)
    if (state == s) return Phase::pending;
  for (const char* s : running)
    if (state == s) return Phase::running;
  return Phase::finished;  // COMPLETED, FAILED, TIMEOUT, NODE_FAIL, PREEMPTED, CANCELLED, BOOT_FAIL, DEADLINE, OUT_OF_MEMORY
}

ProgramResult run_program(const std::vector<std::string>& argv, const std::filesystem::path& bin_dir,
                          std::chrono::milliseconds timeout) {
  ProgramResult res;
  if (argv.empty()) return res;
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) {
    res.err = std::strerror(errno);
    return res;
  }
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    res.err = std::strerror(errno);
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    return res;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&fa, err_pipe[1], 2);
  std::vector<std::string> args = argv;
  const bool search = bin_dir.empty();
  if (!search) args[0] = (bin_dir / args[0]).string();
  std::vector<char*> cargv;
  for (auto& a : args) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = search ? ::posix_spawnp(&pid, cargv[0], &fa, nullptr, cargv.data(), environ)
                        : ::posix_spawn(&pid, cargv[0], &fa, nullptr, cargv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  if (rc != 0) {
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    res.err = "cannot start " + args[0] + ": " + std::strerror(rc);
    return res;
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&res.out, &res.err};
  int open_fds = 2;
  bool timed_out = false;
  while (open_fds > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    const int n = ::poll(fds, 2, static_cast<int>(left.count()));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) continue;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[4096];
      const ssize_t got = ::read(fds[i].fd, buf, sizeof buf);
      if (got > 0) {
        sinks[i]->append(buf, static_cast<std::size_t>(got));
      } else if (got == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  for (auto& f : fds)
    if (f.fd >= 0) ::close(f.fd);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    res.err += "\n" + args[0] + " did not finish in " + std::to_string(timeout.count() / 1000) + " s";
    return res;
  }
  res.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return res;
}

}  // namespace adh::jobs::slurm
