#pragma once
// Stored simulation data set against the equation of state: the least-squares fit of c3 and
// the maximal-loose-packing (MLP) check. Field names map 1:1 to JSON keys; an empty optional
// means "not determined" (null), never NaN.
#include <optional>
#include <string>
#include <vector>

#include "eos/branch.hpp"

namespace adh::eos {

// One measured packing: coordination number, volume fraction, adhesion number.
struct DataPoint {
  double z = 0;   // allowed [2, 6] (the adhesive branch's domain)
  double phi = 0; // allowed (0, 1)
  double ad = 0;  // allowed [0, ∞), finite
};

struct C3FitOptions {
  double b_mlp = 1.47;   // held fixed; allowed [0, 3]
  double c3_min = 0.05;  // search range, 0 < c3_min < c3_max <= 10
  double c3_max = 10.0;
  int scan_points = 41;  // log-spaced scan that picks the basin before Brent, allowed [5, 1001]
  void validate() const;
};

struct C3Fit {
  double c3 = 0;
  std::optional<double> c3_stderr;  // empty with one point or when no point constrains c3
  double residual_rms = 0;          // sqrt(mean squared φ residual)
  double phi_at_z2 = 0;             // of the fitted curve; equals φ(2; b_mlp) whatever c3 is
  double b_mlp = 0;
  int n_points = 0;
  bool at_bound = false;            // minimum on the edge of [c3_min, c3_max]: c3 not bracketed
};

// Least squares in φ over all given points. Throws std::invalid_argument when the input is
// empty, malformed, or holds no point with 2 < z < 6 (only those depend on c3).
C3Fit fit_c3(const std::vector<DataPoint>& points, const C3FitOptions& options = {},
             const QuadratureOptions& quad = {});

struct MlpCheckOptions {
  AdhesiveBranchParams theory;       // the theory curve compared with
  double phi_mlp = 0.125;            // the MLP target, allowed (0, 1)
  double c3_paper = 1.0;             // Liu et al. (2015) fit
  double ad_min = 1.0;               // runs with ad > ad_min are the adhesive branch
  int min_points_fit = 3;            // fewer adhesive runs: the fit is not attempted
  int min_points_extrapolation = 4;  // fewer: φ(2) is not extrapolated (two parameters are fitted)
  double max_band_width = 0.05;      // a wider band of φ(2) establishes nothing
  bool extrapolate = true;           // false: skip the extrapolation (its profile costs ~80 c3 fits)
  double theory_tolerance = 1e-4;    // |φ_theory(2) − phi_mlp| that counts as "theory gives MLP"
  double reach_distance = 0.05;      // normalised (Z, φ) distance that counts as "data reach MLP"
  double z_sigma = 1.96;             // two-sided 95 % threshold for the statistical verdicts
  double c3_max_rel_stderr = 0.25;   // a c3 less precise than this establishes nothing
  void validate() const;
};

struct NearestPoint {
  int index = 0;         // into the input vector
  double z = 0;
  double phi = 0;
  double ad = 0;
  double distance = 0;   // sqrt(((z−2)/4)² + ((φ−φ_MLP)/(φ_RCP−φ_MLP))²): branch spans 0..√2
};

// The data's own φ at Z = 2: least squares in (b(2), c3) together, and the 95 % band of φ(2) from
// the profile of the misfit over b(2) (c3 refitted at each): the b(2) whose best misfit stays below
// SSR_min (1 + F(1, n−2; 0.95) / (n−2)). φ(2) falls monotonically with b(2), so the band is
// [φ(2; b_hi), φ(2; b_lo)]. A band that reaches an end of b(2) ∈ [0, 3] is unbounded on that side:
// the data do not constrain φ(2) there.
struct MlpExtrapolation {
  double b_mlp = 0;        // best b(2)
  double c3 = 0;           // c3 at the best b(2)
  double phi_at_z2 = 0;    // φ(2; best b(2))
  double phi_low = 0;      // band
  double phi_high = 0;
  bool bounded = false;    // both ends inside b(2) ∈ (0, 3)
  bool contains_mlp = false;  // φ_MLP within the band, widened by theory_tolerance
  int n_points = 0;
};

struct MlpCheck {
  double phi_mlp = 0;
  double b_mlp = 0;                  // the theory's b(2)
  double theory_phi_at_z2 = 0;
  double theory_minus_target = 0;
  double b_mlp_exact = 0;            // the b(2) that gives phi_mlp exactly
  int n_points = 0;
  int n_adhesive = 0;                // points with ad > ad_min (used for fit and trend)
  std::optional<C3Fit> fit;
  double c3_paper = 0;
  std::optional<double> c3_deviation_sigma;  // (c3 − c3_paper) / c3_stderr
  std::optional<NearestPoint> nearest;
  std::optional<MlpExtrapolation> extrapolation;  // φ(2) from the data with b(2) free
  bool established_theory_mlp = false;
  bool established_c3_consistent = false;
  bool established_c3_differs = false;
  bool established_extrapolation_contains_mlp = false;  // a bounded band holds φ_MLP
  bool established_extrapolation_excludes_mlp = false;  // the band misses φ_MLP
  bool established_reaches_mlp = false;
  std::vector<std::string> verdicts;         // plain-language, one finding per sentence
};

MlpCheck check_mlp(const std::vector<DataPoint>& data, const MlpCheckOptions& options = {},
                   const QuadratureOptions& quad = {});

}  // namespace adh::eos
