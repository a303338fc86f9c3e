#include "core/px4/control_allocation.hpp"

#include <cmath>

#include <Eigen/Dense>

namespace quadtune::px4 {

namespace {

Effectiveness effectiveness_of(const std::array<RotorGeometry, 4>& rotors) {
  Effectiveness E{};
  for (int i = 0; i < 4; ++i) {
    const RotorGeometry& r = rotors[static_cast<std::size_t>(i)];
    const V3 a = normalized(r.axis);
    const V3 moment = r.ct * cross(r.position, a) - r.ct * r.km * a;
    const V3 thrust = r.ct * a;
    for (int k = 0; k < 3; ++k) {
      E[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] = moment[k];
      E[static_cast<std::size_t>(k + 3)][static_cast<std::size_t>(i)] = thrust[k];
    }
  }
  // Rows too weak to matter are dropped, as PX4 does before inverting.
  for (auto& row : E) {
    bool weak = true;
    for (float v : row) weak = weak && std::fabs(v) <= 0.05f;
    if (weak) row.fill(0.f);
  }
  return E;
}

// The Moore-Penrose pseudo-inverse, computed in double and rounded to float: PX4 computes it
// in float, and the two agree to float rounding (docs/px4.md#allocation).
Mix pseudo_inverse(const Effectiveness& E) {
  Eigen::Matrix<double, 6, 4> A;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 4; ++c) A(r, c) = E[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
  const Eigen::Matrix<double, 4, 6> P = A.completeOrthogonalDecomposition().pseudoInverse();
  Mix M{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 6; ++c) M[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)] = static_cast<float>(P(r, c));
  return M;
}

}  // namespace

ControlAllocator::ControlAllocator(const std::array<RotorGeometry, 4>& rotors, int method) {
  const Effectiveness E = effectiveness_of(rotors);
  Mix M = pseudo_inverse(E);
  Control scale{};
  // Normalise so that a unit roll, pitch or yaw command spends the actuators alike on any
  // geometry (PX4's "normalise RPY" for multirotors).
  auto col = [&](int j, int i) -> float& { return M[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]; };
  int n_roll = 0, n_pitch = 0;
  float roll_sq = 0.f, pitch_sq = 0.f;
  for (int i = 0; i < 4; ++i) {
    if (std::fabs(col(0, i)) > 1e-3f) ++n_roll;
    if (std::fabs(col(1, i)) > 1e-3f) ++n_pitch;
    roll_sq += col(0, i) * col(0, i);
    pitch_sq += col(1, i) * col(1, i);
  }
  float roll_scale = 1.f, pitch_scale = 1.f;
  if (n_roll > 0) roll_scale = std::sqrt(roll_sq / (static_cast<float>(n_roll) / 2.f));
  if (n_pitch > 0) pitch_scale = std::sqrt(pitch_sq / (static_cast<float>(n_pitch) / 2.f));
  const float rp = std::fmax(roll_scale, pitch_scale);
  scale[0] = rp;
  scale[1] = rp;
  // The yaw scale is the signed maximum over every actuator slot PX4 has (16, the unused ones 0).
  float yaw_max = 0.f;
  for (int i = 0; i < 4; ++i) yaw_max = std::fmax(yaw_max, col(2, i));
  scale[2] = yaw_max;
  auto mean_abs = [&](int j) {
    float sum = 0.f;
    int n = 0;
    for (int i = 0; i < 4; ++i) {
      sum += std::fabs(col(j, i));
      if (std::fabs(col(j, i)) > kFltEpsilon) ++n;
    }
    return n > 0 ? sum / static_cast<float>(n) : 0.f;
  };
  scale[5] = mean_abs(5);
  scale[3] = mean_abs(3) > 0.f ? mean_abs(3) : scale[5];
  scale[4] = mean_abs(4) > 0.f ? mean_abs(4) : scale[5];
  for (int j = 0; j < 6; ++j) {
    const float s = scale[static_cast<std::size_t>(j)];
    const bool apply = (j < 2 && scale[0] > kFltEpsilon) || (j == 2 && scale[2] > kFltEpsilon) ||
                       (j >= 3 && scale[3] > kFltEpsilon);
    if (!apply) continue;
    for (int i = 0; i < 4; ++i) col(j, i) = col(j, i) / s;
  }
  for (auto& row : M)
    for (float& v : row)
      if (std::fabs(v) < 1e-3f) v = 0.f;
  Actuators slew{};
  for (std::size_t i = 0; i < 4; ++i) slew[i] = rotors[i].slew;
  run_ = AllocationOf<float>(E, M, scale, slew, method == 0);
}

std::optional<std::string> ControlAllocator::check_geometry(const std::array<RotorGeometry, 4>& rotors) {
  const Effectiveness E = effectiveness_of(rotors);
  Eigen::Matrix4d A;
  const int rows[4] = {0, 1, 2, 5};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) A(r, c) = E[static_cast<std::size_t>(rows[r])][static_cast<std::size_t>(c)];
  const Eigen::FullPivLU<Eigen::Matrix4d> lu(A);
  if (lu.rank() < 4)
    return "the rotor geometry (CA_ROTOR0..3_PX/PY/PZ/AX/AY/AZ/CT/KM) cannot control roll, pitch, yaw and "
           "thrust independently (its effectiveness matrix has rank " +
           std::to_string(lu.rank()) + " of 4); check the rotor positions and the signs of CA_ROTORi_KM";
  return std::nullopt;
}

double ControlAllocator::thrust_per_actuator() const {
  double sum = 0.0;
  for (const auto& row : mix()) sum += -static_cast<double>(row[5]);
  return sum / 4.0;
}

}  // namespace quadtune::px4
