#pragma once
// The lab's material map: φ and Z of settled depositions over the two dimensionless groups that set
// them, log10 Ad and log10 a0/R (docs/predict.md), one Gaussian process per output and per map
// group (the fidelity preset and everything else that is not a coordinate: friction, restitution,
// rolling, the roles, the bed's geometry). Pure functions over stored (spec, result) pairs: the
// daemon's predict service (server/predict/) feeds them from the ledger, the coverage test and the
// bench from docs/data/reproduction.
#include "predict/gp.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace adh::predict {

inline constexpr double kMapGravityEffectLimit = 0.03;  // as the MLP check: a nominal Ad above it is not the Ad of impact
inline constexpr std::size_t kMinRunsToFit = 8;         // runs of one group before a surface is fitted
inline constexpr int kMinScatterDegrees = 3;            // replicate degrees of freedom to measure the seed scatter
inline constexpr double kRangeTolerance = 0.02;         // decades beyond the stored runs still inside the map
inline constexpr std::size_t kMaxFitPoints = 800;       // points a surface conditions on: more runs are pooled

struct MapPoint {
  double log10_ad = 0, log10_a0_over_r = 0;
};

// A stored run the map uses.
struct MapRun {
  std::int64_t job_id = 0;
  std::string group;          // map_group of its spec and result
  std::string replicate_key;  // its canonical spec without the seed: runs that differ only by seed
  MapPoint at;
  double phi = 0, z = 0;
};

// Where a spec sits on the map, before it runs.
struct SpecCoordinates {
  MapPoint at;
  double ad = 0;           // effective: at the impact speed gravity gives (the stored runs' ad_effective)
  double ad_nominal = 0;   // at U0
  double a0_over_r = 0, tabor = 0, gravity_effect = 0;
  std::string group;
  std::vector<std::string> outside;  // why the map cannot speak for it (empty: it can)
};

// The fidelity a run was made at: its preset's name, qualified by the preset table's revision where
// that is not today's, so runs of two definitions of one name are never fitted together. A run
// stored before results recorded revisions is told apart by the φ bound it carries.
std::string fidelity_group(const std::string& preset, const nlohmann::json& result_scalars);

// The run's map group: its fidelity group, then the material and bed parameters that are not map
// coordinates, in words ("standard; mu 0.3, e 0.5, theta_c 0.01, ...").
std::string map_group(const nlohmann::json& canonical_spec, const std::string& fidelity);

// Why a stored run is not on the map; nullopt when it is. `result` may be the full result or its
// scalar summary.
std::optional<std::string> map_exclusion(const nlohmann::json& canonical_spec, const nlohmann::json& result);
// The run as the map uses it; nullopt (with `why`) when it is excluded or its spec cannot be read.
std::optional<MapRun> map_run(std::int64_t job_id, const nlohmann::json& canonical_spec, const nlohmann::json& result,
                              std::string* why = nullptr);

// A spec's coordinates from its preflight (throws api::SpecError as the preflight does).
SpecCoordinates spec_coordinates(const nlohmann::json& canonical_spec);

// The seed scatter: the pooled variance of runs about the mean of their replicate set.
struct SeedScatter {
  double phi_var = 0, z_var = 0;
  int degrees_of_freedom = 0;  // Σ (replicates − 1)
  int replicate_sets = 0;      // sets of two or more
};
SeedScatter seed_scatter(const std::vector<MapRun>& runs);

// One group's fitted surfaces.
struct GroupModel {
  std::string group;
  std::vector<MapRun> runs;
  SeedScatter scatter;
  std::string scatter_basis;  // "this group" or where it was pooled from
  std::optional<GaussianProcess> phi, z;
  MapPoint lo, hi;  // the stored runs' range
  bool pooled = false;  // more runs than kMaxFitPoints: the surfaces condition on cells of runs
};

// Fits both outputs of one group's runs with a measured scatter; `previous` warm-starts the search.
GroupModel fit_group(std::string group, std::vector<MapRun> runs, const SeedScatter& scatter, std::string scatter_basis,
                     const GroupModel* previous = nullptr);

struct OutputPrediction {
  double mean = 0, sd = 0, latent_sd = 0;
};
struct MapPrediction {
  OutputPrediction phi, z;
  std::vector<std::string> outside;  // beyond the stored runs' range, with the range
  std::vector<std::pair<const MapRun*, double>> nearest;  // runs and their distance in length scales
};
MapPrediction predict_at(const GroupModel& m, const MapPoint& at, std::size_t nearest = 5);

// Leave-one-out of every run of a group at its fitted hyperparameters: (run, φ, Z) predictions.
// Throws std::invalid_argument for a pooled model.
struct LooPoint {
  const MapRun* run;
  OutputPrediction phi, z;
};
std::vector<LooPoint> leave_one_out(const GroupModel& m);

// The next runs that teach the map most over a box of coordinates: greedy reduction of the
// latent variance of φ and Z (each over its prior variance) summed over a grid on the box,
// each chosen point added as a run of the measured scatter before the next is chosen.
struct Suggestion {
  MapPoint at;
  std::size_t index = 0;          // of the point in the lattice it was chosen from
  double variance_reduction = 0;  // of the box's mean normalised latent variance, by this point
};
// `lattice`: where runs may go and where the variance is summed (lattice_over for a box).
std::vector<Suggestion> suggest(const GroupModel& m, const std::vector<MapPoint>& lattice, std::size_t n);
std::vector<MapPoint> lattice_over(const MapPoint& lo, const MapPoint& hi, int per_axis = 21);

nlohmann::json output_json(const OutputPrediction& p);

}  // namespace adh::predict
