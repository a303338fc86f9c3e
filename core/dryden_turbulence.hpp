#pragma once
// Dryden turbulence, low-altitude model of MIL-F-8785C §3.7 / MIL-HDBK-1797
// (docs/robust.md#dryden-turbulence):
//
//   L_w = h,  L_u = L_v = h / (0.177 + 0.000823 h)^1.2          (h, L in ft)
//   sigma_w = 0.1 W20,  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4
//
// u (longitudinal) is the first-order process with autocorrelation sigma_u^2 exp(-V|tau|/L_u);
// v and w are the second-order Dryden processes with sigma^2 (1 - V|tau|/(2L)) exp(-V|tau|/L).
// Each is a shaping filter driven by seeded white noise and discretised exactly for the
// fixed step dt (the transition matrix and the integrated noise covariance in closed form), so
// the sampled series has the continuous model's statistics at any dt, and it starts from the
// stationary distribution rather than from rest.
//
// Parameters are frozen at construction (altitude, airspeed): a gain-tuning flight stays within
// a few metres of its start altitude, and recomputing the filters per step would cost
// exponentials in the hot loop for a change the model's accuracy does not resolve.
#include <cstdint>
#include <optional>
#include <string>

#include "core/lanes.hpp"
#include "core/normal_stream.hpp"
#include "core/types.hpp"

namespace quadtune {

struct DrydenOptions {
  std::string key = "wind.turbulence";  ///< prefix of the messages of validate()
  double w20 = 0.0;             ///< mean wind speed at 20 ft (6.1 m) [m/s]; 0 gives no turbulence
  double altitude = 10.0;       ///< height above ground [m]
  double airspeed = 0.0;        ///< speed of the vehicle relative to the mean air mass [m/s]
  double heading = 0.0;         ///< direction the mean wind blows toward, from +x to +y [rad]
  double dt = 1e-3;             ///< sample step [s]
  /// Altitudes below this are raised to it: L_w = h -> 0 would make w white noise of
  /// unbounded bandwidth. 10 ft, where the specification's scale-length curves start.
  double altitude_floor = 3.048;
  /// Airspeeds below this are raised to it: the time constants are L / V, which a hovering
  /// vehicle in calm air would make infinite (turbulence frozen in place).
  double airspeed_floor = 1.0;
  std::uint64_t seed = 1;

