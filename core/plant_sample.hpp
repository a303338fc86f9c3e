#pragma once
// What one run's true world is: the vehicle's real parameters, the wind, and the measurement
// noise stream. Everything here may differ from run to run within one batch (an uncertainty
// set draws one PlantSample per scenario); whether each effect acts at all is the setup's
// DisturbanceTerms (core/sim_setup.hpp).
#include <cstdint>
#include <optional>
#include <string>

#include "core/params.hpp"
#include "core/types.hpp"

namespace quadtune {

struct PlantSample {
  QuadParams truth;                  ///< the true vehicle (the controllers keep the nominal one)
  Vec3 wind_I = Vec3::Zero();        ///< constant wind [m/s]; acts through drag
  std::uint64_t noise_seed = 1;      ///< measurement-noise stream
  double noise_variance = 1e-6;      ///< of x, y, z [m^2] and phi, theta, psi [rad^2]

  [[nodiscard]] std::optional<std::string> validate() const;
};

}  // namespace quadtune
