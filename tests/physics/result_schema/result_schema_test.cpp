// The result contract, schemas/v1/result.schema.json: what each scene writes, run for real through
// the entry point of the daemon and `adhpackd run` (scene::run_job), validates against it with the
// project's own validator (api::CompiledSchema), each failure named by its JSON pointer; and the
// schema refuses a result with a member it does not document or a member of the wrong type, so a
// new member of a result cannot reach the API without its entry in the schema.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../validation/physics_helpers.hpp"
#include "api/schema.hpp"
#include "json/strict_json.hpp"

namespace adh::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const api::CompiledSchema& result_schema() {
  static const api::CompiledSchema schema = [] {
    const std::string path = std::string(ADH_SOURCE_DIR) + "/schemas/v1/result.schema.json";
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return api::CompiledSchema(json_io::read_json(text.str(), path));
  }();
  return schema;
}

// As the ledger stores and serves it: dumped and read back (a NaN or an infinity is null there).
json as_stored(const json& result) { return json::parse(result.dump()); }

std::string listed(const std::vector<api::FieldError>& errors) {
  std::string out;
  for (const auto& e : errors) out += "  " + (e.pointer.empty() ? std::string("(document)") : e.pointer) + ": " + e.message + "\n";
  return out;
}

std::vector<api::FieldError> violations(const json& result) { return result_schema().validate(as_stored(result)); }

void expect_valid(const json& result, const std::string& what) {
  const auto errors = violations(result);
  EXPECT_TRUE(errors.empty()) << what << " does not match schemas/v1/result.schema.json:\n" << listed(errors);
}

bool names(const std::vector<api::FieldError>& errors, const std::string& pointer) {
  for (const auto& e : errors)
    if (e.pointer == pointer) return true;
  return false;
}

json with_fidelity(json spec, json fidelity) {
  spec["fidelity"] = std::move(fidelity);
  return spec;
}

// 1 µm spheres in a narrow box (5 r_p) at draft, so that a bed of 50-60 spheres has a slab.
json bed(int seed, int count, json deposition, json model = json::object(), json fidelity = {{"preset", "draft"}}) {
  deposition.emplace("box_side_radii", 5);
  return {{"scene", "deposition"},
          {"seed", seed},
          {"particles", {{"count", count}, {"radius_um", 1}}},
          {"deposition", std::move(deposition)},
          {"model", std::move(model)},
          {"fidelity", std::move(fidelity)}};
}

struct Case {
  Case(std::string n, json s, bool snap = false, bool resume = false)
      : name(std::move(n)), spec(std::move(s)), snapshot(snap), resumed(resume) {}
  std::string name;
  json spec;
  bool snapshot;
  bool resumed;  // run first to a cap of 2e-4 s with a checkpoint, then resumed from it (the restart's members)
  json result;
};

