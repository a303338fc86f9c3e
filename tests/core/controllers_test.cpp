// The four control laws of docs/controllers.md, evaluated directly (no simulation loop): hover
// equilibrium, sign conventions, the model-based inner loops against Newton–Euler, guards,
// SC's sign function, gains as vectors, and the shell the four share.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include <Eigen/Geometry>

#include "core/controller.hpp"
#include "core/enums.hpp"
#include "core/controllers/any_controller.hpp"
#include "core/controllers/controller_traits.hpp"
#include "core/euler_lagrange.hpp"
#include "core/gain_set.hpp"
#include "core/kinematics.hpp"

namespace quadtune {
namespace {

ControllerContext default_context() { return ControllerContext{}; }

AnyController paper_controller(ControllerKind k, const ControllerContext& ctx = default_context()) {
  return make_controller(paper_gains(k), ctx);
}

std::string label(ControllerKind k) { return std::string(controller_kind_label(k)); }

/// The vehicle exactly at a constant reference: position, yaw, level, at rest.
struct Hover {
  Reference ref;
  Measurement y;
  ControllerState s;
  Hover(double psi = 0.4) {
    ref.pos = Vec3(0.3, -0.2, 1.0);
    ref.psi = psi;
    y.r_I = ref.pos;
    y.eta = Vec3(0.0, 0.0, psi);
  }
};

TEST(Controllers, HoverCommandsWeightZeroTorqueAndZeroDerivatives) {
  const QuadParams p;
  for (ControllerKind k : kAllControllerKinds) {
    for (const char* set : {"paper", "untuned"}) {
      const GainSet g = std::string(set) == "paper"
                            ? paper_gains(k)
                            : read_gain_set(std::string(QUADTUNE_SOURCE_DIR) + "/data/gains/untuned/" +
                                            std::string(controller_kind_name(k)) + ".json");
      const AnyController c = make_controller(g, default_context());
      const Hover h;
      const ControllerOutput out = compute(c, h.y, h.ref, h.s);
      SCOPED_TRACE(label(k) + " " + set);
      EXPECT_NEAR(out.command.F, p.m * p.g, 1e-9);
      EXPECT_NEAR(out.command.tau_B.norm(), 0.0, 1e-12);
      EXPECT_NEAR(out.att_cmd.norm(), 0.0, 1e-12);
      EXPECT_NEAR(out.att_d_ddot.norm(), 0.0, 1e-12);
      EXPECT_NEAR(out.xi_dot.norm(), 0.0, 1e-12);
      EXPECT_NEAR(out.xi_eta_dot.norm(), 0.0, 1e-12);
      EXPECT_FALSE(out.thrust_floor_active);
      EXPECT_FALSE(out.tilt_limit_active);
    }
  }
}

TEST(Controllers, PositiveXErrorCommandsPositivePitch) {
  for (ControllerKind k : kAllControllerKinds) {
    Hover h(0.0);
    h.ref.pos.x() += 0.05;
    const ControllerOutput out = compute(paper_controller(k), h.y, h.ref, h.s);
    SCOPED_TRACE(label(k));
    EXPECT_GT(out.att_cmd[1], 0.0);
    EXPECT_NEAR(out.att_cmd[0], 0.0, 1e-12);
    // The commanded thrust axis leans toward +x (R = Rz Rx Ry).
    const Vec3 b3 = thrust_axis_I(Vec3(out.att_cmd[0], out.att_cmd[1], 0.0));
    EXPECT_GT(b3.x(), 0.0);
  }
}

TEST(Controllers, PositiveYErrorCommandsNegativeRoll) {
  for (ControllerKind k : kAllControllerKinds) {
    Hover h(0.0);
    h.ref.pos.y() += 0.05;
    const ControllerOutput out = compute(paper_controller(k), h.y, h.ref, h.s);
    SCOPED_TRACE(label(k));
    EXPECT_LT(out.att_cmd[0], 0.0);
    EXPECT_NEAR(out.att_cmd[1], 0.0, 1e-12);
    const Vec3 b3 = thrust_axis_I(Vec3(out.att_cmd[0], out.att_cmd[1], 0.0));
    EXPECT_GT(b3.y(), 0.0);
  }
}

TEST(Controllers, XErrorAtYawNinetyDegreesCommandsPositiveRoll) {
  // Facing +y, the body's -y axis points to +x: a positive roll accelerates +x.
  for (ControllerKind k : kAllControllerKinds) {
    Hover h(kPi / 2.0);
    h.ref.pos.x() += 0.05;
    const ControllerOutput out = compute(paper_controller(k), h.y, h.ref, h.s);
    SCOPED_TRACE(label(k));
    EXPECT_GT(out.att_cmd[0], 0.0);
    EXPECT_NEAR(out.att_cmd[1], 0.0, 1e-12);
    const Vec3 b3 = thrust_axis_I(Vec3(out.att_cmd[0], out.att_cmd[1], kPi / 2.0));
    EXPECT_GT(b3.x(), 0.0);
    EXPECT_NEAR(b3.y(), 0.0, 1e-12);
  }
}

TEST(Controllers, PositiveZErrorRaisesThrustAboveWeight) {
  const QuadParams p;
  for (ControllerKind k : kAllControllerKinds) {
    Hover h;
    h.ref.pos.z() += 0.05;
    const ControllerOutput out = compute(paper_controller(k), h.y, h.ref, h.s);
    SCOPED_TRACE(label(k));
    EXPECT_GT(out.command.F, p.m * p.g + 1e-6);
  }
}

TEST(Controllers, PcThrustAxisIsParallelToFp) {
  const PcGains g;
  const QuadParams p;
  Hover h(0.7);
  h.ref.pos += Vec3(0.2, -0.3, 0.1);
  h.ref.acc = Vec3(0.5, 0.1, -0.2);
  h.y.v_I = Vec3(0.1, 0.2, -0.1);
  const ControllerOutput out = compute(make_controller(paper_gains(ControllerKind::PC),
                                                       default_context()),
                                       h.y, h.ref, h.s);
  const Vec3 e = h.ref.pos - h.y.r_I, ed = h.ref.vel - h.y.v_I;
  const Vec3 f_p = p.m * p.g * Vec3::UnitZ() + p.m * h.ref.acc + g.kp.cwiseProduct(e) +
                   g.kd.cwiseProduct(ed);
  const Vec3 b3 = thrust_axis_I(Vec3(out.att_cmd[0], out.att_cmd[1], h.ref.psi));
  EXPECT_NEAR((b3 - f_p.normalized()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(out.command.F, f_p.z(), 1e-12);  // level vehicle: F = f_pz
}

TEST(Controllers, ScThrustVectorEqualsMassTimesV) {
  // At psi = psi_d, F R(eta_d) e_z = m^ (v + g e_z); with zero attitude error and rates the
  // position channels are v_j = r_d_ddot_j + lbar e_dot + abar e + k3 s + q sign(s).
  const ScGains g;
  const QuadParams p;
  Hover h(0.3);
  h.ref.pos += Vec3(0.02, -0.03, 0.01);
  const ControllerOutput out =
      compute(make_controller(paper_gains(ControllerKind::SC), default_context()), h.y, h.ref, h.s);
  Vec3 v;
  for (int j = 0; j < 3; ++j) {
    const double e = h.ref.pos[j] - h.y.r_I[j];
    const double s = g.lbar[j] * e;
    v[j] = g.abar[j] * e + g.k3[j] * s + g.q[j] * (s > 0 ? 1.0 : -1.0);
  }
  const Vec3 f = p.m * (v + p.g * Vec3::UnitZ());
  const Vec3 b3 = thrust_axis_I(Vec3(out.att_cmd[0], out.att_cmd[1], h.y.eta[2]));
  EXPECT_NEAR((out.command.F * b3 - f).norm(), 0.0, 1e-12);
}

/// A generic attitude state, with a consistent body rate zeta = W eta_dot.
Measurement tilted_measurement() {
  Measurement y;
  y.r_I = Vec3(0.1, 0.2, 0.9);
  y.v_I = Vec3(0.3, -0.1, 0.2);
  y.eta = Vec3(0.3, -0.25, 0.6);
  y.eta_dot = Vec3(0.7, -0.4, 0.9);
  y.zeta_B = euler_rate_matrix(y.eta) * y.eta_dot;
  return y;
}

TEST(Controllers, PcTorqueMatchesIndependentComputation) {
  const PcGains g;
  const QuadParams p;
  const Measurement y = tilted_measurement();
  Reference ref;
  ref.pos = Vec3(0.3, 0.0, 1.0);
  ref.vel = Vec3(0.1, 0.1, 0.0);
  ref.acc = Vec3(0.2, -0.3, 0.1);
  ref.psi = 0.5;
  ref.psi_dot = 0.2;
  ref.psi_ddot = -0.3;
  ControllerState s;
  s.xi = Vec3(0.01, -0.02, 0.03);
  s.att_d = Vec2(0.2, -0.1);
  s.att_d_dot = Vec2(0.5, 0.3);
  const ControllerOutput out =
      compute(make_controller(paper_gains(ControllerKind::PC), default_context()), y, ref, s);

  const double wn = ControllerOptions{}.filter_wn;
  const Vec2 att_ddot = wn * wn * (out.att_cmd - s.att_d) - 2.0 * wn * s.att_d_dot;
  EXPECT_NEAR((out.att_d_ddot - att_ddot).norm(), 0.0, 1e-9);
  const Vec3 eta_d(s.att_d[0], s.att_d[1], ref.psi);
  const Vec3 eta_d_dot(s.att_d_dot[0], s.att_d_dot[1], ref.psi_dot);
  const Vec3 eta_d_ddot(att_ddot[0], att_ddot[1], ref.psi_ddot);
  const EulerLagrangeTerms el = euler_lagrange_terms(p.inertia(), y.eta, y.eta_dot);
  const Vec3 e = eta_d - y.eta, ed = eta_d_dot - y.eta_dot;
  const Vec3 L = g.lambda;
  const Vec3 sv = ed + L.cwiseProduct(e);
  const Vec3 tau_o = el.M * (eta_d_ddot + L.cwiseProduct(ed)) +
                     el.C * (eta_d_dot + L.cwiseProduct(e)) + g.k.cwiseProduct(sv);
  const Vec3 tau_bar = euler_rate_matrix(y.eta).transpose().inverse() * tau_o;
  EXPECT_NEAR((out.command.tau_B - tau_bar).norm(), 0.0, 1e-10 * tau_bar.norm());
  const Vec3 er = ref.pos - y.r_I, ev = ref.vel - y.v_I;
  const double fpz = p.m * p.g + p.m * ref.acc.z() + g.kp.z() * er.z() + g.kd.z() * ev.z() +
                     g.ki.z() * s.xi.z();
  EXPECT_NEAR(out.command.F, fpz / (std::cos(y.eta[0]) * std::cos(y.eta[1])), 1e-12);
}

/// eta_ddot under torque tau by Newton–Euler: I zeta_dot = tau - zeta x I zeta,
/// eta_ddot = W^-1 (zeta_dot - Wdot eta_dot).
Vec3 newton_euler_eta_ddot(const Mat3& I, const Vec3& eta, const Vec3& eta_dot, const Vec3& tau) {
  const Vec3 zeta = euler_rate_matrix(eta) * eta_dot;
  const Vec3 zeta_dot = I.inverse() * (tau - zeta.cross(I * zeta));
  return euler_rate_matrix_inverse(eta) *
         (zeta_dot - euler_rate_matrix_dot(eta, eta_dot) * eta_dot);
}

TEST(Controllers, ModelBasedInnerLoopsReproduceDesiredAngularAcceleration) {
  // Zero attitude errors: PC's torque through W^-T and C_o, and SC's inverse Newton–Euler,
  // must give the nominal vehicle exactly eta_ddot = eta_d_ddot.
  const QuadParams p;
  for (ControllerKind k : {ControllerKind::PC, ControllerKind::SC}) {
    ControllerState s;
    s.att_d = Vec2(0.3, -0.25);
    s.att_d_dot = Vec2(0.7, -0.4);
    Reference ref;
    ref.pos = Vec3(0.5, -0.4, 1.2);  // a position error, so att_cmd != att_d: non-zero filter acc.
    ref.psi = 0.6;
    ref.psi_dot = 0.9;
    ref.psi_ddot = -1.3;
    Measurement y = tilted_measurement();
    y.eta = Vec3(s.att_d[0], s.att_d[1], ref.psi);
    y.eta_dot = Vec3(s.att_d_dot[0], s.att_d_dot[1], ref.psi_dot);
    y.zeta_B = euler_rate_matrix(y.eta) * y.eta_dot;
    const ControllerOutput out = compute(paper_controller(k), y, ref, s);
    const Vec3 want(out.att_d_ddot[0], out.att_d_ddot[1], ref.psi_ddot);
    ASSERT_GT(out.att_d_ddot.norm(), 1.0);
    const Vec3 got = newton_euler_eta_ddot(p.inertia(), y.eta, y.eta_dot, out.command.tau_B);
    SCOPED_TRACE(label(k));
    EXPECT_NEAR((got - want).norm(), 0.0, 1e-9 * want.norm());
  }
}

TEST(Controllers, AttitudeCommandDoesNotReadFilterState) {
  for (ControllerKind k : kAllControllerKinds) {
    const AnyController c = paper_controller(k);
    const Measurement y = tilted_measurement();
    Reference ref;
    ref.pos = Vec3(0.4, 0.3, 1.1);
    ref.psi = 0.2;
    ControllerState a, b;
    b.att_d = Vec2(0.4, -0.3);
    b.att_d_dot = Vec2(2.0, 1.0);
    SCOPED_TRACE(label(k));
    EXPECT_EQ(compute(c, y, ref, a).att_cmd, compute(c, y, ref, b).att_cmd);
  }
}

TEST(Controllers, IntegratorDerivativesAreTrackingErrors) {
  for (ControllerKind k : kAllControllerKinds) {
    const Measurement y = tilted_measurement();
    Reference ref;
    ref.pos = Vec3(0.4, 0.3, 1.1);
    ref.psi = 0.2;
    ControllerState s;
    s.att_d = Vec2(0.1, -0.2);
    const ControllerOutput out = compute(paper_controller(k), y, ref, s);
    SCOPED_TRACE(label(k));
    EXPECT_EQ(out.xi_dot, ref.pos - y.r_I);
    const Vec3 e_eta = Vec3(0.1, -0.2, 0.2) - y.eta;
    if (k == ControllerKind::MC || k == ControllerKind::SC)
      EXPECT_NEAR((out.xi_eta_dot - e_eta).norm(), 0.0, 1e-15);
    else
      EXPECT_EQ(out.xi_eta_dot, Vec3::Zero());  // no attitude integrator
  }
}

TEST(Controllers, HugeDownwardErrorHitsThrustFloor) {
  const QuadParams p;
  for (ControllerKind k : kAllControllerKinds) {
    Hover h(0.0);
    h.ref.pos.z() -= 100.0;
    const ControllerOutput out = compute(paper_controller(k), h.y, h.ref, h.s);
    SCOPED_TRACE(label(k));
    EXPECT_TRUE(out.thrust_floor_active);
    // Level vehicle, no lateral error: every law gives exactly the floor.
    EXPECT_NEAR(out.command.F, 0.05 * p.m * p.g, 1e-12);
  }
}

TEST(Controllers, ThrustFloorOffLetsWcCommandPull) {
  ControllerContext ctx;
  ctx.options.thrust_floor = false;
  Hover h(0.0);
  h.ref.pos.z() -= 100.0;
  const ControllerOutput out = compute(paper_controller(ControllerKind::WC, ctx), h.y, h.ref, h.s);
  EXPECT_FALSE(out.thrust_floor_active);
  EXPECT_LT(out.command.F, 0.0);
}

TEST(Controllers, HugeXErrorSaturatesPitchAtTiltMax) {
  for (ControllerKind k : kAllControllerKinds) {
    Hover h(0.0);
    h.ref.pos.x() += 100.0;
    const ControllerOutput out = compute(paper_controller(k), h.y, h.ref, h.s);
    SCOPED_TRACE(label(k));
    EXPECT_TRUE(out.tilt_limit_active);
    EXPECT_EQ(out.att_cmd[1], 1.0);
    ControllerContext off;
    off.options.tilt_limit = false;
    const ControllerOutput free = compute(paper_controller(k, off), h.y, h.ref, h.s);
    EXPECT_FALSE(free.tilt_limit_active);
    EXPECT_GT(free.att_cmd[1], 1.0);
  }
}

TEST(Controllers, ScTrueSignSwitchesAndBoundaryLayerIsContinuous) {
  const QuadParams p;
  const ScGains g;
  auto dF = [&](double width) {
    ControllerContext ctx;
    ctx.options.sign_boundary = width;
    const AnyController c = paper_controller(ControllerKind::SC, ctx);
    Hover up(0.0), down(0.0);
    up.ref.pos.z() += 1e-9;
    down.ref.pos.z() -= 1e-9;
    return compute(c, up.y, up.ref, up.s).command.F - compute(c, down.y, down.ref, down.s).command.F;
  };
  EXPECT_NEAR(dF(0.0), 2.0 * p.m * g.q[2], 1e-6);  // sign(+) - sign(-) = 2
  EXPECT_NEAR(dF(0.5), 0.0, 1e-6);
  // Attitude channel: a yaw error of +-1e-12 switches tau_4 by 2 Izz q_psi at level attitude.
  auto dtau = [&](double width) {
    ControllerContext ctx;
    ctx.options.sign_boundary = width;
    const AnyController c = paper_controller(ControllerKind::SC, ctx);
    Hover up(0.0), down(0.0);
    up.ref.psi = 1e-12;
    down.ref.psi = -1e-12;
    return compute(c, up.y, up.ref, up.s).command.tau_B.z() -
           compute(c, down.y, down.ref, down.s).command.tau_B.z();
  };
  EXPECT_NEAR(dtau(0.0), 2.0 * p.Izz * g.q[5], 1e-9);
  EXPECT_NEAR(dtau(0.5), 0.0, 1e-9);
}

TEST(Controllers, WcAttitudeLawIsPdOnFilteredAngles) {
  const WcGains g;
  Measurement y = tilted_measurement();
  Reference ref;
  ref.pos = y.r_I;
  ref.psi = 0.7;
  ControllerState s;
  s.att_d = Vec2(0.2, 0.1);
  const ControllerOutput out = compute(paper_controller(ControllerKind::WC), y, ref, s);
  const Vec3 want = g.kp_att.cwiseProduct(Vec3(0.2, 0.1, 0.7) - y.eta) -
                    g.kd_att.cwiseProduct(y.eta_dot);
  EXPECT_NEAR((out.command.tau_B - want).norm(), 0.0, 1e-12);
}

TEST(Controllers, McAttitudeLawIsScaledByInertia) {
  const McGains g;
  const QuadParams p;
  Measurement y = tilted_measurement();
  Reference ref;
  ref.pos = y.r_I;
  ref.psi = 0.7;
  ref.psi_ddot = 0.4;
  ControllerState s;
  s.att_d = Vec2(0.2, 0.1);
  s.xi_eta = Vec3(0.01, 0.02, -0.03);
  const ControllerOutput out = compute(paper_controller(ControllerKind::MC), y, ref, s);
  const Vec3 e = Vec3(0.2, 0.1, 0.7) - y.eta;
  const Vec3 dd(out.att_d_ddot[0], out.att_d_ddot[1], 0.4);
  const Vec3 want = p.inertia() * (dd + g.kpo.cwiseProduct(e) + g.kio.cwiseProduct(s.xi_eta) +
                                   g.kdo.cwiseProduct(-y.eta_dot));
  EXPECT_NEAR((out.command.tau_B - want).norm(), 0.0, 1e-12);
}

template <class G>
void expect_vector_round_trip(const std::string& prefix) {
  const auto& names = G::names();
  EXPECT_EQ(names.size(), G::size);
  EXPECT_EQ(std::set<std::string_view>(names.begin(), names.end()).size(), G::size);
  Eigen::VectorXd v(G::size);
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = 0.5 + static_cast<double>(i);
  EXPECT_EQ(G::from_vector(v).to_vector(), v);
  EXPECT_EQ(G::paper().validate(), std::nullopt);
  v[1] = -1.0;
  EXPECT_EQ(G::from_vector(v).validate(),
            prefix + "." + std::string(names[1]) + " = -1: must be a finite number >= 0");
  EXPECT_THROW(G::from_vector(Eigen::VectorXd::Ones(3)), std::invalid_argument);
}

TEST(Gains, VectorRoundTripsWithNamesForEveryController) {
  expect_vector_round_trip<PcGains>("pc");
  expect_vector_round_trip<WcGains>("wc");
  expect_vector_round_trip<McGains>("mc");
  expect_vector_round_trip<ScGains>("sc");
}

TEST(Gains, VectorOrderFollowsNames) {
  const Eigen::VectorXd pc = PcGains::paper().to_vector();
  EXPECT_EQ(PcGains::names()[9], "lambda_phi");
  EXPECT_EQ(pc[9], 21.2403);
  const Eigen::VectorXd wc = WcGains::paper().to_vector();
  EXPECT_EQ(WcGains::names()[4], "kiy");
  EXPECT_EQ(wc[4], 0.0082);
  EXPECT_EQ(WcGains::names()[13], "kp_psi");
  EXPECT_EQ(wc[13], 88.3806);
  const Eigen::VectorXd mc = McGains::paper().to_vector();
  EXPECT_EQ(McGains::names()[10], "kpo_theta");
  EXPECT_EQ(mc[10], 4733.5);
  const Eigen::VectorXd sc = ScGains::paper().to_vector();
  EXPECT_EQ(ScGains::names()[16], "lbar_theta");
  EXPECT_EQ(sc[16], 78.4185);
}

TEST(Gains, WrongVectorSizeMessageNamesController) {
  try {
    (void)McGains::from_vector(Eigen::VectorXd::Ones(15));
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "mc gains: expected 18 values, got 15");
  }
}

TEST(Controllers, ConstructorRejectsInvalidGainsAndOptions) {
  PcGains g;
  g.k[1] = std::nan("");
  try {
    PcController c(g, default_context());
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "pc.k_theta = nan: must be a finite number >= 0");
  }
  ControllerContext ctx;
  ctx.options.tilt_max = 2.0;
  EXPECT_THROW(ScController(ScGains{}, ctx), std::invalid_argument);
}

TEST(ControllerOptions, DefaultsAreValid) { EXPECT_EQ(ControllerOptions{}.validate(), std::nullopt); }

TEST(ControllerOptions, InvalidValuesAreNamed) {
  ControllerOptions o;
  o.filter_wn = 0.0;
  EXPECT_EQ(o.validate(), "controller.options.filter_wn = 0: must be finite and > 0");
  o = {};
  o.tilt_max = 1.6;
  EXPECT_EQ(o.validate(), "controller.options.tilt_max = 1.6: must be in (0, pi/2)");
  o = {};
  o.thrust_floor_factor = 1.0;
  EXPECT_EQ(o.validate(),
            "controller.options.thrust_floor_factor = 1: must be in [0, 1) (a fraction of the hover thrust)");
  o = {};
  o.sign_boundary = -0.1;
  EXPECT_EQ(o.validate(),
            "controller.options.sign_boundary = -0.1: must be finite and >= 0 (0 = true sign function)");
}

TEST(ControllerKind, ParsesNamesCaseInsensitively) {
  EXPECT_EQ(controller_kind_table().parse("pc"), ControllerKind::PC);
  EXPECT_EQ(controller_kind_table().parse("WC"), ControllerKind::WC);
  EXPECT_EQ(controller_kind_table().parse("Mc"), ControllerKind::MC);
  EXPECT_EQ(controller_kind_table().parse("sC"), ControllerKind::SC);
  EXPECT_EQ(controller_kind_table().parse("xc"), std::nullopt);
  EXPECT_EQ(controller_kind_table().parse("pcc"), std::nullopt);
  EXPECT_EQ(controller_kind_table().parse(""), std::nullopt);
  for (ControllerKind k : kAllControllerKinds) {
    EXPECT_EQ(controller_kind_table().parse(controller_kind_name(k)), k);
    EXPECT_EQ(controller_kind_table().parse(controller_kind_label(k)), k);
  }
}

TEST(AnyController, MakesEachKindAndLooksGainsUpByName) {
  for (ControllerKind k : kAllControllerKinds) EXPECT_EQ(kind_of(paper_controller(k)), k);
  GainSet g = paper_gains(ControllerKind::PC);
  std::reverse(g.names.begin(), g.names.end());
  g.values.reverseInPlace();
  const AnyController a = make_controller(g, default_context());
  const Measurement y = tilted_measurement();
  Reference ref;
  ref.pos = Vec3(0.4, 0.3, 1.1);
  const ControllerState s;
  EXPECT_EQ(compute(a, y, ref, s).command.tau_B,
            compute(paper_controller(ControllerKind::PC), y, ref, s).command.tau_B);
  g.names[0] = "kp_q";
  EXPECT_THROW(make_controller(g, default_context()), std::invalid_argument);
}

// The shell the four controllers share (core/controllers/controller_base.hpp) and the flat form
// of their gains (core/controllers/gain_vector.hpp).

/// A Gains struct's numbers as they lie in memory, the way the lane kernels copy them.
template <class G>
std::vector<double> numbers_in_memory(const G& g) {
  static_assert(sizeof(G) == G::size * sizeof(double));
  std::vector<double> v(G::size);
  std::memcpy(v.data(), &g, sizeof(G));
  return v;
}

std::vector<double> as_std(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

TEST(ControllerShell, GainsAreTheirNumbersInMemberOrderForDoublesAndLanes) {
  // The lane kernels copy a Gains struct of doubles into one of lanes number k by number k.
  using L = Lanes<4>;
  static_assert(sizeof(PcGainsOf<L>) == PcGains::size * sizeof(L));
  static_assert(sizeof(WcGainsOf<L>) == WcGains::size * sizeof(L));
  static_assert(sizeof(McGainsOf<L>) == McGains::size * sizeof(L));
  static_assert(sizeof(ScGainsOf<L>) == ScGains::size * sizeof(L));
  // PC, MC and SC list their gains member by member, so memory order is vector order.
  EXPECT_EQ(numbers_in_memory(PcGains{}), as_std(PcGains::paper().to_vector()));
  EXPECT_EQ(numbers_in_memory(McGains{}), as_std(McGains::paper().to_vector()));
  EXPECT_EQ(numbers_in_memory(ScGains{}), as_std(ScGains::paper().to_vector()));
  // WC lists them by axis; in memory they are kp, ki, kd, kp_att, kd_att.
  const WcGains wc;
  std::vector<double> members;
  for (const Vec3* m : {&wc.kp, &wc.ki, &wc.kd, &wc.kp_att, &wc.kd_att})
    members.insert(members.end(), m->data(), m->data() + 3);
  EXPECT_EQ(numbers_in_memory(wc), members);
}

TEST(ControllerShell, EachControllerNamesItsKindGainsAndNumber) {
  static_assert(PcController::kind == ControllerKind::PC && WcController::kind == ControllerKind::WC &&
                McController::kind == ControllerKind::MC && ScController::kind == ControllerKind::SC);
  static_assert(std::is_same_v<PcController::Gains, PcGains> &&
                std::is_same_v<WcController::Gains, WcGains> &&
                std::is_same_v<McController::Gains, McGains> &&
                std::is_same_v<ScController::Gains, ScGains>);
  static_assert(std::is_same_v<McController::Number, double> &&
                std::is_same_v<ScControllerOf<Lanes<4>>::Number, Lanes<4>> &&
                std::is_same_v<PcControllerOf<Lanes<4>>::Gains, PcGainsOf<Lanes<4>>>);
  McGains g;
  g.kio[2] = 4.5;
  ControllerContext ctx;
  ctx.options.tilt_max = 0.5;
  const McController c(g, ctx);
  EXPECT_EQ(c.gains().to_vector(), g.to_vector());
  EXPECT_EQ(c.context().options.tilt_max, 0.5);
}

TEST(ControllerShell, ComputeWithoutTrigIsTheLawAtTheMeasuredAngles) {
  const Measurement y = tilted_measurement();
  Reference ref;
  ref.pos = Vec3(0.4, 0.3, 1.1);
  ref.vel = Vec3(0.1, -0.2, 0.05);
  ref.psi = 0.2;
  ControllerState s;
  s.xi = Vec3(0.01, -0.02, 0.03);
  s.xi_eta = Vec3(-0.01, 0.02, 0.005);
  s.att_d = Vec2(0.05, -0.04);
  for (ControllerKind k : kAllControllerKinds) {
    SCOPED_TRACE(label(k));
    std::visit(
        [&](const auto& c) {
          const ControllerOutput a = c.compute(y, ref, s);
          const ControllerOutput b = c.compute(y, ref, s, EulerTrig(y.eta));
          EXPECT_EQ(a.command.F, b.command.F);
          EXPECT_EQ(a.command.tau_B, b.command.tau_B);
          EXPECT_EQ(a.att_cmd, b.att_cmd);
          EXPECT_EQ(a.att_d_ddot, b.att_d_ddot);
          EXPECT_EQ(a.xi_dot, b.xi_dot);
          EXPECT_EQ(a.xi_eta_dot, b.xi_eta_dot);
        },
        paper_controller(k));
  }
}

TEST(ControllerShell, ConstructorChecksGainsThenOptionsThenNominalModel) {
  ControllerContext bad_options;
  bad_options.options.tilt_max = 2.0;
  ControllerContext bad_model;
  bad_model.nominal.m = -1.0;
  for (ControllerKind k : kAllControllerKinds) {
    SCOPED_TRACE(label(k));
    const ControllerTraits& t = controller_traits(k);
    Eigen::VectorXd v = t.paper_gains();
    v[0] = -1.0;
    const std::string bad_gain =
        std::string(t.name) + "." + std::string(t.gain_names[0]) + " = -1: must be a finite number >= 0";
    for (const ControllerContext& ctx : {bad_options, bad_model}) {
      try {
        (void)make_controller(k, v, ctx);
        FAIL() << "no throw";
      } catch (const std::invalid_argument& e) {
        EXPECT_EQ(std::string(e.what()), bad_gain);
      }
    }
    try {
      (void)make_controller(k, t.paper_gains(), bad_options);
      FAIL() << "no throw";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), *bad_options.options.validate());
    }
    try {
      (void)make_controller(k, t.paper_gains(), bad_model);
      FAIL() << "no throw";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), *bad_model.nominal.validate());
    }
  }
}

TEST(ControllerShell, LaneControllersCheckNothing) {
  // They are gathered from controllers that were checked one by one (core/simd/lane_kernel.hpp).
  using L = Lanes<4>;
  ControllerContext ctx;
  ctx.options.tilt_max = 2.0;
  PcGainsOf<L> g;
  g.kp[0] = L(-1.0);
  EXPECT_NO_THROW(PcControllerOf<L>(g, ctx));
}

}  // namespace
}  // namespace quadtune
