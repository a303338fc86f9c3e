#include "core/controllers/pc_controller.hpp"

#include <algorithm>
#include <cmath>

#include "core/command_filter.hpp"
#include "core/controllers/gain_vector.hpp"
#include "core/controllers/outer_loop.hpp"
#include "core/sin_cos.hpp"

namespace quadtune {

namespace {

constexpr std::string_view kP = "position P [N/m]", kD = "position D [N s/m]",
                           kI = "position I [N/(m s)]", kLambda = "sliding-surface slope [1/s]",
                           kK = "surface gain [N m s/rad]";
constexpr GainTable<PcGains, Vec3, PcGains::size> kTable{
    "pc",
    {{{"kp_x", &PcGains::kp, 0, kP},
      {"kp_y", &PcGains::kp, 1, kP},
      {"kp_z", &PcGains::kp, 2, kP},
      {"kd_x", &PcGains::kd, 0, kD},
      {"kd_y", &PcGains::kd, 1, kD},
      {"kd_z", &PcGains::kd, 2, kD},
      {"ki_x", &PcGains::ki, 0, kI},
      {"ki_y", &PcGains::ki, 1, kI},
      {"ki_z", &PcGains::ki, 2, kI},
      {"lambda_phi", &PcGains::lambda, 0, kLambda},
      {"lambda_theta", &PcGains::lambda, 1, kLambda},
      {"lambda_psi", &PcGains::lambda, 2, kLambda},
      {"k_phi", &PcGains::k, 0, kK},
      {"k_theta", &PcGains::k, 1, kK},
      {"k_psi", &PcGains::k, 2, kK}}}};
static_assert(kTable.covers_each_component_once() &&
              sizeof(PcGains) == sizeof(double) * PcGains::size);
constexpr auto kNames = kTable.names();
constexpr auto kDocs = kTable.docs();

/// The inner loop's model terms M^_o a + C^_o b as products on the sparse W (SPEC §1) and
/// a diagonal I, never forming M_o or C_o as dense matrices:
///   M_o a       = W^T I W a
///   dM_i        = A_i + A_i^T,  A_i = W^T I dW_i                 (dM_o/deta_i; zero for psi)
///   (C_o b)_k   = 1/2 [ sum_i e_i (dM_i b)_k + sum_j b_j (dM_j e)_k - e . (dM_k b) ]
/// with e = eta_dot: the Christoffel sum C_kj = sum_i 1/2 (dM_kj/deta_i + dM_ki/deta_j -
/// dM_ij/deta_k) e_i of core/euler_lagrange.hpp applied to b, in another summation order
/// (equal to rounding; tests/controllers_test.cpp checks PC's torque against the dense form).
/// dW_phi has only its third column, u = (s_phi s_th, c_phi, -s_phi c_th), so A_phi has only
/// its third column a = W^T I u and
///   dM_phi = [0 0 a0; 0 0 a1; a0 a1 2 a2].
/// dW_theta has columns p = (-s_th, 0, c_th) and q = -c_phi (c_th, 0, s_th) (first and third);
/// the middle rows of W^T I p and W^T I q vanish (W's middle row is e_y), so with
/// P = W^T I p and Q = W^T I q
///   dM_theta = [2 P0 0 r; 0 0 0; r 0 2 Q2],  r = Q0 + P2.
class InnerModel {
 public:
  InnerModel(const Vec3& I, const EulerTrig& tr)
      : I_(I), sf_(tr.sf), st_(tr.st), ct_(tr.ct), cfst_(tr.cf * tr.st), cfct_(tr.cf * tr.ct) {
    const double sfst = tr.sf * tr.st, sfct = tr.sf * tr.ct;
    a_ = Wt(Vec3(I[0] * sfst, I[1] * tr.cf, -I[2] * sfct));
    const Vec3 P = Wt(Vec3(-I[0] * tr.st, 0.0, I[2] * tr.ct));
    const Vec3 Q = Wt(Vec3(-I[0] * cfct_, 0.0, -I[2] * cfst_));
    p0_ = 2.0 * P[0];
    q2_ = 2.0 * Q[2];
    r_ = Q[0] + P[2];
  }

  Vec3 M_times(const Vec3& a) const { return Wt(I_.cwiseProduct(W(a))); }

