#include "core/controllers/mc_controller.hpp"

#include "core/controllers/gain_vector.hpp"

namespace quadtune {

namespace {

constexpr std::string_view kP = "position P [1/s^2]", kI = "position I [1/s^3]",
                           kD = "position D [1/s]", kPo = "attitude P [1/s^2]",
                           kIo = "attitude I [1/s^3]", kDo = "attitude D [1/s]";
constexpr GainTable<McGains, Vec3, McGains::size> kTable{
    "mc",
    {{{"kp_x", &McGains::kp, 0, kP},
      {"kp_y", &McGains::kp, 1, kP},
      {"kp_z", &McGains::kp, 2, kP},
      {"ki_x", &McGains::ki, 0, kI},
      {"ki_y", &McGains::ki, 1, kI},
      {"ki_z", &McGains::ki, 2, kI},
      {"kd_x", &McGains::kd, 0, kD},
      {"kd_y", &McGains::kd, 1, kD},
      {"kd_z", &McGains::kd, 2, kD},
      {"kpo_phi", &McGains::kpo, 0, kPo},
      {"kpo_theta", &McGains::kpo, 1, kPo},
      {"kpo_psi", &McGains::kpo, 2, kPo},
      {"kio_phi", &McGains::kio, 0, kIo},
      {"kio_theta", &McGains::kio, 1, kIo},
      {"kio_psi", &McGains::kio, 2, kIo},
      {"kdo_phi", &McGains::kdo, 0, kDo},
      {"kdo_theta", &McGains::kdo, 1, kDo},
      {"kdo_psi", &McGains::kdo, 2, kDo}}}};
static_assert(kTable.covers_each_component_once() &&
              sizeof(McGains) == sizeof(double) * McGains::size);

}  // namespace

const GainTable<McGains, Vec3, McGains::size>& gain_table(GainsTag<McGains>) { return kTable; }

}  // namespace quadtune
