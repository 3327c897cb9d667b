#pragma once
// The (Z, φ) phase diagram of docs/physics.md (6) as data: adhesive branch, frictional branch,
// RCP line and the RLP and MLP points.
#include <vector>

#include "eos/branch.hpp"

namespace adh::eos {

// Song, Wang & Makse (2008): φ = Z / (Z + 2√3); defined on the frictional range 4 <= Z <= 6.
double frictional_phi(double z);

// φ at the frictionless isostatic point Z = 6, √3/(1 + √3) = 0.63397 (docs/physics.md quotes 0.634).
double rcp_phi();

struct PhasePoint {
  double z = 0;
  double phi = 0;
};

struct PhaseDiagram {
  double b_mlp = 0;
  double c3 = 0;
  std::vector<EosPoint> adhesive;     // 2 <= Z <= 6, docs/physics.md (6) with b(Z)
  std::vector<PhasePoint> frictional; // 4 <= Z <= 6
  std::vector<PhasePoint> rcp_line;   // φ = φ_RCP for 4 <= Z <= 6 (its two ends)
  PhasePoint rlp;                     // (4, frictional_phi(4)) = (4, 0.536)
  PhasePoint rcp;                     // (6, rcp_phi())
  PhasePoint mlp;                     // (2, phi_mlp)
};

// n_adhesive in [2, 100000], n_frictional in [2, 100000], phi_mlp in (0, 1).
PhaseDiagram phase_diagram(const AdhesiveBranchParams& params = {}, int n_adhesive = 200,
                           int n_frictional = 51, double phi_mlp = 0.125,
                           const QuadratureOptions& quad = {});

}  // namespace adh::eos
