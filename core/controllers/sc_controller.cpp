#include "core/controllers/sc_controller.hpp"

#include "core/controllers/gain_vector.hpp"

namespace quadtune {

namespace {

// Per channel: position channels in m and s, attitude channels in rad and s.
constexpr std::string_view kK3 = "surface gain [1/s]", kQ = "switching gain [m/s^2 | rad/s^2]",
                           kLbar = "surface slope [1/s]", kAbar = "surface integral gain [1/s^2]";
constexpr GainTable<ScGains, Vec6, ScGains::size> kTable{
    "sc",
    {{{"k3_x", &ScGains::k3, 0, kK3},
      {"k3_y", &ScGains::k3, 1, kK3},
      {"k3_z", &ScGains::k3, 2, kK3},
      {"k3_phi", &ScGains::k3, 3, kK3},
      {"k3_theta", &ScGains::k3, 4, kK3},
      {"k3_psi", &ScGains::k3, 5, kK3},
      {"q_x", &ScGains::q, 0, kQ},
      {"q_y", &ScGains::q, 1, kQ},
      {"q_z", &ScGains::q, 2, kQ},
      {"q_phi", &ScGains::q, 3, kQ},
      {"q_theta", &ScGains::q, 4, kQ},
      {"q_psi", &ScGains::q, 5, kQ},
      {"lbar_x", &ScGains::lbar, 0, kLbar},
      {"lbar_y", &ScGains::lbar, 1, kLbar},
      {"lbar_z", &ScGains::lbar, 2, kLbar},
      {"lbar_phi", &ScGains::lbar, 3, kLbar},
      {"lbar_theta", &ScGains::lbar, 4, kLbar},
      {"lbar_psi", &ScGains::lbar, 5, kLbar},
      {"abar_x", &ScGains::abar, 0, kAbar},
      {"abar_y", &ScGains::abar, 1, kAbar},
      {"abar_z", &ScGains::abar, 2, kAbar},
      {"abar_phi", &ScGains::abar, 3, kAbar},
      {"abar_theta", &ScGains::abar, 4, kAbar},
      {"abar_psi", &ScGains::abar, 5, kAbar}}}};
static_assert(kTable.covers_each_component_once() &&
              sizeof(ScGains) == sizeof(double) * ScGains::size);

}  // namespace

const GainTable<ScGains, Vec6, ScGains::size>& gain_table(GainsTag<ScGains>) { return kTable; }

}  // namespace quadtune
