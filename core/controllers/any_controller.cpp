#include "core/controllers/any_controller.hpp"

#include <stdexcept>
#include <string>

#include "core/gain_set.hpp"

namespace quadtune {

AnyController make_controller(const GainSet& gains, const ControllerContext& context) {
  const Eigen::VectorXd v = ordered_gain_values(gains);
  return make_controller(gains.controller, v, context);
}

AnyController make_controller(ControllerKind kind, const Eigen::VectorXd& values,
                              const ControllerContext& context) {
  switch (kind) {
    case ControllerKind::PC: return PcController(PcGains::from_vector(values), context);
    case ControllerKind::WC: return WcController(WcGains::from_vector(values), context);
    case ControllerKind::MC: return McController(McGains::from_vector(values), context);
    case ControllerKind::SC: return ScController(ScGains::from_vector(values), context);
  }
  throw std::invalid_argument("make_controller: unknown controller kind");
}

ControllerKind kind_of(const AnyController& controller) {
  return static_cast<ControllerKind>(controller.index());
}

}  // namespace quadtune
