// The equation-of-state side of the reproduction's report (report.py): reads the settled runs as
// JSON on stdin and prints, from the project's EOS library, the MLP check over them (c3 fit with
// its error, the extrapolation of φ to Z = 2 with b(2) free), the adhesive branch at the fitted c3,
// at c3 ± 1.96 σ and at the paper's c3 = 1, and the theory P(c) at each requested Z.
//   {"points": [{"z":..,"phi":..,"ad":..}, ...], "cdf": [{"z":.., "c": [..]}, ...]} | adh_eos_report
#include <cstdio>
#include <exception>
#include <iostream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "eos/eos.hpp"

namespace {

using nlohmann::json;

json curve(double c3, double b_mlp) {
  json pts = json::array();
  for (const auto& p : adh::eos::adhesive_curve({b_mlp, c3}, 81).points) pts.push_back({p.z, p.phi});
  return pts;
}

json mlp_json(const adh::eos::MlpCheck& m) {
  json out = {{"n_points", m.n_adhesive}, {"verdicts", m.verdicts}};
  if (m.fit) {
    out["c3"] = m.fit->c3;
    out["c3_stderr"] = m.fit->c3_stderr ? json(*m.fit->c3_stderr) : json(nullptr);
    out["residual_rms"] = m.fit->residual_rms;
  }
  if (m.extrapolation) {
    const auto& e = *m.extrapolation;
    out["extrapolation"] = {{"b_mlp", e.b_mlp}, {"c3", e.c3}, {"phi_at_z2", e.phi_at_z2},
                            {"phi_band", {e.phi_low, e.phi_high}}, {"bounded", e.bounded},
                            {"contains_mlp", e.contains_mlp}};
  }
  out["established"] = {{"c3_consistent", m.established_c3_consistent},
                        {"c3_differs", m.established_c3_differs},
                        {"extrapolation_contains_mlp", m.established_extrapolation_contains_mlp},
                        {"extrapolation_excludes_mlp", m.established_extrapolation_excludes_mlp}};
  return out;
}

}  // namespace

int main() {
  try {
    const json in = json::parse(std::string(std::istreambuf_iterator<char>(std::cin), {}));
    std::vector<adh::eos::DataPoint> pts;
    for (const auto& p : in.at("points")) pts.push_back({p.at("z"), p.at("phi"), p.at("ad")});
    const adh::eos::MlpCheck m = adh::eos::check_mlp(pts);
    json out = {{"mlp", mlp_json(m)}, {"curves", {{"paper_c3_1", curve(1.0, 1.47)}}}};
    if (m.fit) {
      out["curves"]["fit"] = curve(m.fit->c3, 1.47);
      if (m.fit->c3_stderr) {
        const double lo = std::max(0.01, m.fit->c3 - 1.96 * *m.fit->c3_stderr), hi = std::min(10.0, m.fit->c3 + 1.96 * *m.fit->c3_stderr);
        out["curves"]["fit_low"] = curve(lo, 1.47);
        out["curves"]["fit_high"] = curve(hi, 1.47);
      }
    }
    json cdfs = json::array();
    for (const auto& q : in.value("cdf", json::array())) {
      const auto th = adh::eos::theory_cdf(q.at("z"), q.at("c").get<std::vector<double>>());
      json c = json::array(), p = json::array();
      for (const auto& pt : th.points) c.push_back(pt.c), p.push_back(pt.p);
      cdfs.push_back({{"z", th.z}, {"phi", th.phi}, {"c", c}, {"p", p}});
    }
    out["cdf"] = cdfs;
    std::cout << out.dump() << "\n";
  } catch (const std::exception& e) {
    std::fprintf(stderr, "adh_eos_report: %s\n", e.what());
    return 1;
  }
  return 0;
}
