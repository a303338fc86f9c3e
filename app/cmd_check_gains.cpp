// quadtune check-gains: the sufficient gain conditions of the paper's Theorem 1 for PC.
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "app/command_registry.hpp"
#include "app/flag_errors.hpp"
#include "core/enums.hpp"
#include "core/schema.hpp"
#include "tuner/robust/constraints.hpp"
#include "core/gain_set.hpp"
#include "core/params.hpp"
#include "core/theorem1.hpp"

namespace quadtune::app {
namespace {

struct CheckFlags {
  std::string controller = "pc";
  std::string gains_file;
  bool json = false;
  double mass = QuadParams{}.m;
  Theorem1Options eps;
};

int run_check(const CheckFlags& f) {
  const ControllerKind kind = parse_flag("--controller", f.controller, controller_kind_table());
  if (kind != ControllerKind::PC)
    throw UsageError("--controller = " + f.controller +
                     ": Theorem 1 gives conditions for the PC controller only; expected pc");
  // The constants are [constraints]' keys; the flags carry their names.
  ConstraintOptions c;
  c.theorem1_options = f.eps;
  if (auto v = constraint_options_schema().first_violation(c))
    throw UsageError(flag_message(*v, {{"epsilon1", "--epsilon1"}, {"epsilon2", "--epsilon2"},
                                       {"epsilon3", "--epsilon3"}}));
  if (!(f.mass > 0.0)) throw UsageError("--mass = " + std::to_string(f.mass) + ": expected a number > 0 [kg]");
  GainSet g;
  if (f.gains_file.empty()) {
    g = paper_gains(ControllerKind::PC);
  } else {
    try {
      g = read_gain_set(f.gains_file);
    } catch (const GainSetError& e) {
      throw UsageError(e.what());
    }
    if (g.controller != ControllerKind::PC)
      throw UsageError(f.gains_file + ": gains are for controller " +
                       std::string(controller_kind_name(g.controller)) + "; expected pc");
  }
  const auto conds = check_theorem1(PcGains::from_vector(ordered_gain_values(g)), f.mass, f.eps);
  const bool all = theorem1_met(conds);
  if (f.json) {
    nlohmann::json j;
    j["controller"] = "pc";
    j["gains"] = f.gains_file.empty() ? std::string("paper") : f.gains_file;
    j["mass"] = f.mass;
    j["epsilon"] = {f.eps.epsilon1, f.eps.epsilon2, f.eps.epsilon3};
    j["conditions"] = nlohmann::json::array();
    for (const auto& c : conds)
      j["conditions"].push_back({{"id", c.id}, {"formula", c.formula}, {"lhs", c.lhs},
                                 {"rhs", c.rhs}, {"met", c.met}});
    j["all_met"] = all;
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("Theorem 1 (sufficient conditions), m = %g kg, e1 = %g, e2 = %g, e3 = %g, gains %s\n",
                f.mass, f.eps.epsilon1, f.eps.epsilon2, f.eps.epsilon3,
                f.gains_file.empty() ? "paper" : f.gains_file.c_str());
    for (const auto& c : conds)
      std::printf("  (%s) %-8s  %12.6g > %-12.6g  %s\n      %s\n", c.id.c_str(), "", c.lhs, c.rhs,
                  c.met ? "met" : "NOT MET", c.formula.c_str());
    std::printf("%s\n", all ? "all conditions met" : "some conditions are not met");
  }
  return all ? 0 : 1;
}

CommandRegistrar register_check_gains(40, [](Command& root, int& exit_code) {
  auto f = std::make_shared<CheckFlags>();
  Command* cmd = root.add_subcommand(
      "check-gains",
      "Check the PC gain conditions (41)-(43) of the paper's Theorem 1 (exit 0: all met, 1: not)");
  cmd->add_option("--controller", f->controller, "pc (the theorem is for PC)")->capture_default_str();
  cmd->add_option("--gains", f->gains_file, "gain-set JSON (default: the paper's PC gains)");
  cmd->add_option("--mass", f->mass, "vehicle mass m [kg]")->capture_default_str();
  cmd->add_option("--epsilon1", f->eps.epsilon1, "e1")->capture_default_str();
  cmd->add_option("--epsilon2", f->eps.epsilon2, "e2")->capture_default_str();
  cmd->add_option("--epsilon3", f->eps.epsilon3, "e3")->capture_default_str();
  cmd->add_flag("--json", f->json, "print one JSON object");
  cmd->callback([f, &exit_code] { exit_code = run_check(*f); });
});

}  // namespace
}  // namespace quadtune::app
