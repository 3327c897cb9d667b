#include "server/http/handler.hpp"

#include "api/sweep_points.hpp"
#include "bundle/bundle.hpp"
#include "bundle/signature.hpp"
#include "api/job_spec.hpp"
#include "snapshot/snapshot.hpp"
#include "server/auth/tokens.hpp"
#include "eos/eos.hpp"
#include "server/config/limits.hpp"
#include "json/strict_json.hpp"
#include "server/http/packing.hpp"
#include "server/http/points.hpp"
#include "server/http/problem.hpp"
#include "server/http/query.hpp"
#include "server/http/result_json.hpp"
#include "server/http/sweep.hpp"
#include "server/import.hpp"
#include "server/jobs/forecast.hpp"
#include "predict/material_map.hpp"
#include "scene/fidelity.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>
#include <variant>

namespace adh::http {
namespace {
using nlohmann::json;
namespace lim = adh::server::limits;

bool is_write(const std::string& m) { return m == "POST" || m == "DELETE" || m == "PUT" || m == "PATCH"; }

using bundle::rfc3339;  // the API's times and the exchange bundle's are one format
json opt_time(const std::optional<double>& t) { return t ? json(rfc3339(*t)) : json(nullptr); }
template <class T>
json opt(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

Response json_response(int status, const json& body) {
  Response r;
  r.status = status;
  r.body = safe_dump(body);
  return r;
}

Response queue_full() {
  Response r = problem(503, "queue-full", "Queue full",
                       "the job queue holds at most " + std::to_string(lim::kMaxQueuedJobs) + " jobs; retry later");
  r.headers.emplace_back("Retry-After", "30");
  return r;
}

Response with_retry_after(Response r) {
  r.headers.emplace_back("Retry-After", "30");
  return r;
}

// The ledger refused a write for want of storage: nothing was recorded, and the same request
// will work once an admin frees space. 507 for a full disk, 503 for any other storage fault.
Response storage_problem(const store::DbError& e) {
  if (e.disk_full())
    return with_retry_after(problem(507, "insufficient-storage", "Insufficient storage",
                                    "the disk holding the ledger is full; nothing was recorded. Retry once space is freed: " +
                                        std::string(e.what())));
  return with_retry_after(problem(503, "storage-unavailable", "Storage unavailable",
                                  "the ledger cannot be written; nothing was recorded: " + std::string(e.what())));
}

Response not_found(const std::string& what) { return problem(404, "not-found", "Not found", what); }

Response bad_query(std::vector<FieldError> errors) {
  return problem(400, "invalid-query", "Invalid query parameters",
                 "one or more query parameters are malformed or out of range", errors);
}

double now_unix() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// The wall time of a job's dry-run estimate (cached by id); 0 where it cannot be estimated (a
// daemon without dry_run, a spec the engine now refuses): the forecast then counts it as instant.
double estimated_wall_s(AppContext& ctx, const store::JobRow& j) {
  {
    std::lock_guard lk(ctx.estimate_cache.mu);
    if (auto it = ctx.estimate_cache.wall_s.find(j.id); it != ctx.estimate_cache.wall_s.end()) return it->second;
  }
  double wall = 0;
  if (const auto& estimate = ctx.estimate ? ctx.estimate : ctx.dry_run) {
    try {
      const json e = estimate(j.spec).value("estimate", json::object());
      if (e.contains("wall_time_s") && e["wall_time_s"].is_number()) wall = e["wall_time_s"].get<double>();
    } catch (const std::exception&) {
    }
  }
  std::lock_guard lk(ctx.estimate_cache.mu);
  if (ctx.estimate_cache.wall_s.size() > 2 * lim::kMaxQueuedJobs) ctx.estimate_cache.wall_s.clear();
  ctx.estimate_cache.wall_s[j.id] = wall;
  return wall;
}

// Expected start and finish of every queued job the executor orders (jobs/forecast.hpp), from the
// running jobs' remaining time and each queued job's estimate. Empty under Slurm (it decides).
QueueForecast queue_forecast(AppContext& ctx) {
  QueueForecast out;
  const auto order = ctx.jobs.queue_order();
  if (order.empty()) return out;
  const double now = now_unix();
  store::JobFilter running;
  running.state = "running";
  running.limit = static_cast<int>(lim::kMaxQueuedJobs);
  std::vector<double> remaining;
  for (const auto& j : ctx.store.jobs(running)) {
    const auto p = ctx.jobs.progress(j.id);
    const double elapsed = p ? p->progress.wall_time_s : j.started_at ? now - *j.started_at : 0.0;
    remaining.push_back(jobs::remaining_wall_s(p ? p->eta_s : std::nullopt, estimated_wall_s(ctx, j), elapsed));
  }
  std::vector<double> walls;
  std::vector<std::int64_t> ids;
  for (auto id : order) {
    double wall = 0;
    {
      std::lock_guard lk(ctx.estimate_cache.mu);
      auto it = ctx.estimate_cache.wall_s.find(id);
      if (it != ctx.estimate_cache.wall_s.end()) wall = it->second;
      else wall = -1;
    }
    if (wall < 0) {
      auto row = ctx.store.job(id);
      if (!row) continue;  // gone between the two reads
      wall = estimated_wall_s(ctx, *row);
    }
    ids.push_back(id);
    walls.push_back(wall);
  }
  const auto times = jobs::forecast_queue(ctx.jobs.workers(), remaining, walls);
  for (std::size_t i = 0; i < ids.size(); ++i) out[ids[i]] = {times[i], walls[i]};
  return out;
}

// The forecast every reader shares: made again once kForecastShareInterval has passed, or at once
// when the queue, the running jobs or which of them report a live ETA change, or their ETAs have
// moved by more than kForecastEtaTolerance (an early ETA swings by several times within a second).
std::shared_ptr<const QueueForecast> shared_queue_forecast(AppContext& ctx) {
  auto order = ctx.jobs.queue_order();
  const std::size_t running = ctx.jobs.running_count();
  const auto etas = ctx.jobs.running_etas();
  std::lock_guard lk(ctx.shared_forecast.mu);
  auto& f = ctx.shared_forecast;
  const auto now = std::chrono::steady_clock::now();
  if (!f.value || now - f.made_at >= lim::kForecastShareInterval || order != f.queue_order || running != f.running ||
      etas.with_eta != f.etas.with_eta ||
      std::abs(etas.total_s - f.etas.total_s) > lim::kForecastEtaTolerance * f.etas.total_s + lim::kForecastEtaSlack_s) {
    f.value = std::make_shared<const QueueForecast>(queue_forecast(ctx));
    f.made_at = now;
    f.queue_order = std::move(order);
    f.running = running;
    f.etas = etas;
  }
  return f.value;
}

json forecast_json(const jobs::Expected& e, double wall_s) {
  const double now = now_unix();
  return {{"start_in_s", e.start_in_s},
          {"finish_in_s", e.finish_in_s},
          {"start_at", rfc3339(now + e.start_in_s)},
          {"finish_at", rfc3339(now + e.finish_in_s)},
          {"wall_time_s", wall_s}};
}

// `forecast`: the queue's, when the caller made it for many jobs at once; else a queued job
// makes its own.
json job_json(AppContext& ctx, const store::JobRow& j, bool with_result, const QueueForecast* forecast = nullptr) {
  const std::string self = "/v1/jobs/" + std::to_string(j.id);
  json o{{"id", j.id},
         {"state", j.state},
         {"scene", j.scene},
         {"spec", j.spec},
         {"spec_hash", j.spec_hash},
         {"seed", j.seed},
         {"code_version", j.code_version},
         {"attempts", j.attempts},
         {"sweep_id", opt(j.sweep_id)},
         {"created_at", rfc3339(j.created_at)},
         {"started_at", opt_time(j.started_at)},
         {"finished_at", opt_time(j.finished_at)},
         {"error", opt(j.error)},
         {"label", opt(j.label)},
         {"origin", j.origin ? *j.origin : json(nullptr)},
         {"submitter", j.submitter},
         {"progress", nullptr},
         {"links", {{"self", self}, {"events", self + "/events"}}}};
  if (j.state == "queued") {
    if (auto pos = ctx.jobs.queue_position(j.id)) o["queue_position"] = *pos;
    std::shared_ptr<const QueueForecast> shared;
    if (!forecast) shared = shared_queue_forecast(ctx);
    const QueueForecast& f = forecast ? *forecast : *shared;
    if (auto it = f.find(j.id); it != f.end()) o["forecast"] = forecast_json(it->second.first, it->second.second);
  }
  if (j.state == "running") {
    if (auto p = ctx.jobs.progress(j.id)) {
      o["progress"] = {{"fraction", p->progress.fraction},
                       {"sim_time_s", p->progress.sim_time_s},
                       {"steps", p->progress.steps},
                       {"kinetic_energy_J", p->progress.kinetic_energy_J},
                       {"wall_time_s", p->progress.wall_time_s},
                       {"work_fraction", p->progress.work_fraction >= 0.0 ? json(p->progress.work_fraction) : json(nullptr)},
                       {"eta_s", opt(p->eta_s)}};
    }
  }
  if (j.state == "queued" || j.state == "running") {
    if (auto x = ctx.jobs.placement(j.id)) o["executor"] = *x;  // the Slurm job, its state and reason
  }
  if (j.has_result) {
    o["links"]["result"] = "/v1/results/" + std::to_string(j.id);
    if (j.scene == "deposition") {
      // The bed's files only where they were stored: a run imported without its snapshot has none.
      if (j.has_snapshot) {
        o["links"]["snapshot"] = "/v1/results/" + std::to_string(j.id) + "/snapshot";
        o["links"]["packing"] = "/v1/results/" + std::to_string(j.id) + "/packing";
      }
      o["links"]["voronoi"] = "/v1/results/" + std::to_string(j.id) + "/voronoi";
    }
    if (with_result) {
      if (auto r = ctx.store.result(j.id)) o["result"] = store::scalar_summary(r->result);
    }
  }
  return o;
}

// ---- CSV ----
const char* const kCsvColumns[] = {"job_id", "scene", "ad", "radius_um", "work_of_adhesion_mJ_m2", "fidelity",
                                   "phi", "phi_voronoi", "z_mean", "z_mean_no_rattlers", "froude", "settled",
                                   "sim_time_s", "steps", "wall_time_s", "finished_at", "phi_fidelity_bound",
                                   "z_fidelity_bound", "analysis_valid", "tabor_parameter", "a0_over_R",
                                   "impact_over_sticking", "label", "submitter"};

std::string csv_cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) {
    const auto s = v.get<std::string>();
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += (c == '"') ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  return v.dump();
}

std::string csv_row(const store::ResultRow& r) {
  const json flat = result_json(r, false);
  std::string line;
  for (const char* col : kCsvColumns) {
    if (!line.empty() || col != kCsvColumns[0]) line += ',';
    json v = flat.contains(col) ? flat[col] : (r.summary.contains(col) ? r.summary[col] : json());
    if (v.is_object() || v.is_array()) v = nullptr;
    line += csv_cell(v);
  }
  return line + "\r\n";
}

// ---- auth ----
Response unauthorized(const std::string& detail) {
  Response r = problem(401, "unauthorized", "Unauthorized", detail);
  r.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"adhpackd\"");
  return r;
}

// Who sends the request, or the 401 it gets. A request that carries a token must carry a valid
// one (a revoked token stops working at once, reads included); one without a token is
// "anonymous", refused where a token is needed: writes once any token is configured, and every
// route but the probes under --read-token-required.
std::variant<auth::Identity, Response> caller(const Request& req, AppContext& ctx, bool probe) {
  const std::string header = req.header("authorization");  // the view below points into it
  if (!header.empty()) {
    const auto given = bearer_credentials(header);
    auto who = given ? auth::identify(std::string(*given), {ctx.token}, ctx.store) : std::nullopt;
    if (who) return *who;
    if (probe) return auth::Identity{store::kAnonymousSubmitter, false};
    return unauthorized(given ? "the bearer token is not known to this daemon (mistyped, or revoked)"
                              : "the Authorization header must be 'Bearer <token>'");
  }
  if (!probe && ctx.read_token_required) return unauthorized("this daemon needs 'Authorization: Bearer <token>' for reads too");
  if (!probe && is_write(req.method) && (ctx.token || ctx.store.tokens_configured()))
    return unauthorized("write endpoints need 'Authorization: Bearer <token>'");
  return auth::Identity{store::kAnonymousSubmitter, false};
}

// A web page the user visits can send requests to a loopback daemon. Under its own DNS name
// re-pointed at 127.0.0.1 (rebinding) it can even read the answers: refuse names we do not
// serve. A cross-site form or fetch() carries the page's Origin: refuse writes from elsewhere.
std::optional<Response> browser_guard(const Request& req, const AppContext& ctx) {
  if (req.headers.count("host") && !host_allowed(req.header("host"), ctx.hosts))
    return problem(421, "host-not-allowed", "Host not allowed",
                   "this daemon does not answer to host '" + req.header("host") +
                       "'; an administrator can add it with --allowed-host");
  if (is_write(req.method) && req.headers.count("origin") &&
      !origin_allowed(req.header("origin"), req.header("host"), ctx.hosts))
    return problem(403, "origin-not-allowed", "Origin not allowed",
                   "writes from origin '" + req.header("origin") + "' are refused; an administrator can allow it with --allowed-origin");
  return std::nullopt;
}

// ---- body parsing ----
// A body streamed to a file (a bundle import) is parsed from the file, so the text is never held
// in memory beside the document built from it.
json_io::StrictJson parse_body_text(const Request& req) {
  if (req.body_file.empty()) return json_io::parse_strict_json(req.body, lim::kMaxJsonDepth);
  std::ifstream in(req.body_file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read the streamed request body " + req.body_file);
  return json_io::parse_strict_json(in, lim::kMaxJsonDepth);
}

struct Body {
  json doc;
  std::optional<Response> error;
};
Body parse_json_body(const Request& req) {
  Body b;
  // A browser sends a cross-site form (text/plain, form-urlencoded) without asking first: only
  // an exact JSON media type is read, and a body without one is refused too.
  const bool has_ct = req.headers.count("content-type") > 0;
  const std::string ct = req.header("content-type");
  if ((has_ct || !req.body.empty()) && !is_json_media_type(ct)) {
    b.error = problem(415, "unsupported-media-type", "Unsupported media type",
                      has_ct ? "the request body must be application/json, got '" + ct + "'"
                             : "a request body needs 'Content-Type: application/json'");
    return b;
  }
  if (req.body.empty() && (req.body_file.empty() || std::filesystem::file_size(req.body_file) == 0)) {
    b.error = problem(400, "invalid-json", "Malformed JSON", "the request needs a JSON body", {{"", "empty body"}});
    return b;
  }
  auto parsed = parse_body_text(req);
  using json_io::JsonFault;
  switch (parsed.fault) {
    case JsonFault::none: b.doc = std::move(parsed.doc); break;
    case JsonFault::syntax:
      b.error = problem(400, "invalid-json", "Malformed JSON", "the request body is not valid JSON", parsed.errors);
      break;
    case JsonFault::too_deep:
      b.error = problem(400, "json-too-deep", "JSON nested too deeply",
                        "request bodies may nest at most " + std::to_string(lim::kMaxJsonDepth) +
                            " levels of objects and arrays",
                        parsed.errors);
      break;
    case JsonFault::non_finite:
      b.error = problem(400, "invalid-json", "Non-finite number",
                        "JSON numbers must be finite and within the range of a double", parsed.errors);
      break;
    case JsonFault::duplicate_key:
      b.error = problem(400, "invalid-json", "Duplicate key", "a JSON object names the same key twice", parsed.errors);
      break;
  }
  return b;
}

std::optional<bool> query_bool(const Target& t, const char* name, std::vector<FieldError>& errs) {
  auto it = t.params.find(name);
  if (it == t.params.end()) return std::nullopt;
  if (it->second == "true" || it->second == "1" || it->second.empty()) return true;
  if (it->second == "false" || it->second == "0") return false;
  errs.push_back({std::string("/query/") + name, "must be true or false"});
  return std::nullopt;
}

// The label of a job spec (or of a sweep request): free text the schema allows at the top level.
std::optional<std::string> label_of(const json& doc) {
  if (doc.is_object() && doc.contains("label") && doc["label"].is_string()) return doc["label"].get<std::string>();
  return std::nullopt;
}

store::NewJob new_job(AppContext& ctx, const json& spec, std::optional<std::string> label, const std::string& submitter) {
  store::NewJob nj;
  nj.label = std::move(label);
  nj.submitter = submitter;
  nj.spec = spec;
  nj.spec_hash = ctx.hash(spec);
  nj.seed = spec.value("seed", std::int64_t{0});
  nj.code_version = ctx.code_version;
  nj.scene = spec.value("scene", std::string("unknown"));
  return nj;
}

// ---- routes ----
// The write routes take ?force=true (run again despite an identical spec); POST /v1/jobs also
// takes ?dry_run=true (validate and estimate, queue nothing).
struct WriteQuery {
  bool force = false;
  bool dry_run = false;
};

std::optional<Response> read_write_query(const Target& t, WriteQuery& q, bool allow_dry_run) {
  std::vector<FieldError> qerr;
  for (const auto& [k, v] : t.params)
    if (k != "force" && !(allow_dry_run && k == "dry_run"))
      qerr.push_back({"/query/" + json_pointer_escape(k), "unknown query parameter"});
  q.force = query_bool(t, "force", qerr).value_or(false);
  if (allow_dry_run) q.dry_run = query_bool(t, "dry_run", qerr).value_or(false);
  if (!qerr.empty()) return bad_query(qerr);
  return std::nullopt;
}

Response invalid_spec(const api::SpecError& e) {
  return problem(422, "invalid-spec", "Invalid job spec", "the job spec failed validation", spec_field_errors(e, ""));
}

// A request body read as a job spec: the document as sent (its label is not part of the spec) and
// its canonical form, or the answer a submission gives to a body that is not a valid spec.
struct SpecBody {
  json doc, spec;
  std::optional<Response> error;
};
SpecBody spec_body(const Request& req, AppContext& ctx) {
  SpecBody out;
  auto body = parse_json_body(req);
  if (body.error) {
    out.error = std::move(body.error);
    return out;
  }
  out.doc = std::move(body.doc);
  try {
    out.spec = ctx.normalize(out.doc);
  } catch (const api::SpecError& e) {
    out.error = invalid_spec(e);
  }
  return out;
}

Response dry_run_job(const json& spec, AppContext& ctx) {
  if (!ctx.dry_run) return problem(501, "not-implemented", "Not implemented", "this daemon cannot estimate runs");
  try {
    json out = ctx.dry_run(spec);
    out["dry_run"] = true;
    out["spec_hash"] = ctx.hash(spec);
    out["spec"] = spec;
    // What the lab's stored runs expect of it, beside what it would cost.
    out["prediction"] = ctx.material_map->brief(ctx.store, spec);
    return json_response(200, out);
  } catch (const api::SpecError& e) {
    return invalid_spec(e);
  }
}

bool no_query(const Target& t, std::vector<FieldError>& errs);

Response map_answer(const server::MapAnswer& a) {
  if (const auto* r = std::get_if<server::MapRefusal>(&a)) {
    Response resp = problem(r->status, r->slug, r->title, r->detail);
    json body = json::parse(resp.body);  // problem()'s own text, never a client's: the counts go beside its members
    for (const auto& [k, v] : r->extra.items()) body[k] = v;
    resp.body = safe_dump(body);
    return resp;
  }
  return json_response(200, std::get<json>(a));
}

// POST /v1/predict: a job spec (validated as a submission is) -> what the stored runs expect.
Response predict_spec(const Request& req, const Target& t, AppContext& ctx) {
  std::vector<FieldError> qerr;
  if (!no_query(t, qerr)) return bad_query(qerr);
  const SpecBody body = spec_body(req, ctx);
  if (body.error) return *body.error;
  return map_answer(ctx.material_map->predict(ctx.store, body.spec));
}

// GET /v1/material-map: a group's runs and predicted surfaces, for the dashboard's map.
Response material_map(const Target& t, AppContext& ctx) {
  std::vector<FieldError> errs;
  const json q = ctx.schemas.query_object("material_map_query", t.params, errs);
  if (!errs.empty()) return bad_query(errs);
  const auto group = q.contains("group") ? std::optional<std::string>(q["group"].get<std::string>()) : std::nullopt;
  return map_answer(ctx.material_map->surface(ctx.store, group, q.value("points", server::kDefaultSurfacePerAxis)));
}

// GET /v1/suggest: the next runs that would teach the map of a base material most.
Response suggest_runs(const Target& t, AppContext& ctx) {
  std::vector<FieldError> errs;
  const json q = ctx.schemas.query_object("suggest_query", t.params, errs);
  if (!errs.empty()) return bad_query(errs);
  for (const char* axis : {"ad", "a0_over_R"}) {
    const std::string lo = std::string(axis) + "_min", hi = std::string(axis) + "_max";
    if (q.contains(lo) && q.contains(hi) && q[lo].get<double>() >= q[hi].get<double>())
      return bad_query({{"/query/" + lo, lo + " must be below " + hi}});
  }
  server::SuggestRequest r;
  json base = {{"scene", "deposition"},
               {"particles", {{"radius_um", q.value("radius_um", 5.0)}, {"count", q.value("count", 1000)}}},
               {"material", {{"work_of_adhesion_mJ_m2", q.value("work_of_adhesion_mJ_m2", 30.0)},
                             {"youngs_modulus_Pa", q.value("youngs_modulus_Pa", 1e8)}}},
               {"fidelity", {{"preset", q.value("preset", std::string("standard"))}}},
               {"deposition", {{"adhesion_number", 10.0}}}};
  try {
    r.base = ctx.normalize(base);
  } catch (const api::SpecError& e) {
    return invalid_spec(e);
  }
  auto opt = [&](const char* k) { return q.contains(k) ? std::optional<double>(q[k].get<double>()) : std::nullopt; };
  r.ad_min = opt("ad_min"), r.ad_max = opt("ad_max"), r.a0_over_r_min = opt("a0_over_R_min"), r.a0_over_r_max = opt("a0_over_R_max");
  r.count = q.value("n", 5);
  r.replicas = q.value("replicas", 2);
  return map_answer(ctx.material_map->suggest(ctx.store, r));
}

// The admin's limit on a job's expected wall time (--max-expected-wall-s): a spec whose dry-run
// estimate is above it is refused before it is queued, with the estimate and the limit.
std::optional<Response> over_wall_limit(const json& spec, AppContext& ctx, const std::string& where) {
  const auto& estimate = ctx.estimate ? ctx.estimate : ctx.dry_run;
  if (ctx.max_expected_wall_s <= 0 || !estimate) return std::nullopt;
  double wall = 0;
  try {
    const json e = estimate(spec).value("estimate", json::object());
    if (!e.contains("wall_time_s") || !e["wall_time_s"].is_number()) return std::nullopt;
    wall = e["wall_time_s"].get<double>();
  } catch (const std::exception&) {
    return std::nullopt;  // the preflight of submission already refused what cannot run
  }
  if (wall <= ctx.max_expected_wall_s) return std::nullopt;
  char detail[320];
  std::snprintf(detail, sizeof detail,
                "%sthe run is expected to take %.3g s (%.3g days) of wall time, above this daemon's limit "
                "max_expected_wall_s = %.3g s; shrink the spec (particles.count, fidelity.preset) or ask the admin",
                where.c_str(), wall, wall / 86400.0, ctx.max_expected_wall_s);
  Response r = problem(422, "expected-wall-time-over-limit", "Expected wall time over the limit", detail,
                       {{where.empty() ? "" : where.substr(0, where.find(':')), "expected wall time over max_expected_wall_s"}});
  return r;
}

Response submit_job(const Request& req, const Target& t, AppContext& ctx, const auth::Identity& who) {
  WriteQuery q;
  if (auto bad = read_write_query(t, q, true)) return *bad;
  const bool force = q.force;
  const SpecBody body = spec_body(req, ctx);
  if (body.error) return *body.error;
  const json& spec = body.spec;
  if (q.dry_run) return dry_run_job(spec, ctx);
  if (auto refused = over_wall_limit(spec, ctx, "")) return *refused;
  if (!ctx.jobs.has_room(1)) return queue_full();
  auto [sweep, results] = ctx.store.submit({new_job(ctx, spec, label_of(body.doc), who.name)}, force);
  const auto& r = results.front();
  if (r.created) ctx.jobs.enqueue(r.id);
  auto row = ctx.store.job(r.id);
  Response resp = json_response(r.created ? 202 : 200, job_json(ctx, *row, true));
  resp.headers.emplace_back("Location", "/v1/jobs/" + std::to_string(r.id));
  return resp;
}

// A listing's cursor paging, written once: a cursor is good only for its listing and its filters
// (both in the cursor), and one row more than the page is fetched to tell whether a next page exists.
struct Paging {
  std::string_view listing;
  std::string filter_key;
  int want;

  int fetch_limit() const { return want + 1; }
  // The position the query's cursor continues from, or the 400 that refuses it; no cursor, `none`.
  std::variant<std::int64_t, Response> after(const json& q, std::int64_t none = 0) const {
    if (!q.contains("cursor")) return none;
    auto at = decode_cursor(q["cursor"].get<std::string>(), listing, filter_key);
    if (!at) return bad_query({{"/query/cursor", "not a cursor of this listing (malformed, or other filters)"}});
    return *at;
  }
  std::size_t page_rows(std::size_t fetched) const { return std::min<std::size_t>(want, fetched); }
  // The next page's cursor after the last row shown, if more were fetched than shown.
  std::optional<std::string> next(std::size_t fetched, std::int64_t last_shown) const {
    if (fetched <= static_cast<std::size_t>(want)) return std::nullopt;
    return encode_cursor(listing, last_shown, filter_key);
  }
};

Response list_jobs(const Target& t, AppContext& ctx) {
  std::vector<FieldError> errs;
  json q = ctx.schemas.query_object("jobs_query", t.params, errs);
  if (!errs.empty()) return bad_query(errs);
  store::JobFilter f;
  if (q.contains("state")) f.state = q["state"].get<std::string>();
  else if (q.contains("status")) f.state = q["status"].get<std::string>();  // the first API's spelling, kept as an alias
  if (q.contains("sweep_id")) f.sweep_id = q["sweep_id"].get<std::int64_t>();
  if (q.contains("label")) f.label = q["label"].get<std::string>();
  if (q.contains("submitter")) f.submitter = q["submitter"].get<std::string>();
  const Paging page{"jobs",
                    "state=" + f.state.value_or("") + "&sweep=" + std::to_string(f.sweep_id.value_or(0)) +
                        "&label=" + json(f.label.value_or("")).dump() + "&by=" + f.submitter.value_or(""),
                    q.value("limit", lim::kDefaultPageSize)};
  const auto after = page.after(q, f.after_id);
  if (auto* refused = std::get_if<Response>(&after)) return *refused;
  f.after_id = std::get<std::int64_t>(after);
  f.limit = page.fetch_limit();
  auto rows = ctx.store.jobs(f);
  std::shared_ptr<const QueueForecast> shared;  // only if the page holds a queued job
  if (std::any_of(rows.begin(), rows.end(), [](const store::JobRow& j) { return j.state == "queued"; }))
    shared = shared_queue_forecast(ctx);
  const QueueForecast none;
  const QueueForecast& forecast = shared ? *shared : none;
  json items = json::array();
  const std::size_t shown = page.page_rows(rows.size());
  for (std::size_t i = 0; i < shown; ++i) items.push_back(job_json(ctx, rows[i], false, &forecast));
  const auto next = shown ? page.next(rows.size(), rows[shown - 1].id) : std::nullopt;
  return json_response(200, {{"items", items}, {"next_cursor", opt(next)}});
}

Response cancel_job(std::int64_t id, AppContext& ctx, const auth::Identity& who) {
  const auto outcome = ctx.jobs.cancel(id);
  if (outcome == jobs::CancelOutcome::cancelled || outcome == jobs::CancelOutcome::cancelling)
    spdlog::info("job {} cancelled by {}", id, who.name);  // the admin log of who stopped whose work
  switch (outcome) {
    case jobs::CancelOutcome::not_found: return not_found("no job " + std::to_string(id));
    case jobs::CancelOutcome::already_finished: {
      auto row = ctx.store.job(id);
      return problem(409, "job-finished", "Job already finished",
                     "job " + std::to_string(id) + " is " + (row ? row->state : "gone") + "; nothing to cancel");
    }
    case jobs::CancelOutcome::cancelled: return json_response(200, job_json(ctx, *ctx.store.job(id), false));
    case jobs::CancelOutcome::cancelling: return json_response(202, job_json(ctx, *ctx.store.job(id), false));
  }
  return problem(500, "internal", "Internal error", "unreachable");
}

// POST /v1/sweeps?dry_run=true: what the sweep would cost, job by job and in all, with what the
// stored runs expect of each point; nothing is queued. A point's replicas cost the same: one
// estimate a point (the spec without its seed).
Response dry_run_sweep(const std::vector<json>& specs, AppContext& ctx) {
  const auto& estimate = ctx.estimate ? ctx.estimate : ctx.dry_run;
  if (!estimate) return problem(501, "not-implemented", "Not implemented", "this daemon cannot estimate runs");
  std::map<std::string, std::size_t> point_of;  // spec without seed -> index into points
  json points = json::array();
  double wall = 0, max_wall = 0, longest = 0;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    json key = specs[k];
    key.erase("seed");
    auto [it, fresh] = point_of.emplace(key.dump(), points.size());
    if (fresh) {
      json e;
      try {
        e = estimate(specs[k]).value("estimate", json::object());
      } catch (const api::SpecError& err) {
        return problem(422, "invalid-sweep", "Invalid sweep", "a job of the sweep cannot run (the first is reported)",
                       spec_field_errors(err, "/points/" + std::to_string(k)));
      }
      points.push_back({{"first_job", k},
                        {"replicas", 0},
                        {"spec", specs[k]},
                        {"wall_time_s", e.value("wall_time_s", 0.0)},
                        {"max_wall_time_s", e.value("max_wall_time_s", e.value("wall_time_s", 0.0))},
                        {"prediction", ctx.material_map->brief(ctx.store, specs[k])}});
    }
    json& p = points[it->second];
    p["replicas"] = p["replicas"].get<int>() + 1;
    wall += p["wall_time_s"].get<double>();
    max_wall += p["max_wall_time_s"].get<double>();
    longest = std::max(longest, p["wall_time_s"].get<double>());
  }
  return json_response(200, {{"dry_run", true},
                             {"jobs", specs.size()},
                             {"estimate", {{"wall_time_s", wall}, {"max_wall_time_s", max_wall}, {"longest_job_wall_time_s", longest}}},
                             {"points", points}});
}

Response submit_sweep(const Request& req, const Target& t, AppContext& ctx, const auth::Identity& who) {
  WriteQuery q;
  if (auto bad = read_write_query(t, q, true)) return *bad;
  const bool force = q.force;
  auto body = parse_json_body(req);
  if (body.error) return *body.error;
  auto expansion = expand_sweep(body.doc, ctx.schemas, ctx.normalize);
  if (expansion.error) return *expansion.error;
  if (q.dry_run) return dry_run_sweep(expansion.specs, ctx);
  std::vector<store::NewJob> jobs;
  jobs.reserve(expansion.specs.size());
  // Every job of a sweep carries the sweep's label, else its base spec's.
  const auto label = label_of(body.doc) ? label_of(body.doc) : label_of(body.doc.value("base", json::object()));
  for (std::size_t k = 0; k < expansion.specs.size(); ++k)
    if (auto refused = over_wall_limit(expansion.specs[k], ctx, "/points/" + std::to_string(k) + ": "))
      return *refused;  // nothing of the sweep is queued
  for (const auto& spec : expansion.specs) jobs.push_back(new_job(ctx, spec, label, who.name));
  if (!ctx.jobs.has_room(jobs.size())) return queue_full();
  auto [sweep_id, results] = ctx.store.submit(jobs, force, &body.doc);
  json items = json::array();
  int created = 0;
  for (const auto& r : results) {
    if (r.created) {
      ctx.jobs.enqueue(r.id);
      ++created;
    }
    items.push_back({{"id", r.id}, {"state", r.state}, {"created", r.created}});
  }
  Response resp = json_response(202, {{"id", *sweep_id}, {"jobs", items}, {"created", created},
                                      {"existing", static_cast<int>(results.size()) - created}});
  resp.headers.emplace_back("Location", "/v1/sweeps/" + std::to_string(*sweep_id));
  return resp;
}

// The replicas of one sweep point (same Ad, radius and w): mean, standard error over seeds and the
// largest fidelity bound among them; the two errors stay apart and are also combined in quadrature.
struct SweepPoint {
  json key;
  std::vector<double> phi, z;
  std::optional<double> phi_bound, z_bound;
  bool bound_missing = false;
  int unsettled = 0;  // replicas that ended at the simulated-time cap: their φ, Z are of a bed not at rest
};

json mean_and_error(const std::vector<double>& xs, std::optional<double> bound, bool bound_missing) {
  const double n = static_cast<double>(xs.size());
  double mean = 0, var = 0;
  for (double x : xs) mean += x / n;
  for (double x : xs) var += (x - mean) * (x - mean) / std::max(1.0, n - 1.0);
  const json sem = xs.size() >= 2 ? json(std::sqrt(var / n)) : json(nullptr);
  const json fid = bound_missing || !bound ? json(nullptr) : json(*bound);
  json combined = nullptr;
  if (sem.is_number() && fid.is_number()) combined = std::hypot(sem.get<double>(), fid.get<double>());
  return {{"mean", mean}, {"statistical_error", sem}, {"fidelity_bound", fid}, {"combined_error", combined}};
}

json sweep_points(const std::vector<std::int64_t>& job_ids, AppContext& ctx) {
  std::map<std::string, SweepPoint> points;
  for (auto jid : job_ids) {
    auto r = ctx.store.result(jid);
    if (!r || !r->result.contains("phi") || !r->result["phi"].is_number() || !r->result["z_mean"].is_number()) continue;
    const json& res = r->result;
    const json key = {{"ad", res.value("ad", json())}, {"radius_um", res.value("radius_um", json())},
                      {"work_of_adhesion_mJ_m2", res.value("work_of_adhesion_mJ_m2", json())}};
    SweepPoint& p = points[key.dump()];
    p.key = key;
    p.phi.push_back(res["phi"]);
    p.z.push_back(res["z_mean"]);
    if (res.value("settled", true) == false) ++p.unsettled;
    auto bound = [&](const char* field, std::optional<double>& b) {
      if (res.contains(field) && res[field].is_number()) b = std::max(b.value_or(0.0), res[field].get<double>());
      else p.bound_missing = true;
    };
    bound("phi_fidelity_bound", p.phi_bound);
    bound("z_fidelity_bound", p.z_bound);
  }
  json out = json::array();
  for (auto& [k, p] : points) {
    json item = p.key;
    item["replicas"] = p.phi.size();
    item["unsettled"] = p.unsettled;
    item["phi"] = mean_and_error(p.phi, p.phi_bound, p.bound_missing);
    item["z_mean"] = mean_and_error(p.z, p.z_bound, p.bound_missing);
    out.push_back(item);
  }
  // The map above orders its keys as text (1, 20, 5, 50); points go out in numeric order.
  api::sort_sweep_points(out);
  return out;
}

Response get_sweep(std::int64_t id, AppContext& ctx) {
  auto s = ctx.store.sweep(id);
  if (!s) return not_found("no sweep " + std::to_string(id));
  json jobs = json::array();
  std::map<std::string, int> by_state;
  for (auto jid : s->job_ids) {
    if (auto j = ctx.store.job(jid)) {
      ++by_state[j->state];
      jobs.push_back({{"id", j->id}, {"state", j->state}, {"seed", j->seed}, {"spec_hash", j->spec_hash}});
    }
  }
  return json_response(200, {{"id", s->id}, {"request", s->request}, {"created_at", rfc3339(s->created_at)},
                             {"submitter", s->submitter},
                             {"counts", by_state}, {"jobs", jobs}, {"points", sweep_points(s->job_ids, ctx)}});
}

json sweep_summary_json(const store::SweepSummary& w) {
  const bool active = w.counts.at("queued") + w.counts.at("running") > 0;
  const json& req = w.sweep.request;
  return {{"id", w.sweep.id},
          {"state", active ? "active" : "finished"},
          {"label", req.contains("label") && req["label"].is_string() ? req["label"] : json(nullptr)},
          {"submitter", w.sweep.submitter},
          {"created_at", rfc3339(w.sweep.created_at)},
          {"request", req},
          {"jobs", w.jobs},
          {"counts", w.counts},
          {"points", {{"total", w.points}, {"finished", w.points_finished}, {"succeeded", w.points_succeeded}}},
          {"links", {{"self", "/v1/sweeps/" + std::to_string(w.sweep.id)}}}};
}

// GET /v1/sweeps: every sweep, active or past, with its jobs counted by state and its points'
// progress; cursor pages as GET /v1/jobs, oldest or newest first.
Response list_sweeps(const Target& t, AppContext& ctx) {
  std::vector<FieldError> errs;
  json q = ctx.schemas.query_object("sweeps_query", t.params, errs);
  if (!errs.empty()) return bad_query(errs);
  store::SweepFilter f;
  if (q.contains("state")) f.state = q["state"].get<std::string>();
  if (q.contains("label")) f.label = q["label"].get<std::string>();
  if (q.contains("submitter")) f.submitter = q["submitter"].get<std::string>();
  f.newest_first = q.value("order", "oldest_first") == "newest_first";
  const Paging page{"sweeps",
                    "state=" + f.state.value_or("") + "&label=" + json(f.label.value_or("")).dump() + "&by=" +
                        f.submitter.value_or("") + "&order=" + (f.newest_first ? "desc" : "asc"),
                    q.value("limit", lim::kDefaultPageSize)};
  const auto after = page.after(q, f.after_id);
  if (auto* refused = std::get_if<Response>(&after)) return *refused;
  f.after_id = std::get<std::int64_t>(after);
  f.limit = page.fetch_limit();
  auto rows = ctx.store.sweeps(f);
  json items = json::array();
  const std::size_t shown = page.page_rows(rows.size());
  for (std::size_t i = 0; i < shown; ++i) items.push_back(sweep_summary_json(rows[i]));
  const auto next = shown ? page.next(rows.size(), rows[shown - 1].sweep.id) : std::nullopt;
  return json_response(200, {{"items", items}, {"next_cursor", opt(next)}});
}

// Result cursors count in stored order (stored_seq), a listing name of their own ("results" cursors,
// in job-id order, are refused rather than misread).
constexpr const char* kResultListing = "results-stored";

// The result filters GET /v1/results and GET /v1/points share (their query schemas declare the
// same properties and ranges); a range whose ends are the wrong way round is a 400 here.
std::optional<Response> result_filter(const json& q, store::ResultFilter& f) {
  auto num = [&](const char* k) -> std::optional<double> {
    return q.contains(k) ? std::optional<double>(q[k].get<double>()) : std::nullopt;
  };
  f.ad_min = num("ad_min");
  f.ad_max = num("ad_max");
  f.radius_um = num("radius_um");
  f.w_min = num("work_of_adhesion_min");
  f.w_max = num("work_of_adhesion_max");
  if (auto w = num("work_of_adhesion_mJ_m2")) f.w_min = f.w_max = w;
  if (q.contains("fidelity")) f.fidelity = q["fidelity"].get<std::string>();
  if (q.contains("scene")) f.scene = q["scene"].get<std::string>();
  if (q.contains("label")) f.label = q["label"].get<std::string>();
  if (q.contains("submitter")) f.submitter = q["submitter"].get<std::string>();
  if (f.ad_min && f.ad_max && *f.ad_min > *f.ad_max)
    return bad_query({{"/query/ad_min", "ad_min is greater than ad_max"}});
  if (f.w_min && f.w_max && *f.w_min > *f.w_max)
    return bad_query({{"/query/work_of_adhesion_min", "work_of_adhesion_min is greater than work_of_adhesion_max"}});
  return std::nullopt;
}

Response list_results(const Target& t, AppContext& ctx) {
  std::vector<FieldError> errs;
  json q = ctx.schemas.query_object("results_query", t.params, errs);
  if (!errs.empty()) return bad_query(errs);
  const bool csv = q.value("format", "json") == "csv";
  store::ResultFilter f;
  if (auto bad = result_filter(q, f)) return *bad;
  const int max_limit = csv ? lim::kMaxCsvRows : lim::kMaxPageSize;
  f.limit = q.value("limit", csv ? lim::kMaxCsvRows : lim::kDefaultPageSize);
  if (f.limit > max_limit) return bad_query({{"/query/limit", "at most " + std::to_string(max_limit)}});
  std::ostringstream key;
  key << q.value("ad_min", json()).dump() << q.value("ad_max", json()).dump() << q.value("radius_um", json()).dump()
      << (f.w_min ? *f.w_min : -1) << (f.w_max ? *f.w_max : -1) << f.fidelity.value_or("") << "|"
      << f.scene.value_or("") << "|" << json(f.label.value_or("")).dump() << "|" << f.submitter.value_or("");
  const Paging page{kResultListing, key.str(), f.limit};
  if (q.contains("cursor")) {
    const auto cursor = q["cursor"].get<std::string>();
    if (!decode_cursor(cursor, kResultListing, page.filter_key) && decode_cursor(cursor, "results", page.filter_key))
      return bad_query({{"/query/cursor", "a cursor of the job-id order, from before results were paged in stored "
                                          "order; list again without it"}});
  }
  const auto after = page.after(q, f.after_seq);
  if (auto* refused = std::get_if<Response>(&after)) return *refused;
  f.after_seq = std::get<std::int64_t>(after);
  f.limit = page.fetch_limit();
  f.parse_summary = csv;  // a JSON page splices the stored text
  auto rows = ctx.store.results(f);
  const std::size_t n = page.page_rows(rows.size());
  const std::optional<std::string> next = n ? page.next(rows.size(), rows[n - 1].stored_seq) : std::nullopt;
  if (csv) {
    Response r;
    r.content_type = "text/csv; charset=utf-8";
    for (const char* col : kCsvColumns) r.body += std::string(r.body.empty() ? "" : ",") + col;
    r.body += "\r\n";
    for (std::size_t i = 0; i < n; ++i) r.body += csv_row(rows[i]);
    if (next) r.headers.emplace_back("X-Next-Cursor", *next);
    return r;
  }
  Response r;
  r.body = result_page(rows, n, next);
  return r;
}

// GET /v1/points: the stored depositions that match the filters, one point per (r_p, w, Ad), in
// columns (points.hpp). At most as many runs as a CSV answer holds; "truncated" says there were more.
Response list_points(const Target& t, AppContext& ctx) {
  std::vector<FieldError> errs;
  json q = ctx.schemas.query_object("points_query", t.params, errs);
  if (!errs.empty()) return bad_query(errs);
  store::ResultFilter f;
  if (auto bad = result_filter(q, f)) return *bad;
  f.scene = "deposition";
  f.limit = lim::kMaxCsvRows + 1;  // one more than are grouped: whether the ledger holds more
  auto rows = ctx.store.results(f);
  const bool truncated = rows.size() > static_cast<std::size_t>(lim::kMaxCsvRows);
  if (truncated) rows.resize(lim::kMaxCsvRows);
  return json_response(200, points_json(rows, truncated));
}

// POST /v1/import: a results bundle in its wire form ({"manifest", "files": {path: base64}}, as
// `adhpack import` sends it), verified against its checksums and merged in one transaction.
Response import_results(const Request& req, const Target& t, AppContext& ctx, const auth::Identity& who) {
  std::vector<FieldError> qerr;
  for (const auto& [k, v] : t.params) qerr.push_back({"/query/" + json_pointer_escape(k), "unknown query parameter"});
  if (!qerr.empty()) return bad_query(qerr);
  auto body = parse_json_body(req);
  if (body.error) return *body.error;
  try {
    const bundle::Bundle b = bundle::from_wire(body.doc);
    const auto summary = server::import_bundle(ctx.store, b, ctx.jobs.snapshot_dir(), who.name);
    spdlog::info("import: {} of {} result(s) imported, {} already here (bundle from {})", summary.imported,
                 summary.records, summary.existing, b.manifest.value("host", std::string("?")));
    return json_response(200, summary.to_json());
  } catch (const bundle::SignatureError& e) {  // malformed, or does not verify: refused whole
    return problem(422, "invalid-signature", "Invalid bundle signature", std::string(e.what()) + "; nothing was imported",
                   {{"/manifest" + e.pointer(), e.what()}});
  } catch (const bundle::BundleError& e) {
    return problem(422, "invalid-bundle", "Invalid bundle", std::string(e.what()) + "; nothing was imported");
  }
}

Response get_snapshot(std::int64_t id, AppContext& ctx) {
  auto r = ctx.store.result(id);
  if (!r) return not_found("no result for job " + std::to_string(id));
  if (!r->snapshot) return not_found("job " + std::to_string(id) + " has no snapshot (only depositions write one)");
  const auto path = ctx.jobs.snapshot_dir() / *r->snapshot;
  if (!std::filesystem::exists(path)) return not_found("the snapshot file of job " + std::to_string(id) + " is missing");
  Response resp;
  resp.content_type = "application/x-hdf5";
  resp.file_path = path.string();
  resp.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + *r->snapshot + "\"");
  return resp;
}

