#pragma once
// The study's robust part on the output side (docs/reproduce.md#robustness): fragility of the
// untuned, TG, TG-R and the paper's gains on the same held-out draw, the TG-R tunings, and the
// robustness findings, each with its verdict over the K optimizer seeds.
//
//   fragility      rows profile x task x controller x gain set (x seed for TG and TG-R):
//                  held-out runs, failures, the one-sided 95 % Clopper-Pearson upper bound of
//                  the failure probability [%], median and worst L over the completed runs,
//                  the infeasible-sample fraction [%]
//   robust_tuning  rows profile x task x controller x seed: the TG-R objective (CVaR over the
//                  uncertainty set) of the untuned and the tuned gains, evaluations, stop
//
// The findings, per profile and task (a verdict needs every record it compares):
//   (e) TG-R gains never fail on the held-out draw, for every controller;
//   (f) TG-R gains have a lower median held-out L than the untuned gains, for every controller;
//   (g) TG-R gains fail no more often than TG gains of the same seed, for every controller.
// With K seeds, verdict k uses the tunings of seed k, and the summary says "holds in k of K".
#include <optional>
#include <string>
#include <vector>

#include "report/markdown_table.hpp"
#include "study/study.hpp"
#include "study/study_tables.hpp"

namespace quadtune {

/// Whether the result holds a robust part (TG-R tunings or validations).
bool has_robust_part(const StudyResult& r);

/// nullptr when the study holds no such validation.
const ValidationRecord* find_validation(const StudyResult& r, const std::string& profile,
                                        ControllerKind c, TaskKind t, const std::string& set,
                                        int repeat);

StudyTable fragility_table(const StudyResult& r);
StudyTable robust_tuning_table(const StudyResult& r);

/// Both tables when the result has a robust part, else none.
std::vector<StudyTable> robust_tables(const StudyResult& r);

enum class RobustClaim { NoHeldOutFailure, BelowUntuned, NoMoreFragileThanTG };
inline constexpr RobustClaim kAllRobustClaims[] = {
    RobustClaim::NoHeldOutFailure, RobustClaim::BelowUntuned, RobustClaim::NoMoreFragileThanTG};

std::string_view robust_claim_letter(RobustClaim c);     ///< "e", "f", "g"
std::string_view robust_claim_statement(RobustClaim c);
std::string_view robust_claim_test(RobustClaim c);

struct RobustVerdict {
  RobustClaim claim = RobustClaim::NoHeldOutFailure;
  std::string profile;
  TaskKind task = TaskKind::P2P;
  std::optional<bool> holds;                  ///< seed 1
  std::vector<std::optional<bool>> per_seed;  ///< K > 1 only, seed 1 first
  std::vector<std::string> evidence;          ///< one line per controller (seed 1)
};

std::vector<RobustVerdict> evaluate_robust_findings(const StudyResult& r);

/// Rows claim, columns "profile, task": the verdict words (or "holds in k of K").
report::Table robust_verdict_table(const std::vector<RobustVerdict>& v);

/// The Markdown section appended to findings.md; empty without a robust part.
std::string robust_findings_markdown(const std::vector<RobustVerdict>& v, const StudyResult& r);
/// The same as XHTML.
std::string robust_findings_html(const std::vector<RobustVerdict>& v);

/// One sentence on the robust part and the seeds, for run_description; empty without them.
std::string robust_run_description(const StudyResult& r);

}  // namespace quadtune
