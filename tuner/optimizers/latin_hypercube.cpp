#include "tuner/optimizers/latin_hypercube.hpp"

#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/rng.hpp"

namespace quadtune {

namespace {
constexpr std::uint64_t kLatinHypercubeStream = 0x4C48530000000000ull;
}  // namespace

std::optional<std::string> LatinHypercubeOptions::validate() const {
  if (samples < 1) return key + ".samples = " + std::to_string(samples) + ": must be >= 1";
  if (dimensions < 1)
    return key + ".dimensions = " + std::to_string(dimensions) + ": must be >= 1";
  // Beyond 2^53 strata the stratum widths are below the spacing of doubles near 1.
  if (samples > (std::size_t{1} << 40))
    return key + ".samples = " + std::to_string(samples) + ": must be <= 2^40";
  return std::nullopt;
}

std::vector<double> latin_hypercube_column(std::uint64_t seed, std::size_t samples,
                                           std::uint64_t d) {
  std::vector<double> column(samples);
  std::vector<std::size_t> perm(samples);
  const double n = static_cast<double>(samples);
  Rng rng(derive_seed(seed, {kLatinHypercubeStream, d}));
  std::iota(perm.begin(), perm.end(), std::size_t{0});
  for (std::size_t i = samples; i > 1; --i) std::swap(perm[i - 1], perm[rng.below(i)]);
  for (std::size_t i = 0; i < samples; ++i) {
    const std::size_t k = perm[i];
    double x = (static_cast<double>(k) + rng.uniform()) / n;
    // The division can round onto the next stratum's edge (or onto 1.0); step back so that
    // floor(x N), evaluated in doubles, is k.
    while (x > 0.0 && static_cast<std::size_t>(x * n) > k) x = std::nextafter(x, 0.0);
    while (static_cast<std::size_t>(x * n) < k) x = std::nextafter(x, 1.0);
    column[i] = x;
  }
  return column;
}

LatinHypercube::LatinHypercube(const LatinHypercubeOptions& options)
    : n_(options.samples), d_(options.dimensions) {
  if (auto err = options.validate()) throw std::invalid_argument(*err);
  x_.resize(n_ * d_);
  for (std::size_t d = 0; d < d_; ++d) {
    const std::vector<double> column = latin_hypercube_column(options.seed, n_, d);
    for (std::size_t i = 0; i < n_; ++i) x_[i * d_ + d] = column[i];
  }
}

}  // namespace quadtune
