#include "core/run_summary.hpp"

#include <cstdio>

#include "core/scenario_schema.hpp"
#include "core/schema_json.hpp"

namespace quadtune {

nlohmann::json scenario_to_json(const Scenario& s) {
  // The fields each table's schema marks `json` (core/scenario_schema.cpp); the overrides of
  // the plant preset and the effects the paper's plant lacks only where set, so a scenario
  // without them reads as before they existed.
  nlohmann::json j;
  schema::add_to_json(task_schema(), s, j);
  schema::add_to_json(scenario_entry_schema(), s, j);
  schema::add_to_json(simulation_schema(), s, j);
  schema::add_to_json(cost_options_schema(), s.cost, j);
  // Two values no single key holds: a waypoint plan replaces the task, and the gusts' seed
  // defaults to the noise seed.
  if (s.waypoints) j["task"] = "waypoints";
  if (s.turbulence_w20 > 0.0) j["turbulence_seed"] = s.turbulence_seed.value_or(s.seed);
  return j;
}

nlohmann::json summary_to_json(const RunSummary& r) {
  nlohmann::json j;
  j["rms"] = {{"ex", r.rms_pos[0]},   {"ey", r.rms_pos[1]},     {"ez", r.rms_pos[2]},
              {"ephi", r.rms_att[0]}, {"etheta", r.rms_att[1]}, {"epsi", r.rms_att[2]}};
  j["L"] = r.terms.L;
  j["L_rms"] = r.L_rms;
  j["objective_value"] = r.objective;
  j["tracking_term"] = r.terms.tracking;
  j["mech_power_rms"] = r.terms.mechanical;
  j["elec_power_mean"] = r.terms.electrical;
  j["pe_hover"] = r.pe_hover;
  j["peak_current"] = r.peak_current;
  j["rms_current"] = r.rms_current;
  j["energy_J"] = r.energy_J;
  j["infeasible_samples"] = r.infeasible_samples;
  j["clipped_samples"] = r.clipped_samples;
  j["guard_samples"] = {{"thrust_floor", r.thrust_floor_samples},
                        {"tilt_limit", r.tilt_limit_samples}};
  j["status"] = run_status_name(r.status);
  j["status_sentence"] = r.sentence;
  j["diverged"] = r.diverged;
  j["t_end"] = r.t_end;
  j["Ts"] = r.Ts;
  j["steps"] = r.steps;
  j["samples"] = r.samples;
  j["rhs_evaluations"] = r.solver_evaluations;
  j["wall_s"] = r.wall_s;
  return j;
}

std::string summary_to_text(const RunSummary& r) {
  char buf[1400];
  std::snprintf(
      buf, sizeof buf,
      "status        %s\n"
      "cost L        %.6g   (tracking %.6g + mech. power RMS %.6g W + elec. power mean %.6g W)\n"
      "L_rms         %.6g\n"
      "RMS error     x %.3e  y %.3e  z %.3e m\n"
      "              phi %.3e  theta %.3e  psi %.3e rad\n"
      "motor current peak %.3f A, RMS %.3f A; energy %.2f J\n"
      "samples       %ld (infeasible %ld, clipped %ld, thrust floor %ld, tilt limit %ld)\n"
      "wall time     %.3f s for %ld steps\n",
      r.sentence.c_str(), r.terms.L, r.terms.tracking, r.terms.mechanical, r.terms.electrical,
      r.L_rms, r.rms_pos[0], r.rms_pos[1], r.rms_pos[2], r.rms_att[0], r.rms_att[1],
      r.rms_att[2], r.peak_current, r.rms_current, r.energy_J, r.samples, r.infeasible_samples,
      r.clipped_samples, r.thrust_floor_samples, r.tilt_limit_samples, r.wall_s, r.steps);
  return buf;
}

}  // namespace quadtune
