#include "core/controllers/controller_traits.hpp"

#include <cctype>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace quadtune {

namespace {

constexpr std::size_t kKinds = kAllControllerKinds.size();

struct Texts {
  ControllerKind kind;
  std::string_view name, label, description;
};

constexpr std::array<Texts, kKinds> kTexts = {{
    {ControllerKind::PC, "pc", "PC",
     "PC: robust PID, model-based attitude loop (Miranda-Colorado & Aguilar 2019)"},
    {ControllerKind::WC, "wc", "WC", "WC: PID position, PD attitude (Wang et al.)"},
    {ControllerKind::MC, "mc", "MC",
     "MC: PID position, inertia-scaled PID attitude (Mellinger et al.)"},
    {ControllerKind::SC, "sc", "SC", "SC: sliding mode with a PID-like surface (Sumantri et al.)"},
}};

// Row i of the table is the enum's value i, kTexts[i] and AnyController's alternative i;
// kind_of() and controller_traits() rely on it, so any reordering fails to compile here.
template <std::size_t... I>
constexpr bool orders_agree(std::index_sequence<I...>) {
  return ((static_cast<std::size_t>(kAllControllerKinds[I]) == I) && ...) &&
         ((kTexts[I].kind == kAllControllerKinds[I]) && ...) &&
         ((std::variant_alternative_t<I, AnyController>::kind == kAllControllerKinds[I]) && ...);
}
static_assert(std::variant_size_v<AnyController> == kKinds);
static_assert(orders_agree(std::make_index_sequence<kKinds>{}));

template <class C>
AnyController make_as(const Eigen::VectorXd& values, const ControllerContext& context) {
  return C(C::Gains::from_vector(values), context);
}

template <class C>
Eigen::VectorXd paper_as() {
  return C::Gains::paper().to_vector();
}

template <std::size_t... I>
std::array<ControllerTraits, kKinds> make_table(std::index_sequence<I...>) {
  return {ControllerTraits{kTexts[I].kind, kTexts[I].name, kTexts[I].label, kTexts[I].description,
                           std::variant_alternative_t<I, AnyController>::Gains::names(),
                           std::variant_alternative_t<I, AnyController>::Gains::docs(),
                           &paper_as<std::variant_alternative_t<I, AnyController>>,
                           &make_as<std::variant_alternative_t<I, AnyController>>}...};
}

bool in_enum(ControllerKind kind) { return static_cast<std::size_t>(kind) < kKinds; }

}  // namespace

const std::array<ControllerTraits, kKinds>& all_controller_traits() {
  // Built on first use: the gain names live in the controllers' translation units.
  static const std::array<ControllerTraits, kKinds> table =
      make_table(std::make_index_sequence<kKinds>{});
  return table;
}

const ControllerTraits& controller_traits(ControllerKind kind) {
  if (kind == ControllerKind::PX4)
    throw std::invalid_argument("px4 is not one of the paper's controllers: it flies an airframe in a loop of its own "
                                "(core/px4/px4_run.hpp)");
  if (!in_enum(kind))
    throw std::invalid_argument("unknown controller kind " +
                                std::to_string(static_cast<int>(kind)));
  return all_controller_traits()[static_cast<std::size_t>(kind)];
}

// The name functions of controller_kind.hpp read kTexts directly: they need no gains.

std::string_view controller_kind_name(ControllerKind kind) {
  if (kind == ControllerKind::PX4) return "px4";
  return in_enum(kind) ? kTexts[static_cast<std::size_t>(kind)].name : "?";
}

std::string_view controller_kind_label(ControllerKind kind) {
  if (kind == ControllerKind::PX4) return "PX4";
  return in_enum(kind) ? kTexts[static_cast<std::size_t>(kind)].label : "?";
}

std::string_view controller_kind_description(ControllerKind kind) {
  if (kind == ControllerKind::PX4)
    return "PX4: PX4 v1.16.2's multicopter cascade on an airframe, gains named by PX4 parameters (docs/px4.md)";
  return in_enum(kind) ? kTexts[static_cast<std::size_t>(kind)].description : "?";
}

}  // namespace quadtune
