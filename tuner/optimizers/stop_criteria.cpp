#include "tuner/optimizers/stop_criteria.hpp"

#include "core/schema.hpp"

namespace quadtune {

const schema::Schema<StopCriteria>& stop_criteria_schema() {
  using namespace schema;
  using B = StopCriteria;
  static const Schema<B> s{
      "budget",
      {
          integer("max_evaluations", &B::max_evaluations, at_least(0, "(0 = no limit)"),
                  "objective evaluations; never exceeded"),
          integer("max_generations", &B::max_generations, at_least(0, "(0 = no limit)"),
                  "completed generations"),
          number("wall_seconds", &B::wall_seconds, non_negative("(0 = no limit)"), "s",
                 "wall-clock budget"),
          optional_number("target_cost", &B::target_cost, any_number(), "",
                          "stop once the best cost is at or below this (the paper's rule)"),
          integer("stagnation_generations", &B::stagnation_generations, at_least(0, "(0 = off)"),
                  "stop after this many generations without improvement"),
          number("stagnation_tolerance", &B::stagnation_tolerance, non_negative(), "",
                 "an improvement counts when it lowers the best cost by more than this fraction "
                 "of its magnitude"),
      },
      [](const B& b, const Schema<B>&) -> std::optional<Violation> {
        if (b.max_evaluations == 0 && b.max_generations == 0 && b.wall_seconds == 0.0)
          return Violation{"", "budget: none of max_evaluations, max_generations, wall_seconds is "
                               "set: set at least one so that the run ends"};
        return std::nullopt;
      }};
  return s;
}

std::optional<std::string> StopCriteria::validate() const { return stop_criteria_schema().validate(*this); }

namespace {
struct NameOf {
  StopReason reason;
  const char* name;
};
constexpr NameOf kNames[] = {
    {StopReason::MaxEvaluations, "max_evaluations"}, {StopReason::MaxGenerations, "max_generations"},
    {StopReason::TargetReached, "target_reached"},   {StopReason::WallClock, "wall_clock"},
    {StopReason::Stagnation, "stagnation"},          {StopReason::Interrupted, "interrupted"},
    {StopReason::Converged, "converged"},            {StopReason::Failed, "failed"},
};
}  // namespace

const char* stop_reason_name(StopReason reason) {
  for (const auto& n : kNames)
    if (n.reason == reason) return n.name;
  return "unknown";
}

std::optional<StopReason> stop_reason_from_name(const std::string& name) {
  for (const auto& n : kNames)
    if (name == n.name) return n.reason;
  return std::nullopt;
}

}  // namespace quadtune
