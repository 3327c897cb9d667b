#include "client/progress.hpp"

#include "client/output.hpp"

#include <signal.h>
#include <sys/ioctl.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <iostream>
#include <map>
#include <thread>

namespace adh::client {
using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string expected_text(const json& j) {
  const std::string state = j.value("state", "");
  if (state == "running" && j.contains("progress") && j["progress"].is_object() && j["progress"].contains("eta_s") &&
      j["progress"]["eta_s"].is_number())
    return "ETA " + duration(j["progress"]["eta_s"].get<double>());
  if (state == "queued" && j.contains("forecast") && j["forecast"].is_object()) {
    const json& f = j["forecast"];
    return "starts in " + duration(f.value("start_in_s", -1.0)) + ", done in " + duration(f.value("finish_in_s", -1.0));
  }
  return "";
}

namespace {
volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_sigint(int) { g_interrupted = 1; }

// Installs the Ctrl-C handler for the lifetime of a wait and restores the previous one.
struct SigintGuard {
  struct sigaction old {};
  SigintGuard() {
    g_interrupted = 0;
    struct sigaction sa {};
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    sigaction(SIGINT, &sa, &old);
  }
  ~SigintGuard() { sigaction(SIGINT, &old, nullptr); }
};

struct Progress {
  bool has = false;
  double fraction = 0, sim_time_s = 0;
  std::optional<double> eta_s;
};
Progress progress_of(const json& j) {
  Progress p;
  if (!j.contains("progress") || !j["progress"].is_object()) return p;
  const auto& pr = j["progress"];
  p.has = true;
  p.fraction = std::clamp(pr.value("fraction", 0.0), 0.0, 1.0);
  p.sim_time_s = pr.value("sim_time_s", 0.0);
  if (pr.contains("eta_s") && pr["eta_s"].is_number()) p.eta_s = pr["eta_s"].get<double>();
  return p;
}

// The terminal's width in columns (stderr's), 80 when it cannot be had.
int terminal_columns() {
  struct winsize ws {};
  if (::ioctl(2, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) return ws.ws_col;
  return 80;
}

std::string progress_text(const Progress& p) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%3.0f%% deposited, t_sim %s s, ETA %s", p.fraction * 100.0,
                fmt_num(p.sim_time_s, 3).c_str(), p.eta_s ? duration(*p.eta_s).c_str() : "?");
  return buf;
}

// How many queued jobs a queued job waits behind: the job's own queue_position when the server
// reports one, else the queued jobs with a lower id (workers take them in id order), from one page
// of GET /v1/jobs?state=queued. nullopt when neither can be had.
std::optional<long long> queued_ahead(const Context& ctx, const json& j, std::int64_t id) {
  if (j.contains("queue_position") && j["queue_position"].is_number_integer())
    return std::max<long long>(0, j["queue_position"].get<long long>());
  try {
    const json page = ctx.get("/v1/jobs?state=queued&limit=1000");
    long long ahead = 0;
    for (const auto& q : page.at("items"))
      if (q.value("id", std::int64_t{0}) < id) ++ahead;
    if (page.contains("next_cursor") && page["next_cursor"].is_string()) return std::nullopt;  // more than a page
    return ahead;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::string queued_text(std::optional<long long> ahead, double waited_s) {
  std::string s = ahead ? (*ahead == 0 ? std::string("next for a worker") : std::to_string(*ahead) + " queued ahead of it")
                        : std::string("waiting for a worker");
  return s + ", waited " + duration(waited_s);
}

std::string final_line(const json& j) {
  const std::int64_t id = j.value("id", std::int64_t{0});
  const std::string state = j.value("state", "?");
  std::string s = "job " + std::to_string(id) + ": " + state;
  if (state == "failed" && j.contains("error") && j["error"].is_string()) s += " (" + j["error"].get<std::string>() + ")";
  return s;
}
}  // namespace

bool is_terminal(const std::string& s) { return s == "succeeded" || s == "failed" || s == "cancelled"; }

bool WaitResult::all_succeeded() const {
  return std::all_of(jobs.begin(), jobs.end(), [](const json& j) { return j.value("state", "") == "succeeded"; });
}

int wait_exit_code(const WaitResult& w) {
  if (w.interrupted) return kExitInterrupted;
  if (w.timed_out) return kExitError;
  return w.all_succeeded() ? kExitOk : kExitJobFailed;
}

WaitResult wait_for_jobs(const Context& ctx, const std::vector<std::int64_t>& ids, double timeout_s, bool quiet) {
  SigintGuard guard;
  const bool tty = stderr_is_tty() && !quiet;
  const auto start = Clock::now();
  WaitResult w;
  w.jobs.assign(ids.size(), json::object());
  std::vector<bool> done(ids.size(), false);
  std::map<std::size_t, std::string> last_state;
  std::map<std::size_t, Clock::time_point> last_line;
  std::map<std::size_t, double> last_fraction;
  std::map<std::size_t, std::optional<long long>> ahead;  // queue position at the last check
  std::map<std::size_t, Clock::time_point> ahead_checked;
  std::map<std::size_t, std::optional<long long>> ahead_printed;  // the position the last line showed
  std::size_t drawn = 0;  // lines of the live block on the terminal now
  auto clear_bar = [&] {
    if (drawn) std::cerr << redraw(drawn, {}) << std::flush;
    drawn = 0;
  };

  for (;;) {
    std::size_t n_done = 0;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (done[i]) {
        ++n_done;
        continue;
      }
      if (g_interrupted) break;
      json j = ctx.get("/v1/jobs/" + std::to_string(ids[i]));
      w.jobs[i] = j;
      const std::string state = j.value("state", "");
      const auto now = Clock::now();
      if (is_terminal(state)) {
        done[i] = true;
        ++n_done;
        if (!quiet) {
          clear_bar();
          std::cerr << final_line(j) << '\n';
        }
        continue;
      }
      if (quiet) continue;
      // The daemon reports the job's queue_position on every poll; only without it is the
      // position worked out from the queue listing, and then at the heartbeat's pace.
      if (state == "queued" && (j.contains("queue_position") || !ahead_checked.count(i) ||
                                now - ahead_checked[i] >= kQueuedHeartbeat)) {
        ahead[i] = queued_ahead(ctx, j, ids[i]);
        ahead_checked[i] = now;
      }
      if (tty) continue;
      const Progress p = progress_of(j);
      const double waited = std::chrono::duration<double>(now - start).count();
      if (state == "queued") {  // no progress to show: the queue position as it moves, and a heartbeat
        if (last_state[i] != state || now - last_line[i] >= kQueuedHeartbeat || ahead[i] != ahead_printed[i]) {
          const std::string expected = expected_text(j);
          std::cerr << "job " << ids[i] << ": queued, " << queued_text(ahead[i], waited)
                    << (expected.empty() ? "" : "; " + expected) << '\n';
          last_state[i] = state;
          last_line[i] = now;
          ahead_printed[i] = ahead[i];
        }
        continue;
      }
      const bool state_changed = last_state[i] != state;
      const bool due = !last_line.count(i) || now - last_line[i] >= kPlainProgressEvery;
      const bool moved = p.has && (!last_fraction.count(i) || p.fraction != last_fraction[i]);
      if (state_changed || (due && moved)) {
        std::string line = "job " + std::to_string(ids[i]) + ": " + state;
        if (p.has) line += ", " + progress_text(p);
        std::cerr << line << '\n';
        last_state[i] = state;
        last_line[i] = now;
        if (p.has) last_fraction[i] = p.fraction;
      }
    }
    if (g_interrupted) {
      w.interrupted = true;
      break;
    }
    if (n_done == ids.size()) break;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (tty) {  // the live block: how many are done, a bar per running job, the next queued one
      const int columns = terminal_columns();
      auto fit = [&](std::string line) {
        if (line.size() >= static_cast<std::size_t>(columns)) line.resize(static_cast<std::size_t>(columns - 1));
        return line;
      };
      std::vector<std::string> lines;
      std::size_t running = 0, queued = 0, first_queued = ids.size();
      for (std::size_t k = 0; k < ids.size(); ++k) {
        if (done[k]) continue;
        const json& j = w.jobs[k];
        if (j.value("state", "") == "queued") {
          if (queued++ == 0) first_queued = k;
          continue;
        }
        if (running++ >= kMaxBars) continue;
        const Progress p = progress_of(j);
        lines.push_back(bar_line({ids[k], j.value("state", "?"), p.has, p.fraction, p.eta_s, p.sim_time_s}, columns));
      }
      if (running > kMaxBars) lines.push_back("... and " + std::to_string(running - kMaxBars) + " more running");
      if (queued > 0) {
        const std::string expected = expected_text(w.jobs[first_queued]);
        lines.push_back(fit("job " + std::to_string(ids[first_queued]) + " queued, " + queued_text(ahead[first_queued], elapsed) +
                            (expected.empty() ? "" : "; " + expected) +
                            (queued > 1 ? "; " + std::to_string(queued - 1) + " more queued" : "")));
      }
      if (ids.size() > 1)
        lines.insert(lines.begin(), fit(std::to_string(n_done) + "/" + std::to_string(ids.size()) + " done, " + std::to_string(running) +
                                        " running, " + std::to_string(queued) + " queued  (" + duration(elapsed) + ")"));
      std::cerr << redraw(drawn, lines) << std::flush;
      drawn = lines.size();
    }
    if (timeout_s > 0 && elapsed >= timeout_s) {
      w.timed_out = true;
      break;
    }
    // Sleep in small steps so Ctrl-C is answered at once.
    const auto until = Clock::now() + kPollInterval;
    while (Clock::now() < until && !g_interrupted) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  clear_bar();
  if (w.interrupted) {
    std::string list;
    for (std::size_t i = 0; i < ids.size(); ++i)
      if (!done[i]) list += " " + std::to_string(ids[i]);
    note("stopped waiting; the job(s) keep running on the server. Resume with `adhpack wait" + list +
         "`, stop with `adhpack cancel" + list + "`.");
  } else if (w.timed_out) {
    note("gave up waiting after " + duration(timeout_s) + "; the job(s) keep running on the server.");
  }
  return w;
}

void print_job_summaries(const std::vector<json>& jobs, Format f) {
  if (f == Format::json) return print_json(jobs);
  Table t{{"id", "state", "scene", "ad", "phi", "z_mean", "settled", "error_or_note"}, {}};
  for (const auto& j : jobs) {
    std::string phi = cell_at(j, "/result/phi"), z = cell_at(j, "/result/z_mean"), note_or_error = cell_at(j, "/error");
    const auto valid = "/result/analysis_valid"_json_pointer;
    if (j.contains(valid) && j.at(valid).is_boolean() && !j.at(valid).get<bool>()) {  // a bed too thin to measure
      const std::string reason = cell_at(j, "/result/analysis_reason");
      note_or_error = "no phi/Z: " + (reason.empty() ? std::string("analysis invalid") : reason);
      if (phi.empty()) phi = "-";
      if (z.empty()) z = "-";
    }
    t.rows.push_back({cell_at(j, "/id"), cell_at(j, "/state"), cell_at(j, "/scene"), cell_at(j, "/spec/deposition/adhesion_number"),
                      phi, z, cell_at(j, "/result/settled"), note_or_error});
  }
  print_table(t, f);
}

}  // namespace adh::client
