#pragma once
// The closed-loop simulation (docs/model.md#simulation): plant, controller states, command
// filter and the three cost integrals in one fixed-size ODE state, integrated on the grid
// t_k = k h. A run is simulate(setup, sample, controller): what a batch shares, what this
// run draws, and a controller built (and validated) once per candidate.
//
// Scoring (running integrals, RMS sums, counts) always happens; recording (the full time
// series) only when a SampleSink is given, so a tuning run stores nothing per step.
#include <optional>
#include <string>
#include <string_view>

#include "core/controller.hpp"
#include "core/cost.hpp"
#include "core/controllers/any_controller.hpp"
#include "core/rotor_mixer.hpp"
#include "core/plant_sample.hpp"
#include "core/scenario.hpp"
#include "core/sim_setup.hpp"
#include "core/types.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

/// Layout of the ODE state vector.
namespace sim_index {
inline constexpr int r = 0, v = 3, eta = 6, zeta = 9;        // rigid body
inline constexpr int xi = 12, xi_eta = 15;                   // controller integrators
inline constexpr int att_d = 18, att_d_dot = 20;             // command filter
inline constexpr int cost_tracking = 22, cost_pm_sq = 23, cost_pe = 24;
inline constexpr int size = 25;
/// With the rotor lag on (DisturbanceTerms::rotor_lag) the state grows by the four rotors'
/// squared speeds w_k^2 [rad^2/s^2], after everything above (docs/model.md#rotor-lag).
inline constexpr int rotor_w_sq = 25;
inline constexpr int size_rotor_lag = 29;
}  // namespace sim_index

enum class RunStatus {
  Completed,           ///< the run reached Ts
  DivergedNonFinite,   ///< a state became NaN or infinite
  DivergedTilt,        ///< |phi| or |theta| exceeded the limit
  DivergedPosition,    ///< the position error exceeded the limit
  SolverFailed,        ///< the adaptive solver could not meet its tolerance
};

std::string_view run_status_name(RunStatus s);

/// Everything recorded at one grid time t_k, from the state at the start of the step.
struct Sample {
  double t = 0.0;
  RigidState x;                 ///< true state
  Measurement y;                ///< what the controller saw
  Reference ref;                ///< the reference the controller received
  Vec3 eta_d = Vec3::Zero();    ///< (phi_d, theta_d) from the command filter, psi_d
  Vec3 e_pos = Vec3::Zero();    ///< r_d - r (true)
  Vec3 e_att = Vec3::Zero();    ///< eta_d - eta (true)
  Wrench command;               ///< what the controller asked for
  Wrench applied;               ///< what the plant received
  Vec4 w = Vec4::Zero();        ///< rotor speeds [rad/s]
  Vec4 currents = Vec4::Zero(); ///< motor currents [A]
  double Pm = 0.0;              ///< mechanical power [W]
  double Pe = 0.0;              ///< electrical power [W]
  CostTerms L;                  ///< running index L(t) and its terms
  bool out_of_range = false, thrust_floor = false, tilt_limit = false;
};

/// Receives every grid sample when recording. Called once per step: never on the hot path
/// of a tuning run, which passes no sink.
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  /// Before the first sample: how many the run will record at most. Defined out of line (the
  /// lane kernels, compiled per instruction set, must not emit their own copy).
  virtual void begin(long samples);
  virtual void record(const Sample& s) = 0;
};

struct RunSummary {
  RunStatus status = RunStatus::Completed;
  std::string sentence;          ///< why the run stopped, for people
  bool diverged = false;
  double t_end = 0.0;            ///< time reached [s]
  double Ts = 0.0;               ///< task duration [s]
  long steps = 0;                ///< integration steps taken
  long samples = 0;              ///< grid samples scored
  Vec3 rms_pos = Vec3::Zero();   ///< RMS of e_x, e_y, e_z [m]
  Vec3 rms_att = Vec3::Zero();   ///< RMS of e_phi, e_theta, e_psi [rad]
  CostTerms terms;               ///< L(Ts) and its three terms (L = penalty when diverged)
  double L_rms = 0.0;            ///< sqrt(mean_k L(t_k)^2) (penalty when diverged)
  double objective = 0.0;        ///< what a tuner minimises: L or L_rms, or the penalty
  double peak_current = 0.0;     ///< max over samples and motors [A]
  double peak_tilt = 0.0;        ///< max over samples of |phi| and |theta| (true) [rad]
  double rms_current = 0.0;      ///< over samples and motors [A]
  double energy_J = 0.0;         ///< int Pe dt [J]
  double pe_hover = 0.0;         ///< nominal hover electrical power [W]
  long infeasible_samples = 0;   ///< samples with some w_k^2 outside [0, w_max^2]
  long clipped_samples = 0;      ///< the same, in clipped actuator mode
  long thrust_floor_samples = 0;
  long tilt_limit_samples = 0;
  long solver_evaluations = 0;   ///< right-hand-side evaluations
  double wall_s = 0.0;
};

/// Runs one closed-loop simulation: the hot path. Nothing is validated here: a SimSetup from
/// Scenario::setup(), a PlantSample that passed validate() and a controller that its
/// constructor checked are what it expects (a tuner validates each once, not per run).
RunSummary simulate(const SimSetup& setup, const PlantSample& sample,
                    const AnyController& controller, SampleSink* sink = nullptr);

}  // namespace quadtune
