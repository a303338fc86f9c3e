#include "tuner/robust/validation_verdict.hpp"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "report/markdown_table.hpp"

namespace quadtune {

namespace {

/// A relative change in whole percent once it is large, so that a sentence reads "43 %".
std::string change_percent(double change) {
  const double p = 100.0 * std::abs(change);
  return (p >= 10.0 ? report::format_significant(std::round(p), 6) : report::format_significant(p, 2)) +
         " %";
}

std::string cost_text(double L) { return report::format_significant(L, 4); }

std::string label_of(const std::string& subject) {
  return subject.starts_with("the ") ? subject.substr(4) : subject;
}

/// "2 infeasible current, 1 Theorem 1": the reasons that occurred.
std::string reasons_text(const ValidationFigures& f) {
  std::string s;
  for (const auto& [kind, n] : f.reasons) {
    if (n == 0) continue;
    if (!s.empty()) s += ", ";
    s += std::to_string(n) + " " + failure_kind_text(kind);
  }
  return s;
}

/// "3 of 200 held-out runs failed (2 diverged, 1 Theorem 1; failure probability <= 4.6 % at 95 %)".
std::string failures_clause(const ValidationFigures& f, const std::string& noun) {
  const std::string reasons = reasons_text(f);
  return std::to_string(f.failures) + " of " + std::to_string(f.runs) + " " + noun + " failed (" +
         (reasons.empty() ? "" : reasons + "; ") + "failure probability <= " +
         report::format_percent(f.failure_upper_95) + " at 95 %)";
}

std::string advice(bool uncertainty) {
  return uncertainty ? "tune on a wider uncertainty set, with a robust aggregate and, for PC, the "
                       "Theorem 1 constraint: docs/robust.md"
                     : "tune on an uncertainty set: docs/robust.md";
}

nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

std::optional<double> optional_of(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_number()) return std::nullopt;
  return j[key].get<double>();
}

}  // namespace

const std::vector<std::string>& validation_failure_kinds() {
  static const std::vector<std::string> kinds = {"diverged", "solver_failed", "error",
                                                 "infeasible_current", "theorem1"};
  return kinds;
}

std::string failure_kind_text(const std::string& kind) {
  if (kind == "solver_failed") return "solver failed";
  if (kind == "error") return "threw";
  if (kind == "infeasible_current") return "infeasible current";
  if (kind == "theorem1") return "Theorem 1";
  return kind;
}

std::string ValidationVerdict::name() const {
  if (worse_than_base()) return "worse than base";
  return failed ? "failed" : "passed";
}

std::string ValidationVerdict::headline() const {
  std::string s = worse_than_base() ? "WORSE THAN THE BASE GAINS" : failed ? "FAILED" : "passed";
  s += ": " + failures_clause(gains, "held-out runs");
  if (same_as_base) return s + "; these are the job's base gains";
  if (!base) return s;
  if (gains.median_L && base->median_L) {
    s += "; median L " + cost_text(*gains.median_L) + " against " + cost_text(*base->median_L) +
         " for the base gains";
    if (median_change)
      s += " (" + change_percent(*median_change) + (*median_change > 0 ? " more" : *median_change < 0 ? " less" : "") + ")";
  }
  if (base->failures != gains.failures)
    s += "; the base gains fail " + std::to_string(base->failures) + " of " + std::to_string(base->runs);
  return s;
}

std::vector<std::string> ValidationVerdict::figure_lines() const {
  std::string a = label_of(subject), b = "base gains";
  const std::size_t w = std::max(a.size(), base ? b.size() : 0);
  auto line = [w](std::string label, const ValidationFigures& f) {
    label.resize(w, ' ');
    std::string s = label + "  " + std::to_string(f.failures) + " of " + std::to_string(f.runs) +
                    " failed (<= " + report::format_percent(f.failure_upper_95) + " at 95 %)";
    s += ", median L " + (f.median_L ? cost_text(*f.median_L) : std::string("none"));
    s += ", worst L " + (f.worst_L ? cost_text(*f.worst_L) : std::string("none"));
    s += ", infeasible samples " + report::format_percent(f.infeasible_fraction);
    return s;
  };
  std::vector<std::string> out{line(a, gains)};
  if (base) out.push_back(line(b, *base));
  return out;
}

std::vector<std::string> ValidationVerdict::warnings() const {
  std::vector<std::string> w;
  if (higher_median && median_change)
    w.push_back("warning: " + subject + " cost " + change_percent(*median_change) +
                " more than the base gains on held-out perturbed flights; do not fly them — " +
                advice(uncertainty));
  if (more_failures)
    w.push_back("warning: " + subject + " fail " + std::to_string(gains.failures) + " of " +
                std::to_string(gains.runs) + " held-out perturbed flights, the base gains " +
                std::to_string(base->failures) + "; do not fly them — " + advice(uncertainty));
  else if (failed)
    w.push_back("warning: " + std::to_string(gains.failures) + " of " + std::to_string(gains.runs) +
                " held-out flights of " + subject + " failed (" + reasons_text(gains) +
                "); do not fly them until each failure is understood — validation.html lists "
                "them with the command that reproduces each");
  return w;
}