// The snapshot as positions, radii and per-sphere Z (http/packing.hpp), with the result's
// measurement slab: what the dashboard's viewer draws.
Response get_packing(std::int64_t id, AppContext& ctx) {
  auto r = ctx.store.result(id);
  if (!r) return not_found("no result for job " + std::to_string(id));
  if (!r->snapshot) return not_found("job " + std::to_string(id) + " has no snapshot (only depositions write one)");
  const auto path = ctx.jobs.snapshot_dir() / *r->snapshot;
  if (!std::filesystem::exists(path)) return not_found("the snapshot file of job " + std::to_string(id) + " is missing");
  std::optional<MeasurementSlab> slab;
  const json& res = r->result;
  if (res.contains("slab_z_min_m") && res["slab_z_min_m"].is_number() && res.contains("slab_z_max_m") &&
      res["slab_z_max_m"].is_number())
    slab = MeasurementSlab{res["slab_z_min_m"].get<double>(), res["slab_z_max_m"].get<double>()};
  Response resp;
  resp.content_type = kPackingMediaType;
  try {
    resp.body = encode_packing(snapshot::read_h5md(path.string()), slab);
  } catch (const std::runtime_error& e) {  // a stored file damaged since (imports are checked whole)
    spdlog::error("GET /v1/results/{}/packing: {}", id, e.what());
    return problem(500, "snapshot-damaged", "Snapshot damaged",
                   "the stored snapshot of job " + std::to_string(id) + " cannot be read: " + e.what());
  }
  return resp;
}

