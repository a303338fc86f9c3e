#include "core/plant_sample.hpp"

#include <cmath>

#include "core/controllers/gain_vector.hpp"

namespace quadtune {

std::optional<std::string> PlantSample::validate() const {
  if (auto e = truth.validate()) return e;
  if (!wind_I.allFinite()) return "sample.wind: must be finite";
  if (!(noise_variance >= 0.0) || !std::isfinite(noise_variance))
    return "sample.noise_variance = " + format_number(noise_variance) +
           ": must be a finite number >= 0";
  return std::nullopt;
}

}  // namespace quadtune
