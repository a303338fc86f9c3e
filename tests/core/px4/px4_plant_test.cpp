// The airframe plant of the px4 loop against values worked out from the specification
// (docs/px4.md; the specification's section 8): the trim, rotor drag and the rolling moment in
// wind, through the plant's derivative (loop::derivative) and through one plant step of a run;
// the measurement delay; and a trimmed hover that holds its position.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/px4/airframe.hpp"
#include "core/px4/cascade_settings.hpp"
#include "core/px4/parameters.hpp"
#include "core/px4/px4_loop.hpp"
#include "core/px4/px4_run.hpp"

namespace quadtune::px4 {
namespace {

using loop::kQ;
using loop::kRotor;
using loop::kV;
using loop::kW;

CascadeSettings x500_settings() { return cascade_settings(x500_params()); }

loop::AirframeOf<double> plant_of(const Airframe& af, const Eigen::Vector3d& wind) {
  loop::AirframeOf<double> a{};
  a.mass = af.mass;
  a.inertia[0] = af.Ixx;
  a.inertia[1] = af.Iyy;
  a.inertia[2] = af.Izz;
  a.k_T = af.k_T;
  a.k_m = af.k_m;
  a.c_d = af.c_d;
  a.c_r = af.c_r;
  a.K_t = af.K_t;
  a.R_a = af.R_a;
  a.tau_up = af.tau_up;
  a.tau_down = af.tau_down;
  a.omega_max = af.omega_max;
  for (std::size_t r = 0; r < 4; ++r) {
    for (int k = 0; k < 3; ++k) a.rotor_position[r][k] = af.rotors[r].position[k];
    a.spin[r] = af.rotors[r].spin;
  }
  for (int k = 0; k < 3; ++k) a.wind[k] = wind[k];
  return a;
}

// The body force and torque the rotors exert [N, N m], read back from the derivative:
// F_b = m (v_dot - g e_z) in world axes (R = identity below) and tau_b = J w_dot + w x J w.
struct Wrench {
  Eigen::Vector3d force, torque;
};

Wrench wrench_at(const Airframe& af, const Eigen::Vector3d& wind, bool drag, const Eigen::Vector3d& v_ned,
                 const Eigen::Vector4d& q, const Eigen::Vector3d& omega = Eigen::Vector3d::Zero()) {
  const loop::AirframeOf<double> a = plant_of(af, wind);
  const double omega_h = hover_rotor_speed(af);
  loop::State<double> s{};
  for (int i = 0; i < 3; ++i) {
    s[static_cast<std::size_t>(kV + i)] = v_ned[i];
    s[static_cast<std::size_t>(kW + i)] = omega[i];
  }
  for (int i = 0; i < 4; ++i) s[static_cast<std::size_t>(kQ + i)] = q[i];
  loop::Held<double> held{};
  for (int r = 0; r < 4; ++r) {
    s[static_cast<std::size_t>(kRotor + r)] = omega_h;
    held.command[r] = omega_h;
    held.tau[r] = af.tau_up;
  }
  held.q_sp[0] = 1.0;
  const double ref[3] = {0.0, 0.0, 0.0};
  loop::State<double> d{};
  loop::derivative(a, drag, held, ref, 0.0, s, d);
  Wrench w;
  for (int i = 0; i < 3; ++i) {
    w.force[i] = af.mass * (d[static_cast<std::size_t>(kV + i)] - (i == 2 ? px4_gravity : 0.0));
  }
  const Eigen::Vector3d J = af.inertia();
  Eigen::Vector3d w_dot(d[kW], d[kW + 1], d[kW + 2]);
  w.torque = J.cwiseProduct(w_dot) + omega.cross(J.cwiseProduct(omega));
  return w;
}

const Eigen::Vector4d kLevel(1.0, 0.0, 0.0, 0.0);

TEST(Px4Plant, TrimCarriesTheWeightWithNoTorque) {
  // T_i = k_T Omega_h^2 = m g / 4 with Omega_h = sqrt(m g / (4 k_T)) = 769.432573 rad/s; the
  // spins +1, +1, -1, -1 cancel the yaw torques and the symmetric arms the roll and pitch ones.
  const Airframe af;
  EXPECT_NEAR(hover_rotor_speed(af), 769.432573, 1e-6);
  const Wrench w = wrench_at(af, Eigen::Vector3d::Zero(), true, Eigen::Vector3d::Zero(), kLevel);
  EXPECT_NEAR(w.force.z(), -af.mass * px4_gravity, 1e-12);
  EXPECT_NEAR(w.force.x(), 0.0, 1e-15);
  EXPECT_NEAR(w.force.y(), 0.0, 1e-15);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(w.torque[i], 0.0, 1e-15) << i;
}

TEST(Px4Plant, OneMetrePerSecondAlongBodyXGivesSection81sDragAndMoments) {
  const Airframe af;
  const double omega_h = hover_rotor_speed(af);
  const Eigen::Vector3d v(1.0, 0.0, 0.0);
  const Wrench on = wrench_at(af, Eigen::Vector3d::Zero(), true, v, kLevel);
  const Wrench off = wrench_at(af, Eigen::Vector3d::Zero(), false, v, kLevel);
  const Eigen::Vector3d dF = on.force - off.force, dM = on.torque - off.torque;
  // D_i = -|Omega_i| c_d a_perp at each hub: 4 Omega_h c_d = 0.2482 N against the airspeed.
  const double drag = 4.0 * omega_h * af.c_d;
  EXPECT_NEAR(dF.x(), -drag, 1e-12);
  EXPECT_NEAR(dF.y(), 0.0, 1e-15);
  EXPECT_NEAR(dF.z(), 0.0, 1e-15);
  // r_i x D_i: the hubs 5.8 cm above the CG (r_z = -0.05813087) pitch the nose up,
  // 4 (0.05813087) Omega_h c_d = 0.01443 N m; the arms' y components cancel in yaw.
  EXPECT_NEAR(dM.y(), 4.0 * 0.05813087 * omega_h * af.c_d, 1e-12);
  EXPECT_NEAR(dM.z(), 0.0, 1e-15);
  // M_i = -|Omega_i| c_r a_perp, the same sign for both spins: -4 Omega_h c_r = -0.003078 N m.
  EXPECT_NEAR(dM.x(), -4.0 * omega_h * af.c_r, 1e-12);
  // The decimals of section 8.1.
  EXPECT_NEAR(-dF.x(), 0.248, 5e-4);
  EXPECT_NEAR(-dF.x() / af.mass, 0.12, 1e-3);
  EXPECT_NEAR(dM.y(), 0.0144, 5e-5);
  EXPECT_NEAR(dM.x(), -0.0031, 5e-5);
}

TEST(Px4Plant, WindActsThroughTheAirspeedInBodyAxes) {
  const Airframe af;
  // At rest in a wind of 1 m/s toward the south the air moves past at +1 m/s along body x:
  // the same wrench as flying north at 1 m/s in still air, to the bit (v - w is the same number).
  const Wrench flying = wrench_at(af, Eigen::Vector3d::Zero(), true, Eigen::Vector3d(1, 0, 0), kLevel);
  const Wrench windy = wrench_at(af, Eigen::Vector3d(-1, 0, 0), true, Eigen::Vector3d::Zero(), kLevel);
  EXPECT_EQ(flying.force, windy.force);
  EXPECT_EQ(flying.torque, windy.torque);
  // Yawed 90 deg (nose east), flying east: the airspeed is again along body x, and the drag
  // points west in world axes. F_b = m (v_dot - g e_z) is in world axes.
  const Eigen::Vector4d east(std::cos(M_PI / 4), 0.0, 0.0, std::sin(M_PI / 4));
  const Wrench yawed = wrench_at(af, Eigen::Vector3d::Zero(), true, Eigen::Vector3d(0, 1, 0), east);
  EXPECT_NEAR(yawed.force.y(), flying.force.x(), 1e-12);
  EXPECT_NEAR(yawed.force.x(), 0.0, 1e-12);
  EXPECT_NEAR(yawed.torque.y(), flying.torque.y(), 1e-12);  // torques are in body axes
  EXPECT_NEAR(yawed.torque.x(), flying.torque.x(), 1e-12);
}

TEST(Px4Plant, HubVelocityIncludesTheBodyRate) {
  // a_i = R^T (v - w) + omega x r_i: yawing at 1 rad/s moves each hub tangentially; the drags
  // cancel as a force and damp the yaw by 4 Omega_h c_d (r_x^2 + r_y^2) = 8 Omega_h c_d 0.174^2.
  const Airframe af;
  const double omega_h = hover_rotor_speed(af);
  const Eigen::Vector3d yaw_rate(0.0, 0.0, 1.0);
  const Wrench on = wrench_at(af, Eigen::Vector3d::Zero(), true, Eigen::Vector3d::Zero(), kLevel, yaw_rate);
  const Wrench off = wrench_at(af, Eigen::Vector3d::Zero(), false, Eigen::Vector3d::Zero(), kLevel, yaw_rate);
  EXPECT_NEAR(on.torque.z() - off.torque.z(), -8.0 * omega_h * af.c_d * 0.174 * 0.174, 1e-12);
  EXPECT_NEAR((on.force - off.force).norm(), 0.0, 1e-15);
  EXPECT_NEAR(on.torque.x() - off.torque.x(), 0.0, 1e-15);
  EXPECT_NEAR(on.torque.y() - off.torque.y(), 0.0, 1e-15);
}

TEST(Px4Plant, OnePlantStepInWindAcceleratesAndPitchesAsTheDragSays) {
  // A run of a single 500 us step from the trim in 1 m/s of wind toward the south: the controllers
  // see the vehicle at rest and hold the trim, so the step integrates the drag alone:
  // v_x = -(4 Omega_h c_d / m) h and w = (M / J) h, to the change of drag within the step.
  const Airframe af;
  const double omega_h = hover_rotor_speed(af), h = 500e-6;
  RunOptions o;
  o.task = Task::step;
  o.duration = h;
  o.wind_ned = Eigen::Vector3d(-1, 0, 0);
  const Px4Metrics windy = simulate_px4(af, x500_settings(), o);
  o.wind_ned = Eigen::Vector3d::Zero();
  const Px4Metrics calm = simulate_px4(af, x500_settings(), o);
  ASSERT_DOUBLE_EQ(windy.T_flown, h);
  const Eigen::Vector3d dv = windy.final_velocity - calm.final_velocity;
  const Eigen::Vector3d dw = windy.final_omega - calm.final_omega;
  EXPECT_NEAR(dv.x(), -4.0 * omega_h * af.c_d / af.mass * h, 1e-3 * 6.0e-5);
  EXPECT_NEAR(dv.y(), 0.0, 1e-9);  // the rolling moment's roll tilts the thrust by 1e-8 rad within the step
  EXPECT_NEAR(dw.y(), 4.0 * 0.05813087 * omega_h * af.c_d / af.Iyy * h, 1e-3 * 3.0e-4);
  EXPECT_NEAR(dw.x(), -4.0 * omega_h * af.c_r / af.Ixx * h, 1e-3 * 6.5e-5);
  EXPECT_NEAR(dw.z(), 0.0, 1e-12);
}

TEST(Px4Plant, WindWithoutRotorDragIsRefused) {
  RunOptions o;
  o.wind_ned = Eigen::Vector3d(2, 0, 0);
  o.rotor_drag = false;
  EXPECT_THROW((void)simulate_px4(Airframe{}, x500_settings(), o), SettingsError);
}

// ---------------------------------------------------------------- section 8.3: the delay

std::vector<Px4Sample> step_rows(double delay, double duration) {
  RunOptions o;
  o.task = Task::step;
  o.duration = duration;
  o.delay = delay;
  std::vector<Px4Sample> rows;
  (void)simulate_px4(Airframe{}, x500_settings(), o, [&](const Px4Sample& r) { rows.push_back(r); }, 1);
  return rows;
}

long first_difference(const std::vector<Px4Sample>& a, const std::vector<Px4Sample>& b) {
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k)
    if (a[k].torque_sp != b[k].torque_sp || a[k].rate_sp != b[k].rate_sp) return static_cast<long>(k);
  return -1;
}

TEST(Px4Delay, ControllersSeeTheVehicleMoveTheDelayLater) {
  // px4-step at h = 500 us. The setpoint is sampled at t_k, not t_k - d, so every run answers
  // the step alike: the position loop at 1.000 s (k 2000), the attitude loop's rates at 1.005 s
  // (k 2010), the rate loop's torque at 1.0075 s (k 2015); the vehicle moves from then on.
  // Without delay the gyro sees that motion at its next sample, 1.010 s (k 2020). With 5 ms
  // (10 steps) it sees it at 1.015 s (k 2030), and with 10 ms at 1.020 s (k 2040).
  const auto none = step_rows(0.0, 1.05), five = step_rows(0.005, 1.05), ten = step_rows(0.010, 1.05);
  for (const auto* rows : {&none, &five, &ten}) {
    EXPECT_EQ((*rows)[2009].rate_sp, Eigen::Vector3d::Zero());
    EXPECT_NE((*rows)[2010].rate_sp, Eigen::Vector3d::Zero());
    EXPECT_EQ((*rows)[2014].torque_sp, Eigen::Vector3d::Zero());
    EXPECT_NE((*rows)[2015].torque_sp, Eigen::Vector3d::Zero());
  }
  // (The rates and torques stay exactly 0 through the trim's float drift of nm/s, which the
  // collective thrust alone answers by float steps; so they are the columns to compare.)
  EXPECT_EQ(first_difference(none, five), 2020);
  EXPECT_EQ(first_difference(five, ten), 2020 + 10);
}

TEST(Px4Delay, MustBeAWholeNumberOfPlantSteps) {
  RunOptions o;
  o.delay = 0.00075;  // 1.5 steps of 500 us
  EXPECT_THROW((void)simulate_px4(Airframe{}, x500_settings(), o), SettingsError);
}

// ---------------------------------------------------------------- trim

TEST(Px4Trim, HoverAtItsSetpointHoldsToAMicrometre) {
  // px4-step before its step at 1 s starts at its setpoint (0, 0, -2) in trim. Only float
  // rounding of the output chain (H, the mix, the ESC map) can move it, and no controller
  // output leaves zero torque (every rates and torque setpoint stays exactly 0).
  const auto rows = step_rows(0.0, 0.99);
  ASSERT_EQ(rows.size(), 1980u);
  double worst = 0.0;
  for (const Px4Sample& r : rows) {
    worst = std::max(worst, (r.position - Eigen::Vector3d(0, 0, -2)).norm());
    ASSERT_EQ(r.torque_sp, Eigen::Vector3d::Zero()) << r.t;
    ASSERT_EQ(r.rate_sp, Eigen::Vector3d::Zero()) << r.t;
  }
  EXPECT_LT(worst, 1e-6);
  RunOptions o;
  o.task = Task::step;
  o.duration = 0.99;
  const Px4Metrics m = simulate_px4(Airframe{}, x500_settings(), o);
  EXPECT_LT((m.final_position - Eigen::Vector3d(0, 0, -2)).norm(), 1e-6);
  EXPECT_LT(m.final_velocity.norm(), 1e-6);
  EXPECT_LT(m.pos_max, 1e-6);
  EXPECT_EQ(m.alloc_saturated_frac, 0.0);
}

}  // namespace
}  // namespace quadtune::px4

namespace quadtune::px4 {
namespace {

// In trim at its setpoint, PX4's cascade on the x500 holds the hover: over the 10 s of
// px4-hover, started at its setpoint, no step end is more than 1e-6 m away.
TEST(Px4Trim, TheTrimHoverHoldsWithinAMicrometreOverTenSeconds) {
  RunOptions o;
  o.task = Task::hover;
  o.duration = 10.0;
  o.start_at_setpoint = true;
  const Px4Metrics m = simulate_px4(Airframe{}, cascade_settings(x500_params()), o);
  EXPECT_FALSE(m.diverged);
  EXPECT_DOUBLE_EQ(m.T_flown, 10.0);
  EXPECT_LT(m.pos_max, 1e-6) << "largest position error over 10 s [m]";
  std::printf("trim hold over 10 s: pos_max %.3g m\n", m.pos_max);
}

}  // namespace
}  // namespace quadtune::px4
