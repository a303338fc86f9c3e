#pragma once
// What the benchmark programs share: the scenarios they time and a representative in-flight
// operating point (a tilted, moving vehicle, so no branch sees the trivial hover case).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/controller.hpp"
#include "core/controllers/controller_kind.hpp"
#include "core/rng.hpp"
#include "core/scenario.hpp"
#include "core/types.hpp"
#include "trajgen/reference.hpp"

namespace quadtune::bench {

/// The target scenario of bench/results/README.md: p2p-T, nominal plant, default profile,
/// BS3 with h = 1 ms (25,000 steps).
inline Scenario p2p_t_nominal() {
  Scenario s;
  s.task.kind = TaskKind::P2P;
  s.task.traj = TrajMode::T;
  apply_profile(s, Profile::Default);
  return s;
}

/// n points near the centre of the cube (factors within about +-12 % of the paper gains), so
/// that every run completes and the load is even; the seed depends on n only. The candidates
/// of bench_population and bench_mpi_batch.
inline std::vector<Eigen::VectorXd> centre_candidates(int n, Eigen::Index dim) {
  Rng rng(derive_seed(7, {static_cast<std::uint64_t>(n)}));
  std::vector<Eigen::VectorXd> points;
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd u(dim);
    for (Eigen::Index j = 0; j < dim; ++j) u[j] = 0.45 + 0.1 * rng.uniform();
    points.push_back(u);
  }
  return points;
}

inline RigidState flight_state() {
  RigidState x;
  x.r_I = Vec3(0.31, 0.52, 0.77);
  x.v_I = Vec3(0.12, -0.08, 0.05);
  x.eta = Vec3(0.031, -0.024, 0.21);
  x.zeta_B = Vec3(0.05, -0.03, 0.02);
  return x;
}

inline Measurement flight_measurement() {
  const RigidState x = flight_state();
  Measurement y;
  y.r_I = x.r_I;
  y.v_I = x.v_I;
  y.eta = x.eta;
  y.zeta_B = x.zeta_B;
  y.eta_dot = Vec3(0.049, -0.031, 0.021);
  return y;
}

inline Reference flight_reference() {
  Reference r;
  r.pos = Vec3(0.35, 0.5, 0.8);
  r.vel = Vec3(0.1, -0.05, 0.04);
  r.acc = Vec3(0.02, 0.01, -0.01);
  r.psi = 0.2;
  r.psi_dot = 0.01;
  return r;
}

inline ControllerState flight_controller_state() {
  ControllerState s;
  s.xi = Vec3(0.01, -0.02, 0.005);
  s.xi_eta = Vec3(0.001, 0.002, -0.001);
  s.att_d = Vec2(0.03, -0.025);
  s.att_d_dot = Vec2(0.01, 0.02);
  return s;
}

}  // namespace quadtune::bench
