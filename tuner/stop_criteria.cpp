#include "tuner/stop_criteria.hpp"

#include <cmath>
#include <sstream>

namespace quadtune {

namespace {
template <typename T>
std::string bad(const char* field, T value, const char* want) {
  std::ostringstream os;
  os << "stop." << field << " = " << value << ": " << want;
  return os.str();
}
}  // namespace

std::optional<std::string> StopCriteria::validate() const {
  if (max_evaluations < 0) return bad("max_evaluations", max_evaluations, "must be >= 0 (0 = no limit)");
  if (max_generations < 0) return bad("max_generations", max_generations, "must be >= 0 (0 = no limit)");
  if (!(std::isfinite(wall_seconds) && wall_seconds >= 0.0))
    return bad("wall_seconds", wall_seconds, "must be finite and >= 0 (0 = no limit)");
  if (target_cost && std::isnan(*target_cost)) return bad("target_cost", *target_cost, "must be a number");
  if (stagnation_generations < 0)
    return bad("stagnation_generations", stagnation_generations, "must be >= 0 (0 = off)");
  if (!(std::isfinite(stagnation_tolerance) && stagnation_tolerance >= 0.0))
    return bad("stagnation_tolerance", stagnation_tolerance, "must be finite and >= 0");
  if (max_evaluations == 0 && max_generations == 0 && wall_seconds == 0.0)
    return std::string(
        "stop: none of max_evaluations, max_generations, wall_seconds is set: set at least one "
        "so that the run ends");
  return std::nullopt;
}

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
