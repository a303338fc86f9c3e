#pragma once
// AnyController named without the controllers' headers, for declarations that only take or
// return one (core/gain_set.hpp's make_controller). To build, copy or visit one, include
// core/controllers/any_controller.hpp.
#include <variant>

namespace quadtune {

template <class T>
class PcControllerOf;
template <class T>
class WcControllerOf;
template <class T>
class McControllerOf;
template <class T>
class ScControllerOf;

/// One of the four controllers; the alternatives in the order of ControllerKind (checked in
/// core/controllers/controller_traits.cpp).
using AnyController = std::variant<PcControllerOf<double>, WcControllerOf<double>,
                                   McControllerOf<double>, ScControllerOf<double>>;

}  // namespace quadtune
