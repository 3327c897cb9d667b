// The DMT normal force through the full engine, docs/physics.md (2.11): its pull-off against 2π w R,
// a head-on collision against LAMMPS's `pair granular ... dmt` (figures stored by
// tests/bench/lammps/dmt_collision.py), the spec's rules for naming the law, and the regime warning.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "physics_helpers.hpp"
#include "scene/scenes.hpp"

namespace adh::test {
namespace {

using nlohmann::json;

// Quasi-static pull from the rest overlap δ0 = a0²/R: the tension peaks just before touching, at
// F_C = 2π w R (less the stiffness's last step and plus the dashpot at the pull speed: within 0.5 %),
// and the contact lets go at touching (δ ≤ 0, within one step's travel).
TEST(Dmt, PullOffForceIsTwoPiWR) {
  for (double radius_um : {1.0, 5.0}) {
    for (double w_mJ : {5.0, 30.0}) {
      SCOPED_TRACE(testing::Message() << "r = " << radius_um << " um, w = " << w_mJ << " mJ/m2");
      const json res = run_spec({{"scene", "pull_off"},
                                 {"particles", {{"radius_um", radius_um}}},
                                 {"material", {{"work_of_adhesion_mJ_m2", w_mJ}}},
                                 {"model", {{"gravity", false}, {"normal", "dmt"}}}});
      const double R = radius_um * 1e-6 / 2;
      EXPECT_NEAR(res["pull_off_force_N"].get<double>() / (2.0 * M_PI * w_mJ * 1e-3 * R), 1.0, 0.005);
      EXPECT_EQ(res["critical_overlap_m"].get<double>(), 0.0) << "no neck";
      EXPECT_LE(res["separation_overlap_m"].get<double>(), 0.0);
      EXPECT_EQ(res["model"]["roles"]["normal"], "dmt");
    }
  }
}

// The same head-on collision in LAMMPS (its figures stored beside the script that made them): the
// restitution and the contact time within 1 % at every speed stored, the tolerance (both
// codes integrate by velocity Verlet at the same step, so they agree far closer, ~1e-12).
TEST(Dmt, HeadOnCollisionMatchesLammps) {
  std::ifstream in(std::string(ADH_SOURCE_DIR) + "/tests/bench/lammps/dmt_collision_reference.json");
  ASSERT_TRUE(in) << "tests/bench/lammps/dmt_collision_reference.json is missing";
  const json ref = json::parse(in);
  ASSERT_GE(ref["runs"].size(), 3u);
  json material = ref["material"];
  const double radius_um = material["radius_um"];
  material.erase("radius_um");
  for (const json& run : ref["runs"]) {
    const double v = run["speed_m_s"];
    SCOPED_TRACE(v);
    json spec = collision_spec(v, {{"normal", "dmt"}, {"sliding", false}, {"twisting", false}, {"rolling", false},
                                   {"gravity", false}}, material);
    spec["particles"] = {{"radius_um", radius_um}};
    const json res = run_spec(spec);
    ASSERT_FALSE(res["stuck"].get<bool>());
    EXPECT_NEAR(res["time_step_s"].get<double>() / run["time_step_s"].get<double>(), 1.0, 1e-12)
        << "the stored run used the same step";
    EXPECT_NEAR(res["restitution"].get<double>() / run["restitution"].get<double>(), 1.0, 0.01);
    EXPECT_NEAR(res["contact_time_s"].get<double>() / run["contact_time_s"].get<double>(), 1.0, 0.01);
  }
}

// A DMT contact makes and breaks at touching: without damping an impact loses nothing (e = 1 within
// Verlet's energy error at the default step), where JKR's neck keeps a share.
TEST(Dmt, UndampedImpactIsElastic) {
  const json model = {{"normal", "dmt"}, {"damping", false}, {"sliding", false}, {"twisting", false},
                      {"rolling", false}, {"gravity", false}};
  const json res = run_spec(collision_spec(1.0, model));
  EXPECT_NEAR(res["restitution"].get<double>(), 1.0, 1e-3);
}

// model.normal names the law; with model.adhesion beside it the two must agree, and the error names
// the field; an unknown law is refused by the schema with its choices.
TEST(Dmt, TheSpecNamesTheLawAndItsContradictionsAreRefused) {
  const json base = {{"scene", "collision"}, {"collision", {{"velocity_m_s", 1.0}}}};
  json contradiction = base;
  contradiction["model"] = {{"normal", "dmt"}, {"adhesion", false}};
  try {
    api::normalize_job_spec(contradiction);
    FAIL() << "a DMT law without adhesion was accepted";
  } catch (const api::SpecError& e) {
    EXPECT_NE(std::string(e.what()).find("/model/normal"), std::string::npos) << e.what();
  }
  json unknown = base;
  unknown["model"] = {{"normal", "maugis"}};
  try {
    api::normalize_job_spec(unknown);
    FAIL() << "an unknown law was accepted";
  } catch (const api::SpecError& e) {
    EXPECT_NE(std::string(e.what()).find("/model/normal"), std::string::npos) << e.what();
  }
  json hertz = base;
  hertz["model"] = {{"normal", "hertz"}};
  EXPECT_FALSE(run_spec(hertz)["model"]["roles"]["adhesion"].get<bool>()) << "hertz is the law without adhesion";
  json pull_hertz = {{"scene", "pull_off"}, {"model", {{"normal", "hertz"}}}};
  EXPECT_THROW(api::normalize_job_spec(pull_hertz), api::SpecError) << "a pull-off needs an adhesive law";
  for (const json& fidelity : {json{{"preset", "standard"}, {"stiffness_reduction", 0.1}}, json{{"preset", "draft"}}}) {
    SCOPED_TRACE(fidelity.dump());
    const json reduced = api::normalize_job_spec({{"scene", "deposition"},
                                                  {"particles", {{"count", 100}}},
                                                  {"deposition", {{"adhesion_number", 10.0}}},
                                                  {"fidelity", fidelity},
                                                  {"model", {{"normal", "dmt"}}}});
    try {
      scene::preflight(reduced);
      FAIL() << "DMT with a reduced stiffness was accepted";
    } catch (const api::SpecError& e) {
      EXPECT_NE(std::string(e.what()).find(fidelity.contains("stiffness_reduction") ? "/fidelity/stiffness_reduction"
                                                                                    : "/fidelity/preset"),
                std::string::npos) << e.what();
    }
  }
}

// The regime says which way the law is off: a DMT run of soft, large spheres (Tabor parameter ≫ 1)
// carries the warning that names JKR; the stiff, small spheres of the DMT limit carry none.
TEST(Dmt, ARunOutsideTheDmtRegimeSaysSo) {
  auto dry_run_warnings = [](double radius_um, double youngs) {
    const json spec = api::normalize_job_spec({{"scene", "deposition"},
                                               {"particles", {{"radius_um", radius_um}, {"count", 100}}},
                                               {"material", {{"youngs_modulus_Pa", youngs}}},
                                               {"deposition", {{"adhesion_number", 10.0}}},
                                               {"model", {{"normal", "dmt"}}}});
    return scene::dry_run(spec, 1, false).dump();
  };
  EXPECT_NE(dry_run_warnings(10.0, 1e8).find("JKR regime"), std::string::npos) << "Tabor ~ 30";
  EXPECT_EQ(dry_run_warnings(0.5, 1e11).find("Tabor"), std::string::npos) << "Tabor ~ 0.1: DMT's own regime";
}

}  // namespace
}  // namespace adh::test
