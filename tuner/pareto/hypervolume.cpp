#include "tuner/pareto/hypervolume.hpp"

#include <algorithm>
#include <iterator>
#include <map>
#include <stdexcept>
#include <string>

namespace quadtune {

namespace {

using HvPoints = std::vector<const double*>;  // each points at m coordinates; only the first d are read

double hv_1d(const HvPoints& pts, const double* ref) {
  double lo = ref[0];
  for (const double* p : pts) lo = std::min(lo, p[0]);
  return ref[0] - lo;
}

double hv_2d(HvPoints pts, const double* ref) {
  std::sort(pts.begin(), pts.end(), [](const double* a, const double* b) {
    return a[0] != b[0] ? a[0] < b[0] : a[1] < b[1];
  });
  double area = 0.0;
  double y_min = ref[1];
  for (const double* p : pts) {
    if (p[1] >= y_min) continue;  // dominated by (or equal to) an earlier point
    area += (ref[0] - p[0]) * (y_min - p[1]);
    y_min = p[1];
  }
  return area;
}

/// The 2-D staircase of the m = 3 sweep: non-dominated (x, y), x increasing and y strictly
/// decreasing, and the area they dominate within the reference's first two coordinates.
class HvStaircase {
 public:
  HvStaircase(double rx, double ry) : rx_(rx), ry_(ry) {}

  void insert(double x, double y) {
    auto it = stairs_.lower_bound(x);  // first stair with x_i >= x
    // The stair with the largest x_i <= x has the smallest y of all stairs left of x.
    auto weak = (it != stairs_.end() && it->first == x) ? it : (it != stairs_.begin() ? std::prev(it) : stairs_.end());
    if (weak != stairs_.end() && weak->second <= y) return;  // dominated: adds nothing
    // The added area is the integral over u in [x, rx) of (covered bottom at u) - y, where
    // that is positive; the covered bottom starts at the stair strictly left of x.
    double cur_x = x;
    double cur_y = it != stairs_.begin() ? std::prev(it)->second : ry_;
    while (it != stairs_.end() && it->second >= y) {  // stairs the new point dominates
      area_ += (it->first - cur_x) * (cur_y - y);
      cur_x = it->first;
      cur_y = it->second;
      it = stairs_.erase(it);
    }
    const double next_x = it != stairs_.end() ? it->first : rx_;
    area_ += (next_x - cur_x) * (cur_y - y);
    stairs_.emplace_hint(it, x, y);
  }

  [[nodiscard]] double area() const { return area_; }

 private:
  double rx_, ry_;
  double area_ = 0.0;
  std::map<double, double> stairs_;
};

double hv_3d(HvPoints pts, const double* ref) {
  std::sort(pts.begin(), pts.end(), [](const double* a, const double* b) { return a[2] < b[2]; });
  HvStaircase stairs(ref[0], ref[1]);
  double volume = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    stairs.insert(pts[i][0], pts[i][1]);
    const double next_z = i + 1 < pts.size() ? pts[i + 1][2] : ref[2];
    volume += stairs.area() * (next_z - pts[i][2]);
  }
  return volume;
}

double hv_slices(HvPoints pts, std::size_t d, const double* ref) {
  if (pts.empty()) return 0.0;
  if (d == 1) return hv_1d(pts, ref);
  if (d == 2) return hv_2d(std::move(pts), ref);
  if (d == 3) return hv_3d(std::move(pts), ref);
  const std::size_t last = d - 1;
  std::sort(pts.begin(), pts.end(), [last](const double* a, const double* b) { return a[last] < b[last]; });
  double volume = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double next = i + 1 < pts.size() ? pts[i + 1][last] : ref[last];
    const double thickness = next - pts[i][last];
    if (thickness <= 0.0) continue;  // a tie: the slice comes with the last of the tied points
    HvPoints below(pts.begin(), pts.begin() + static_cast<std::ptrdiff_t>(i + 1));
    volume += hv_slices(std::move(below), d - 1, ref) * thickness;
  }
  return volume;
}

}  // namespace

double hypervolume(std::span<const std::vector<double>> points, std::span<const double> reference) {
  const std::size_t m = reference.size();
  if (m == 0) throw std::invalid_argument("hypervolume: the reference point has no coordinates");
  HvPoints inside;
  inside.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::vector<double>& p = points[i];
    if (p.size() != m) {
      throw std::invalid_argument("hypervolume: point " + std::to_string(i) + " has " + std::to_string(p.size()) +
                                  " objectives, the reference point " + std::to_string(m));
    }
    bool strictly = true;
    for (std::size_t k = 0; k < m && strictly; ++k) strictly = p[k] < reference[k];  // false for NaN
    if (strictly) inside.push_back(p.data());
  }
  return hv_slices(std::move(inside), m, reference.data());
}

}  // namespace quadtune
