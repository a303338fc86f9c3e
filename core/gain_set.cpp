#include "core/gain_set.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>
#include <nlohmann/json.hpp>

#include "core/controllers/any_controller.hpp"
#include "core/controllers/controller_traits.hpp"
#include "core/controllers/gain_vector.hpp"
#include "core/px4/px4_gains.hpp"
#include "core/enums.hpp"
#include "core/format.hpp"
#include "core/join.hpp"
#include "core/scenario.hpp"
#include "core/simulation.hpp"

namespace quadtune {

namespace {

const char* kControllerChoices = "expected one of \"pc\", \"wc\", \"mc\", \"sc\", \"px4\"";

[[noreturn]] void fail(const std::string& origin, const std::string& what) {
  throw GainSetError(origin + ": " + what);
}

std::string optional_string(const nlohmann::json& j, const char* key, const std::string& origin) {
  const auto it = j.find(key);
  if (it == j.end()) return {};
  if (!it->is_string()) fail(origin, std::string(key) + " = " + it->dump() + ": expected a string");
  return it->get<std::string>();
}

}  // namespace

std::vector<std::string> gain_names(ControllerKind kind) {
  if (kind == ControllerKind::PX4) return px4::gain_set_names();
  const auto names = controller_traits(kind).gain_names;
  return std::vector<std::string>(names.begin(), names.end());
}

GainSet make_gain_set(ControllerKind kind, const Eigen::VectorXd& values, std::string name,
                      std::string source) {
  GainSet g;
  g.controller = kind;
  g.names = gain_names(kind);
  require_gain_count(controller_kind_name(kind), g.names.size(), values);
  g.values = values;
  g.name = std::move(name);
  g.source = std::move(source);
  return g;
}

Eigen::VectorXd ordered_gain_values(const GainSet& g) {
  const std::string prefix(controller_kind_name(g.controller));
  if (static_cast<std::size_t>(g.values.size()) != g.names.size())
    throw std::invalid_argument(prefix + " gain set: " + std::to_string(g.names.size()) +
                                " names but " + std::to_string(g.values.size()) + " values");
  const std::vector<std::string> canon = gain_names(g.controller);
  for (std::size_t i = 0; i < g.names.size(); ++i) {
    if (std::find(canon.begin(), canon.end(), g.names[i]) == canon.end())
      throw std::invalid_argument(prefix + "." + g.names[i] + ": unknown gain (expected " +
                                  join(canon) + ")");
    if (std::find(g.names.begin(), g.names.begin() + static_cast<std::ptrdiff_t>(i),
                  g.names[i]) != g.names.begin() + static_cast<std::ptrdiff_t>(i))
      throw std::invalid_argument(prefix + "." + g.names[i] + ": given twice");
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(canon.size()));
  for (std::size_t k = 0; k < canon.size(); ++k) {
    const auto it = std::find(g.names.begin(), g.names.end(), canon[k]);
    if (it == g.names.end()) throw std::invalid_argument(prefix + "." + canon[k] + ": missing");
    v[static_cast<Eigen::Index>(k)] = g.values[it - g.names.begin()];
  }
  return v;
}

// A px4 gain set names PX4 parameters, any of them, with any value PX4 accepts (offsets and
// signs included); the ones it leaves out keep the x500's boot values.
static GainSet parse_px4_gains(const nlohmann::json& gains, const nlohmann::json& j, const std::string& origin) {
  px4::ParamSet p = px4::x500_params();
  for (auto it = gains.begin(); it != gains.end(); ++it) {
    if (!px4::find_parameter(it.key()))
      fail(origin, "gains." + it.key() + ": not a PX4 parameter the px4 controller reads (docs/px4.md#parameters)");
    if (!it->is_number()) fail(origin, "gains." + it.key() + " = " + it->dump() + ": expected a number");
    const double v = it->get<double>();
    if (!std::isfinite(v)) fail(origin, "gains." + it.key() + " = " + format_number(v) + ": must be finite");
    try {
      p.set(it.key(), v);
    } catch (const std::exception& e) {
      fail(origin, "gains." + it.key() + ": " + e.what());
    }
  }
  return px4::gain_set_of(p, optional_string(j, "name", origin), optional_string(j, "source", origin));
}

GainSet parse_gain_set(const nlohmann::json& j, const std::string& origin) {
  if (!j.is_object())
    fail(origin, std::string("expected a JSON object at the top level, got ") + j.type_name());
  if (const auto it = j.find("schema"); it != j.end()) {
    if (!it->is_string() || it->get<std::string>() != kGainSetSchema)
      fail(origin, "schema = " + it->dump() + ": expected \"" + std::string(kGainSetSchema) + "\"");
  }
  const auto ctrl = j.find("controller");
  if (ctrl == j.end()) fail(origin, std::string("controller missing: ") + kControllerChoices);
  std::optional<ControllerKind> kind;
  if (ctrl->is_string()) kind = controller_kind_table().parse(ctrl->get<std::string>());
  if (!kind) fail(origin, "controller = " + ctrl->dump() + ": " + kControllerChoices);

  const auto gains = j.find("gains");
  if (gains == j.end() || !gains->is_object())
    fail(origin, std::string("gains ") + (gains == j.end() ? "missing" : "= " + gains->dump()) +
                     ": expected an object of gain values");

  if (*kind == ControllerKind::PX4) return parse_px4_gains(*gains, j, origin);
  const std::vector<std::string> canon = gain_names(*kind);
  // Unknown keys first: a misspelt key would otherwise show up as the gain it misses.
  for (auto it = gains->begin(); it != gains->end(); ++it) {
    if (std::find(canon.begin(), canon.end(), it.key()) == canon.end())
      fail(origin, "gains." + it.key() + ": unknown gain for controller " +
                       std::string(controller_kind_name(*kind)) + " (expected " + join(canon) +
                       ")");
  }
  Eigen::VectorXd values(static_cast<Eigen::Index>(canon.size()));
  for (std::size_t k = 0; k < canon.size(); ++k) {
    const std::string& key = canon[k];
    const auto it = gains->find(key);
    if (it == gains->end()) fail(origin, "gains." + key + " missing: expected a number");
    if (!it->is_number()) fail(origin, "gains." + key + " = " + it->dump() + ": expected a number");
    const double v = it->get<double>();
    if (!(std::isfinite(v) && v >= 0.0))
      fail(origin, "gains." + key + " = " + format_number(v) + ": must be a finite number >= 0");
    values[static_cast<Eigen::Index>(k)] = v;
  }
  return make_gain_set(*kind, values, optional_string(j, "name", origin),
                       optional_string(j, "source", origin));
}

nlohmann::json read_gain_set_json(const std::filesystem::path& file) {
  const std::string origin = file.string();
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) fail(origin, "no such file");
  if (std::filesystem::is_directory(file, ec))
    fail(origin, "is a directory, expected a gain-set JSON file");
  std::ifstream in(file);
  if (!in) fail(origin, "cannot open file for reading");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    // Drop nlohmann's "[json.exception.parse_error.101] " tag; keep line and column.
    std::string what = e.what();
    if (const auto pos = what.find("] "); pos != std::string::npos) what.erase(0, pos + 2);
    fail(origin, "invalid JSON: " + what);
  }
  return j;
}

