#include "tuner/jobs/job_docs.hpp"

#include <stdexcept>

#include "core/controller.hpp"
#include "core/cost.hpp"
#include "core/enums.hpp"
#include "core/params.hpp"
#include "core/scenario_schema.hpp"
#include "core/schema.hpp"
#include "tuner/robust/constraints.hpp"
#include "tuner/robust/distribution.hpp"
#include "tuner/jobs/job_schema.hpp"
#include "tuner/optimizers/optimizer_registry.hpp"
#include "tuner/robust/robust_aggregate.hpp"
#include "tuner/optimizers/search_space.hpp"
#include "tuner/optimizers/stop_criteria.hpp"
#include "tuner/robust/uncertainty_set.hpp"

namespace quadtune {

namespace {

template <class E>
void enum_rows(std::string& out, const std::string& where, const EnumTable<E>& t) {
  for (const auto& e : t.entries()) {
    std::string aliases;
    for (const auto& a : t.aliases())
      if (a.value == e.value) aliases += (aliases.empty() ? " (also `\"" : ", `\"") + std::string(a.name) + "\"`";
    if (!aliases.empty()) aliases += ")";
    out += "| " + where + " | `\"" + std::string(e.name) + "\"`" + aliases + " | " + std::string(e.doc) + " |\n";
  }
}

std::string enums_markdown() {
  std::string out = "| key | value | meaning |\n|---|---|---|\n";
  enum_rows(out, "`controller.kind`", controller_kind_table());
  enum_rows(out, "`controller.scale`", scale_table());
  enum_rows(out, "`task.kind`", task_kind_table());
  enum_rows(out, "`task.traj`", traj_mode_table());
  enum_rows(out, "`task.profile`", profile_table());
  enum_rows(out, "`task.yaw`", yaw_mode_table());
  enum_rows(out, "`task.feedforward`", feedforward_table());
  enum_rows(out, "`cost.electrical`", electrical_term_table());
  enum_rows(out, "`cost.objective`", objective_table());
  enum_rows(out, "`simulation.integrator`", integrator_table());
  enum_rows(out, "`scenarios.plant`", plant_case_table());
  enum_rows(out, "`scenarios.actuator`", actuator_table());
  enum_rows(out, "`uncertainty.sampling`", sampling_table());
  enum_rows(out, "`uncertainty.<parameter>.dist`", distribution_kind_table());
  enum_rows(out, "`objective.aggregate`", aggregate_kind_table());
  return out;
}

/// The keys of a distribution's inline table, from distribution_keys().
std::string distribution_markdown() {
  std::string out = "| key | read by | meaning |\n|---|---|---|\n";
  for (const DistributionKey& k : distribution_keys())
    out += "| `" + std::string(k.key) + "` | " +
           (k.kind ? "`\"" + std::string(distribution_kind_name(*k.kind)) + "\"`" : std::string("every kind")) +
           " | " + std::string(k.doc) + " |\n";
  return out;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> job_doc_tables() {
  return {
      {"top-level", schema::markdown_table(job_schema(), JobSpec{})},
      {"controller", schema::markdown_table(controller_table_schema(), ControllerTable{})},
      {"vehicle", schema::markdown_table(quad_params_schema(), QuadParams{})},
      {"controller.options", schema::markdown_table(controller_options_schema(), ControllerOptions{})},
      {"cost", schema::markdown_table(cost_options_schema(), CostOptions{})},
      {"task", schema::markdown_table(task_schema(), Scenario{})},
      {"scenarios", schema::markdown_table(scenario_entry_schema(), Scenario{})},
      {"simulation", schema::markdown_table(simulation_schema(), Scenario{})},
      {"optimizer", optimizer_markdown()},
      {"budget", schema::markdown_table(stop_criteria_schema(), StopCriteria{})},
      {"uncertainty", schema::markdown_table(uncertainty_schema(), UncertaintySet{})},
      {"uncertainty.distribution", distribution_markdown()},
      {"objective", schema::markdown_table(aggregate_options_schema(), AggregateOptions{})},
      {"constraints", schema::markdown_table(constraint_options_schema(), ConstraintOptions{})},
      {"validation", schema::markdown_table(validation_options_schema(), ValidationOptions{})},
      {"enums", enums_markdown()},
  };
}

std::string update_job_doc_tables(const std::string& text) {
  std::string out = text;
  for (const auto& [name, table] : job_doc_tables()) {
    const std::string open = "<!-- schema:" + name + " -->\n";
    const std::string close = "<!-- /schema:" + name + " -->";
    const auto a = out.find(open);
    if (a == std::string::npos) throw std::invalid_argument("no " + open.substr(0, open.size() - 1) + " block");
    const auto b = out.find(close, a);
    if (b == std::string::npos) throw std::invalid_argument("the " + name + " block is not closed by " + close);
    out.replace(a + open.size(), b - (a + open.size()), table);
  }
  return out;
}

}  // namespace quadtune
