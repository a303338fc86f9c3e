#pragma once
// Everything quadtune knows about a controller kind, in one row per kind: what the names,
// gain-set files, help texts and factories read, so adding a controller is one row plus its
// alternative in AnyController, not an edit to every switch over ControllerKind.
#include <array>
#include <span>
#include <string_view>

#include <Eigen/Core>

#include "core/controllers/any_controller.hpp"
#include "core/controllers/controller_kind.hpp"

namespace quadtune {

struct ControllerTraits {
  ControllerKind kind;
  std::string_view name;         ///< "pc": files and the command line (null-terminated)
  std::string_view label;        ///< "PC": tables and plots (null-terminated)
  std::string_view description;  ///< one line for help texts and reports
  std::span<const std::string_view> gain_names;  ///< the Gains struct's names(), vector order
  std::span<const std::string_view> gain_docs;   ///< meaning and unit of each gain
  Eigen::VectorXd (*paper_gains)();              ///< the paper's tuned gains, vector order
  /// The controller with `values` in gain_names order; throws std::invalid_argument.
  AnyController (*make)(const Eigen::VectorXd& values, const ControllerContext& context);
};

/// The rows in the order of kAllControllerKinds (= the enum's, = AnyController's).
const std::array<ControllerTraits, kAllControllerKinds.size()>& all_controller_traits();

/// The row of `kind`; throws std::invalid_argument for a value outside the enum.
const ControllerTraits& controller_traits(ControllerKind kind);

}  // namespace quadtune
