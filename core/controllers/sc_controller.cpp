#include "core/controllers/sc_controller.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "core/command_filter.hpp"
#include "core/controllers/gain_vector.hpp"
#include "core/controllers/outer_loop.hpp"
#include "core/sin_cos.hpp"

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
constexpr auto kNames = kTable.names();
constexpr auto kDocs = kTable.docs();

}  // namespace

template <>
const std::array<std::string_view, ScGains::size>& ScGains::names() { return kNames; }
template <>
const std::array<std::string_view, ScGains::size>& ScGains::docs() { return kDocs; }
template <>
Eigen::VectorXd ScGains::to_vector() const { return kTable.to_vector(*this); }
template <>
ScGains ScGains::from_vector(const Eigen::VectorXd& v) { return kTable.from_vector(v); }
template <>
std::optional<std::string> ScGains::validate() const { return kTable.validate(*this); }




}  // namespace quadtune
