#pragma once
// The N scenarios of an uncertainty set (docs/robust.md#sampling): row i of a Latin hypercube
// mapped through each parameter's inverse CDF. Drawn once from the set's own seed, the rows
// are the common random numbers every candidate is scored on.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "tuner/robust/distribution.hpp"

namespace quadtune {

/// draws[i][j] = parameters[j].sample(LatinHypercube{samples, parameters.size(), seed}(i, j)).
/// No parameters give `samples` empty rows. Throws std::invalid_argument when samples < 1.
[[nodiscard]] std::vector<std::vector<double>> draw_parameters(
    std::span<const Distribution> parameters, std::size_t samples, std::uint64_t seed);

/// The same with parameter j on design column columns[j] (latin_hypercube_column) instead of
/// column j; columns must be distinct. columns = {0, 1, ..., D - 1} is the overload above.
[[nodiscard]] std::vector<std::vector<double>> draw_parameters(
    std::span<const Distribution> parameters, std::span<const std::uint64_t> columns,
    std::size_t samples, std::uint64_t seed);

}  // namespace quadtune
