// adhpack download ID -o FILE.h5: GET /v1/results/ID/snapshot (the run's H5MD snapshot).
#include "client/commands/commands.hpp"
#include "client/output.hpp"

#include <filesystem>
#include <fstream>

namespace adh::client {
namespace {
struct DownloadOptions {
  std::int64_t id = 0;
  std::string out;
  bool force = false;
};

int run_download(const DownloadOptions& o, Context& ctx) {
  namespace fs = std::filesystem;
  if (fs::exists(o.out) && !o.force) throw CliError(kExitError, o.out + " exists; pass --force to overwrite it");
  const std::string target = "/v1/results/" + std::to_string(o.id) + "/snapshot";
  const HttpResponse r = ctx.download(target);
  static const std::string kHdf5Magic("\x89HDF\r\n\x1a\n", 8);
  if (r.body.compare(0, kHdf5Magic.size(), kHdf5Magic) != 0)
    note("warning: the snapshot does not start with the HDF5 signature (content type '" + r.content_type() + "')");
  const std::string tmp = o.out + ".part";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw CliError(kExitError, "cannot write " + tmp);
    f.write(r.body.data(), static_cast<std::streamsize>(r.body.size()));
    if (!f) throw CliError(kExitError, "writing " + tmp + " failed");
  }
  std::error_code ec;
  fs::rename(tmp, o.out, ec);
  if (ec) throw CliError(kExitError, "cannot move " + tmp + " to " + o.out + ": " + ec.message());
  note("wrote " + o.out + " (" + std::to_string(r.body.size()) + " bytes)");
  return kExitOk;
}
}  // namespace

void setup_download(CLI::App& app, Context& ctx) {
  auto [sub, opt] = add_command<DownloadOptions>(app, ctx, "download", "Download the H5MD snapshot of a deposition run", run_download);
  sub->add_option("ID", opt->id, "job id")->required()->check(id_check());
  sub->add_option("-o,--output", opt->out, "file to write (FILE.h5)")->required();
  sub->add_flag("--force,-f", opt->force, "overwrite FILE if it exists");
  sub->footer(example("  adhpack download 12 -o run12.h5 && h5ls -r run12.h5"));
}

}  // namespace adh::client
