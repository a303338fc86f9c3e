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

const std::array<std::string_view, ScGains::size>& ScGains::names() { return kNames; }
const std::array<std::string_view, ScGains::size>& ScGains::docs() { return kDocs; }
Eigen::VectorXd ScGains::to_vector() const { return kTable.to_vector(*this); }
ScGains ScGains::from_vector(const Eigen::VectorXd& v) { return kTable.from_vector(v); }
std::optional<std::string> ScGains::validate() const { return kTable.validate(*this); }

ScController::ScController(const ScGains& gains, const ControllerContext& context)
    : g_(gains), ctx_(context), I_hat_(context.nominal.inertia()) {
  check_controller_inputs(g_.validate(), ctx_);
}

double ScController::sgn(double s) const {
  const double w = ctx_.options.sign_boundary;
  if (w > 0.0) return std::clamp(s / w, -1.0, 1.0);
  return static_cast<double>((s > 0.0) - (s < 0.0));
}

ControllerOutput ScController::compute(const Measurement& y, const Reference& ref,
                                       const ControllerState& s, const EulerTrig& trig_y) const {
  const QuadParams& p = ctx_.nominal;
  const ControllerOptions& o = ctx_.options;
  ControllerOutput out;

  // Position channels j = 0..2: they set the attitude command, so they come first.
  const PositionErrors e = position_errors(y, ref);
  Vec3 v_r;
  for (int j = 0; j < 3; ++j) {
    const double sj = e.e_v[j] + g_.lbar[j] * e.e_r[j] + g_.abar[j] * s.xi[j];
    v_r[j] = ref.acc[j] + g_.lbar[j] * e.e_v[j] + g_.abar[j] * e.e_r[j] + g_.k3[j] * sj +
             g_.q[j] * sgn(sj);
  }
  const double w = apply_thrust_floor(v_r.z() + p.g, thrust_floor_acceleration(ctx_), o, out);
  out.command.F = p.m * std::sqrt(v_r.x() * v_r.x() + v_r.y() * v_r.y() + w * w);
  // SC uses the measured yaw where the others use psi_d (docs/controllers.md).
  const SinCos yaw{trig_y.ss, trig_y.cs};
  finish_outer_loop(attitude_from_force(Vec3(v_r.x(), v_r.y(), w), yaw), e.e_r, s, o, out);

  // Attitude channels j = 3..5.
  const DesiredAttitude d = desired_attitude(s, out.att_d_ddot, ref);
  const Vec3 e_o = d.eta - y.eta;
  const Vec3 e_o_dot = d.eta_dot - y.eta_dot;
  Vec3 v_o;
  for (int j = 0; j < 3; ++j) {
    const int c = 3 + j;
    const double sj = e_o_dot[j] + g_.lbar[c] * e_o[j] + g_.abar[c] * s.xi_eta[j];
    v_o[j] = d.eta_ddot[j] + g_.lbar[c] * e_o_dot[j] + g_.abar[c] * e_o[j] + g_.k3[c] * sj +
             g_.q[c] * sgn(sj);
  }
  const Vec3 Iz = I_hat_ * y.zeta_B;
  out.command.tau_B =
      I_hat_ * (trig_y.W() * v_o + trig_y.W_dot(y.eta_dot) * y.eta_dot) + y.zeta_B.cross(Iz);
  out.xi_eta_dot = e_o;
  return out;
}

}  // namespace quadtune
