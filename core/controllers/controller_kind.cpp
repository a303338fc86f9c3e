#include "core/controllers/controller_kind.hpp"

#include <cctype>

namespace quadtune {

std::optional<ControllerKind> parse_controller_kind(std::string_view name) {
  if (name.size() != 2) return std::nullopt;
  const char a = static_cast<char>(std::tolower(static_cast<unsigned char>(name[0])));
  const char b = static_cast<char>(std::tolower(static_cast<unsigned char>(name[1])));
  if (b != 'c') return std::nullopt;
  switch (a) {
    case 'p': return ControllerKind::PC;
    case 'w': return ControllerKind::WC;
    case 'm': return ControllerKind::MC;
    case 's': return ControllerKind::SC;
    default: return std::nullopt;
  }
}

std::string_view controller_kind_name(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::PC: return "pc";
    case ControllerKind::WC: return "wc";
    case ControllerKind::MC: return "mc";
    case ControllerKind::SC: return "sc";
  }
  return "?";
}

std::string_view controller_kind_label(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::PC: return "PC";
    case ControllerKind::WC: return "WC";
    case ControllerKind::MC: return "MC";
    case ControllerKind::SC: return "SC";
  }
  return "?";
}

std::string_view controller_kind_description(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::PC: return "PC: robust PID, model-based attitude loop (Miranda-Colorado & Aguilar 2019)";
    case ControllerKind::WC: return "WC: PID position, PD attitude (Wang et al.)";
    case ControllerKind::MC: return "MC: PID position, inertia-scaled PID attitude (Mellinger et al.)";
    case ControllerKind::SC: return "SC: sliding mode with a PID-like surface (Sumantri et al.)";
  }
  return "?";
}

}  // namespace quadtune
