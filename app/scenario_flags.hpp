#pragma once
// The scenario flags every simulating command shares (simulate, tune overrides, bench...).
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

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
  double step = 1e-3;
  std::uint64_t seed = 1;

  void add_to(CLI::App* cmd);
  /// Throws UsageError naming the flag, the value and what was expected.
  Scenario resolve() const;
};

}  // namespace quadtune::app
