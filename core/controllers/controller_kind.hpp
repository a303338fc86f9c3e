#pragma once
// The four controllers (docs/controllers.md) by name. The names are rows of the traits table
// (core/controllers/controller_traits.cpp); this header stays light for files that only
// need the enum and its names.
#include <array>
#include <optional>
#include <string_view>

namespace quadtune {

enum class ControllerKind { PC, WC, MC, SC };

inline constexpr std::array<ControllerKind, 4> kAllControllerKinds = {
    ControllerKind::PC, ControllerKind::WC, ControllerKind::MC, ControllerKind::SC};

/// "pc", "wc", "mc", "sc": the form files and the command line use.
std::string_view controller_kind_name(ControllerKind kind);

/// "PC", "WC", "MC", "SC": the form tables and plots use.
std::string_view controller_kind_label(ControllerKind kind);

/// One line for help texts and reports, e.g. "PC: robust PID (Miranda-Colorado & Aguilar 2019)".
std::string_view controller_kind_description(ControllerKind kind);

}  // namespace quadtune
