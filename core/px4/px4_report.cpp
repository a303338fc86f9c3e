#include "core/px4/px4_report.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace quadtune::px4 {

namespace {

nlohmann::json vec(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

// ZYX Euler angles [deg] of a unit quaternion (w, x, y, z).
Eigen::Vector3d euler_deg(const Eigen::Vector4d& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  const double pitch = std::asin(std::clamp(2.0 * (w * y - z * x), -1.0, 1.0));
  const double yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  return Eigen::Vector3d(roll, pitch, yaw) * (180.0 / M_PI);
}

}  // namespace

nlohmann::json metrics_to_json(const Px4Metrics& m) {
  nlohmann::json j;
  j["hover_thrust"] = m.hover_thrust;
  j["hover_thrust_trim"] = m.hover_thrust_trim;
  j["hover_rotor_speed"] = m.hover_rotor_speed;
  j["diverged"] = m.diverged;
  j["t_div"] = m.t_div ? nlohmann::json(*m.t_div) : nlohmann::json(nullptr);
  j["T_flown"] = m.T_flown;
  j["pos_rms"] = m.pos_rms;
  j["pos_max"] = m.pos_max;
  j["att_rms_deg"] = m.att_rms_deg;
  j["t_settle_5cm"] = m.t_settle_5cm;
  if (m.step_overshoot) j["step_overshoot"] = *m.step_overshoot;
  j["J_track"] = m.J_track;
  j["P_wrench_rms"] = m.P_wrench_rms;
  j["P_wrench_mean"] = m.P_wrench_mean;
  j["P_shaft_mean"] = m.P_shaft_mean;
  j["P_copper_mean"] = m.P_copper_mean;
  j["P_elec_mean"] = m.P_elec_mean;
  j["L"] = m.L;
  j["alloc_saturated_frac"] = m.alloc_saturated_frac;
  j["pos_update_failed"] = m.pos_update_failed;
  j["final"] = {{"pos", vec(m.final_position)},
                {"vel", vec(m.final_velocity)},
                {"euler_deg", vec(euler_deg(m.final_q))},
                {"omega", vec(m.final_omega)},
                {"rotor_w", vec(m.final_rotor_speed)}};
  return j;
}

std::string metrics_to_text(const Px4Metrics& m) {
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "status        %s\n"
                "pos_rms       %.6g m    pos_max %.6g m    att_rms %.6g deg\n"
                "J_track       %.6g m s  P_wrench_rms %.6g W  P_copper_mean %.6g W\n"
                "L             %.9g\n"
                "P_elec_mean   %.6g W (shaft %.6g W)\n"
                "t_settle_5cm  %.6g s    alloc_saturated_frac %.4g\n",
                m.diverged ? ("diverged at " + std::to_string(m.t_div.value_or(0.0)) + " s").c_str() : "completed",
                m.pos_rms, m.pos_max, m.att_rms_deg, m.J_track, m.P_wrench_rms, m.P_copper_mean, m.L, m.P_elec_mean,
                m.P_shaft_mean, m.t_settle_5cm, m.alloc_saturated_frac);
  std::string s = buf;
  if (m.step_overshoot) {
    std::snprintf(buf, sizeof buf, "step_overshoot %.6g m\n", *m.step_overshoot);
    s += buf;
  }
  return s;
}

void write_px4_csv(const std::filesystem::path& file, const std::vector<Px4Sample>& rows) {
  std::ostringstream o;
  o << "t,x,y,z,vx,vy,vz,roll_deg,pitch_deg,yaw_deg,qw,qx,qy,qz,p,q,r,x_ref,y_ref,z_ref,e_norm,"
       "W1,W2,W3,W4,wcmd1,wcmd2,wcmd3,wcmd4,u1,u2,u3,u4,thrust_sp,thrust_alloc,tq_roll,tq_pitch,tq_yaw,"
       "rate_sp_roll,rate_sp_pitch,rate_sp_yaw,att_err_deg,sat\n";
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, ",%.9g", v);
    o << buf;
  };
  for (const Px4Sample& s : rows) {
    std::snprintf(buf, sizeof buf, "%.6f", s.t);
    o << buf;
    for (int i = 0; i < 3; ++i) num(s.position[i]);
    for (int i = 0; i < 3; ++i) num(s.velocity[i]);
    const Eigen::Vector3d e = euler_deg(s.q);
    for (int i = 0; i < 3; ++i) num(e[i]);
    for (int i = 0; i < 4; ++i) num(s.q[i]);
    for (int i = 0; i < 3; ++i) num(s.omega[i]);
    for (int i = 0; i < 3; ++i) num(s.reference[i]);
    num(s.error);
    for (int i = 0; i < 4; ++i) num(s.rotor_speed[i]);
    for (int i = 0; i < 4; ++i) num(s.speed_command[i]);
    for (int i = 0; i < 4; ++i) num(s.actuator[i]);
    num(s.thrust_sp);
    num(s.thrust_alloc);
    for (int i = 0; i < 3; ++i) num(s.torque_sp[i]);
    for (int i = 0; i < 3; ++i) num(s.rate_sp[i]);
    num(s.attitude_error_deg);
    o << "," << (s.saturated ? 1 : 0) << "\n";
  }
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error(file.string() + ": cannot be written");
    out << o.str();
    if (!out) throw std::runtime_error(file.string() + ": write failed");
  }
  std::filesystem::rename(tmp, file);
}

}  // namespace quadtune::px4
