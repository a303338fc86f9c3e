#include "core/px4/cascade_settings.hpp"

#include <cmath>
#include <string>

namespace quadtune::px4 {

float motor_speed_command(float u, float f, float esc_min, float esc_max) {
  return motor_speed_command_of(u, f, esc_min, esc_max);
}

CascadeSettings cascade_settings(const ParamSet& p, int h_us, float gyro_hz) {
  if (const auto refusal = unsupported_setting(p)) throw SettingsError(*refusal);
  CascadeSettings s;
  s.gyro_hz = gyro_hz;
  s.gyro_period_us = static_cast<int>(std::lround(1e6 / gyro_hz));
  const float gyro_period = 1e6f / gyro_hz;
  const int ratemax = p.integer("IMU_GYRO_RATEMAX");
  const int integ = p.integer("IMU_INTEG_RATE");
  if (ratemax <= 0) throw SettingsError("IMU_GYRO_RATEMAX = " + std::to_string(ratemax) + ": must be positive");
  if (integ <= 0) throw SettingsError("IMU_INTEG_RATE = " + std::to_string(integ) + ": must be positive");
  s.rate_divider = std::max(1, static_cast<int>(std::round((1e6f / static_cast<float>(ratemax)) / gyro_period)));
  s.attitude_divider = std::max(1, static_cast<int>(std::round((1e6f / static_cast<float>(integ)) / gyro_period)));
  s.position_period_us = p.integer("EKF2_PREDICT_US");
  auto whole = [&](const char* what, int period_us) {
    if (period_us <= 0 || period_us % h_us != 0)
      throw SettingsError(std::string(what) + ": a period of " + std::to_string(period_us) +
                          " us is not a whole number of plant steps of " + std::to_string(h_us) +
                          " us; choose a rate whose period is a multiple of the step");
  };
  whole("gyro sample rate", s.gyro_period_us);
  whole("EKF2_PREDICT_US", s.position_period_us);
  s.gyro_cutoff_hz = p.real("IMU_GYRO_CUTOFF");
  s.dgyro_cutoff_hz = p.real("IMU_DGYRO_CUTOFF");

  const char* axes[3] = {"ROLL", "PITCH", "YAW"};
  const char* lims[3] = {"MC_RR_INT_LIM", "MC_PR_INT_LIM", "MC_YR_INT_LIM"};
  for (int a = 0; a < 3; ++a) {
    const std::string base = std::string("MC_") + axes[a] + "RATE_";
    const float K = p.real(base + "K");
    s.rate.p[a] = K * p.real(base + "P");
    s.rate.i[a] = K * p.real(base + "I");
    s.rate.d[a] = K * p.real(base + "D");
    s.rate.ff[a] = p.real(base + "FF");
    s.rate.integrator_limit[a] = p.real(lims[a]);
    s.attitude.p[a] = p.real(std::string("MC_") + axes[a] + "_P");
    s.attitude.rate_max[a] = radians(p.real(base + "MAX"));
  }
  s.rate.yaw_torque_cutoff_hz = p.real("MC_YAW_TQ_CUTOFF");
  s.attitude.yaw_weight = p.real("MC_YAW_WEIGHT");

  PositionGains& g = s.position;
  g.pos_p = {p.real("MPC_XY_P"), p.real("MPC_XY_P"), p.real("MPC_Z_P")};
  g.vel_p = {p.real("MPC_XY_VEL_P_ACC"), p.real("MPC_XY_VEL_P_ACC"), p.real("MPC_Z_VEL_P_ACC")};
  g.vel_i = {p.real("MPC_XY_VEL_I_ACC"), p.real("MPC_XY_VEL_I_ACC"), p.real("MPC_Z_VEL_I_ACC")};
  g.vel_d = {p.real("MPC_XY_VEL_D_ACC"), p.real("MPC_XY_VEL_D_ACC"), p.real("MPC_Z_VEL_D_ACC")};
  g.vel_max_xy = p.real("MPC_XY_VEL_MAX");
  g.vel_max_up = p.real("MPC_Z_VEL_MAX_UP");
  g.vel_max_down = p.real("MPC_Z_VEL_MAX_DN");
  // The responsiveness parameters override the limits when they are set (non-negative).
  if (p.real("MPC_XY_VEL_ALL") >= 0.f) g.vel_max_xy = p.real("MPC_XY_VEL_ALL");
  if (p.real("MPC_Z_VEL_ALL") >= 0.f) {
    g.vel_max_up = p.real("MPC_Z_VEL_ALL");
    g.vel_max_down = 0.75f * p.real("MPC_Z_VEL_ALL");
  }
  float tilt = p.real("MPC_TILTMAX_AIR");
  const float resp = p.real("SYS_VEHICLE_RESP");
  if (resp >= 0.f) {
    const float r = resp * resp;
    tilt = r < 0.5f ? 45.f : std::fmin(89.f, 45.f + (70.f - 45.f) * ((r - 0.5f) * 2.f));
  }
  tilt = std::fmin(tilt, 89.f);
  g.tilt_max = radians(tilt);
  g.thr_min = p.real("MPC_THR_MIN");
  g.thr_max = p.real("MPC_THR_MAX");
  g.thr_xy_margin = p.real("MPC_THR_XY_MARG");
  g.decouple_acceleration = p.integer("MPC_ACC_DECOUPLE") != 0;
  const float position_hz = 1e6f / static_cast<float>(s.position_period_us);
  const float dt_n = 1.f / position_hz;
  g.vel_lp_alpha = AlphaFilter::alpha_for(dt_n, p.real("MPC_VEL_LP"));
  // An invalid derivative cutoff leaves PX4's filter at its initial alpha of 0: no output.
  const float veld = p.real("MPC_VELD_LP");
  g.veld_lp_alpha = veld >= position_hz / 2.f ? 0.f : AlphaFilter::alpha_for(dt_n, veld);
  if (p.real("MPC_VEL_LP") >= position_hz / 2.f) g.vel_lp_alpha = 0.f;
  s.thr_hover_param = clampf(p.real("MPC_THR_HOVER"), g.thr_min, g.thr_max);
  s.use_hover_estimate = p.integer("MPC_USE_HTE") != 0;

  for (int i = 0; i < 4; ++i) {
    const std::string r = "CA_ROTOR" + std::to_string(i) + "_";
    RotorGeometry& rg = s.rotors[static_cast<std::size_t>(i)];
    rg.position = {p.real(r + "PX"), p.real(r + "PY"), p.real(r + "PZ")};
    rg.axis = {p.real(r + "AX"), p.real(r + "AY"), p.real(r + "AZ")};
    rg.ct = p.real(r + "CT");
    rg.km = p.real(r + "KM");
    rg.slew = p.real("CA_R" + std::to_string(i) + "_SLEW");
  }
  if (const auto bad = ControlAllocator::check_geometry(s.rotors)) throw SettingsError(*bad);
  s.ca_method = p.integer("CA_METHOD");
  s.thr_mdl_fac = p.real("THR_MDL_FAC");
  const float lo = static_cast<float>(p.integer("SIM_GZ_EC_MIN1"));
  const float hi = static_cast<float>(p.integer("SIM_GZ_EC_MAX1"));
  s.esc_min = std::fmin(lo, hi);
  s.esc_max = std::fmax(lo, hi);
  s.esc_from_params = p.has("SIM_GZ_EC_MIN1") || p.has("SIM_GZ_EC_MAX1");
  return s;
}

}  // namespace quadtune::px4
