#pragma once
// What the four controllers share around their laws: they are built from a Gains struct and a
// context (validated here, once), keep the nominal inertia I^ taken once, take sin/cos of the
// measured angles for the caller that has none, and show their gains and context to the
// simulation and the lane kernels. A controller derives from ControllerBase and writes only
// its law:
//
//   template <class T>
//   class XcControllerOf : public ControllerBase<XcControllerOf<T>, XcGainsOf, T, ControllerKind::XC> {
//     using Base = ControllerBase<...the same...>;
//    public:
//     using Base::Base;     // the constructor
//     using Base::compute;  // the overload without trig
//     ControllerOutputOf<T> compute(y, ref, s, trig_y) const;  // the law
//    private:
//     using Base::g_, Base::ctx_, Base::I_hat_;
//   };
//
// T is double for one simulation, Lanes<W> for W candidates in lockstep (core/lanes.hpp).
#include <optional>
#include <string>
#include <type_traits>

#include "core/controller.hpp"
#include "core/controllers/controller_kind.hpp"
#include "core/controllers/gain_vector.hpp"
#include "core/kinematics.hpp"
#include "core/types.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

/// What every controller's constructor checks: its gains, then the shared options and the
/// nominal model it believes in.
inline void check_controller_inputs(const std::optional<std::string>& gains_error,
                                    const ControllerContext& context) {
  throw_if_invalid(gains_error);
  throw_if_invalid(context.options.validate());
  throw_if_invalid(context.nominal.validate());
}

/// The shell of controller `Derived` = its XcControllerOf<T>, whose gains are GainsOf<T>.
template <class Derived, template <class> class GainsOf, class T, ControllerKind Kind>
class ControllerBase {
 public:
  using Gains = GainsOf<T>;
  using Number = T;
  static constexpr ControllerKind kind = Kind;

  /// Throws std::invalid_argument when the gains, the options or the nominal model are invalid
  /// (the lane form checks nothing: it is gathered from controllers that were checked one by
  /// one).
  ControllerBase(const Gains& gains, const ControllerContext& context)
      : g_(gains), ctx_(context), I_hat_(context.nominal.inertia()) {
    if constexpr (std::is_same_v<T, double>) check_controller_inputs(g_.validate(), ctx_);
  }

  /// Allocation-free; one sin/cos per measured angle, then the law with them
  /// (Derived::compute(y, ref, s, trig_y), core/controller.hpp).
  ControllerOutputOf<T> compute(const MeasurementOf<T>& y, const Reference& ref,
                                const ControllerStateOf<T>& s) const {
    return static_cast<const Derived&>(*this).compute(y, ref, s, EulerTrigOf<T>(y.eta));
  }

  const Gains& gains() const { return g_; }
  const ControllerContext& context() const { return ctx_; }

 protected:
  Gains g_;
  ControllerContext ctx_;
  Mat3 I_hat_;  ///< the nominal inertia [kg m^2]
};

}  // namespace quadtune
