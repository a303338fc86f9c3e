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
using Effectiveness = std::array<std::array<float, 4>, 6>;
/// Rows the four motors; columns roll, pitch, yaw, Fx, Fy, Fz.
using Mix = std::array<std::array<float, 6>, 4>;
using Actuators = std::array<float, 4>;
using Control = std::array<float, 6>;

struct AllocationStatus {
  bool torque_achieved = true;
  V3 unallocated_torque;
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
  Actuators allocate(V3 torque, V3 thrust_body, float dt);
  /// The status of the last allocation.
  [[nodiscard]] AllocationStatus status() const;

  void set_previous(const Actuators& u) { previous_ = u; }
  [[nodiscard]] const Effectiveness& effectiveness() const { return E_; }
  [[nodiscard]] const Mix& mix() const { return M_; }
  [[nodiscard]] const Control& scale() const { return scale_; }
  /// Mean of -M(i, Fz): the actuator value per unit of normalised collective thrust.
  [[nodiscard]] double thrust_per_actuator() const;

 private:
  static float gain(const Actuators& d, const Actuators& u, float u_max);
  static void desaturate(Actuators& u, const Actuators& d, bool increase_only, float u_max);

  std::array<RotorGeometry, 4> rotors_{};
  int method_ = 2;
  Effectiveness E_{};
  Mix M_{};
  Control scale_{};
  Control control_{};
  Actuators u_{};
  Actuators previous_{};
};

}  // namespace quadtune::px4
