// The material map (common/predict/material_map.hpp) on the lab's own campaign runs: which runs it
// takes, where a spec sits on it, and whether its intervals mean what they say.
#include "predict/material_map.hpp"
#include "api/job_spec.hpp"
#include "tests/support/reproduction_runs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

using namespace adh;
using nlohmann::json;

namespace {

json deposition_spec(double radius_um, double youngs_Pa, double ad) {
  return api::normalize_job_spec({{"scene", "deposition"},
                                  {"particles", {{"count", 1000}, {"radius_um", radius_um}}},
                                  {"material", {{"youngs_modulus_Pa", youngs_Pa}, {"work_of_adhesion_mJ_m2", 30.0}}},
                                  {"deposition", {{"adhesion_number", ad}}}});
}

std::vector<predict::MapRun> largest_group(const std::vector<predict::MapRun>& runs) {
  std::map<std::string, std::vector<predict::MapRun>> g;
  for (const auto& r : runs) g[r.group].push_back(r);
  std::vector<predict::MapRun> best;
  for (auto& [_, v] : g)
    if (v.size() > best.size()) best = v;
  return best;
}

}  // namespace

// The fixed subset: the soft campaign (132 runs, 5 radii, w 5-30, E 1e8 and 5e8 Pa, Ad 1-96, two
// seeds each), all in the JKR regime and the gravity envelope. Held out one at a time, each run
// must fall inside its 95 % interval at least 90 % of the time; a 68 % interval that covered
// nearly everything would be too wide to mean anything, so it must cover 55-85 %; and the map must
// predict a held-out run to within twice the seed scatter (RMS), the best any map could do being
// the scatter itself.
TEST(MaterialMap, LeaveOneOutIntervalsCoverTheSoftCampaign) {
  const auto data = test::read_reproduction_runs(ADH_REPRODUCTION_DIR, {"soft"});
  const auto runs = largest_group(data.runs);
  ASSERT_GE(runs.size(), 100u) << "the soft campaign's runs did not reach the map";
  const auto scatter = predict::seed_scatter(runs);
  ASSERT_GE(scatter.degrees_of_freedom, 50);
  const auto m = predict::fit_group(runs.front().group, runs, scatter, "this group");
  int phi95 = 0, z95 = 0, phi68 = 0, z68 = 0;
  double ss_phi = 0, ss_z = 0;
  for (const auto& l : predict::leave_one_out(m)) {
    const double dp = std::abs(l.run->phi - l.phi.mean), dz = std::abs(l.run->z - l.z.mean);
    phi95 += dp <= 1.96 * l.phi.sd, z95 += dz <= 1.96 * l.z.sd;
    phi68 += dp <= l.phi.sd, z68 += dz <= l.z.sd;
    ss_phi += dp * dp, ss_z += dz * dz;
  }
  const double n = static_cast<double>(runs.size());
  EXPECT_GE(phi95 / n, 0.90);
  EXPECT_GE(z95 / n, 0.90);
  EXPECT_GE(phi68 / n, 0.55);
  EXPECT_LE(phi68 / n, 0.85);
  EXPECT_GE(z68 / n, 0.55);
  EXPECT_LE(z68 / n, 0.85);
  EXPECT_LE(std::sqrt(ss_phi / n), 2.0 * std::sqrt(scatter.phi_var));
  EXPECT_LE(std::sqrt(ss_z / n), 2.0 * std::sqrt(scatter.z_var));
  std::printf("soft campaign: %zu runs, phi LOO RMS %.4f (scatter %.4f), 95 %% cover %.0f %%; Z %.3f (%.3f), %.0f %%\n",
              runs.size(), std::sqrt(ss_phi / n), std::sqrt(scatter.phi_var), 100 * phi95 / n, std::sqrt(ss_z / n),
              std::sqrt(scatter.z_var), 100 * z95 / n);
}

