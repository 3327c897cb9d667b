#pragma once
// What the lab's stored results predict (docs/predict.md): the material map of common/predict fed
// from the ledger, for POST /v1/predict, GET /v1/suggest and the prediction in every dry run.
// It takes the store, not the app context: any front end (the HTTP routes, a command) can ask it.
//
// The stored runs are read once and then incrementally (results are only ever appended, so the
// rows after the last stored_seq seen are all that is new); a group's surfaces are refitted when
// the ledger's results generation has moved since they were fitted, warm-started from the last fit.
#include "predict/material_map.hpp"
#include "server/store/ledger.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace adh::server {

// An answer the map cannot give, as the HTTP layer will say it (problem+json).
struct MapRefusal {
  int status = 409;
  std::string slug, title, detail;
  nlohmann::json extra = nlohmann::json::object();  // more members of the problem document
};
using MapAnswer = std::variant<nlohmann::json, MapRefusal>;

// GET /v1/suggest's box and base material.
struct SuggestRequest {
  nlohmann::json base;  // a canonical spec: its material and bed set the map group
  std::optional<double> ad_min, ad_max, a0_over_r_min, a0_over_r_max;
  std::size_t count = 5;
  int replicas = 1;
};

inline constexpr int kSuggestLatticePerAxis = 15;  // candidates per axis of the box (15² specs preflighted)
inline constexpr std::size_t kMaxSuggestions = 50;
inline constexpr std::size_t kNearestRuns = 5;
inline constexpr int kDefaultSurfacePerAxis = 30;

class MaterialMapService {
 public:
  // φ and Z with 68 % and 95 % intervals for a canonical spec, its coordinates, the nearest runs.
  MapAnswer predict(store::Store& store, const nlohmann::json& spec);
  // The short form a dry run carries: {"available": true, phi, z_mean, inside_map} or
  // {"available": false, "reason": ...}. Never throws.
  nlohmann::json brief(store::Store& store, const nlohmann::json& spec);
  // The next runs that would teach the map most over the box.
  MapAnswer suggest(store::Store& store, const SuggestRequest& request);
  // A group's runs and its predicted surfaces (mean and sd of φ and Z) on a lattice over their
  // range, for plotting; the group with the most runs where none is named.
  MapAnswer surface(store::Store& store, const std::optional<std::string>& group, int per_axis);

 private:
  struct Fitted {
    std::uint64_t generation = 0;
    std::shared_ptr<const predict::GroupModel> model;
  };
  // Brings the stored runs up to date; returns the generation they are current for.
  std::uint64_t refresh(store::Store& store);
  // The group's fitted model, or why there is none. Caller holds mu_.
  std::variant<std::shared_ptr<const predict::GroupModel>, MapRefusal> model_for(const std::string& group,
                                                                                  std::uint64_t generation);
  nlohmann::json groups_json() const;

  std::mutex mu_;
  std::int64_t after_seq_ = 0;  // stored_seq of the last result read
  std::map<std::string, std::vector<predict::MapRun>> runs_;  // by group
  std::map<std::string, int> excluded_;                       // reason -> runs left off the map
  std::map<std::string, Fitted> fitted_;
};

}  // namespace adh::server
