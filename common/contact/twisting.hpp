#pragma once
// Twisting spring-dashpot-slider, MODEL.md (2.6): k_Q = k_T a²/2, η_Q = η_T a²/2,
// limit M_t,crit = 3π a F_s,crit / 16 (the paper's value, not LAMMPS's 2a/3).
#include <cmath>

namespace adh::contact {

struct TwistingRole {
  // Integrates θ_t by Ω_t dt and returns the twisting moment on i along n.
  double moment(double& theta, double twist_rate_rad_s, double k_T, double eta_T, double a_m,
                double sliding_limit_N, double dt) const {
    const double kq = 0.5 * k_T * a_m * a_m;
    const double eq = 0.5 * eta_T * a_m * a_m;
    const double limit = 3.0 * 3.14159265358979323846 * a_m * sliding_limit_N / 16.0;
    theta += twist_rate_rad_s * dt;
    double m = -kq * theta - eq * twist_rate_rad_s;
    if (std::abs(m) > limit) {
      m = std::copysign(limit, m);
      theta = kq > 0.0 ? -(m + eq * twist_rate_rad_s) / kq : 0.0;
    }
    return m;
  }
};

}  // namespace adh::contact