eos::AdhesiveBranchParams branch_params(const json& q) {
  eos::AdhesiveBranchParams p;
  p.b_mlp = q.value("b_mlp", p.b_mlp);
  p.c3 = q.value("c3", p.c3);
  return p;
}

Response get_voronoi(std::int64_t id, const Target& t, AppContext& ctx) {
  std::vector<FieldError> errs;
  json q = ctx.schemas.query_object("theory_query", t.params, errs);
  if (!errs.empty()) return bad_query(errs);
  auto r = ctx.store.result(id);
  if (!r) return not_found("no result for job " + std::to_string(id));
  const json& res = r->result;
  const json::json_pointer cp("/voronoi_cdf/c"), pp("/voronoi_cdf/p");
  if (!res.contains(cp) || !res.contains(pp) || !res.at(cp).is_array())
    return problem(409, "no-voronoi", "No Voronoi data", "the result of job " + std::to_string(id) + " has no voronoi_cdf");
  // Stored data from an import may be anything: a malformed CDF is named, not a type error's 500.
  const auto finite_numbers = [](const json& a) {
    return a.is_array() && std::all_of(a.begin(), a.end(), [](const json& x) { return x.is_number() && std::isfinite(x.get<double>()); });
  };
  if (!finite_numbers(res.at(cp)) || !finite_numbers(res.at(pp)) || res.at(cp).size() != res.at(pp).size())
    return problem(409, "no-voronoi", "Malformed Voronoi data",
                   "the stored voronoi_cdf of job " + std::to_string(id) + " is not two arrays of finite numbers of one length");
  if (!r->index.z_mean)
    return problem(409, "no-voronoi", "No coordination number", "the result has no z_mean to evaluate P(c, Z) at");
  std::vector<double> c = res.at(cp).get<std::vector<double>>();
  const double z = std::clamp(*r->index.z_mean, eos::kZMin, eos::kZMax);
  eos::TheoryCdf th = eos::theory_cdf(z, c, branch_params(q));
  json tc = json::array(), tp = json::array();
  for (const auto& p : th.points) {
    tc.push_back(p.c);
    tp.push_back(p.p);
  }
  return json_response(200, {{"job_id", id},
                             {"z_mean", *r->index.z_mean},
                             {"z_theory", z},
                             {"z_clamped", z != *r->index.z_mean},
                             {"measured", {{"c", res.at(cp)}, {"p", res.at(pp)}}},
                             {"theory", {{"z", th.z}, {"phi", th.phi}, {"b", th.b}, {"wbar", th.wbar}, {"c", tc}, {"p", tp}}},
                             {"parameters", {{"b_mlp", branch_params(q).b_mlp}, {"c3", branch_params(q).c3}}}});
}