  Vec3 C_times(const Vec3& e, const Vec3& b) const {
    const Vec3 d0b = dM_phi(b), d1b = dM_theta(b), d0e = dM_phi(e), d1e = dM_theta(e);
    Vec3 c = e[0] * d0b + e[1] * d1b + b[0] * d0e + b[1] * d1e;
    c[0] -= e.dot(d0b);
    c[1] -= e[0] * d1b[0] + e[2] * d1b[2];  // e . dM_theta b; its middle entry is zero
    return 0.5 * c;
  }

 private:
  // W = [ct 0 -cf st; 0 1 sf; st 0 cf ct].
  Vec3 W(const Vec3& x) const {
    return Vec3(ct_ * x[0] - cfst_ * x[2], x[1] + sf_ * x[2], st_ * x[0] + cfct_ * x[2]);
  }
  Vec3 Wt(const Vec3& y) const {
    return Vec3(ct_ * y[0] + st_ * y[2], y[1], -cfst_ * y[0] + sf_ * y[1] + cfct_ * y[2]);
  }
  Vec3 dM_phi(const Vec3& x) const {
    return Vec3(a_[0] * x[2], a_[1] * x[2], a_[0] * x[0] + a_[1] * x[1] + 2.0 * a_[2] * x[2]);
  }
  Vec3 dM_theta(const Vec3& x) const {
    return Vec3(p0_ * x[0] + r_ * x[2], 0.0, r_ * x[0] + q2_ * x[2]);
  }

  // Copies, not references: the compiler may keep them in registers.
  const Vec3 I_;
  const double sf_, st_, ct_, cfst_, cfct_;
  Vec3 a_;                 // third column of A_phi
  double p0_, q2_, r_;     // dM_theta's entries
};

}  // namespace

const std::array<std::string_view, PcGains::size>& PcGains::names() { return kNames; }
const std::array<std::string_view, PcGains::size>& PcGains::docs() { return kDocs; }
Eigen::VectorXd PcGains::to_vector() const { return kTable.to_vector(*this); }
PcGains PcGains::from_vector(const Eigen::VectorXd& v) { return kTable.from_vector(v); }
std::optional<std::string> PcGains::validate() const { return kTable.validate(*this); }

PcController::PcController(const PcGains& gains, const ControllerContext& context)
    : g_(gains), ctx_(context), I_hat_(context.nominal.inertia()) {
  check_controller_inputs(g_.validate(), ctx_);
}

ControllerOutput PcController::compute(const Measurement& y, const Reference& ref,
                                       const ControllerState& s, const EulerTrig& trig_y) const {
  const QuadParams& p = ctx_.nominal;
  const ControllerOptions& o = ctx_.options;
  ControllerOutput out;

  // Outer loop.
  const PositionErrors e = position_errors(y, ref);
  Vec3 f_p = p.m * ref.acc + g_.kp.cwiseProduct(e.e_r) + g_.kd.cwiseProduct(e.e_v) +
             g_.ki.cwiseProduct(s.xi);
  f_p.z() += p.m * p.g;
  f_p.z() = apply_thrust_floor(f_p.z(), thrust_floor_force(ctx_), o, out);
  finish_outer_loop(attitude_from_force(f_p, sin_cos(ref.psi)), e.e_r, s, o, out);

  const EulerTrig& tr = trig_y;
  out.command.F = f_p.z() / (tr.cf * tr.ct);

  // Inner loop.
  const DesiredAttitude d = desired_attitude(s, out.att_d_ddot, ref);
  const Vec3 e_eta = d.eta - y.eta;
  const Vec3 e_eta_dot = d.eta_dot - y.eta_dot;
  const Vec3 surface = e_eta_dot + g_.lambda.cwiseProduct(e_eta);
  const InnerModel model(I_hat_.diagonal(), tr);
  const Vec3 tau_o = model.M_times(d.eta_ddot + g_.lambda.cwiseProduct(e_eta_dot)) +
                     model.C_times(y.eta_dot, d.eta_dot + g_.lambda.cwiseProduct(e_eta)) +
                     g_.k.cwiseProduct(surface);
  // tau_bar = W^-T tau_o, the columns of W^-1 (core/kinematics.hpp) written out.
  const double inv_cf = 1.0 / tr.cf;
  out.command.tau_B = Vec3(tr.ct * tau_o[0] + (tr.sf * tr.st * tau_o[1] - tr.st * tau_o[2]) * inv_cf,
                           tau_o[1],
                           tr.st * tau_o[0] + (tr.ct * tau_o[2] - tr.sf * tr.ct * tau_o[1]) * inv_cf);
  // PC has no attitude integrator; its state stays at zero.
  out.xi_eta_dot.setZero();
  return out;
}

}  // namespace quadtune