GainSet read_gain_set(const std::filesystem::path& file) {
  // A QGroundControl parameter file is the px4 controller's gain set as a vehicle holds it.
  if (file.extension() == ".params") return px4::read_params_gain_set(file);
  return parse_gain_set(read_gain_set_json(file), file.string());
}

nlohmann::json to_json(const GainSet& g) {
  nlohmann::json gains = nlohmann::json::object();
  for (std::size_t i = 0; i < g.names.size() && i < static_cast<std::size_t>(g.values.size()); ++i)
    gains[g.names[i]] = g.values[static_cast<Eigen::Index>(i)];
  return nlohmann::json{{"schema", kGainSetSchema},
                        {"controller", controller_kind_name(g.controller)},
                        {"name", g.name},
                        {"source", g.source},
                        {"gains", gains}};
}

void write_gain_set(const std::filesystem::path& file, const GainSet& g) {
  const std::string origin = file.string();
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  std::ofstream out(file);
  if (!out) fail(origin, "cannot open file for writing");
  out << to_json(g).dump(2) << "\n";
  if (!out) fail(origin, "write failed");
}

GainSet paper_gains(ControllerKind kind) {
  if (kind == ControllerKind::PX4) return px4::x500_gain_set();
  static constexpr const char* kSource =
      "Miranda-Colorado & Aguilar (2019), Robust PID control of quadrotors with power "
      "reduction analysis, ISA Transactions, doi:10.1016/j.isatra.2019.08.045: published "
      "tuned gains";
  return make_gain_set(kind, controller_traits(kind).paper_gains(), "paper", kSource);
}

AnyController make_controller(const GainSet& g, const ControllerContext& context) {
  return make_controller(g.controller, ordered_gain_values(g), context);
}

RunSummary simulate(const Scenario& scenario, const GainSet& gains, SampleSink* sink) {
  const SimSetup setup = scenario.setup();  // validates
  const AnyController controller =
      make_controller(gains, ControllerContext{setup.nominal, setup.controller});
  return simulate(setup, scenario.sample(), controller, sink);
}

}  // namespace quadtune
