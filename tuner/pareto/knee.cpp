#include "tuner/pareto/knee.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace quadtune {

std::size_t knee_point(std::span<const std::vector<double>> front) {
  if (front.empty()) throw std::invalid_argument("knee_point: the front is empty");
  const std::size_t m = front.front().size();
  for (std::size_t i = 0; i < front.size(); ++i) {
    if (front[i].size() != m) {
      throw std::invalid_argument("knee_point: point " + std::to_string(i) + " has " +
                                  std::to_string(front[i].size()) + " objectives, point 0 " + std::to_string(m));
    }
    for (std::size_t k = 0; k < m; ++k) {
      if (!std::isfinite(front[i][k])) {
        std::ostringstream os;
        os << "knee_point: point " << i << " objective " << k << " = " << front[i][k] << ": must be finite";
        throw std::invalid_argument(os.str());
      }
    }
  }
  std::vector<double> lo(front.front()), hi(front.front());
  for (const auto& p : front) {
    for (std::size_t k = 0; k < m; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  }
  std::size_t best = 0;
  double best_sum = 0.0;
  for (std::size_t i = 0; i < front.size(); ++i) {
    double sum = 0.0;
    for (std::size_t k = 0; k < m; ++k)
      if (hi[k] > lo[k]) sum += (front[i][k] - lo[k]) / (hi[k] - lo[k]);
    if (i == 0 || sum < best_sum) {
      best = i;
      best_sum = sum;
    }
  }
  return best;
}

}  // namespace quadtune
