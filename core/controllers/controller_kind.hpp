#pragma once
// The controllers by name: the paper's four (docs/controllers.md), whose names are rows of the
// traits table (core/controllers/controller_traits.cpp), and PX4's multicopter cascade
// (docs/px4.md), which flies an airframe in a loop of its own (core/px4/px4_run.hpp) and whose
// "gains" are PX4 parameters. This header stays light for files that only need the enum and
// its names.
#include <array>
#include <optional>
#include <string_view>

namespace quadtune {

enum class ControllerKind { PC, WC, MC, SC, PX4 };

/// The paper's four controllers: the rows of the traits table and the alternatives of
/// AnyController, flying the paper's vehicle (PX4 is not among them).
inline constexpr std::array<ControllerKind, 4> kAllControllerKinds = {
    ControllerKind::PC, ControllerKind::WC, ControllerKind::MC, ControllerKind::SC};

/// "pc", "wc", "mc", "sc", "px4": the form files and the command line use.
std::string_view controller_kind_name(ControllerKind kind);

/// "PC", "WC", "MC", "SC": the form tables and plots use.
std::string_view controller_kind_label(ControllerKind kind);

/// One line for help texts and reports, e.g. "PC: robust PID (Miranda-Colorado & Aguilar 2019)".
std::string_view controller_kind_description(ControllerKind kind);

}  // namespace quadtune
