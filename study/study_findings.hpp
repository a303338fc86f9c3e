#pragma once
// The claims of docs/reproduce.md#reading-the-findings (the paper's conclusions) checked against
// the study's own runs, per profile and task. Whether a claim holds is a finding, not a target.
//
//   (a) PC has the lowest index in every case: L_rms of PC <= L_rms of every other controller,
//       in each of NTNG, TG, NTNG-P, TG-P.
//   (b) Trajectory design plus gain tuning lowers both the index and the errors of every
//       controller: for each controller, L_rms(TG) < L_rms(NTNG) and ||e_pos||(TG) <
//       ||e_pos||(NTNG), and the same for TG-P against NTNG-P (e_pos = RMS position errors).
//   (c) SC has the smallest attitude errors: ||e_att|| of SC <= that of every other
//       controller, in each of NTNG, TG, NTNG-P, TG-P.
//   (d) PC's motor currents are feasible (in TG-P): peak current <= i(w_max) =
//       (d w_max^2 + c_v w_max) / k_m and no infeasible sample.
// A verdict needs every record it compares; when one is missing it is "not evaluated".
// The paper's own gains (PG, PG-P) are listed beside (a) and (c) but do not enter a verdict.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "report/markdown_table.hpp"
#include "study/study_index.hpp"

namespace quadtune {

enum class StudyClaim { PcLowestIndex, DesignAndTuningLower, ScSmallestAttitude, PcCurrentsFeasible };

inline constexpr StudyClaim kAllStudyClaims[] = {
    StudyClaim::PcLowestIndex, StudyClaim::DesignAndTuningLower, StudyClaim::ScSmallestAttitude,
    StudyClaim::PcCurrentsFeasible};

/// "a".."d"
std::string_view claim_letter(StudyClaim c);
/// The paper's claim in one sentence, e.g. "PC has the lowest index in every case".
std::string_view claim_statement(StudyClaim c);
/// How the claim is tested here, in one sentence.
std::string_view claim_test(StudyClaim c);

struct ClaimVerdict {
  StudyClaim claim = StudyClaim::PcLowestIndex;
  std::string profile;
  TaskKind task = TaskKind::P2P;
  std::optional<bool> holds;          ///< nullopt: a record it needs is missing
  std::vector<std::string> evidence;  ///< one line per case or controller, with the numbers
  /// With K > 1 optimizer seeds: the verdict with each seed's tunings (seed 1 first, the one
  /// `holds` and `evidence` are about); empty with one seed.
  std::vector<std::optional<bool>> per_seed;
};

/// "holds", "does not hold" or "not evaluated".
std::string_view verdict_word(const std::optional<bool>& holds);

/// verdict_word(holds) with one seed; "holds in k of K" over K seeds (", m not evaluated"
/// when some seed lacks a record).
std::string verdict_text(const std::optional<bool>& holds,
                         const std::vector<std::optional<bool>>& per_seed);

/// " (seed 1 holds, seed 2 does not hold, ...)" or nothing with one seed.
std::string per_seed_note(const std::vector<std::optional<bool>>& per_seed);

struct IndexReduction {
  std::string profile;
  TaskKind task = TaskKind::P2P;
  ControllerKind controller = ControllerKind::PC;
  double ntng = 0.0, tg = 0.0;  ///< L_rms
  double percent = 0.0;         ///< 100 (ntng - tg) / ntng
};

struct StudyFindings {
  std::vector<ClaimVerdict> verdicts;      ///< claim, then profile, then task
  std::vector<IndexReduction> reductions;  ///< profile, task, controller (NTNG -> TG)

  const ClaimVerdict* find(StudyClaim c, std::string_view profile, TaskKind task) const;
};

StudyFindings evaluate_findings(const StudyIndex& ix);

/// evaluate_findings on the result, and with K > 1 seeds each claim's verdict per seed: the
/// TG and TG-P cases replaced by those of the seed's tunings (NTNG, NTNG-P, PG, PG-P do not
/// depend on the optimizer seed).
StudyFindings evaluate_findings_over_seeds(const StudyResult& r);

/// Rows claim, columns "profile, task": the verdict words.
report::Table findings_verdict_table(const StudyFindings& f);

/// Rows task x controller; per profile L_rms in NTNG and TG and the reduction [%].
report::Table findings_reduction_table(const StudyFindings& f);

/// The run in one paragraph: quick or full, seed, evaluations, generations, wall time.
std::string run_description(const StudyResult& r);

/// findings.md: a heading, run_description, per claim a section with one bullet per profile
/// and task ("- paper, p2p: **holds**. <evidence>"), then the reductions NTNG -> TG.
std::string findings_markdown(const StudyFindings& f, const StudyResult& r);

/// The same text as XHTML (lists, <strong>), for HtmlReport::add_html.
std::string findings_html(const StudyFindings& f);

}  // namespace quadtune
