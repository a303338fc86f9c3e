#pragma once
// PX4's control allocation for a quadrotor (docs/px4.md#allocation): the effectiveness matrix
// from the rotor geometry PX4 believes (CA_ROTOR*), its pseudo-inverse normalised per axis, the
// sequential desaturation that gives up thrust before roll and pitch and yaw before either,
// the slew limit and the clip; and the status the rate controller's anti-windup reads.
#include <array>
#include <optional>
#include <string>

#include "core/px4/float_math.hpp"

namespace quadtune::px4 {

struct RotorGeometry {
  V3 position;                   ///< CA_ROTORi_PX/PY/PZ [m]
  V3 axis{0.f, 0.f, -1.f};       ///< CA_ROTORi_AX/AY/AZ
  float ct = 6.5f;               ///< CA_ROTORi_CT
  float km = 0.05f;              ///< CA_ROTORi_KM
  float slew = 0.f;              ///< CA_Ri_SLEW [s]
};

/// Rows roll, pitch, yaw, Fx, Fy, Fz; columns the four motors.
template <class F>
using EffectivenessOf = std::array<std::array<F, 4>, 6>;
/// Rows the four motors; columns roll, pitch, yaw, Fx, Fy, Fz.
template <class F>
using MixOf = std::array<std::array<F, 6>, 4>;
template <class F>
using ActuatorsOf = std::array<F, 4>;
template <class F>
using ControlOf = std::array<F, 6>;
using Effectiveness = EffectivenessOf<float>;
using Mix = MixOf<float>;
using Actuators = ActuatorsOf<float>;
using Control = ControlOf<float>;

template <class F>
struct AllocationStatusOf {
  Mask<F> torque_achieved = mask_all<F>(true);
  Vec3<F> unallocated_torque;
};
using AllocationStatus = AllocationStatusOf<float>;

/// The allocation itself, once the matrices are known: generic over the float type F (float,
/// or Lanes<W, float>: each lane its own geometry, method and slew). ControlAllocator builds
/// the float one; a lane one gathers its lanes from float ones (set_lane).
template <class F>
class AllocationOf {
 public:
  AllocationOf() = default;
  AllocationOf(const EffectivenessOf<F>& E, const MixOf<F>& M, const ControlOf<F>& scale,
               const ActuatorsOf<F>& slew, Mask<F> pseudo_inverse_only)
      : E_(E), M_(M), scale_(scale), slew_(slew), clip_only_(pseudo_inverse_only) {}

  /// Lane i from a float allocation (F = Lanes<W, float>).
  void set_lane(int i, const AllocationOf<float>& one) {
    for (std::size_t r = 0; r < 6; ++r)
      for (std::size_t c = 0; c < 4; ++c) {
        E_[r][c].set(i, one.E_[r][c]);
        M_[c][r].set(i, one.M_[c][r]);
      }
    for (std::size_t j = 0; j < 6; ++j) {
      scale_[j].set(i, one.scale_[j]);
      control_[j].set(i, one.control_[j]);
    }
    for (std::size_t k = 0; k < 4; ++k) {
      slew_[k].set(i, one.slew_[k]);
      u_[k].set(i, one.u_[k]);
      previous_[k].set(i, one.previous_[k]);
    }
    clip_only_.set(i, one.clip_only_);
  }

  /// One allocation of torque (normalised) and body thrust; `dt` is the time since the last one.
  ActuatorsOf<F> allocate(Vec3<F> torque, Vec3<F> thrust_body, F dt) {
    control_ = {torque.x, torque.y, torque.z, thrust_body.x, thrust_body.y, thrust_body.z};
    const ControlOf<F>& c = control_;
    // CA_METHOD 0: the pseudo-inverse, clipped below.
    ActuatorsOf<F> clipped;
    for (std::size_t i = 0; i < 4; ++i) {
      F s = 0.f;
      for (std::size_t j = 0; j < 6; ++j) s = s + M_[i][j] * c[j];
      clipped[i] = s;
    }
    // CA_METHOD 1 and 2: sequential desaturation.
    ActuatorsOf<F> u, fz, roll, pitch, yaw;
    for (std::size_t i = 0; i < 4; ++i) {
      u[i] = F(0.f) + M_[i][0] * c[0] + M_[i][1] * c[1] + M_[i][3] * c[3] + M_[i][4] * c[4] + M_[i][5] * c[5];
      roll[i] = M_[i][0];
      pitch[i] = M_[i][1];
      yaw[i] = M_[i][2];
      fz[i] = M_[i][5];
    }
    desaturate(u, fz, true, F(1.f));
    desaturate(u, roll, false, F(1.f));
    desaturate(u, pitch, false, F(1.f));
    for (std::size_t i = 0; i < 4; ++i) u[i] = u[i] + M_[i][2] * c[2];
    // Some yaw authority is kept at full thrust: yaw may push the upper bound by 15 %.
    desaturate(u, yaw, false, F(1.f + 0.15f));
    desaturate(u, fz, true, F(1.f));
    for (std::size_t i = 0; i < 4; ++i) u[i] = select(clip_only_, clipped[i], u[i]);

    const F dt_a = clampf(dt, 2e-4f, 0.02f);
    for (std::size_t i = 0; i < 4; ++i) {
      const F delta = dt_a * F(1.f - 0.f) / slew_[i];
      u[i] = select(slew_[i] > F(kFltEpsilon), clampf(u[i], previous_[i] - delta, previous_[i] + delta), u[i]);
      u[i] = clampf(u[i], 0.f, 1.f);
    }
    previous_ = u;
    u_ = u;
    return u;
  }

