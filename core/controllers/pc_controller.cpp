#include "core/controllers/pc_controller.hpp"

#include "core/controllers/gain_vector.hpp"

namespace quadtune {

namespace {

constexpr std::string_view kP = "position P [N/m]", kD = "position D [N s/m]",
                           kI = "position I [N/(m s)]", kLambda = "sliding-surface slope [1/s]",
                           kK = "surface gain [N m s/rad]";
constexpr GainTable<PcGains, Vec3, PcGains::size> kTable{
    "pc",
    {{{"kp_x", &PcGains::kp, 0, kP},
      {"kp_y", &PcGains::kp, 1, kP},
      {"kp_z", &PcGains::kp, 2, kP},
      {"kd_x", &PcGains::kd, 0, kD},
      {"kd_y", &PcGains::kd, 1, kD},
      {"kd_z", &PcGains::kd, 2, kD},
      {"ki_x", &PcGains::ki, 0, kI},
      {"ki_y", &PcGains::ki, 1, kI},
      {"ki_z", &PcGains::ki, 2, kI},
      {"lambda_phi", &PcGains::lambda, 0, kLambda},
      {"lambda_theta", &PcGains::lambda, 1, kLambda},
      {"lambda_psi", &PcGains::lambda, 2, kLambda},
      {"k_phi", &PcGains::k, 0, kK},
      {"k_theta", &PcGains::k, 1, kK},
      {"k_psi", &PcGains::k, 2, kK}}}};
static_assert(kTable.covers_each_component_once() &&
              sizeof(PcGains) == sizeof(double) * PcGains::size);

}  // namespace

const GainTable<PcGains, Vec3, PcGains::size>& gain_table(GainsTag<PcGains>) { return kTable; }

}  // namespace quadtune
