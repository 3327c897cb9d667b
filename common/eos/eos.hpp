#pragma once
// Umbrella header of adh_eos: the equation of state of docs/physics.md (6), the phase diagram, the
// c3 fit and the MLP check. Pure numerics; see docs/eos.md.
#include "eos/branch.hpp"
#include "eos/fit.hpp"
#include "eos/phase_diagram.hpp"
