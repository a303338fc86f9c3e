#pragma once
// One of the four controllers, chosen at run time without virtual calls: the simulation
// std::visit's once and runs its loop on the concrete type. A gain set (core/gain_set.hpp)
// becomes one through its own make_controller there.
#include <variant>

#include <Eigen/Core>

#include "core/controller.hpp"
#include "core/controllers/any_controller_fwd.hpp"
#include "core/controllers/controller_kind.hpp"
#include "core/controllers/mc_controller.hpp"
#include "core/controllers/pc_controller.hpp"
#include "core/controllers/sc_controller.hpp"
#include "core/controllers/wc_controller.hpp"

namespace quadtune {

/// The tuner's form: `values` in the order of the Gains struct's names().
/// Throws std::invalid_argument for a wrong count or an invalid gain, or an invalid context.
AnyController make_controller(ControllerKind kind, const Eigen::VectorXd& values,
                              const ControllerContext& context);

ControllerKind kind_of(const AnyController& controller);

/// One evaluation through std::visit; for loops, visit once outside instead.
inline ControllerOutput compute(const AnyController& c, const Measurement& y,
                                const Reference& ref, const ControllerState& s) {
  return std::visit([&](const auto& k) { return k.compute(y, ref, s); }, c);
}

}  // namespace quadtune
