// The whole request handler, as the daemon runs it (the daemon's normaliser with preflight, a
// real SQLite ledger in a temporary directory; workers not started, so submissions queue). The
// input is a request in a plain-text form:
//   METHOD TARGET\n
//   name: value\n   (any number of header lines)
//   \n
//   body
// Contract: every answer is a status in 200..599 other than 500 (a 500 is an exception that
// escaped a route: a client mistake must be a 4xx), and every JSON answer is valid JSON.
#include "tests/fuzz/fuzz_support.hpp"

#include "common/api/job_spec.hpp"
#include "common/scene/runner.hpp"
#include "common/scene/scenes.hpp"
#include "server/http/handler.hpp"
#include "server/jobs/job_manager.hpp"
#include "server/http/request_policy.hpp"

#include <spdlog/spdlog.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <unistd.h>

namespace {
using nlohmann::json;

struct Daemon {
  std::filesystem::path dir;
  std::unique_ptr<adh::store::Store> store;
  std::unique_ptr<adh::jobs::JobManager> jobs;
  adh::http::SchemaSet schemas;
  std::unique_ptr<adh::http::AppContext> ctx;

  Daemon() {
    spdlog::set_level(spdlog::level::off);  // a refused request logs; millions of them would drown the output
    const char* base = std::getenv("TMPDIR");
    std::string dir = std::string(base ? base : (std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp")) +
                      "/adh-fuzz-handler-XXXXXX";
    if (!mkdtemp(dir.data())) adh::fuzz::violated("mkdtemp failed");
    this->dir = dir;
    store = std::make_unique<adh::store::Store>(this->dir / "adhpack.sqlite");
    jobs = std::make_unique<adh::jobs::JobManager>(*store, this->dir / "snapshots", 1, 1u << 30,
                                                   [](const json&, const adh::scene::RunControl&) {
                                                     return adh::scene::RunOutcome{};  // never started
                                                   });
    const std::string version(adh::api::code_version());
    ctx.reset(new adh::http::AppContext{
        *store, *jobs, schemas, std::nullopt,
        [](const json& raw) {
          json spec = adh::api::normalize_job_spec(raw);
          (void)adh::scene::preflight(spec);
          return spec;
        },
        [version](const json& s) { return adh::api::spec_hash(s, version); }, version,
        [](const json& s) { return adh::scene::dry_run(s, 1); }, {false}, {0}, {}, {}});
  }
  // libFuzzer ends a bounded run with exit(): the ledger goes with it (/dev/shm is memory).
  ~Daemon() {
    ctx.reset();
    jobs.reset();
    store.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

std::string_view next_line(std::string_view& rest) {
  const auto nl = rest.find('\n');
  std::string_view line = rest.substr(0, nl);
  rest = nl == std::string_view::npos ? std::string_view() : rest.substr(nl + 1);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

adh::http::Request request_of(std::string_view in) {
  adh::http::Request r;
  const auto first = next_line(in);
  const auto sp = first.find(' ');
  r.method = std::string(first.substr(0, sp));
  r.target = sp == std::string_view::npos ? "/" : std::string(first.substr(sp + 1));
  for (auto line = next_line(in); !line.empty(); line = next_line(in)) {
    const auto colon = line.find(':');
    if (colon == std::string_view::npos) continue;
    auto value = line.substr(colon + 1);
    while (!value.empty() && value.front() == ' ') value.remove_prefix(1);
    r.headers[adh::http::ascii_lower(line.substr(0, colon))] = std::string(value);
  }
  r.body = std::string(in);
  return r;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Daemon d;
  const auto req = request_of(adh::fuzz::text(data, size));
  const auto res = adh::http::handle(req, *d.ctx);
  if (res.status < 200 || res.status > 599 || res.status == 500)
    adh::fuzz::violated("status out of contract", std::to_string(res.status) + " " + res.body);
  const bool json_answer = res.content_type.find("json") != std::string::npos && !res.sse_job && res.file_path.empty();
  if (json_answer && !json::accept(res.body)) adh::fuzz::violated("a JSON answer is not JSON", res.body);
  return 0;
}
