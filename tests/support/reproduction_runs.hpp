#pragma once
// The stored campaign runs of docs/data/reproduction (<set>.jsonl: one finished run a line, its
// canonical spec and result), as the material map reads them: for the predict coverage test and
// the predict bench. Header-only; each line is read with the project's strict reader.
#include "json/strict_json.hpp"
#include "predict/material_map.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace adh::test {

struct ReproductionRuns {
  std::vector<predict::MapRun> runs;
  std::map<std::string, int> excluded;  // reason -> runs
};

// The runs of the named sets (file stems) under `dir`; every set when `sets` is empty. A line's
// job id is its position across the files read (1-based), so ids are unique within one call.
inline ReproductionRuns read_reproduction_runs(const std::filesystem::path& dir, const std::vector<std::string>& sets = {}) {
  ReproductionRuns out;
  std::vector<std::filesystem::path> files;
  if (sets.empty()) {
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().extension() == ".jsonl" && e.path().stem().string().find(".failed") == std::string::npos) files.push_back(e.path());
    std::sort(files.begin(), files.end());
  } else {
    for (const auto& s : sets) files.push_back(dir / (s + ".jsonl"));
  }
  std::int64_t id = 0;
  for (const auto& f : files) {
    std::ifstream in(f);
    for (std::string line; std::getline(in, line);) {
      if (line.empty()) continue;
      ++id;
      const nlohmann::json rec = json_io::read_json(line, f.filename().string() + " line " + std::to_string(id));
      if (rec.value("state", std::string()) != "succeeded" || !rec["result"].is_object()) {
        ++out.excluded["not succeeded"];
        continue;
      }
      const nlohmann::json& spec = rec.contains("canonical_spec") ? rec["canonical_spec"] : rec["spec"];
      std::string why;
      if (auto r = predict::map_run(id, spec, rec["result"], &why)) out.runs.push_back(std::move(*r));
      else ++out.excluded[why];
    }
  }
  return out;
}

}  // namespace adh::test
