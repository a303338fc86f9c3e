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

#include "core/rng.hpp"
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

class DrydenTurbulence {
 public:
  /// Throws std::invalid_argument with validate()'s message.
  explicit DrydenTurbulence(const DrydenOptions& options);

  /// Gust velocity at the current sample t_k = k dt, inertial frame (z up) [m/s].
  [[nodiscard]] const Vec3& gust_I() const { return gust_I_; }
  /// The same in wind axes: (u along the mean wind, v to its left, w up).
  [[nodiscard]] const Vec3& gust_wind_axes() const { return uvw_; }
  [[nodiscard]] std::uint64_t index() const { return k_; }
  [[nodiscard]] const DrydenParameters& parameters() const { return params_; }
  [[nodiscard]] const DrydenOptions& options() const { return options_; }

  /// Advances to t_{k+1}. No allocation.
  void step();
  /// Back to k = 0 and the seed's first sample.
  void reset();

 private:
  /// Exact discrete form of one second-order Dryden filter (v or w).
  struct Second {
    double phi[2][2] = {};  ///< state transition over dt
    double chol[2][2] = {};  ///< lower Cholesky factor of the noise covariance over dt
    double p11 = 0.0, p22 = 0.0;  ///< stationary state variances (the states are uncorrelated)
    double c1 = 0.0, c2 = 0.0;    ///< output row
    double x1 = 0.0, x2 = 0.0;
  };
  static Second make_second(double sigma, double L, double V, double dt);
  static void start(Second& f, Rng& rng);
  static double advance(Second& f, Rng& rng);
  void update_output();

  DrydenOptions options_;
  DrydenParameters params_;
  double a_u_ = 0.0, b_u_ = 0.0;  ///< u_{k+1} = a u_k + b n_k
  Second v_, w_;
  double u_ = 0.0;
  Rng rng_u_, rng_v_, rng_w_;
  Vec3 uvw_ = Vec3::Zero();
  Vec3 gust_I_ = Vec3::Zero();
  double cos_h_ = 1.0, sin_h_ = 0.0;
  std::uint64_t k_ = 0;
};

}  // namespace quadtune
