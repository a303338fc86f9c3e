#include "tuner/parameter_draw.hpp"

#include <stdexcept>
#include <string>

#include "tuner/latin_hypercube.hpp"

namespace quadtune {

std::vector<std::vector<double>> draw_parameters(std::span<const Distribution> parameters,
                                                 std::size_t samples, std::uint64_t seed) {
  if (samples < 1)
    throw std::invalid_argument("uncertainty.samples = " + std::to_string(samples) +
                                ": must be >= 1");
  std::vector<std::vector<double>> draws(samples, std::vector<double>(parameters.size()));
  if (parameters.empty()) return draws;
  LatinHypercubeOptions o;
  o.samples = samples;
  o.dimensions = parameters.size();
  o.seed = seed;
  const LatinHypercube design(o);
  for (std::size_t i = 0; i < samples; ++i)
    for (std::size_t j = 0; j < parameters.size(); ++j)
      draws[i][j] = parameters[j].sample(design(i, j));
  return draws;
}

}  // namespace quadtune
