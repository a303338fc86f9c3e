#include "core/controllers/wc_controller.hpp"

#include <cmath>

#include "core/command_filter.hpp"
#include "core/controllers/gain_vector.hpp"
#include "core/controllers/outer_loop.hpp"
#include "core/sin_cos.hpp"

namespace quadtune {

namespace {
constexpr std::array<std::string_view, WcGains::size> kNames = {
    "kpx", "kix", "kdx", "kpy", "kiy", "kdy", "kpz", "kiz", "kdz",
    "kp_phi", "kd_phi", "kp_theta", "kd_theta", "kp_psi", "kd_psi"};
}  // namespace

const std::array<std::string_view, WcGains::size>& WcGains::names() { return kNames; }

Eigen::VectorXd WcGains::to_vector() const {
  Eigen::VectorXd v(size);
  v << kp.x(), ki.x(), kd.x(), kp.y(), ki.y(), kd.y(), kp.z(), ki.z(), kd.z(),
       kp_att.x(), kd_att.x(), kp_att.y(), kd_att.y(), kp_att.z(), kd_att.z();
  return v;
}

WcGains WcGains::from_vector(const Eigen::VectorXd& v) {
  require_gain_count("wc", size, v);
  WcGains g;
  for (int a = 0; a < 3; ++a) {
    g.kp[a] = v[3 * a];
    g.ki[a] = v[3 * a + 1];
    g.kd[a] = v[3 * a + 2];
    g.kp_att[a] = v[9 + 2 * a];
    g.kd_att[a] = v[9 + 2 * a + 1];
  }
  return g;
}

std::optional<std::string> WcGains::validate() const {
  return check_gain_vector("wc", kNames, to_vector());
}

WcController::WcController(const WcGains& gains, const ControllerContext& context)
    : g_(gains), ctx_(context) {
  check_controller_inputs(g_.validate(), ctx_);
}

ControllerOutput WcController::compute(const Measurement& y, const Reference& ref,
                                       const ControllerState& s, const EulerTrig& trig_y) const {
  const QuadParams& p = ctx_.nominal;
  const ControllerOptions& o = ctx_.options;
  ControllerOutput out;

  const PositionErrors e = position_errors(y, ref);
  const Vec3 u = g_.kp.cwiseProduct(e.e_r) + g_.ki.cwiseProduct(s.xi) + g_.kd.cwiseProduct(e.e_v);
  finish_outer_loop(yaw_frame(u.x(), u.y(), sin_cos(ref.psi)), e.e_r, s, o, out);

  const double cf = trig_y.cf, ct = trig_y.ct;
  out.command.F =
      apply_thrust_floor(p.m * p.g / (cf * ct) + u.z(), thrust_floor_force(ctx_), o, out);

  const DesiredAttitude d = desired_attitude(s, out.att_d_ddot, ref);
  out.command.tau_B = g_.kp_att.cwiseProduct(d.eta - y.eta) - g_.kd_att.cwiseProduct(y.eta_dot);
  // WC has no attitude integrator; its state stays at zero.
  out.xi_eta_dot.setZero();
  return out;
}

}  // namespace quadtune