Response get_eos(const Target& t, AppContext& ctx) {
  std::vector<FieldError> errs;
  json q = ctx.schemas.query_object("eos_query", t.params, errs);
  if (!errs.empty()) return bad_query(errs);
  const std::string branch = q.value("branch", "adhesive");
  const bool adhesive = branch == "adhesive";
  const double lo = adhesive ? eos::kZMin : 4.0;
  const double z_min = q.value("z_min", lo), z_max = q.value("z_max", eos::kZMax);
  const int n = q.value("points", lim::kDefaultEosPoints);
  if (z_min < lo) errs.push_back({"/query/z_min", "the " + branch + " branch starts at Z = " + std::to_string(lo)});
  if (!(z_min < z_max)) errs.push_back({"/query/z_max", "z_max must be greater than z_min"});
  if (!adhesive && (q.contains("c3") || q.contains("b_mlp")))
    errs.push_back({q.contains("c3") ? "/query/c3" : "/query/b_mlp", "the frictional branch takes no gap parameters"});
  if (!errs.empty()) return bad_query(errs);
  json points = json::array();
  json params;
  if (adhesive) {
    const auto p = branch_params(q);
    const auto curve = eos::adhesive_curve(p, n, z_min, z_max);
    for (const auto& pt : curve.points) points.push_back({{"z", pt.z}, {"phi", pt.phi}, {"b", pt.b}});
    params = {{"b_mlp", curve.b_mlp}, {"c3", curve.c3}, {"c1", curve.c1}, {"c2", curve.c2}};
  } else {
    for (int i = 0; i < n; ++i) {
      const double z = (i == n - 1) ? z_max : z_min + (z_max - z_min) * i / (n - 1);
      points.push_back({{"z", z}, {"phi", eos::frictional_phi(z)}, {"b", 0.0}});
    }
    params = json::object();
  }
  return json_response(200, {{"branch", branch}, {"parameters", params}, {"points", points}});
}

