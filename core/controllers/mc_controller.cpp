#include "core/controllers/mc_controller.hpp"

#include <cmath>

#include "core/command_filter.hpp"
#include "core/controllers/gain_vector.hpp"
#include "core/controllers/outer_loop.hpp"
#include "core/sin_cos.hpp"

namespace quadtune {

namespace {
constexpr std::array<std::string_view, McGains::size> kNames = {
    "kp_x", "kp_y", "kp_z", "ki_x", "ki_y", "ki_z", "kd_x", "kd_y", "kd_z",
    "kpo_phi", "kpo_theta", "kpo_psi", "kio_phi", "kio_theta", "kio_psi",
    "kdo_phi", "kdo_theta", "kdo_psi"};
}  // namespace

const std::array<std::string_view, McGains::size>& McGains::names() { return kNames; }

Eigen::VectorXd McGains::to_vector() const {
  Eigen::VectorXd v(size);
  v << kp, ki, kd, kpo, kio, kdo;
  return v;
}

McGains McGains::from_vector(const Eigen::VectorXd& v) {
  require_gain_count("mc", size, v);
  McGains g;
  g.kp = v.segment<3>(0);
  g.ki = v.segment<3>(3);
  g.kd = v.segment<3>(6);
  g.kpo = v.segment<3>(9);
  g.kio = v.segment<3>(12);
  g.kdo = v.segment<3>(15);
  return g;
}

std::optional<std::string> McGains::validate() const {
  return check_gain_vector("mc", kNames, to_vector());
}

McController::McController(const McGains& gains, const ControllerContext& context)
    : g_(gains), ctx_(context), I_hat_(context.nominal.inertia()) {
  check_controller_inputs(g_.validate(), ctx_);
}

ControllerOutput McController::compute(const Measurement& y, const Reference& ref,
                                       const ControllerState& s, const EulerTrig& /*trig_y*/) const {
  const QuadParams& p = ctx_.nominal;
  const ControllerOptions& o = ctx_.options;
  ControllerOutput out;

  const PositionErrors e = position_errors(y, ref);
  const Vec3 a_c = ref.acc + g_.kd.cwiseProduct(e.e_v) + g_.kp.cwiseProduct(e.e_r) +
                   g_.ki.cwiseProduct(s.xi);
  finish_outer_loop(yaw_frame(a_c.x(), a_c.y(), sin_cos(ref.psi)) / p.g, e.e_r, s, o, out);
  out.command.F = apply_thrust_floor(p.m * (p.g + a_c.z()), thrust_floor_force(ctx_), o, out);

  const DesiredAttitude d = desired_attitude(s, out.att_d_ddot, ref);
  const Vec3 e_o = d.eta - y.eta;
  // The nominal inertia is diagonal (QuadParams::inertia()): a product per axis.
  out.command.tau_B = I_hat_.diagonal().cwiseProduct(d.eta_ddot + g_.kpo.cwiseProduct(e_o) +
                                g_.kio.cwiseProduct(s.xi_eta) +
                                g_.kdo.cwiseProduct(d.eta_dot - y.eta_dot));
  out.xi_eta_dot = e_o;
  return out;
}

}  // namespace quadtune
