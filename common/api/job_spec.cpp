#include "api/job_spec.hpp"

#include "api/schema.hpp"
#include "api/sha256.hpp"

#include <nlohmann/json.hpp>

#include <cmath>

namespace adh::api {

using nlohmann::json;

namespace {

std::string join_messages(const std::vector<FieldError>& errors) {
  std::string text;
  for (const auto& e : errors) {
    if (!text.empty()) text += "; ";
    text += (e.pointer.empty() ? std::string("/") : e.pointer) + ": " + e.message;
  }
  return text;
}

const CompiledSchema& compiled_schema() {
  static const CompiledSchema schema(json::parse(job_spec_schema_text()));
  return schema;
}

// Numbers declared "number" are stored as doubles so 5 and 5.0 give one canonical form.
void fill_defaults(json& value, const json& schema) {
  if (!schema.contains("properties") || !value.is_object()) return;
  for (const auto& [key, sub] : schema["properties"].items()) {
    if (!value.contains(key) && sub.contains("default")) value[key] = sub["default"];
    if (!value.contains(key)) continue;
    if (sub.value("type", "") == "number" && value[key].is_number()) value[key] = value[key].get<double>();
    fill_defaults(value[key], sub);
  }
}

const char* const kSceneSections[] = {"collision", "pull_off", "deposition"};

// The fields of one insertion protocol are refused under the other; an inlet's flux is given once,
// as a rate or as the stream's solid fraction (kDefaultInletVolumeFraction when neither is given).
void insertion_rules(json& d, const json& raw, std::vector<FieldError>& errors) {
  const bool inlet = d["insertion"] == "inlet";
  const char* const inlet_fields[] = {"inlet_height_radii", "inlet_volume_fraction", "arrival_rate_per_s"};
  if (inlet) {
    if (raw.contains("initial_volume_fraction")) {
      errors.push_back({"/deposition/initial_volume_fraction", "applies to insertion \"column\" only; an inlet's flux is "
                                                               "inlet_volume_fraction [1e-05, 0.1] or arrival_rate_per_s"});
    }
    d.erase("initial_volume_fraction");
    if (d.contains("inlet_volume_fraction") && d.contains("arrival_rate_per_s")) {
      errors.push_back({"/deposition", "give inlet_volume_fraction [1e-05, 0.1] or arrival_rate_per_s (0, 1e15], not both"});
    }
    if (!d.contains("inlet_volume_fraction") && !d.contains("arrival_rate_per_s")) {
      d["inlet_volume_fraction"] = kDefaultInletVolumeFraction;
    }
    return;
  }
  for (const char* f : inlet_fields) {
    if (raw.contains(f)) errors.push_back({std::string("/deposition/") + f, "applies to insertion \"inlet\" only"});
    d.erase(f);
  }
}

// model.normal names the law; model.adhesion is the older switch. Both given, they must agree: "hertz" is
// the law without adhesion, "jkr" and "dmt" are laws of it.
void normal_law_rules(const json& model, const json& raw_model, std::vector<FieldError>& errors) {
  if (!raw_model.contains("normal") || !raw_model.contains("adhesion")) return;
  const bool adhesive_law = model["normal"] != "hertz";
  if (model["adhesion"].get<bool>() != adhesive_law) {
    errors.push_back({"/model/normal", "model.normal \"" + model["normal"].get<std::string>() + "\" contradicts model.adhesion " +
                                           (model["adhesion"].get<bool>() ? "true" : "false") +
                                           ": hertz is the law without adhesion, jkr and dmt need it; give one of the two"});
  }
}

void scene_rules(json& spec, const json& raw, std::vector<FieldError>& errors) {
  const std::string scene = spec["scene"];
  for (const char* section : kSceneSections) {
    if (scene != section && spec.contains(section)) {
      errors.push_back({std::string("/") + section, std::string("applies to scene \"") + section + "\" only, this spec runs \"" + scene + "\""});
    }
  }
  if (scene == "collision" && !spec.contains("collision")) {
    errors.push_back({"/collision", "required for scene \"collision\": give collision.velocity_m_s in (0, 100]"});
  }
  normal_law_rules(spec["model"], raw.value("model", json::object()), errors);
  if (scene == "pull_off") {
    if (!spec["model"]["adhesion"].get<bool>() || spec["model"].value("normal", "jkr") == "hertz" ||
        spec["material"]["work_of_adhesion_mJ_m2"].get<double>() <= 0.0) {
      errors.push_back({"/material/work_of_adhesion_mJ_m2", "pull_off needs adhesion: model.adhesion true, model.normal jkr or dmt, and work_of_adhesion_mJ_m2 in (0, 1000]"});
    }
  }
  if (scene == "deposition") {
    const json& d = spec["deposition"];
    if (d.contains("velocity_m_s") == d.contains("adhesion_number")) {
      errors.push_back({"/deposition", "give exactly one of velocity_m_s (0, 100] or adhesion_number (0, 1e6]"});
    }
    if (d.contains("adhesion_number") && spec["material"]["work_of_adhesion_mJ_m2"].get<double>() <= 0.0) {
      errors.push_back({"/deposition/adhesion_number", "Ad = w/(2 rho U0^2 r_p) needs work_of_adhesion_mJ_m2 > 0; give velocity_m_s instead"});
    }
    insertion_rules(spec["deposition"], raw.value("deposition", json::object()), errors);
  } else if (spec["particles"].contains("count") && spec["particles"]["count"] != 1000) {
    errors.push_back({"/particles/count", "applies to scene \"deposition\" only"});
  }
  if (spec["fidelity"].contains("time_step_s") && spec["fidelity"].contains("time_step_factor")) {
    errors.push_back({"/fidelity", "give time_step_s or time_step_factor, not both"});
  }
  if (!spec["fidelity"].contains("preset")) spec["fidelity"]["preset"] = scene == "deposition" ? "standard" : "reference";
  if (scene != "deposition") spec["particles"].erase("count");
}

}  // namespace

SpecError::SpecError(std::vector<FieldError> errors)
    : std::runtime_error("invalid job spec: " + join_messages(errors)), errors_(std::move(errors)) {}

json normalize_job_spec(const json& raw) {
  if (!raw.is_object()) throw SpecError("", "a job spec must be a JSON object");
  std::vector<FieldError> errors = compiled_schema().validate(raw);
  if (!errors.empty()) throw SpecError(std::move(errors));
  json spec = raw;
  const std::string scene = spec["scene"];
  for (const char* section : {"particles", "material", "model", "fidelity"}) {
    if (!spec.contains(section)) spec[section] = json::object();
  }
  if ((scene == "pull_off" || scene == "deposition") && !spec.contains(scene)) spec[scene] = json::object();
  fill_defaults(spec, compiled_schema().document());
  scene_rules(spec, raw, errors);
  if (!errors.empty()) throw SpecError(std::move(errors));
  spec.erase("label");  // free text: kept by the caller, not part of the physics or the hash
  return spec;
}

std::string canonical_dump(const json& value) {
  // nlohmann's object_t is a std::map: keys are sorted; doubles print shortest round-trip.
  return value.dump(-1, ' ', false, json::error_handler_t::strict);
}

std::string spec_hash(const json& canonical_spec, std::string_view version) {
  return sha256_hex(canonical_dump(canonical_spec) + "\n" + std::string(version));
}

std::string_view code_version() { return ADH_CODE_VERSION; }

}  // namespace adh::api