// Stored deposition results as (Z, φ, Ad) points for the EOS comparisons.
struct StoredPoints {
  std::vector<eos::DataPoint> in_domain;
  std::vector<std::int64_t> ids;
  int excluded = 0;
};
StoredPoints stored_points(AppContext& ctx) {
  StoredPoints sp;
  store::ResultFilter f;
  f.scene = "deposition";
  f.limit = lim::kMaxCsvRows;
  f.parse_summary = false;
  for (const auto& r : ctx.store.results(f)) {
    if (!r.index.z_mean || !r.index.phi) continue;
    const double z = *r.index.z_mean, phi = *r.index.phi, ad = r.index.ad.value_or(0.0);
    if (z >= eos::kZMin && z <= eos::kZMax && phi > 0 && phi < 1 && ad >= 0) {
      sp.in_domain.push_back({z, phi, ad});
      sp.ids.push_back(r.job_id);
    } else {
      ++sp.excluded;
    }
  }
  return sp;
}

// The runs the MLP check fits by default: settled depositions of the adhesive regime (Ad > ad_min),
// of one fidelity preset with its own knobs, whose measured gravity effect is below 3 %, with Z on
// the branch's domain. Every other run is counted under the reason it was left out.
constexpr double kMlpGravityEffectLimit = 0.03;
struct MlpSelection {
  StoredPoints points;
  std::string fidelity;
  std::map<std::string, int> excluded;
  std::map<std::string, std::vector<std::int64_t>> excluded_examples;  // the first few of each reason
};
std::optional<std::string> mlp_exclusion(const store::ResultRow& r, double ad_min) {
  const json& s = r.summary;
  if (!r.index.z_mean || !r.index.phi) return "no phi or Z (the analysis was not valid)";
  if (s.value("analysis_valid", true) == false) return "a thin or tenuous bed (phi and Z not measurable within their bound)";
  if (!s.value("settled", false)) return "not settled (phi and Z of a bed not at rest)";
  if (r.index.ad.value_or(0.0) <= ad_min) return "Ad at or below ad_min (not the adhesive regime)";
  if (!s.contains("gravity_effect") || !s["gravity_effect"].is_number()) return "no measured gravity effect (an older run)";
  if (s["gravity_effect"].get<double>() > kMlpGravityEffectLimit) return "gravity effect above 3 %";
  if (s.contains("phi_fidelity_bound") && s["phi_fidelity_bound"].is_null()) return "fidelity knobs set by hand";
  const double z = *r.index.z_mean, phi = *r.index.phi;
  if (!(z >= eos::kZMin && z <= eos::kZMax && phi > 0 && phi < 1)) return "Z outside the branch's domain [2, 6]";
  return std::nullopt;
}
// The fidelity a run was made at (predict/material_map.hpp says how revisions are told apart).
std::string fidelity_group(const store::ResultRow& r) {
  return predict::fidelity_group(r.index.fidelity.value_or(""), r.summary);
}
MlpSelection mlp_selection(AppContext& ctx, double ad_min, std::optional<std::string> fidelity) {
  constexpr std::size_t kExamples = 10;
  store::ResultFilter f;
  f.scene = "deposition";
  f.limit = lim::kMaxCsvRows;
  std::vector<store::ResultRow> eligible;
  std::map<std::string, int> per_fidelity;
  MlpSelection sel;
  auto exclude = [&](const std::string& why, std::int64_t id) {
    ++sel.excluded[why];
    if (sel.excluded_examples[why].size() < kExamples) sel.excluded_examples[why].push_back(id);
  };
  for (auto& r : ctx.store.results(f)) {
    if (auto why = mlp_exclusion(r, ad_min)) {
      exclude(*why, r.job_id);
      continue;
    }
    ++per_fidelity[fidelity_group(r)];
    eligible.push_back(std::move(r));
  }
  // One fidelity: the one asked for, else the one with the most eligible runs.
  if (fidelity) sel.fidelity = *fidelity;
  else {
    int most = -1;
    for (const auto& [name, count] : per_fidelity)
      if (count > most) most = count, sel.fidelity = name;
  }
  for (const auto& r : eligible) {
    if (const std::string group = fidelity_group(r); group != sel.fidelity) {
      exclude("another fidelity preset (" + (group.empty() ? std::string("none") : group) + ")", r.job_id);
      continue;
    }
    sel.points.in_domain.push_back({*r.index.z_mean, *r.index.phi, r.index.ad.value_or(0.0)});
    sel.points.ids.push_back(r.job_id);
  }
  sel.points.excluded = 0;
  for (const auto& [_, count] : sel.excluded) sel.points.excluded += count;
  return sel;
}

