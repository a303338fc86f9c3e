#include "core/controllers/any_controller.hpp"

#include <type_traits>

#include "core/controllers/controller_traits.hpp"

namespace quadtune {

AnyController make_controller(ControllerKind kind, const Eigen::VectorXd& values,
                              const ControllerContext& context) {
  return controller_traits(kind).make(values, context);
}

ControllerKind kind_of(const AnyController& controller) {
  // From the alternative's type, not its index: reordering the variant cannot change it.
  return std::visit([](const auto& c) { return std::decay_t<decltype(c)>::kind; }, controller);
}

}  // namespace quadtune
