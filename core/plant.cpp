#include "core/plant.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "core/disturbance.hpp"

namespace quadtune {

RigidStateDerivative Plant::derivative(const RigidState& x, const Wrench& u,
                                       const Vec4& w) const {
  return derivative(x, u, w, EulerTrig(x.eta));
}

}  // namespace quadtune