// The theory parameters /v1/mlp and /v1/phase-diagram share, checked the same way for both:
// the schema's ranges, then phi_mlp against what the EOS can reach at Z = 2 (calibrating b_mlp
// is what /v1/mlp does with it; the phase diagram must not accept a target it cannot meet).
json theory_query(const char* schema, const Target& t, AppContext& ctx, std::vector<FieldError>& errs) {
  json q = ctx.schemas.query_object(schema, t.params, errs);
  if (errs.empty() && q.contains("phi_mlp")) {
    try {
      (void)eos::calibrate_b_mlp(q["phi_mlp"].get<double>());
    } catch (const std::invalid_argument& e) {
      errs.push_back({"/query/phi_mlp", e.what()});
    }
  }
  return q;
}

Response get_phase_diagram(const Target& t, AppContext& ctx) {
  std::vector<FieldError> errs;
  json q = theory_query("phase_diagram_query", t, ctx, errs);
  if (!errs.empty()) return bad_query(errs);
  const auto p = branch_params(q);
  const auto d = eos::phase_diagram(p, q.value("points", lim::kDefaultEosPoints), 51, q.value("phi_mlp", 0.125));
  auto pts = [](const std::vector<eos::PhasePoint>& v) {
    json a = json::array();
    for (const auto& x : v) a.push_back({{"z", x.z}, {"phi", x.phi}});
    return a;
  };
  json adhesive = json::array();
  for (const auto& x : d.adhesive) adhesive.push_back({{"z", x.z}, {"phi", x.phi}, {"b", x.b}});
  const auto sp = stored_points(ctx);
  json stored = json::array();
  for (std::size_t i = 0; i < sp.in_domain.size(); ++i)
    stored.push_back({{"job_id", sp.ids[i]}, {"z", sp.in_domain[i].z}, {"phi", sp.in_domain[i].phi}, {"ad", sp.in_domain[i].ad}});
  return json_response(
      200, {{"parameters", {{"b_mlp", d.b_mlp}, {"c3", d.c3}}},
            {"branches", {{"adhesive", adhesive}, {"frictional", pts(d.frictional)}, {"rcp_line", pts(d.rcp_line)}}},
            {"landmarks",
             {{"rlp", {{"z", d.rlp.z}, {"phi", d.rlp.phi}}},
              {"rcp", {{"z", d.rcp.z}, {"phi", d.rcp.phi}}},
              {"mlp", {{"z", d.mlp.z}, {"phi", d.mlp.phi}}}}},
            {"stored", stored},
            {"stored_excluded", sp.excluded}});
}