  /// Empty when usable; otherwise "<key>.<field> = <value>: <what is wanted>".
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// The model's quantities after the floors, SI units.
struct DrydenParameters {
  double altitude = 0.0;  ///< h used [m]
  double airspeed = 0.0;  ///< V used [m/s]
  double L_u = 0.0, L_v = 0.0, L_w = 0.0;              ///< scale lengths [m]
  double sigma_u = 0.0, sigma_v = 0.0, sigma_w = 0.0;  ///< intensities [m/s]
};

/// Upper end of the low-altitude model (1000 ft); validate() rejects altitudes above it.
inline constexpr double kDrydenMaxAltitude = 304.8;

[[nodiscard]] DrydenParameters dryden_parameters(const DrydenOptions& options);

/// One lane's filter coefficients, after the floors: what the sampled process needs, computed
/// with the C library at construction (exponentials and powers; not in the hot loop).
struct DrydenCoefficients {
  /// Exact discrete form of one second-order Dryden filter (v or w).
  struct Second {
    double phi[2][2] = {};   ///< state transition over dt
    double chol[2][2] = {};  ///< lower Cholesky factor of the noise covariance over dt
    double sd1 = 0.0, sd2 = 0.0;  ///< stationary standard deviations of the two (uncorrelated) states
    double c1 = 0.0, c2 = 0.0;    ///< output row
  };
  DrydenParameters params;
  double a_u = 0.0, b_u = 0.0;  ///< u_{k+1} = a u_k + b n_k
  Second v, w;
  double cos_h = 1.0, sin_h = 0.0;  ///< of the heading
  std::uint64_t seed[3] = {};       ///< the u, v and w streams' seeds
};

/// Throws std::invalid_argument with validate()'s message.
[[nodiscard]] DrydenCoefficients dryden_coefficients(const DrydenOptions& options);

// The sampled process over a number type T (core/lanes.hpp): double for one run, Lanes<W> for W
// runs, lane i built from its own options and equal bit for bit, sample for sample, to the
// scalar object built from them. In the lane types' per-instruction-set namespace, so each lane
// kernel has its own copy, T = double included.
inline namespace QUADTUNE_LANE_ISA {

/// Gust velocities sampled every dt. Each lane draws its normals from its own three streams
/// (u, v, w: derive_seed(seed, {stream tag, component}), so a component's series does not depend
/// on how many numbers the others consume), through NormalStreamOf (core/normal_stream.hpp):
/// v and w take one Box-Muller pair per sample, u one pair every second sample (the pair's
/// second normal is the next sample's).
template <class T>
class DrydenTurbulenceOf {
 public:
  static constexpr int kLanes = lane_count<T>;
  using V3 = Vec3Of<T>;

  /// One run (T = double). Throws std::invalid_argument with validate()'s message.
  explicit DrydenTurbulenceOf(const DrydenOptions& options)
    requires(kLanes == 1)
      : DrydenTurbulenceOf(&options) {}

  /// kLanes runs, lane i from per_lane[i]. Throws std::invalid_argument with the message of
  /// the first lane whose options are not usable.
  explicit DrydenTurbulenceOf(const DrydenOptions* per_lane) {
    for (int i = 0; i < kLanes; ++i) {
      const DrydenCoefficients c = dryden_coefficients(per_lane[i]);
      params_[i] = c.params;
      for (int j = 0; j < 3; ++j) seed_[j][i] = c.seed[j];
      set_lane(a_u_, i, c.a_u);
      set_lane(b_u_, i, c.b_u);
      set_lane(sigma_u_, i, c.params.sigma_u);
      set_lane(cos_h_, i, c.cos_h);
      set_lane(sin_h_, i, c.sin_h);
      set_second(v_, i, c.v);
      set_second(w_, i, c.w);
    }
    reset();
  }

  /// Gust velocity at the current sample t_k = k dt, inertial frame (z up) [m/s].
  [[nodiscard]] const V3& gust_I() const { return gust_I_; }
  /// The same in wind axes: (u along the mean wind, v to its left, w up).
  [[nodiscard]] const V3& gust_wind_axes() const { return uvw_; }
  [[nodiscard]] std::uint64_t index() const { return k_; }
  [[nodiscard]] const DrydenParameters& parameters(int lane = 0) const { return params_[lane]; }

  /// Advances to t_{k+1}. No allocation, no loop over lanes.
  void step() {
    T n_u;
    if (have_spare_u_) {
      n_u = spare_u_;
    } else {
      rng_u_.normal_pair(n_u, spare_u_);
    }
    have_spare_u_ = !have_spare_u_;
    u_ = a_u_ * u_ + b_u_ * n_u;
    uvw_ = V3(u_, advance(v_, rng_v_), advance(w_, rng_w_));
    ++k_;
    update_output();
  }

  /// Back to k = 0 and the seeds' first sample, drawn from the stationary distribution.
  void reset() {
    for (int i = 0; i < kLanes; ++i) {
      rng_u_.seed_lane(i, seed_[0][i]);
      rng_v_.seed_lane(i, seed_[1][i]);
      rng_w_.seed_lane(i, seed_[2][i]);
    }
    k_ = 0;
    T n_u;
    rng_u_.normal_pair(n_u, spare_u_);
    have_spare_u_ = true;
    u_ = sigma_u_ * n_u;
    start(v_, rng_v_);
    start(w_, rng_w_);
    uvw_ = V3(u_, v_.c1 * v_.x1 + v_.c2 * v_.x2, w_.c1 * w_.x1 + w_.c2 * w_.x2);
    update_output();
  }

 private:
  /// DrydenCoefficients::Second per lane, with the filter's state.
  struct Second {
    T phi00, phi01, phi10, phi11;
    T chol00, chol10, chol11;
    T sd1, sd2, c1, c2;
    T x1, x2;
  };

  static void set_second(Second& f, int i, const DrydenCoefficients::Second& c) {
    set_lane(f.phi00, i, c.phi[0][0]);
    set_lane(f.phi01, i, c.phi[0][1]);
    set_lane(f.phi10, i, c.phi[1][0]);
    set_lane(f.phi11, i, c.phi[1][1]);
    set_lane(f.chol00, i, c.chol[0][0]);
    set_lane(f.chol10, i, c.chol[1][0]);
    set_lane(f.chol11, i, c.chol[1][1]);
    set_lane(f.sd1, i, c.sd1);
    set_lane(f.sd2, i, c.sd2);
    set_lane(f.c1, i, c.c1);
    set_lane(f.c2, i, c.c2);
  }
  static void start(Second& f, NormalStreamOf<T>& rng) {
    T n1, n2;
    rng.normal_pair(n1, n2);
    f.x1 = f.sd1 * n1;
    f.x2 = f.sd2 * n2;
  }
  static T advance(Second& f, NormalStreamOf<T>& rng) {
    T n1, n2;
    rng.normal_pair(n1, n2);
    const T x1 = f.phi00 * f.x1 + f.phi01 * f.x2 + f.chol00 * n1;
    const T x2 = f.phi10 * f.x1 + f.phi11 * f.x2 + f.chol10 * n1 + f.chol11 * n2;
    f.x1 = x1;
    f.x2 = x2;
    return f.c1 * f.x1 + f.c2 * f.x2;
  }
  void update_output() {
    gust_I_ = V3(cos_h_ * uvw_.x() - sin_h_ * uvw_.y(), sin_h_ * uvw_.x() + cos_h_ * uvw_.y(),
                 uvw_.z());
  }

  // Plain arrays of trivial types: nothing here needs a destructor, which a lane kernel would
  // otherwise emit outside its namespace (std::array<DrydenOptions, W>'s did).
  DrydenParameters params_[kLanes];
  std::uint64_t seed_[3][kLanes] = {};
  T a_u_, b_u_, sigma_u_;
  Second v_, w_;
  T u_, spare_u_;
  bool have_spare_u_ = false;
  NormalStreamOf<T> rng_u_, rng_v_, rng_w_;
  V3 uvw_ = V3::Zero();
  V3 gust_I_ = V3::Zero();
  T cos_h_, sin_h_;
  std::uint64_t k_ = 0;
};

/// One run's turbulence, the scalar case.
using DrydenTurbulence = DrydenTurbulenceOf<double>;

}  // namespace QUADTUNE_LANE_ISA
}  // namespace quadtune
