#pragma once
// The scenario flags every simulating command shares (simulate, tune overrides, bench...).
#include <optional>
#include <string>
#include <vector>

#include "app/cli.hpp"

#include "core/scenario.hpp"

namespace quadtune::app {

struct ScenarioFlags {
  std::string task = "p2p";
  std::string traj = "T";
  std::string scenario = "nominal";
  std::string profile = "default";
  std::string yaw;          ///< empty: from the profile
  std::string feedforward;  ///< empty: from the profile
  std::string actuator = "ideal";
  std::string integrator = "bs3";
  std::string electrical = "absolute";
  std::string noise;        ///< on | off; empty: as the plant preset (--scenario) says
  std::string drag;         ///< on | off; empty: the preset's
  std::string gyro;         ///< on | off; empty: the preset's
  std::vector<double> wind; ///< empty or three numbers [m/s]
  double rotor_tau = 0.0;   ///< rotor time constant [s]; 0: instant rotors
  double delay = 0.0;       ///< measurement delay [s]; 0: none
  double turbulence = 0.0;  ///< Dryden W20 [m/s]; 0: none
  std::uint64_t turbulence_seed = 1;             ///< when given; otherwise --seed
  Option* turbulence_seed_flag = nullptr;        ///< set by add_to: was --turbulence-seed given
  std::vector<double> initial_position_offset;   ///< empty or three numbers [m]
  std::vector<double> initial_attitude_offset;   ///< empty or three numbers [rad]
  double step = 1e-3;
  std::uint64_t seed = 1;

  void add_to(Command* cmd);
  /// Throws UsageError naming the flag, the value and what was expected.
  Scenario resolve() const;
};

}  // namespace quadtune::app