Response get_mlp(const Target& t, AppContext& ctx) {
  std::vector<FieldError> errs;
  json q = theory_query("mlp_query", t, ctx, errs);
  if (!errs.empty()) return bad_query(errs);
  eos::MlpCheckOptions o;
  o.theory = branch_params(q);
  o.phi_mlp = q.value("phi_mlp", o.phi_mlp);
  o.ad_min = q.value("ad_min", o.ad_min);
  o.c3_paper = q.value("c3_paper", o.c3_paper);
  const auto sel = mlp_selection(ctx, o.ad_min, q.contains("fidelity") ? std::optional(q["fidelity"].get<std::string>()) : std::nullopt);
  const auto& sp = sel.points;
  const auto m = eos::check_mlp(sp.in_domain, o);
  json fit = nullptr;
  if (m.fit)
    fit = {{"c3", m.fit->c3},           {"c3_stderr", opt(m.fit->c3_stderr)}, {"residual_rms", m.fit->residual_rms},
           {"phi_at_z2", m.fit->phi_at_z2}, {"b_mlp", m.fit->b_mlp},          {"n_points", m.fit->n_points},
           {"at_bound", m.fit->at_bound}};
  json extrapolation = nullptr;
  if (m.extrapolation) {
    const auto& e = *m.extrapolation;
    extrapolation = {{"b_mlp", e.b_mlp},         {"c3", e.c3},          {"phi_at_z2", e.phi_at_z2},
                     {"phi_band", {e.phi_low, e.phi_high}}, {"bounded", e.bounded}, {"contains_mlp", e.contains_mlp},
                     {"n_points", e.n_points}};
  }
  json nearest = nullptr;
  if (m.nearest)
    nearest = {{"job_id", sp.ids.at(static_cast<std::size_t>(m.nearest->index))},
               {"z", m.nearest->z},
               {"phi", m.nearest->phi},
               {"ad", m.nearest->ad},
               {"distance", m.nearest->distance}};
  return json_response(200, {{"phi_mlp", m.phi_mlp},
                             {"b_mlp", m.b_mlp},
                             {"theory_phi_at_z2", m.theory_phi_at_z2},
                             {"theory_minus_target", m.theory_minus_target},
                             {"b_mlp_exact", m.b_mlp_exact},
                             {"n_points", m.n_points},
                             {"n_adhesive", m.n_adhesive},
                             {"n_excluded", sp.excluded},
                             {"runs",
                              {{"fidelity", sel.fidelity},
                               {"used", sp.ids},
                               {"rule", "settled depositions with Ad > ad_min, of one fidelity preset with its own knobs "
                                        "and of today's preset table (the one given, else the one with the most runs), "
                                        "measured gravity effect below 3 %, Z in [2, 6]"},
                               {"excluded", sel.excluded},
                               {"excluded_examples", sel.excluded_examples}}},
                             {"fit", fit},
                             {"c3_paper", m.c3_paper},
                             {"c3_deviation_sigma", opt(m.c3_deviation_sigma)},
                             {"nearest", nearest},
                             {"extrapolation", extrapolation},
                             {"established",
                              {{"theory_mlp", m.established_theory_mlp},
                               {"c3_consistent", m.established_c3_consistent},
                               {"c3_differs", m.established_c3_differs},
                               {"extrapolation_contains_mlp", m.established_extrapolation_contains_mlp},
                               {"extrapolation_excludes_mlp", m.established_extrapolation_excludes_mlp},
                               {"reaches_mlp", m.established_reaches_mlp}}},
                             {"verdicts", m.verdicts}});
}

// The response cache's key: the request as sent (target, and the Authorization header: the
// caller was checked before, and no token's answer is another's).
std::string cache_key(const Request& req) { return req.target + '\n' + req.header("authorization"); }

// The read routes' answers from the response cache while nothing they read has changed. A route
// that reads results keeps an answer only if no write to results began or ended while it was
// computed (an odd or moved generation); one that reads nothing stored (the EOS curve) keeps it
// at generation 0, for good.
Response cached(const Request& req, AppContext& ctx, bool reads_results, const std::function<Response()>& compute) {
  const std::uint64_t g = reads_results ? ctx.store.results_generation() : 0;
  if (g % 2 == 1) return compute();  // a result is being stored: its page is not the one to keep
  const std::string key = cache_key(req);
  if (auto hit = ctx.response_cache.find(key, g)) return std::move(*hit);
  Response r = compute();  // outside the cache's lock: a slow fit does not hold up other routes
  if (r.status == 200 && r.file_path.empty() && !r.sse_job && (!reads_results || ctx.store.results_generation() == g))
    ctx.response_cache.put(key, g, r, reads_results);
  return r;
}

Response metrics(AppContext& ctx) {
  std::string out;
  out += "# HELP adhpack_queue_depth Jobs waiting for a worker.\n# TYPE adhpack_queue_depth gauge\n";
  out += "adhpack_queue_depth " + std::to_string(ctx.jobs.queue_depth()) + "\n";
  out += "# HELP adhpack_workers Worker threads.\n# TYPE adhpack_workers gauge\n";
  out += "adhpack_workers " + std::to_string(ctx.jobs.workers()) + "\n";
  out += "# HELP adhpack_jobs Jobs in the ledger by state.\n# TYPE adhpack_jobs gauge\n";
  for (const auto& [state, n] : ctx.store.count_by_state())
    out += "adhpack_jobs{state=\"" + state + "\"} " + std::to_string(n) + "\n";
  out += "# HELP adhpack_particle_steps_per_second Particle-steps per second of the running jobs, summed.\n"
         "# TYPE adhpack_particle_steps_per_second gauge\n";
  out += "adhpack_particle_steps_per_second " + std::to_string(ctx.jobs.live_particle_steps_per_s()) + "\n";
  ctx.jobs.metrics().render(out);
  const auto c = ctx.response_cache.stats();
  out += "# HELP adhpack_response_cache_hits_total Read requests answered from the response cache.\n"
         "# TYPE adhpack_response_cache_hits_total counter\n";
  out += "adhpack_response_cache_hits_total " + std::to_string(c.hits) + "\n";
  out += "# HELP adhpack_response_cache_misses_total Read requests the response cache had no current answer for.\n"
         "# TYPE adhpack_response_cache_misses_total counter\n";
  out += "adhpack_response_cache_misses_total " + std::to_string(c.misses) + "\n";
  out += "# HELP adhpack_response_cache_bytes Bytes of answers the response cache holds.\n"
         "# TYPE adhpack_response_cache_bytes gauge\n";
  out += "adhpack_response_cache_bytes " + std::to_string(c.bytes) + "\n";
  Response r;
  r.content_type = "text/plain; version=0.0.4; charset=utf-8";
  r.body = std::move(out);
  return r;
}

Response method_not_allowed(const std::string& allow) {
  Response r = problem(405, "method-not-allowed", "Method not allowed", "allowed: " + allow);
  r.headers.emplace_back("Allow", allow);
  return r;
}

bool no_query(const Target& t, std::vector<FieldError>& errs) {
  for (const auto& [k, v] : t.params) errs.push_back({"/query/" + json_pointer_escape(k), "unknown query parameter"});
  return errs.empty();
}

// ---- the route table ----
// What a matched route is handed: the request, its parsed target, the daemon, the caller, and the id
// its pattern's {job} or {sweep} segment held.
struct Call {
  const Request& req;
  const Target& t;
  AppContext& ctx;
  const auth::Identity& who;
  std::int64_t id = 0;
};
using RouteFn = Response (*)(const Call&);

struct Method {
  std::string_view verb;  // "GET" answers HEAD too
  RouteFn fn = nullptr;
  bool takes_query = true;  // false: any query parameter is a 400
};

// One path: its pattern (segments after "/", "{job}" and "{sweep}" a positive id of that kind), the
// Allow header of its 405, and what each verb runs.
struct Route {
  std::string_view pattern;
  std::string_view allow;
  std::array<Method, 2> methods;
};

Response readiness(const Call& c) {
  AppContext& ctx = c.ctx;
  if (ctx.draining || !ctx.jobs.ready())
    return problem(503, "not-ready", "Not ready", ctx.draining ? "the daemon is shutting down" : "workers not started");
  // Not ready while the ledger cannot take a write: submissions would fail. Probing only
  // then keeps a healthy /readyz read-only, and notices the moment space returns.
  if (!ctx.store.writable() && !ctx.store.probe_write())
    return with_retry_after(problem(503, "storage-unavailable", "Storage unavailable",
                                    "the ledger cannot be written: " + ctx.store.write_error()));
  // The snapshots may sit on another disk than the ledger: a deposition could not store its bed.
  if (const std::string why = store::directory_write_problem(ctx.jobs.snapshot_dir()); !why.empty())
    return with_retry_after(problem(503, "storage-unavailable", "Storage unavailable",
                                    "the snapshot directory " + ctx.jobs.snapshot_dir().string() + " cannot be written: " + why));
  ctx.store.count_by_state();  // the ledger answers
  return json_response(200, {{"status", "ready"}, {"workers", ctx.jobs.workers()}});
}

Response openapi_document(const Call&) {
  Response r;
  r.body = std::string(embedded_openapi());
  // Its $refs ("v1/job_spec.schema.json") are relative to schemas/, where /schemas serves them.
  r.headers.emplace_back("Content-Location", "/schemas/openapi.json");
  return r;
}

Response job_events(const Call& c) {
  AppContext& ctx = c.ctx;
  if (!ctx.store.job(c.id)) return not_found("no job " + std::to_string(c.id));
  // The place is taken here, in one step, and given back when the stream ends (or its answer
  // is dropped unsent): checking then counting let 129 and 135 streams past a limit of 128.
  if (ctx.event_streams.fetch_add(1) >= lim::kMaxEventStreams) {
    --ctx.event_streams;
    return problem(503, "too-many-streams", "Too many event streams",
                   "at most " + std::to_string(lim::kMaxEventStreams) + " event streams at once");
  }
  Response r;
  r.content_type = "text/event-stream";
  r.sse_job = c.id;
  r.sse_slot = std::shared_ptr<void>(nullptr, [&ctx](void*) { --ctx.event_streams; });
  for (const char* h : {"host", "authorization"})
    if (c.req.headers.count(h)) r.sse_caller[h] = c.req.header(h);
  return r;
}

Response one_job(const Call& c) {
  auto row = c.ctx.store.job(c.id);
  return row ? json_response(200, job_json(c.ctx, *row, true)) : not_found("no job " + std::to_string(c.id));
}

Response one_result(const Call& c) {
  auto r = c.ctx.store.result(c.id);
  return r ? json_response(200, result_json(*r, true)) : not_found("no result for job " + std::to_string(c.id));
}

