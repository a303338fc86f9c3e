#pragma once
// A JobSpec as text, for tests that compare two of them (JobSpec has no operator==): every
// field of every schema by its value text (core/schema.hpp), plus what no schema holds (the
// scenarios' labels and weights, the search space, the base gains, the distributions). It
// reads the schemas, not the job writer, so the writer's tests can lean on it.
#include <sstream>
#include <string>

#include "core/format.hpp"
#include "core/scenario_schema.hpp"
#include "core/schema.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/job_schema.hpp"

namespace quadtune::testing {

namespace job_description_detail {

template <class S>
inline void dump(std::ostringstream& os, const std::string& prefix, const schema::Schema<S>& sc, const S& s) {
  for (const auto& f : sc.fields)
    if (f.type != schema::Type::Custom) os << prefix << f.key << " = " << f.value_text(s, true) << "\n";
}

inline std::string numbers(const Eigen::VectorXd& v) {
  std::string out;
  for (Eigen::Index i = 0; i < v.size(); ++i) out += format_number(v[i]) + " ";
  return out;
}

}  // namespace job_description_detail

/// Every value of a JobSpec a job file can set, one per line.
inline std::string describe_job(const JobSpec& j) {
  using job_description_detail::dump;
  using job_description_detail::numbers;
  std::ostringstream os;
  dump(os, "", job_schema(), j);
  os << "output = " << j.output << "\ncontroller = " << controller_kind_name(j.controller)
     << "\nbase_gains = " << j.base_gains_source << " " << controller_kind_name(j.base_gains.controller) << "\n";
  for (std::size_t i = 0; i < j.base_gains.names.size(); ++i)
    os << "  " << j.base_gains.names[i] << " = " << format_number(j.base_gains.values[static_cast<Eigen::Index>(i)]) << "\n";
  for (std::size_t i = 0; i < j.space.names.size(); ++i)
    os << "space." << j.space.names[i] << " = [" << format_number(j.space.lower[static_cast<Eigen::Index>(i)]) << ", "
       << format_number(j.space.upper[static_cast<Eigen::Index>(i)]) << "] " << scale_name(j.space.scales[i]) << "\n";
  for (const JobScenario& js : j.scenarios) {
    const Scenario& s = js.scenario;
    const std::string p = "scenario '" + js.label + "' ";
    os << p << "weight = " << format_number(js.weight) << "\n";
    dump(os, p + "task.", task_schema(), s);
    dump(os, p + "simulation.", simulation_schema(), s);
    dump(os, p + "entry.", scenario_entry_schema(), s);
    dump(os, p + "vehicle.", quad_params_schema(), s.vehicle);
    dump(os, p + "controller.options.", controller_options_schema(), s.controller);
    dump(os, p + "cost.", cost_options_schema(), s.cost);
    if (s.waypoints)
      for (const Waypoint& w : s.waypoints->waypoints)
        os << p << "waypoint " << format_number(w.t) << ": " << numbers(w.pos) << "| " << numbers(w.vel) << "| "
           << numbers(w.acc) << "\n";
  }
  dump(os, "uncertainty.", uncertainty_schema(), j.uncertainty);
  for (const UncertainParameter& u : j.uncertainty.parameters) {
    const DistributionOptions& o = u.distribution.options();
    os << "uncertainty." << u.target->key << " = " << distribution_kind_name(o.kind) << " key " << o.key
       << " relative " << o.relative << " nominal " << format_number(o.nominal) << " fraction "
       << format_number(o.fraction) << " lo " << format_number(o.lo) << " hi " << format_number(o.hi) << " sd "
       << format_number(o.sd) << " truncation " << format_number(o.truncation) << " positive " << o.positive
       << " values ";
    for (double v : o.values) os << format_number(v) << " ";
    os << "\n";
  }
  dump(os, "objective.", aggregate_options_schema(), j.aggregate);
  os << "objective.objectives =";  // a Custom field: dump() leaves it out
  for (ObjectiveTerm t : j.aggregate.objectives) os << " " << objective_term_name(t);
  os << "\n";
  dump(os, "constraints.", constraint_options_schema(), j.constraints);
  dump(os, "validation.", validation_options_schema(), j.validation);
  os << "algorithm = " << j.algorithm << "\noptimizer seed = " << j.optimizer.seed << " dim = " << j.optimizer.dim
     << "\n";
  dump(os, "cuckoo.", cuckoo_options_schema(), j.optimizer.cuckoo);
  dump(os, "cmaes.", cmaes_options_schema(), j.optimizer.cmaes);
  dump(os, "nlopt.", nlopt_options_schema(), j.optimizer.nlopt);
  dump(os, "nsga2.", nsga2_options_schema(), j.optimizer.nsga2);
  os << "optimizer.warm_start = " << j.optimizer.warm_start << "\n";
  dump(os, "budget.", stop_criteria_schema(), j.budget);
  return os.str();
}

}  // namespace quadtune::testing