// A stored run is on the map only when its phi and Z mean what a lab member would read into them.
TEST(MaterialMap, RunsThatAreNotValidPhysicsAreLeftOffTheMapWithTheirReason) {
  const json spec = deposition_spec(5.0, 1e8, 10);
  const json good = {{"phi", 0.2}, {"z_mean", 2.5}, {"settled", true}, {"analysis_valid", true}, {"gravity_effect", 0.01},
                     {"phi_fidelity_bound", 0.02}, {"ad", 10.0}, {"ad_effective", 9.8}, {"work_of_adhesion_mJ_m2", 30.0}};
  std::string why;
  const auto run = predict::map_run(1, spec, good, &why);
  ASSERT_TRUE(run) << why;
  EXPECT_NEAR(run->at.log10_ad, std::log10(9.8), 1e-12) << "the effective Ad, not the nominal one";
  auto with = [&](const char* key, json value) {
    json r = good;
    r[key] = value;
    return predict::map_exclusion(spec, r).value_or("");
  };
  EXPECT_NE(with("settled", false).find("not settled"), std::string::npos);
  EXPECT_NE(with("analysis_valid", false).find("thin"), std::string::npos);
  EXPECT_NE(with("gravity_effect", 0.05).find("gravity"), std::string::npos);
  EXPECT_NE(with("phi_fidelity_bound", nullptr).find("by hand"), std::string::npos);
  EXPECT_NE(with("phi", nullptr).find("no phi"), std::string::npos);
  // 1 um at E 2e11 Pa: Tabor parameter 0.08, outside the JKR regime.
  EXPECT_FALSE(predict::map_run(2, deposition_spec(1.0, 2e11, 10), good, &why));
  EXPECT_NE(why.find("Tabor"), std::string::npos) << why;
}

TEST(MaterialMap, ASpecsCoordinatesAreItsEffectiveAdAndA0OverR) {
  const auto c = predict::spec_coordinates(deposition_spec(5.0, 1e8, 10));
  EXPECT_TRUE(c.outside.empty()) << c.outside.front();
  EXPECT_NEAR(c.ad_nominal, 10.0, 1e-9);
  EXPECT_NEAR(c.ad, c.ad_nominal / std::pow(1 + c.gravity_effect, 2), 1e-12);
  EXPECT_GT(c.gravity_effect, 0.0);
  // JKR: a0 = (9 pi w R^2 / (2 E*))^(1/3) with R = r_p / 2 and E* = E / (2 (1 - nu^2)).
  const double R = 2.5e-6, e_star = 1e8 / (2 * (1 - 0.33 * 0.33));
  EXPECT_NEAR(c.a0_over_r, std::cbrt(9 * M_PI * 0.030 * R * R / (2 * e_star)) / R, 1e-6 * c.a0_over_r);
  const auto stiff = predict::spec_coordinates(deposition_spec(1.0, 2e11, 10));
  ASSERT_FALSE(stiff.outside.empty());
  EXPECT_NE(stiff.outside.front().find("Tabor"), std::string::npos);
  EXPECT_NE(predict::spec_coordinates(deposition_spec(5.0, 1e8, 10)).group, predict::spec_coordinates([&] {
              json s = deposition_spec(5.0, 1e8, 10);
              s["material"]["friction_coefficient"] = 0.1;
              return s;
            }()).group)
      << "another friction is another map";
}

// Where the stored runs are dense the map is sure; the next runs it suggests lie where it is not.
TEST(MaterialMap, SuggestionsGoWhereTheMapIsLeastSure) {
  const auto runs = largest_group(test::read_reproduction_runs(ADH_REPRODUCTION_DIR, {"soft"}).runs);
  const auto m = predict::fit_group("soft", runs, predict::seed_scatter(runs), "this group");
  // A box reaching a decade beyond the stored Ad range on the high side: the first suggestions belong there.
  predict::MapPoint lo = m.lo, hi = m.hi;
  hi.log10_ad += 1.0;
  const auto s = predict::suggest(m, predict::lattice_over(lo, hi), 3);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_GT(s[0].at.log10_ad, m.hi.log10_ad) << "the first suggestion extends the map";
  EXPECT_GT(s[0].variance_reduction, s[2].variance_reduction) << "each next run teaches less";
  const double before = predict::predict_at(m, s[0].at).phi.latent_sd, inside = predict::predict_at(m, {1.0, m.lo.log10_a0_over_r}).phi.latent_sd;
  EXPECT_GT(before, inside);
}
