#include "tuner/robust/parameter_draw.hpp"

#include <stdexcept>
#include <string>

#include "tuner/optimizers/latin_hypercube.hpp"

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

std::vector<std::vector<double>> draw_parameters(std::span<const Distribution> parameters,
                                                 std::span<const std::uint64_t> columns,
                                                 std::size_t samples, std::uint64_t seed) {
  if (columns.size() != parameters.size())
    throw std::invalid_argument("draw_parameters: one column per parameter");
  // Validates samples (and, through the design's options, the seed's use) as above.
  std::vector<std::vector<double>> draws = draw_parameters({}, samples, seed);
  LatinHypercubeOptions o;
  o.samples = samples;
  o.seed = seed;
  if (auto err = o.validate()) throw std::invalid_argument(*err);
  for (auto& row : draws) row.resize(parameters.size());
  for (std::size_t j = 0; j < parameters.size(); ++j) {
    for (std::size_t k = 0; k < j; ++k)
      if (columns[k] == columns[j])
        throw std::invalid_argument("draw_parameters: column " + std::to_string(columns[j]) +
                                    " given twice");
    const std::vector<double> column = latin_hypercube_column(seed, samples, columns[j]);
    for (std::size_t i = 0; i < samples; ++i) draws[i][j] = parameters[j].sample(column[i]);
  }
  return draws;
}

}  // namespace quadtune
