#pragma once
// A controller's gains as data: the gain-set JSON file (docs/gains.md) shared by the paper's
// gains, the hand-tuned "untuned" sets and the tuner's results:
//   {"schema": "quadtune-gains/1", "controller": "pc", "name": "...", "source": "...",
//    "gains": {"kp_x": 9.3026, ...}}
// Every gain of the controller must be present, as a finite number >= 0; no other gain may
// be. Other top-level fields are ignored (the tuner's best.json adds job, cost, ...);
// "schema" may be left out, but when present must be "quadtune-gains/1".
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "core/controllers/any_controller_fwd.hpp"
#include "core/controllers/controller_kind.hpp"

namespace quadtune {

struct ControllerContext;
struct RunSummary;
struct Scenario;
class SampleSink;

inline constexpr std::string_view kGainSetSchema = "quadtune-gains/1";

/// A malformed gain-set file or JSON value; the message names the file, the key and what
/// was expected, e.g. "pc.json: gains.kd_y = -1: must be a finite number >= 0".
class GainSetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct GainSet {
  ControllerKind controller = ControllerKind::PC;
  std::vector<std::string> names;  ///< gain names; read_gain_set gives the canonical order
  Eigen::VectorXd values;          ///< one value per name
  std::string name;                ///< e.g. "paper", "untuned", "cuckoo seed 1"
  std::string source;              ///< where the values come from
};

/// The canonical gain names of a controller (its Gains struct's names(), the JSON keys).
std::vector<std::string> gain_names(ControllerKind kind);

/// A gain set with the canonical names; `values` in that order (size-checked:
/// std::invalid_argument).
GainSet make_gain_set(ControllerKind kind, const Eigen::VectorXd& values, std::string name = {},
                      std::string source = {});

/// The values of `g` in the canonical order of its controller, looked up by name.
/// Throws std::invalid_argument naming the missing, unknown or repeated gain.
Eigen::VectorXd ordered_gain_values(const GainSet& g);

/// Reads and checks a gain-set file; throws GainSetError.
GainSet read_gain_set(const std::filesystem::path& file);
/// The JSON document of a gain-set file, with read_gain_set's errors for a file that is
/// missing, unreadable or not JSON (for readers of its other fields, e.g. `validation`).
nlohmann::json read_gain_set_json(const std::filesystem::path& file);

/// Checks a parsed gain-set value; `origin` (a file name) starts every error message.
GainSet parse_gain_set(const nlohmann::json& j, const std::string& origin);

/// The gain-set JSON of `g`, with "schema" set.
nlohmann::json to_json(const GainSet& g);

/// Writes to_json(g) (indented, parent folders created); throws GainSetError.
void write_gain_set(const std::filesystem::path& file, const GainSet& g);

/// The paper's tuned gains (the Gains structs' defaults); equal to data/gains/paper/*.json.
GainSet paper_gains(ControllerKind kind);

/// The controller of `g.controller` with the gains looked up by name (any order); the
/// controller layer's make_controller(kind, values, context) takes them in vector order.
/// Throws std::invalid_argument when a gain is missing, unknown or invalid, or the context
/// is invalid. (Include core/controllers/any_controller.hpp to use the result.)
AnyController make_controller(const GainSet& g, const ControllerContext& context);

/// One run as a user describes it (core/simulation.hpp has the run itself): validates the
/// scenario and the gains (std::invalid_argument), then runs simulate(scenario.setup(),
/// scenario.sample(), controller). (Include core/simulation.hpp to use the result.)
RunSummary simulate(const Scenario& scenario, const GainSet& gains, SampleSink* sink = nullptr);

}  // namespace quadtune
