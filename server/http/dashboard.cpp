#include "server/http/dashboard.hpp"

#include "server/http/problem.hpp"

#include <fstream>
#include <sstream>

namespace adh::http {
namespace {

std::string content_type_of(const std::filesystem::path& p) {
  const std::string ext = p.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".json") return "application/json";
  if (ext == ".map") return "application/json";
  return "application/octet-stream";
}

bool has_index(const std::filesystem::path& dir) {
  std::error_code ec;
  return !dir.empty() && std::filesystem::is_regular_file(dir / "index.html", ec);
}

// The page runs only its own scripts (no inline script, no eval), talks only to this origin and
// cannot be framed by another site; styles may be inline (the chart library sets them).
constexpr const char* kContentSecurityPolicy =
    "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:; "
    "connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'";

}  // namespace

std::optional<DashboardAssets> load_dashboard(const std::filesystem::path& dir) {
  if (!has_index(dir)) return std::nullopt;
  DashboardAssets a;
  a.dir = dir;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::ostringstream body;
    body << in.rdbuf();
    a.files[entry.path().filename().string()] = {content_type_of(entry.path()), body.str()};
  }
  return a;
}

std::filesystem::path find_dashboard_dir(const std::filesystem::path& given, const std::filesystem::path& executable,
                                         const std::filesystem::path& build_dir) {
  if (!given.empty()) return has_index(given) ? given : std::filesystem::path();
  const auto installed = executable.parent_path().parent_path() / "share" / "adhpack" / "dashboard";
  if (has_index(installed)) return installed;
  if (has_index(build_dir)) return build_dir;
  return {};
}

std::optional<Response> dashboard_response(const std::string& method, const std::string& path,
                                           const DashboardAssets* assets) {
  const bool is_page = path == "/" || path == "/index.html";
  const std::string prefix = "/dashboard/";
  const bool is_asset = path.rfind(prefix, 0) == 0;
  if (!is_page && !is_asset) return std::nullopt;
  if (method != "GET" && method != "HEAD") {
    Response r = problem(405, "method-not-allowed", "Method not allowed", "allowed: GET, HEAD");
    r.headers.emplace_back("Allow", "GET, HEAD");
    return r;
  }
  if (!assets)
    return problem(404, "no-dashboard", "No dashboard",
                   "this daemon was started without the dashboard's files; build them (npm ci in server/dashboard, "
                   "then cmake --build) or give --dashboard-dir");
  const std::string name = is_page ? "index.html" : path.substr(prefix.size());
  const auto it = assets->files.find(name);  // a flat map of names: "../x" or "a/b" is simply not in it
  if (it == assets->files.end()) return problem(404, "not-found", "Not found", "no dashboard file " + path);
  Response r;
  r.content_type = it->second.content_type;
  r.body = it->second.body;
  // Files change only with a new build: the browser revalidates instead of keeping a stale bundle.
  r.headers.emplace_back("Cache-Control", "no-cache");
  r.headers.emplace_back("X-Content-Type-Options", "nosniff");
  if (is_page) {
    r.headers.emplace_back("Content-Security-Policy", kContentSecurityPolicy);
    r.headers.emplace_back("Referrer-Policy", "no-referrer");
  }
  return r;
}

}  // namespace adh::http