// Every branch of what the scenes write: a rebound and a stuck contact, a sphere and the floor, the
// fixed and the adaptive step, JKR and Hertz; a deposition through an inlet (with its snapshot) and
// from a column, settled by energy and by structure, with and without gravity and adhesion, with a
// measured bed and with one too thin to measure, with sleeping islands on, resumed from a checkpoint.
std::vector<Case>& cases() {
  static std::vector<Case> all = [] {
    std::vector<Case> c;
    c.push_back({"collision, JKR rebound", collision_spec(0.5, json::object())});
    c.push_back({"collision, stuck on the floor",
                 {{"scene", "collision"}, {"collision", {{"velocity_m_s", 0.01}, {"target", "floor"}}}}});
    c.push_back({"collision, elastic Hertz", collision_spec(0.5, kElastic)});
    c.push_back({"collision, adaptive step", with_fidelity(collision_spec(0.5, json::object()), {{"preset", "standard"}})});
    c.push_back({"pull-off", {{"scene", "pull_off"}}});
    c.push_back({"deposition, inlet, snapshot", bed(3, 60, {{"adhesion_number", 10}}), true});
    c.push_back({"deposition, column without gravity",
                 bed(4, 50, {{"adhesion_number", 20}, {"insertion", "column"}, {"initial_volume_fraction", 0.05}},
                     {{"gravity", false}})});
    c.push_back({"deposition, Hertz bed under gravity",
                 [] {
                   json s = bed(5, 50, {{"velocity_m_s", 0.5}}, {{"adhesion", false}});
                   s["particles"]["radius_um"] = 5;
                   return s;
                 }()});
    c.push_back({"deposition, too thin to measure",
                 {{"scene", "deposition"},
                  {"seed", 2},
                  {"particles", {{"count", 10}, {"radius_um", 1}}},
                  {"deposition", {{"adhesion_number", 10}}},
                  {"fidelity", {{"preset", "draft"}}}}});
    c.push_back({"deposition, sleeping islands", bed(6, 60, {{"adhesion_number", 10}}, json::object(),
                                                     {{"preset", "draft"}, {"sleep_bound", 0.05}})});
    c.push_back({"deposition, resumed from a checkpoint", bed(7, 60, {{"adhesion_number", 10}}), false, true});
    const fs::path dir = fs::temp_directory_path() / ("adh-result-schema-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir);
    std::vector<std::thread> team;
    for (std::size_t i = 0; i < c.size(); ++i) {
      team.emplace_back([&c, &dir, i] {
        scene::RunControl control;
        if (c[i].snapshot) control.snapshot_path = (dir / ("run" + std::to_string(i) + ".h5")).string();
        if (c[i].resumed) {
          const std::string checkpoint = (dir / ("run" + std::to_string(i) + ".ckpt")).string();
          json capped = c[i].spec;
          capped["deposition"]["max_sim_time_s"] = 2e-4;
          scene::RunControl first;
          first.checkpoint.path = checkpoint;
          (void)scene::run_job(api::normalize_job_spec(capped), first);
          control.resume_path = control.checkpoint.path = checkpoint;
        }
        const scene::RunOutcome out = scene::run_job(api::normalize_job_spec(c[i].spec), control);
        c[i].result = out.result;
        if (out.status != scene::RunStatus::succeeded) c[i].result["test_error"] = "run did not succeed: " + out.error;
      });
    }
    for (auto& t : team) t.join();
    std::error_code ec;
    fs::remove_all(dir, ec);
    return c;
  }();
  return all;
}

const json& result_of(const std::string& name) {
  for (const auto& c : cases())
    if (c.name == name) return c.result;
  throw std::logic_error("no case " + name);
}

TEST(ResultSchema, EveryScenesRealOutputValidates) {
  for (const auto& c : cases()) {
    SCOPED_TRACE(c.name);
    ASSERT_FALSE(c.result.contains("test_error")) << c.result["test_error"];
    expect_valid(c.result, c.name);
  }
  // The branches are really taken (else the schema's conditional parts would go unchecked).
  EXPECT_TRUE(result_of("collision, stuck on the floor")["stuck"].get<bool>());
  EXPECT_FALSE(result_of("collision, JKR rebound")["stuck"].get<bool>());
  EXPECT_TRUE(result_of("collision, adaptive step")["time_step"]["adaptive"].get<bool>());
  EXPECT_TRUE(result_of("deposition, inlet, snapshot")["snapshot"].is_string());
  EXPECT_TRUE(result_of("deposition, inlet, snapshot").contains("adaptive_time_step"));
  EXPECT_TRUE(result_of("deposition, column without gravity").contains("column_height_m"));
  EXPECT_TRUE(result_of("deposition, column without gravity")["froude"].is_null());
  EXPECT_EQ(result_of("deposition, Hertz bed under gravity")["rest_energy_basis"], "weight_overlap");
  EXPECT_FALSE(result_of("deposition, too thin to measure")["analysis_valid"].get<bool>());
  const json& sleeping = result_of("deposition, sleeping islands");
  ASSERT_TRUE(sleeping.contains("sleeping")) << "fidelity.sleep_bound > 0 writes the sleeping member";
  std::printf("sleeping islands: %s\n", sleeping["sleeping"].dump().c_str());
  const json& resumed = result_of("deposition, resumed from a checkpoint");
  ASSERT_TRUE(resumed.contains("resumed")) << "a resumed run writes the resumed member";
  EXPECT_TRUE(resumed["resumed"]["cap_changed"].get<bool>());
  EXPECT_TRUE(resumed.contains("checkpoints_written"));
}

// On real results of the cheap scenes (a collision, a pull-off, a deposition of ten spheres), each
// changed in one member.
TEST(ResultSchema, RefusesAnUnknownMemberOrAWrongTypeNamingIt) {
  const json collision = run_spec(collision_spec(0.5, json::object()));
  const json pull_off = run_spec({{"scene", "pull_off"}});
  const json deposition = run_spec({{"scene", "deposition"},
                                    {"seed", 2},
                                    {"particles", {{"count", 10}, {"radius_um", 1}}},
                                    {"deposition", {{"adhesion_number", 10}}},
                                    {"fidelity", {{"preset", "draft"}}}});
  ASSERT_TRUE(violations(collision).empty());
  ASSERT_TRUE(violations(deposition).empty());

  json unknown = collision;
  unknown["restitution_corrected"] = 0.5;
  auto errors = violations(unknown);
  EXPECT_TRUE(names(errors, "/restitution_corrected")) << listed(errors);
  // The scene's shape is chosen by a subschema: the message names no list of allowed members
  // (the top level's own list is `scene` alone, which would mislead).
  for (const auto& e : errors) {
    if (e.pointer == "/restitution_corrected") {
      EXPECT_EQ(e.message, "unknown field") << listed(errors);
    }
  }

  json nested = deposition;
  nested["model"]["fidelity"]["sleep_window_s"] = 1e-6;
  errors = violations(nested);
  EXPECT_TRUE(names(errors, "/model/fidelity/sleep_window_s")) << listed(errors);

  json wrong = collision;
  wrong["restitution"] = "0.42";
  errors = violations(wrong);
  EXPECT_TRUE(names(errors, "/restitution")) << listed(errors);

  json counts = deposition;
  counts["z_distribution"] = {0, 1.5, 2};
  errors = violations(counts);
  EXPECT_FALSE(errors.empty()) << "a fractional count of spheres";

  json missing = deposition;
  missing.erase("phi");
  errors = violations(missing);
  EXPECT_TRUE(names(errors, "/phi")) << listed(errors);

  json scene = collision;
  scene["scene"] = "teleport";
  EXPECT_TRUE(names(violations(scene), "/scene"));

  // A pull-off's members are not a collision's.
  json relabelled = pull_off;
  relabelled["scene"] = "collision";
  EXPECT_FALSE(violations(relabelled).empty());

  // An inlet's run has no column, and an unsettled run must say why.
  json both = deposition;
  both["column_height_m"] = 1e-5;
  EXPECT_FALSE(violations(both).empty());
  json unsettled = deposition;
  unsettled["settled"] = false;
  unsettled["settled_by"] = nullptr;
  EXPECT_FALSE(violations(unsettled).empty());
  unsettled["settled_reason"] = "simulated-time cap reached";
  EXPECT_TRUE(violations(unsettled).empty()) << listed(violations(unsettled));
}

// What a physicist reads the schema for: every member has a type (or a fixed value, or a
// definition of its own) and a description, through every nested object.
void expect_documented(const json& node, const std::string& where, const json& root) {
  if (!node.contains("properties")) return;
  for (const auto& [key, member] : node["properties"].items()) {
    const std::string at = where + "/" + key;
    const json* m = &member;
    if (member.contains("$ref")) {
      const std::string ref = member["$ref"].get<std::string>();
      ASSERT_EQ(ref.rfind("#/definitions/", 0), 0u) << at;
      m = &root["definitions"][ref.substr(14)];
      ASSERT_FALSE(m->is_null()) << at << ": " << ref << " is not defined";
    }
    EXPECT_TRUE(m->contains("type") || m->contains("const") || m->contains("enum")) << at << " has no type";
    EXPECT_TRUE(m->contains("description") && !(*m)["description"].get<std::string>().empty()) << at << " has no description";
    if (m->value("type", json()) == "object") {
      EXPECT_EQ(m->value("additionalProperties", json(true)), false) << at << " is open to undocumented members";
    }
    expect_documented(*m, at, root);
  }
}

TEST(ResultSchema, EveryMemberHasATypeAndADescription) {
  const json& doc = result_schema().document();
  for (const char* scene : {"collision", "pull_off", "deposition"}) {
    SCOPED_TRACE(scene);
    const json& shape = doc["definitions"][scene];
    ASSERT_TRUE(shape.is_object());
    EXPECT_EQ(shape["additionalProperties"], false);
    expect_documented(shape, std::string("/") + scene, doc);
  }
}

}  // namespace
}  // namespace adh::test
