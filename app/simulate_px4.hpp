#pragma once
// `quadtune simulate --controller px4`: one run of PX4's cascade flying an airframe
// (docs/px4.md#simulate), reported under the metric names of docs/px4.md#metrics.
#include <cstdint>
#include <string>
#include <vector>

namespace quadtune::app {

struct Px4SimulateFlags {
  std::string airframe = "x500";   ///< a preset, or a TOML file with an [airframe] table
  std::string gains_file;          ///< a QGroundControl .params file
  std::string task = "px4-step";
  double duration = 0.0;           ///< [s]; 0: the task's default
  double step = 0.0005;            ///< plant step [s]
  std::vector<double> wind;        ///< NED [m/s]
  double delay = 0.0;              ///< [s]
  double turbulence = 0.0;         ///< Dryden W20 [m/s]; 0: no gusts
  std::uint64_t turbulence_seed = 1;
  bool turbulence_seed_given = false;
  std::string drag = "on";         ///< rotor drag and rolling moment
  std::string hover = "auto";      ///< auto | trim | param
  bool quantize_esc = false;
  bool verbose = false;
  bool json = false;
  std::string csv_file;
  /// Scenario flags of the paper model that were given: each is refused with a reason.
  std::vector<std::string> foreign_flags;
};

int run_px4_simulate(const Px4SimulateFlags& flags);

}  // namespace quadtune::app
