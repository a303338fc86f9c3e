// `quadtune airframes`: the airframe presets an [airframe] table starts from (docs/px4.md#airframes).
//   quadtune airframes                 one line per preset
//   quadtune airframes --json          the same, and every key of each, as JSON
//   quadtune airframes x500 --toml     the preset as an [airframe] table to paste into a job
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/command_registry.hpp"
#include "core/schema.hpp"
#include "core/px4/airframe.hpp"
#include "tuner/jobs/airframe_table.hpp"

namespace quadtune::app {
namespace {

struct AirframesFlags {
  std::string name;
  bool json = false;
  bool toml = false;
};

std::vector<const px4::AirframePreset*> chosen_presets(const AirframesFlags& f) {
  std::vector<const px4::AirframePreset*> out;
  for (const px4::AirframePreset& p : px4::airframe_presets())
    if (f.name.empty() || equal_ignoring_case(f.name, p.name)) out.push_back(&p);
  if (out.empty())
    throw UsageError("airframes: \"" + f.name + "\" is not a preset; expected " + px4::airframe_preset_names());
  return out;
}

nlohmann::json airframe_json(const px4::Airframe& a) {
  nlohmann::json j;
  for (const auto& field : px4::airframe_schema().fields)
    if (field.type == schema::Type::Number) j[std::string(field.key)] = field.number(a);
  j["rotors"] = nlohmann::json::array();
  for (const px4::Rotor& r : a.rotors)
    j["rotors"].push_back({{"position", {r.position.x(), r.position.y(), r.position.z()}}, {"spin", r.spin}});
  return j;
}

void print_presets(const std::vector<const px4::AirframePreset*>& presets) {
  std::printf("%-8s %9s %8s %17s %13s  %s\n", "name", "mass [kg]", "arm [m]", "k_T [N/(rad/s)^2]",
              "hover [rad/s]", "description");
  for (const px4::AirframePreset* p : presets) {
    const px4::Airframe& a = p->airframe;
    std::printf("%-8s %9.4g %8.4g %17s %13.6g  %s\n", std::string(p->name).c_str(), a.mass, px4::arm_length(a),
                format_number(a.k_T).c_str(), px4::hover_rotor_speed(a), std::string(p->description).c_str());
  }
}

int run_airframes(const AirframesFlags& f) {
  if (f.toml && f.name.empty())
    throw UsageError("--toml: name the preset to print, e.g. `quadtune airframes x500 --toml`");
  const auto presets = chosen_presets(f);
  if (f.toml) {
    std::cout << "# The " << presets.front()->name << " preset: " << presets.front()->description << "\n"
              << "# Keep `preset` and the keys you change; every key left out comes from the preset.\n"
              << airframe_table_toml(presets.front()->airframe, presets.front()->name);
  } else if (f.json) {
    nlohmann::json out = nlohmann::json::array();
    for (const px4::AirframePreset* p : presets) {
      const px4::Airframe& a = p->airframe;
      out.push_back({{"name", p->name},
                     {"description", p->description},
                     {"mass", a.mass},
                     {"arm", px4::arm_length(a)},
                     {"k_T", a.k_T},
                     {"hover_rotor_speed", px4::hover_rotor_speed(a)},
                     {"airframe", airframe_json(a)}});
    }
    std::cout << (f.name.empty() ? out : out.front()).dump(2) << "\n";
  } else {
    print_presets(presets);
  }
  return 0;
}

CommandRegistrar register_airframes(12, [](Command& root, int& exit_code) {
  auto f = std::make_shared<AirframesFlags>();
  Command* cmd = root.add_subcommand(
      "airframes", "List the airframe presets a job's [airframe] table starts from (the px4 controller's vehicles)");
  cmd->add_option("name", f->name, "one preset only, e.g. x500");
  Option* json = cmd->add_flag("--json", f->json,
                               "print JSON: an array of presets (one object with a name), each with every key");
  Option* toml = cmd->add_flag("--toml", f->toml,
                               "print the named preset as an [airframe] table to paste into a job and edit");
  toml->excludes(json);
  cmd->footer(
      "Columns: the mass, the mean distance of the hubs from the CG in x-y (arm), the thrust\n"
      "coefficient k_T (T = k_T Omega^2) and the rotor speed that carries the weight,\n"
      "sqrt(m g / (4 k_T)) with g = 9.80665 m/s^2. A job names a preset with\n"
      "`[airframe] preset = \"x500\"` and changes any key below it; see docs/px4.md#airframes.");
  cmd->callback([f, &exit_code] { exit_code = run_airframes(*f); });
});

}  // namespace
}  // namespace quadtune::app
