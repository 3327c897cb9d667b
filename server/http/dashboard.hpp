#pragma once
// The dashboard's static files (bundled from server/dashboard/ at build time), held in memory and
// served at / and /dashboard/<file> from the API's own origin, so the page's writes pass the
// request policy's same-origin rule without widening it.
#include "server/http/message.hpp"

#include <filesystem>
#include <map>
#include <optional>
#include <string>

namespace adh::http {

struct DashboardFile {
  std::string content_type;
  std::string body;
};

struct DashboardAssets {
  std::filesystem::path dir;                   // where they were read from (the start-up log names it)
  std::map<std::string, DashboardFile> files;  // by file name; index.html is the page at /
};

// Reads every regular file directly in `dir` (the bundle is flat; nothing below it is served, so
// no request can name a path outside it). nullopt when `dir` has no index.html.
std::optional<DashboardAssets> load_dashboard(const std::filesystem::path& dir);

// The folder the daemon reads the dashboard from: `given` if not empty; else the installed copy
// beside the executable (<prefix>/share/adhpack/dashboard for <prefix>/bin/adhpackd); else the
// build tree's bundle (`build_dir`, compiled in). Empty when none holds an index.html.
std::filesystem::path find_dashboard_dir(const std::filesystem::path& given, const std::filesystem::path& executable,
                                         const std::filesystem::path& build_dir);

// GET / (the page) and GET /dashboard/<file>; nullopt for any other path. `assets` null: the
// daemon was started without a dashboard, and / says how to get one.
std::optional<Response> dashboard_response(const std::string& method, const std::string& path,
                                           const DashboardAssets* assets);

}  // namespace adh::http
