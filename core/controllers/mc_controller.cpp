#include "core/controllers/mc_controller.hpp"

#include <cmath>

#include "core/command_filter.hpp"
#include "core/controllers/gain_vector.hpp"
#include "core/controllers/outer_loop.hpp"
#include "core/sin_cos.hpp"

namespace quadtune {

namespace {

constexpr std::string_view kP = "position P [1/s^2]", kI = "position I [1/s^3]",
                           kD = "position D [1/s]", kPo = "attitude P [1/s^2]",
                           kIo = "attitude I [1/s^3]", kDo = "attitude D [1/s]";
constexpr GainTable<McGains, Vec3, McGains::size> kTable{
    "mc",
    {{{"kp_x", &McGains::kp, 0, kP},
      {"kp_y", &McGains::kp, 1, kP},
      {"kp_z", &McGains::kp, 2, kP},
      {"ki_x", &McGains::ki, 0, kI},
      {"ki_y", &McGains::ki, 1, kI},
      {"ki_z", &McGains::ki, 2, kI},
      {"kd_x", &McGains::kd, 0, kD},
      {"kd_y", &McGains::kd, 1, kD},
      {"kd_z", &McGains::kd, 2, kD},
      {"kpo_phi", &McGains::kpo, 0, kPo},
      {"kpo_theta", &McGains::kpo, 1, kPo},
      {"kpo_psi", &McGains::kpo, 2, kPo},
      {"kio_phi", &McGains::kio, 0, kIo},
      {"kio_theta", &McGains::kio, 1, kIo},
      {"kio_psi", &McGains::kio, 2, kIo},
      {"kdo_phi", &McGains::kdo, 0, kDo},
      {"kdo_theta", &McGains::kdo, 1, kDo},
      {"kdo_psi", &McGains::kdo, 2, kDo}}}};
static_assert(kTable.covers_each_component_once() &&
              sizeof(McGains) == sizeof(double) * McGains::size);
constexpr auto kNames = kTable.names();
constexpr auto kDocs = kTable.docs();

}  // namespace

const std::array<std::string_view, McGains::size>& McGains::names() { return kNames; }
const std::array<std::string_view, McGains::size>& McGains::docs() { return kDocs; }
Eigen::VectorXd McGains::to_vector() const { return kTable.to_vector(*this); }
McGains McGains::from_vector(const Eigen::VectorXd& v) { return kTable.from_vector(v); }
std::optional<std::string> McGains::validate() const { return kTable.validate(*this); }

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
