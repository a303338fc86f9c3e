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

ControlAllocator::ControlAllocator(const std::array<RotorGeometry, 4>& rotors, int method)
    : rotors_(rotors), method_(method), E_(effectiveness_of(rotors)), M_(pseudo_inverse(E_)) {
  // Normalise so that a unit roll, pitch or yaw command spends the actuators alike on any
  // geometry (PX4's "normalise RPY" for multirotors).
  auto col = [&](int j, int i) -> float& { return M_[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]; };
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
  scale_[0] = rp;
  scale_[1] = rp;
  // The yaw scale is the signed maximum over every actuator slot PX4 has (16, the unused ones 0).
  float yaw_max = 0.f;
  for (int i = 0; i < 4; ++i) yaw_max = std::fmax(yaw_max, col(2, i));
  scale_[2] = yaw_max;
  auto mean_abs = [&](int j) {
    float sum = 0.f;
    int n = 0;
    for (int i = 0; i < 4; ++i) {
      sum += std::fabs(col(j, i));
      if (std::fabs(col(j, i)) > kFltEpsilon) ++n;
    }
    return n > 0 ? sum / static_cast<float>(n) : 0.f;
  };
  scale_[5] = mean_abs(5);
  scale_[3] = mean_abs(3) > 0.f ? mean_abs(3) : scale_[5];
  scale_[4] = mean_abs(4) > 0.f ? mean_abs(4) : scale_[5];
  for (int j = 0; j < 6; ++j) {
    const float s = scale_[static_cast<std::size_t>(j)];
    const bool apply = (j < 2 && scale_[0] > kFltEpsilon) || (j == 2 && scale_[2] > kFltEpsilon) ||
                       (j >= 3 && scale_[3] > kFltEpsilon);
    if (!apply) continue;
    for (int i = 0; i < 4; ++i) col(j, i) = col(j, i) / s;
  }
  for (auto& row : M_)
    for (float& v : row)
      if (std::fabs(v) < 1e-3f) v = 0.f;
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
  for (const auto& row : M_) sum += -static_cast<double>(row[5]);
  return sum / 4.0;
}

float ControlAllocator::gain(const Actuators& d, const Actuators& u, float u_max) {
  float k_lo = 0.f, k_hi = 0.f;
  for (std::size_t i = 0; i < 4; ++i) {
    // A weak direction would need a huge gain to desaturate with; PX4 skips it.
    if (std::fabs(d[i]) < 0.2f) continue;
    if (u[i] < 0.f) {
      const float k = (0.f - u[i]) / d[i];
      k_lo = std::fmin(k_lo, k);
      k_hi = std::fmax(k_hi, k);
    }
    if (u[i] > u_max) {
      const float k = (u_max - u[i]) / d[i];
      k_lo = std::fmin(k_lo, k);
      k_hi = std::fmax(k_hi, k);
    }
  }
  return k_lo + k_hi;
}

void ControlAllocator::desaturate(Actuators& u, const Actuators& d, bool increase_only, float u_max) {
  float k = gain(d, u, u_max);
  if (increase_only && k < 0.f) return;
  for (std::size_t i = 0; i < 4; ++i) u[i] += k * d[i];
  // A second, half step settles a desaturation that moved another actuator out of range.
  k = 0.5f * gain(d, u, u_max);
  for (std::size_t i = 0; i < 4; ++i) u[i] += k * d[i];
}

Actuators ControlAllocator::allocate(V3 torque, V3 thrust_body, float dt) {
  control_ = {torque.x, torque.y, torque.z, thrust_body.x, thrust_body.y, thrust_body.z};
  const Control& c = control_;
  Actuators u{};
  if (method_ == 0) {
    for (std::size_t i = 0; i < 4; ++i) {
      float s = 0.f;
      for (std::size_t j = 0; j < 6; ++j) s += M_[i][j] * c[j];
      u[i] = s;
    }
  } else {
    Actuators fz{}, roll{}, pitch{}, yaw{};
    for (std::size_t i = 0; i < 4; ++i) {
      u[i] = 0.f + M_[i][0] * c[0] + M_[i][1] * c[1] + M_[i][3] * c[3] + M_[i][4] * c[4] + M_[i][5] * c[5];
      roll[i] = M_[i][0];
      pitch[i] = M_[i][1];
      yaw[i] = M_[i][2];
      fz[i] = M_[i][5];
    }
    desaturate(u, fz, true, 1.f);
    desaturate(u, roll, false, 1.f);
    desaturate(u, pitch, false, 1.f);
    for (std::size_t i = 0; i < 4; ++i) u[i] += M_[i][2] * c[2];
    // Some yaw authority is kept at full thrust: yaw may push the upper bound by 15 %.
    desaturate(u, yaw, false, 1.f + 0.15f);
    desaturate(u, fz, true, 1.f);
  }
  const float dt_a = clampf(dt, 2e-4f, 0.02f);
  for (std::size_t i = 0; i < 4; ++i) {
    const float slew = rotors_[i].slew;
    if (slew > kFltEpsilon) {
      const float delta = dt_a * (1.f - 0.f) / slew;
      u[i] = clampf(u[i], previous_[i] - delta, previous_[i] + delta);
    }
    u[i] = clampf(u[i], 0.f, 1.f);
  }
  previous_ = u;
  u_ = u;
  return u;
}

AllocationStatus ControlAllocator::status() const {
  AllocationStatus s;
  float un[3];
  for (std::size_t k = 0; k < 3; ++k) {
    float e = 0.f;
    for (std::size_t i = 0; i < 4; ++i) e += E_[k][i] * u_[i];
    un[k] = control_[k] - e * scale_[k];
  }
  s.unallocated_torque = {un[0], un[1], un[2]};
  s.torque_achieved = un[0] * un[0] + un[1] * un[1] + un[2] * un[2] < 1e-6f;
  return s;
}

}  // namespace quadtune::px4
