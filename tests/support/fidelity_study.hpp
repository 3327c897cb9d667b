#pragma once
// The fidelity study's own runs (docs/data/fidelity/study.jsonl) and the preset error bounds they
// give: a preset's largest |Δφ| and |ΔZ| of its settled runs against the full-stiffness, half-step
// reference on the same beds, rounded up to 0.005 and 0.05 (docs/fidelity.md). Tests hold the code's preset table, the
// table of docs/fidelity.md and the bound a result carries against these, never against literals.
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

namespace adh::test {

struct StudyBound {
  double phi = 0, z_mean = 0;
  int pairs = 0;      // settled runs of the preset with a reference run on the same bed
  int unsettled = 0;  // runs on such beds that ended unsettled (their result says so; not bounded)
};

inline constexpr double kPhiBoundStep = 0.005, kZBoundStep = 0.05;

// Bounds by preset name, from the study's runs under `source_dir`.
inline std::map<std::string, StudyBound> study_bounds(const std::string& source_dir) {
  const std::string path = source_dir + "/docs/data/fidelity/study.jsonl";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::vector<nlohmann::json> runs;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) runs.push_back(nlohmann::json::parse(line));
  auto bed = [](const nlohmann::json& r) {
    return std::to_string(r["spec"]["particles"]["radius_um"].get<double>()) + "/" +
           std::to_string(r["ad"].get<double>()) + "/" + std::to_string(r["seed"].get<int>());
  };
  std::map<std::string, nlohmann::json> reference;
  for (const auto& r : runs)
    if (r["variant"].get<std::string>().rfind("reference (", 0) == 0) reference[bed(r)] = r;
  std::map<std::string, StudyBound> bounds;
  for (const auto& r : runs) {
    const std::string variant = r["variant"];
    if (variant.rfind("preset ", 0) != 0 || !reference.count(bed(r))) continue;
    StudyBound& b = bounds[variant.substr(7)];
    if (!r["settled"].get<bool>()) {  // an unsettled result says so; the bound is for settled ones
      ++b.unsettled;
      continue;
    }
    const nlohmann::json& ref = reference[bed(r)];
    b.phi = std::max(b.phi, std::abs(r["phi"].get<double>() - ref["phi"].get<double>()));
    b.z_mean = std::max(b.z_mean, std::abs(r["z_mean"].get<double>() - ref["z_mean"].get<double>()));
    ++b.pairs;
  }
  for (auto& [preset, b] : bounds) {
    b.phi = std::ceil(b.phi / kPhiBoundStep - 1e-9) * kPhiBoundStep;
    b.z_mean = std::ceil(b.z_mean / kZBoundStep - 1e-9) * kZBoundStep;
  }
  return bounds;
}

// The presets table of docs/fidelity.md ("| `draft` | λ | s | rest | φ bound | Z bound | ..."): its
// φ and Z bounds by preset name.
inline std::map<std::string, StudyBound> documented_bounds(const std::string& source_dir) {
  const std::string path = source_dir + "/docs/fidelity.md";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  const std::regex row(R"(^\| `(\w+)`[^|]*\|[^|]*\|[^|]*\|[^|]*\| ([0-9.]+) \| ([0-9.]+) \|)");
  std::map<std::string, StudyBound> bounds;
  std::smatch m;
  for (std::string line; std::getline(in, line);)
    if (std::regex_search(line, m, row)) bounds[m[1]] = {std::stod(m[2]), std::stod(m[3]), 0};
  return bounds;
}

}  // namespace adh::test