ValidationVerdict validation_verdict(ValidationFigures gains, std::optional<ValidationFigures> base,
                                     bool same_as_base, bool uncertainty, std::string subject) {
  ValidationVerdict v;
  v.gains = std::move(gains);
  v.base = same_as_base ? std::nullopt : std::move(base);
  v.same_as_base = same_as_base;
  v.uncertainty = uncertainty;
  v.subject = std::move(subject);
  v.failed = v.gains.failures > 0;
  if (v.base) {
    v.more_failures = v.gains.failures > v.base->failures;
    if (v.gains.median_L && v.base->median_L && *v.base->median_L != 0.0) {
      v.median_change = (*v.gains.median_L - *v.base->median_L) / std::abs(*v.base->median_L);
      v.higher_median = *v.gains.median_L > *v.base->median_L;
    }
  }
  return v;
}

nlohmann::json figures_json(const ValidationFigures& f) {
  nlohmann::json j;
  j["runs"] = f.runs;
  j["failures"] = f.failures;
  j["completed"] = f.completed;
  j["failure_upper_95"] = f.failure_upper_95;
  j["median_L"] = optional_json(f.median_L);
  j["worst_L"] = optional_json(f.worst_L);
  j["infeasible_fraction"] = f.infeasible_fraction;
  nlohmann::json reasons = nlohmann::json::object();
  for (const auto& [kind, n] : f.reasons) reasons[kind] = n;
  j["failure_reasons"] = reasons;
  return j;
}

ValidationFigures figures_from_json(const nlohmann::json& j) {
  ValidationFigures f;
  f.runs = j.value("runs", std::size_t{0});
  f.failures = j.value("failures", std::size_t{0});
  f.completed = j.value("completed", f.runs - f.failures);
  f.failure_upper_95 = j.value("failure_upper_95", 1.0);
  f.median_L = optional_of(j, "median_L");
  f.worst_L = optional_of(j, "worst_L");
  f.infeasible_fraction = j.value("infeasible_fraction", 0.0);
  const nlohmann::json reasons = j.value("failure_reasons", nlohmann::json::object());
  for (const std::string& kind : validation_failure_kinds())
    f.reasons.emplace_back(kind, reasons.is_object() ? reasons.value(kind, std::size_t{0}) : 0);
  return f;
}

nlohmann::json comparison_json(const ValidationVerdict& v) {
  nlohmann::json j;
  j["verdict"] = v.name();
  j["refused"] = v.refused();
  j["failed"] = v.failed;
  j["worse_than_base"] = v.worse_than_base();
  j["more_failures"] = v.more_failures;
  j["higher_median"] = v.higher_median;
  j["median_L_change"] = optional_json(v.median_change);
  j["same_as_base"] = v.same_as_base;
  j["with_base"] = v.base.has_value();
  j["headline"] = v.headline();
  j["lines"] = v.figure_lines();
  j["warnings"] = v.warnings();
  return j;
}

nlohmann::json verdict_summary_json(const ValidationVerdict& v) {
  nlohmann::json j = figures_json(v.gains);
  j["uncertainty"] = v.uncertainty;
  j["subject"] = v.subject;
  j["same_as_base"] = v.same_as_base;
  j["base"] = v.base ? figures_json(*v.base) : nlohmann::json(nullptr);
  j["comparison"] = comparison_json(v);
  return j;
}

std::optional<ValidationVerdict> verdict_of_summary(const nlohmann::json& s) {
  if (!s.is_object() || !s.contains("runs") || !s["runs"].is_number()) return std::nullopt;
  std::optional<ValidationFigures> base;
  if (s.contains("base") && s["base"].is_object() && s["base"].contains("runs"))
    base = figures_from_json(s["base"]);
  return validation_verdict(figures_from_json(s), std::move(base), s.value("same_as_base", false),
                            s.value("uncertainty", false), s.value("subject", std::string("the gains")));
}

std::vector<std::string> verdict_lines(const ValidationVerdict& v, const std::string& lead,
                                       const std::string& indent, const std::string& warning_indent) {
  std::vector<std::string> out{lead + v.headline()};
  for (const std::string& l : v.figure_lines()) out.push_back(indent + l);
  for (const std::string& w : v.warnings()) out.push_back(warning_indent + w);
  return out;
}

}  // namespace quadtune
