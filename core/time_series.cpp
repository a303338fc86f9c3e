#include "core/time_series.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace quadtune {

const char* time_series_csv_header() {
  return "t,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r,"
         "x_d,y_d,z_d,vx_d,vy_d,vz_d,ax_d,ay_d,az_d,phi_d,theta_d,psi_d,"
         "e_x,e_y,e_z,e_phi,e_theta,e_psi,"
         "F_cmd,tau_phi_cmd,tau_theta_cmd,tau_psi_cmd,F,tau_phi,tau_theta,tau_psi,"
         "w1,w2,w3,w4,i1,i2,i3,i4,Pm,Pe,L,out_of_range,thrust_floor,tilt_limit";
}

void write_time_series_csv(const std::filesystem::path& file, const std::vector<Sample>& samples) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::FILE* f = std::fopen(tmp.c_str(), "w");
    if (!f) throw std::runtime_error(file.string() + ": cannot write the time series");
    std::fprintf(f, "%s\n", time_series_csv_header());
    for (const Sample& s : samples) {
      std::fprintf(f, "%.6f", s.t);
      auto put3 = [f](const Vec3& v) { std::fprintf(f, ",%.9g,%.9g,%.9g", v[0], v[1], v[2]); };
      auto put4 = [f](const Vec4& v) {
        std::fprintf(f, ",%.9g,%.9g,%.9g,%.9g", v[0], v[1], v[2], v[3]);
      };
      put3(s.x.r_I);
      put3(s.x.v_I);
      put3(s.x.eta);
      put3(s.x.zeta_B);
      put3(s.ref.pos);
      put3(s.ref.vel);
      put3(s.ref.acc);
      put3(s.eta_d);
      put3(s.e_pos);
      put3(s.e_att);
      std::fprintf(f, ",%.9g", s.command.F);
      put3(s.command.tau_B);
      std::fprintf(f, ",%.9g", s.applied.F);
      put3(s.applied.tau_B);
      put4(s.w);
      put4(s.currents);
      std::fprintf(f, ",%.9g,%.9g,%.9g,%d,%d,%d\n", s.Pm, s.Pe, s.L.L, s.out_of_range ? 1 : 0,
                   s.thrust_floor ? 1 : 0, s.tilt_limit ? 1 : 0);
    }
    const bool ok = std::fflush(f) == 0 && !std::ferror(f);
    std::fclose(f);
    if (!ok) {
      std::filesystem::remove(tmp);
      throw std::runtime_error(file.string() + ": writing the time series failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) throw std::runtime_error(file.string() + ": " + ec.message());
}

}  // namespace quadtune