  /// The status of the last allocation.
  [[nodiscard]] AllocationStatusOf<F> status() const {
    AllocationStatusOf<F> s;
    F un[3];
    for (std::size_t k = 0; k < 3; ++k) {
      F e = 0.f;
      for (std::size_t i = 0; i < 4; ++i) e = e + E_[k][i] * u_[i];
      un[k] = control_[k] - e * scale_[k];
    }
    s.unallocated_torque = {un[0], un[1], un[2]};
    s.torque_achieved = un[0] * un[0] + un[1] * un[1] + un[2] * un[2] < F(1e-6f);
    return s;
  }

  void set_previous(const ActuatorsOf<F>& u) { previous_ = u; }
  [[nodiscard]] const EffectivenessOf<F>& effectiveness() const { return E_; }
  [[nodiscard]] const MixOf<F>& mix() const { return M_; }
  [[nodiscard]] const ControlOf<F>& scale() const { return scale_; }

 private:
  template <class>
  friend class AllocationOf;

  static F gain(const ActuatorsOf<F>& d, const ActuatorsOf<F>& u, F u_max) {
    F k_lo = 0.f, k_hi = 0.f;
    for (std::size_t i = 0; i < 4; ++i) {
      // A weak direction would need a huge gain to desaturate with; PX4 skips it.
      const Mask<F> strong = !(abs_of(d[i]) < F(0.2f));
      const Mask<F> below = strong && u[i] < F(0.f);
      const F k_below = (F(0.f) - u[i]) / d[i];
      k_lo = select(below, fmin_of(k_lo, k_below), k_lo);
      k_hi = select(below, fmax_of(k_hi, k_below), k_hi);
      const Mask<F> above = strong && u[i] > u_max;
      const F k_above = (u_max - u[i]) / d[i];
      k_lo = select(above, fmin_of(k_lo, k_above), k_lo);
      k_hi = select(above, fmax_of(k_hi, k_above), k_hi);
    }
    return k_lo + k_hi;
  }

  static void desaturate(ActuatorsOf<F>& u, const ActuatorsOf<F>& d, bool increase_only, F u_max) {
    const ActuatorsOf<F> before = u;
    F k = gain(d, u, u_max);
    for (std::size_t i = 0; i < 4; ++i) u[i] = u[i] + k * d[i];
    // A second, half step settles a desaturation that moved another actuator out of range.
    const F k2 = F(0.5f) * gain(d, u, u_max);
    for (std::size_t i = 0; i < 4; ++i) u[i] = u[i] + k2 * d[i];
    if (increase_only) {
      const Mask<F> skip = k < F(0.f);
      for (std::size_t i = 0; i < 4; ++i) u[i] = select(skip, before[i], u[i]);
    }
  }

  EffectivenessOf<F> E_{};
  MixOf<F> M_{};
  ControlOf<F> scale_{};
  ActuatorsOf<F> slew_{};
  Mask<F> clip_only_ = mask_all<F>(false);
  ControlOf<F> control_{};
  ActuatorsOf<F> u_{};
  ActuatorsOf<F> previous_{};
};

class ControlAllocator {
 public:
  ControlAllocator() = default;
  /// `method` is CA_METHOD (0 pseudo-inverse with clipping, 1 and 2 sequential desaturation).
  ControlAllocator(const std::array<RotorGeometry, 4>& rotors, int method);

  /// Empty when the geometry gives a pseudo-inverse that controls roll, pitch, yaw and thrust;
  /// otherwise why not.
  [[nodiscard]] static std::optional<std::string> check_geometry(const std::array<RotorGeometry, 4>& rotors);

  /// One allocation of torque (normalised) and body thrust; `dt` is the time since the last one.
  Actuators allocate(V3 torque, V3 thrust_body, float dt) { return run_.allocate(torque, thrust_body, dt); }
  /// The status of the last allocation.
  [[nodiscard]] AllocationStatus status() const { return run_.status(); }

  void set_previous(const Actuators& u) { run_.set_previous(u); }
  [[nodiscard]] const Effectiveness& effectiveness() const { return run_.effectiveness(); }
  [[nodiscard]] const Mix& mix() const { return run_.mix(); }
  [[nodiscard]] const Control& scale() const { return run_.scale(); }
  /// The allocation with its state, to run (or to gather into lanes).
  [[nodiscard]] const AllocationOf<float>& allocation() const { return run_; }
  [[nodiscard]] AllocationOf<float>& allocation() { return run_; }
  /// Mean of -M(i, Fz): the actuator value per unit of normalised collective thrust.
  [[nodiscard]] double thrust_per_actuator() const;

 private:
  AllocationOf<float> run_;
};

}  // namespace quadtune::px4
