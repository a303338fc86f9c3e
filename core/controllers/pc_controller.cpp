#include "core/controllers/pc_controller.hpp"

#include <algorithm>
#include <cmath>

#include "core/command_filter.hpp"
#include "core/controllers/attitude_trig.hpp"
#include "core/controllers/gain_vector.hpp"

namespace quadtune {

namespace {

constexpr std::array<std::string_view, PcGains::size> kNames = {
    "kp_x", "kp_y", "kp_z", "kd_x", "kd_y", "kd_z", "ki_x", "ki_y", "ki_z",
    "lambda_phi", "lambda_theta", "lambda_psi", "k_phi", "k_theta", "k_psi"};

/// M_o = W^T I W and C_kj = sum_i 1/2 (dM_kj/deta_i + dM_ki/deta_j - dM_ij/deta_k) eta_dot_i,
/// as core/euler_lagrange.cpp, but from trigonometry already taken.
void euler_lagrange(const Mat3& I, const AttitudeTrig& tr, const Vec3& eta_dot, Mat3& M,
                    Mat3& C) {
  const Mat3 W = tr.W();
  const Mat3 IW = I * W;
  M = W.transpose() * IW;
  Mat3 dM[3];
  for (int i = 0; i < 2; ++i) {
    const Mat3 A = tr.W_partial(i).transpose() * IW;
    dM[i] = A + A.transpose();
  }
  dM[2].setZero();
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j) {
      double c = 0.0;
      for (int i = 0; i < 3; ++i)
        c += 0.5 * (dM[i](k, j) + dM[j](k, i) - dM[k](i, j)) * eta_dot[i];
      C(k, j) = c;
    }
}

}  // namespace

const std::array<std::string_view, PcGains::size>& PcGains::names() { return kNames; }

Eigen::VectorXd PcGains::to_vector() const {
  Eigen::VectorXd v(size);
  v << kp, kd, ki, lambda, k;
  return v;
}

PcGains PcGains::from_vector(const Eigen::VectorXd& v) {
  require_gain_count("pc", size, v);
  PcGains g;
  g.kp = v.segment<3>(0);
  g.kd = v.segment<3>(3);
  g.ki = v.segment<3>(6);
  g.lambda = v.segment<3>(9);
  g.k = v.segment<3>(12);
  return g;
}

std::optional<std::string> PcGains::validate() const {
  return check_gain_vector("pc", kNames, to_vector());
}

PcController::PcController(const PcGains& gains, const ControllerContext& context)
    : g_(gains), ctx_(context), I_hat_(context.nominal.inertia()) {
  throw_if_invalid(g_.validate());
  throw_if_invalid(ctx_.options.validate());
  throw_if_invalid(ctx_.nominal.validate());
}

ControllerOutput PcController::compute(const Measurement& y, const Reference& ref,
                                       const ControllerState& s) const {
  const QuadParams& p = ctx_.nominal;
  const ControllerOptions& o = ctx_.options;
  ControllerOutput out;

  // Outer loop.
  const Vec3 e_r = ref.pos - y.r_I;
  const Vec3 e_v = ref.vel - y.v_I;
  Vec3 f_p = p.m * ref.acc + g_.kp.cwiseProduct(e_r) + g_.kd.cwiseProduct(e_v) +
             g_.ki.cwiseProduct(s.xi);
  f_p.z() += p.m * p.g;
  const double f_min = o.thrust_floor_factor * p.m * p.g;
  if (o.thrust_floor && f_p.z() < f_min) {
    f_p.z() = f_min;
    out.thrust_floor_active = true;
  }
  const double spd = std::sin(ref.psi), cpd = std::cos(ref.psi);
  const double a = spd * f_p.x() - cpd * f_p.y();
  const Vec2 att_raw(std::atan(a / f_p.z()),
                     std::atan((cpd * f_p.x() + spd * f_p.y()) / std::sqrt(a * a + f_p.z() * f_p.z())));
  const TiltLimited tilt = limit_tilt(att_raw, o);
  out.att_cmd = tilt.att_cmd;
  out.tilt_limit_active = tilt.active;
  out.att_d_ddot = command_filter_acceleration(out.att_cmd, s.att_d, s.att_d_dot, o.filter_wn);
  out.xi_dot = e_r;

  const AttitudeTrig tr(y.eta);
  out.command.F = f_p.z() / (tr.cf * tr.ct);

  // Inner loop.
  const DesiredAttitude d = desired_attitude(s, out.att_d_ddot, ref);
  const Vec3 e_eta = d.eta - y.eta;
  const Vec3 e_eta_dot = d.eta_dot - y.eta_dot;
  const Vec3 surface = e_eta_dot + g_.lambda.cwiseProduct(e_eta);
  Mat3 M, C;
  euler_lagrange(I_hat_, tr, y.eta_dot, M, C);
  const Vec3 tau_o = M * (d.eta_ddot + g_.lambda.cwiseProduct(e_eta_dot)) +
                     C * (d.eta_dot + g_.lambda.cwiseProduct(e_eta)) + g_.k.cwiseProduct(surface);
  out.command.tau_B = tr.W_inverse().transpose() * tau_o;
  // PC has no attitude integrator; its state stays at zero.
  out.xi_eta_dot.setZero();
  return out;
}

}  // namespace quadtune
