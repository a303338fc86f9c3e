#include "core/stage_references.hpp"

#include <cmath>

#include "core/integrators/bs3.hpp"
#include "core/integrators/rk4.hpp"
#include "core/sim_setup.hpp"

namespace quadtune {

namespace {

Reference with_feedforward(Reference r, FeedForward f) {
  // As ClosedLoop::reference: without feed-forward the controller sees positions and yaw only.
  if (f != FeedForward::Full) {
    r.vel.setZero();
    r.acc.setZero();
    r.jerk.setZero();
    r.psi_dot = r.psi_ddot = r.psi_dddot = 0.0;
  }
  return r;
}

}  // namespace

std::shared_ptr<const StageReferences> StageReferences::sample(const SimSetup& s) {
  if (!s.reference || s.method == IntegratorMethod::DP45) return nullptr;
  std::shared_ptr<StageReferences> table(new StageReferences());
  const double h = s.step;
  const long N = std::lround(s.reference->duration() / h);
  table->per_step_ = s.method == IntegratorMethod::RK4 ? 4 : 3;
  table->steps_ = N + 1;
  table->reference_ = s.reference.get();
  table->step_ = h;
  table->method_ = static_cast<int>(s.method);
  table->feedforward_ = static_cast<int>(s.feedforward);
  table->refs_.reserve(static_cast<std::size_t>(table->steps_ * table->per_step_));
  using Probe = Eigen::Matrix<double, 1, 1>;
  const Probe zero = Probe::Zero();
  auto record = [&](double t, const Probe&) {
    table->refs_.push_back(with_feedforward(s.reference->at(t), s.feedforward));
    return zero;
  };
  for (long k = 0; k <= N; ++k) {
    // The drivers' grid time, then the stage times exactly as the integrator forms them.
    const double t = static_cast<double>(k) * h;
    table->refs_.push_back(with_feedforward(s.reference->at(t), s.feedforward));
    if (s.method == IntegratorMethod::RK4) rk4_step(record, t, h, zero, zero);
    else bs3_step(record, t, h, zero, zero);
  }
  return table;
}

const StageReferences* StageReferences::for_run(const SimSetup& s) noexcept {
  return s.method != IntegratorMethod::DP45 && s.stage_references && s.stage_references->fits(s)
             ? s.stage_references.get()
             : nullptr;
}

bool StageReferences::fits(const SimSetup& s) const noexcept {
  return s.reference.get() == reference_ && s.step == step_ &&
         static_cast<int>(s.method) == method_ && static_cast<int>(s.feedforward) == feedforward_;
}

}  // namespace quadtune
