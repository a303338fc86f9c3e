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
constexpr std::array<std::string_view, ScGains::size> kNames = {
    "k3_x",   "k3_y",   "k3_z",   "k3_phi",   "k3_theta",   "k3_psi",
    "q_x",    "q_y",    "q_z",    "q_phi",    "q_theta",    "q_psi",
    "lbar_x", "lbar_y", "lbar_z", "lbar_phi", "lbar_theta", "lbar_psi",
    "abar_x", "abar_y", "abar_z", "abar_phi", "abar_theta", "abar_psi"};
}  // namespace

const std::array<std::string_view, ScGains::size>& ScGains::names() { return kNames; }

Eigen::VectorXd ScGains::to_vector() const {
  Eigen::VectorXd v(size);
  v << k3, q, lbar, abar;
  return v;
}

ScGains ScGains::from_vector(const Eigen::VectorXd& v) {
  require_gain_count("sc", size, v);
  ScGains g;
  g.k3 = v.segment<6>(0);
  g.q = v.segment<6>(6);
  g.lbar = v.segment<6>(12);
  g.abar = v.segment<6>(18);
  return g;
}

std::optional<std::string> ScGains::validate() const {
  return check_gain_vector("sc", kNames, to_vector());
}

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
