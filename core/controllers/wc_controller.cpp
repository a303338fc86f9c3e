#include "core/controllers/wc_controller.hpp"

#include "core/controllers/gain_vector.hpp"

namespace quadtune {

namespace {

// x and y gains act on the tilt angle [rad], z gains on the thrust [N].
constexpr std::string_view kP = "position P [rad/m | N/m]",
                           kI = "position I [rad/(m s) | N/(m s)]",
                           kD = "position D [rad s/m | N s/m]", kPatt = "attitude P [N m/rad]",
                           kDatt = "attitude D [N m s/rad]";
// Grouped by axis, as the paper lists them (not by member).
constexpr GainTable<WcGains, Vec3, WcGains::size> kTable{
    "wc",
    {{{"kpx", &WcGains::kp, 0, kP},
      {"kix", &WcGains::ki, 0, kI},
      {"kdx", &WcGains::kd, 0, kD},
      {"kpy", &WcGains::kp, 1, kP},
      {"kiy", &WcGains::ki, 1, kI},
      {"kdy", &WcGains::kd, 1, kD},
      {"kpz", &WcGains::kp, 2, kP},
      {"kiz", &WcGains::ki, 2, kI},
      {"kdz", &WcGains::kd, 2, kD},
      {"kp_phi", &WcGains::kp_att, 0, kPatt},
      {"kd_phi", &WcGains::kd_att, 0, kDatt},
      {"kp_theta", &WcGains::kp_att, 1, kPatt},
      {"kd_theta", &WcGains::kd_att, 1, kDatt},
      {"kp_psi", &WcGains::kp_att, 2, kPatt},
      {"kd_psi", &WcGains::kd_att, 2, kDatt}}}};
static_assert(kTable.covers_each_component_once() &&
              sizeof(WcGains) == sizeof(double) * WcGains::size);

}  // namespace

const GainTable<WcGains, Vec3, WcGains::size>& gain_table(GainsTag<WcGains>) { return kTable; }

}  // namespace quadtune