// The routes by resource. A path not here is a 404 naming it; a verb not listed for it a 405 with its Allow.
const Route kRoutes[] = {
    // probes and the API's own description
    {"healthz", "GET, HEAD", {{{"GET", [](const Call& c) { return json_response(200, {{"status", "ok"}, {"code_version", c.ctx.code_version}}); }, false}}}},
    {"readyz", "GET, HEAD", {{{"GET", readiness, false}}}},
    {"metrics", "GET, HEAD", {{{"GET", [](const Call& c) { return metrics(c.ctx); }, false}}}},
    {"openapi.json", "GET, HEAD", {{{"GET", openapi_document, false}}}},
    {"v1/whoami", "GET, HEAD", {{{"GET", [](const Call& c) {
       return json_response(200, {{"name", c.who.name}, {"authenticated", c.who.authenticated}}); }, false}}}},
    // jobs
    {"v1/jobs", "GET, HEAD, POST", {{{"POST", [](const Call& c) { return submit_job(c.req, c.t, c.ctx, c.who); }},
                                     {"GET", [](const Call& c) { return list_jobs(c.t, c.ctx); }}}}},
    {"v1/jobs/{job}", "GET, HEAD, DELETE", {{{"GET", one_job, false},
                                              {"DELETE", [](const Call& c) { return cancel_job(c.id, c.ctx, c.who); }}}}},
    {"v1/jobs/{job}/events", "GET", {{{"GET", job_events}}}},
    // sweeps
    {"v1/sweeps", "GET, HEAD, POST", {{{"POST", [](const Call& c) { return submit_sweep(c.req, c.t, c.ctx, c.who); }},
                                       {"GET", [](const Call& c) { return list_sweeps(c.t, c.ctx); }}}}},
    {"v1/sweeps/{sweep}", "GET, HEAD", {{{"GET", [](const Call& c) { return get_sweep(c.id, c.ctx); }}}}},
    // results, their snapshots and the points of the plots
    {"v1/results", "GET, HEAD", {{{"GET", [](const Call& c) {
       return cached(c.req, c.ctx, true, [&] { return list_results(c.t, c.ctx); }); }}}}},
    {"v1/results/{job}", "GET, HEAD", {{{"GET", one_result, false}}}},
    {"v1/results/{job}/snapshot", "GET, HEAD", {{{"GET", [](const Call& c) { return get_snapshot(c.id, c.ctx); }, false}}}},
    {"v1/results/{job}/voronoi", "GET, HEAD", {{{"GET", [](const Call& c) { return get_voronoi(c.id, c.t, c.ctx); }}}}},
    {"v1/results/{job}/packing", "GET, HEAD", {{{"GET", [](const Call& c) { return get_packing(c.id, c.ctx); }, false}}}},
    {"v1/points", "GET, HEAD", {{{"GET", [](const Call& c) {
       return cached(c.req, c.ctx, true, [&] { return list_points(c.t, c.ctx); }); }}}}},
    {"v1/import", "POST", {{{"POST", [](const Call& c) { return import_results(c.req, c.t, c.ctx, c.who); }}}}},
    // the lab's material map
    {"v1/predict", "POST", {{{"POST", [](const Call& c) { return predict_spec(c.req, c.t, c.ctx); }}}}},
    {"v1/material-map", "GET, HEAD", {{{"GET", [](const Call& c) {
       return cached(c.req, c.ctx, true, [&] { return material_map(c.t, c.ctx); }); }}}}},
    {"v1/suggest", "GET, HEAD", {{{"GET", [](const Call& c) { return suggest_runs(c.t, c.ctx); }}}}},
    // the theory
    {"v1/eos", "GET, HEAD", {{{"GET", [](const Call& c) {
       return cached(c.req, c.ctx, false, [&] { return get_eos(c.t, c.ctx); }); }}}}},
    {"v1/mlp", "GET, HEAD", {{{"GET", [](const Call& c) {
       return cached(c.req, c.ctx, true, [&] { return get_mlp(c.t, c.ctx); }); }}}}},
    {"v1/phase-diagram", "GET, HEAD", {{{"GET", [](const Call& c) {
       return cached(c.req, c.ctx, true, [&] { return get_phase_diagram(c.t, c.ctx); }); }}}}},
};

std::vector<std::string_view> pattern_segments(std::string_view pattern) {
  std::vector<std::string_view> out;
  while (!pattern.empty()) {
    const auto slash = pattern.find('/');
    out.push_back(pattern.substr(0, slash));
    pattern = slash == std::string_view::npos ? std::string_view() : pattern.substr(slash + 1);
  }
  return out;
}

// The route whose literal segments equal the path's (an id segment matches anything here; it is
// parsed after the verb is known to be allowed, so a bad id is a 404 naming it).
const Route* match(const std::vector<std::string>& segments) {
  for (const Route& r : kRoutes) {
    const auto pat = pattern_segments(r.pattern);
    if (pat.size() != segments.size()) continue;
    bool same = true;
    for (std::size_t k = 0; k < pat.size() && same; ++k) same = pat[k].front() == '{' || pat[k] == segments[k];
    if (same) return &r;
  }
  return nullptr;
}

Response dispatch(const Route& r, const Call& base) {
  const std::string& m = base.req.method;
  const std::string_view verb = m == "HEAD" ? std::string_view("GET") : std::string_view(m);
  const Method* chosen = nullptr;
  for (const Method& x : r.methods)
    if (x.fn && x.verb == verb) chosen = &x;
  if (!chosen) return method_not_allowed(std::string(r.allow));
  Call c = base;
  const auto pat = pattern_segments(r.pattern);
  for (std::size_t k = 0; k < pat.size(); ++k) {
    if (pat[k].front() != '{') continue;
    const auto id = parse_id(base.t.segments[k]);
    const std::string_view kind = pat[k].substr(1, pat[k].size() - 2);
    if (!id) return not_found("'" + base.t.segments[k] + "' is not a " + std::string(kind) + " id");
    c.id = *id;
  }
  std::vector<FieldError> qerr;
  if (!chosen->takes_query && !no_query(base.t, qerr)) return bad_query(qerr);
  return chosen->fn(c);
}

Response schema_file(const Request& req, const Target& t) {
  const auto& s = t.segments;
  if (req.method != "GET" && req.method != "HEAD") return method_not_allowed("GET, HEAD");
  if (s.size() == 2 && s[1] == "openapi.json") {
    Response r;
    r.body = std::string(embedded_openapi());
    return r;
  }
  if (s.size() == 3 && s[1] == "v1") {
    const auto& files = embedded_schemas();
    if (auto it = files.find(s[2]); it != files.end()) {
      Response r;
      r.content_type = "application/schema+json";
      r.body = std::string(it->second);
      return r;
    }
  }
  return not_found("no schema " + t.path);
}

Response route(const Request& req, AppContext& ctx) {
  const Target t = parse_target(req.target);
  if (!t.ok) return bad_query({{"/query", "malformed percent-encoding"}});
  const auto& s = t.segments;

  if (auto refused = browser_guard(req, ctx)) return *refused;
  // The dashboard's own files hold no data: a browser loads them without a token, even under
  // --read-token-required; the page's API calls then carry the user's token.
  if (auto page = dashboard_response(req.method, t.path, ctx.dashboard)) return *page;
  const bool probe = s.size() == 1 && (s[0] == "healthz" || s[0] == "readyz");
  auto who_or_refusal = caller(req, ctx, probe);
  if (auto* refusal = std::get_if<Response>(&who_or_refusal)) return *refusal;
  const auto& who = std::get<auth::Identity>(who_or_refusal);

  if (!s.empty() && s[0] == "schemas") return schema_file(req, t);
  if (const Route* r = match(s)) return dispatch(*r, Call{req, t, ctx, who});
  return not_found("no route " + t.path);
}

}  // namespace

std::optional<Response> admit_upload(const Request& head, AppContext& ctx) {
  try {
    if (auto refused = browser_guard(head, ctx)) return refused;
    auto who_or_refusal = caller(head, ctx, false);
    if (auto* refusal = std::get_if<Response>(&who_or_refusal)) return std::move(*refusal);
    return std::nullopt;
  } catch (const store::DbError& e) {  // the token lookup could not read the ledger
    spdlog::error("{} {}: {}", head.method, head.target, e.what());
    return e.storage_unavailable() ? storage_problem(e)
                                   : problem(500, "internal", "Internal error", "the request could not be completed; see the daemon log");
  }
}

std::filesystem::path upload_directory(const AppContext& ctx) {
  return ctx.upload_dir.empty() ? ctx.jobs.snapshot_dir().parent_path() / "uploads" : ctx.upload_dir;
}

Response handle(const Request& req, AppContext& ctx) {
  Response r;
  try {
    r = route(req, ctx);
  } catch (const std::invalid_argument& e) {
    // adh::eos validates its inputs; anything that slipped past the schemas lands here.
    r = problem(400, "invalid-argument", "Invalid argument", e.what());
  } catch (const store::DbError& e) {
    spdlog::error("{} {}: {}", req.method, req.target, e.what());
    r = e.storage_unavailable() ? storage_problem(e)
        : e.damaged()           ? problem(500, "ledger-damaged", "Ledger damaged", e.what())
                                : problem(500, "internal", "Internal error", "the request could not be completed; see the daemon log");
  } catch (const std::exception& e) {
    spdlog::error("{} {}: {}", req.method, req.target, e.what());
    r = problem(500, "internal", "Internal error", "the request could not be completed; see the daemon log");
  }
  ctx.jobs.metrics().count_request(r.status);
  return r;
}

std::shared_ptr<const Response> cached_answer(const Request& req, AppContext& ctx) {
  if (req.method != "GET" && req.method != "HEAD") return nullptr;
  // A token is checked against the ledger (a revoked one stops at once), which may wait on
  // SQLite; under --read-token-required every read carries one. Those go to the handler pool.
  if (ctx.read_token_required || req.headers.count("authorization")) return nullptr;
  if (browser_guard(req, ctx)) return nullptr;  // the handler answers the refusal
  auto hit = ctx.response_cache.find_shared(cache_key(req), ctx.store.results_generation());
  if (hit) ctx.jobs.metrics().count_request(hit->status);
  return hit;
}

std::optional<Response> stream_refusal(const std::map<std::string, std::string>& caller, AppContext& ctx) {
  Request head;
  head.method = "GET";
  head.target = "/v1/jobs";
  head.headers = caller;
  return admit_upload(head, ctx);  // the same Host and token checks, from the headers alone
}

std::optional<JobEvent> job_event(AppContext& ctx, std::int64_t id) {
  auto row = ctx.store.job(id);
  if (!row) return std::nullopt;
  JobEvent e;
  const bool terminal = row->state == "succeeded" || row->state == "failed" || row->state == "cancelled";
  e.terminal = terminal;
  e.event = terminal ? "state" : "progress";
  json j = job_json(ctx, *row, terminal);
  j.erase("spec");
  e.data = j.dump();
  return e;
}

}  // namespace adh::http
