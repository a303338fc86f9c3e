#include "study/study_findings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "report/markdown_table.hpp"
#include "report/svg_plot.hpp"
#include "study/study_robust.hpp"
#include "study/study_tables.hpp"
#include "study/study_text.hpp"

namespace quadtune {
namespace {

using namespace study_text;


// " (diverged at t = 12.3 s)" for a run that diverged, else nothing: its index is the penalty.
std::string diverged(const RunSummary& s) {
  return s.diverged ? " (diverged at t = " + report::format_significant(s.t_end, 4) + " s)" : "";
}

// "8.65 % lower" / "3.1 % higher" for a change from `before` to `after`.
std::string change(double before, double after) {
  const double p = reduction_percent(before, after);
  return report::format_significant(std::abs(p), 3) + " % " + (p >= 0.0 ? "lower" : "higher");
}

// Claims (a) and (c): `who` has the smallest `value` among the controllers in every case.
ClaimVerdict lowest_in_every_case(const StudyIndex& ix, StudyClaim claim, ControllerKind who,
                                  const std::string& profile, TaskKind task,
                                  double (*value)(const RunSummary&), const char* unit,
                                  int digits) {
  ClaimVerdict v{claim, profile, task, true, {}, {}};
  bool missing = false, contradicted = false;
  auto line = [&](const std::string& c, bool counts) {
    const CaseRecord* mine = ix.find(profile, who, task, c);
    std::vector<const CaseRecord*> others;
    for (ControllerKind k : ix.controllers())
      if (k != who)
        if (const CaseRecord* o = ix.find(profile, k, task, c)) others.push_back(o);
    if (!mine || others.empty()) {
      if (counts) {
        missing = true;
        v.evidence.push_back(c + ": not evaluated (" + (mine ? "no other controller" : label(who) + " missing") + ")");
      }
      return;
    }
    const double x = value(mine->summary);
    std::string s = c + ": " + label(who) + " " + num(x, digits) + unit + diverged(mine->summary) + " vs";
    const CaseRecord* best = mine;
    for (std::size_t i = 0; i < others.size(); ++i) {
      const double y = value(others[i]->summary);
      s += (i ? ", " : " ") + label(others[i]->controller) + " " + num(y, digits) + unit +
           diverged(others[i]->summary);
      if (y < value(best->summary)) best = others[i];
    }
    const bool lowest = best == mine;
    s += lowest ? " (" + label(who) + " lowest)" : " (lowest: " + label(best->controller) + ")";
    if (!counts) s += " [paper's gains; not part of the verdict]";
    if (counts && !lowest) contradicted = true;
    v.evidence.push_back(std::move(s));
  };
  for (const auto& c : paper_table_cases()) line(c, true);
  for (const char* c : {"PG", "PG-P"}) line(c, false);
  // One counter-example decides; otherwise every case must be there.
  if (contradicted)
    v.holds = false;
  else if (missing)
    v.holds = std::nullopt;
  return v;
}

ClaimVerdict design_and_tuning_lower(const StudyIndex& ix, const std::string& profile,
                                     TaskKind task) {
  ClaimVerdict v{StudyClaim::DesignAndTuningLower, profile, task, true, {}, {}};
  const std::pair<const char*, const char*> pairs[] = {{"NTNG", "TG"}, {"NTNG-P", "TG-P"}};
  bool missing = false;
  for (ControllerKind k : ix.controllers()) {
    std::string s = label(k) + ":";
    bool first = true;
    for (const auto& [from, to] : pairs) {
      const CaseRecord* a = ix.find(profile, k, task, from);
      const CaseRecord* b = ix.find(profile, k, task, to);
      s += first ? " " : "; ";
      first = false;
      if (!a || !b) {
        missing = true;
        s += std::string(from) + " or " + to + " not evaluated";
        continue;
      }
      const double ia = a->summary.L_rms, ib = b->summary.L_rms;
      const double ea = position_error_norm(a->summary), eb = position_error_norm(b->summary);
      const bool ok = ib < ia && eb < ea;
      if (!ok) v.holds = false;
      // A penalty is no index: a percent change against it would mean nothing.
      const bool penalty = a->summary.diverged || b->summary.diverged;
      s += std::string(from) + " → " + to + " index " + num(ia) + diverged(a->summary) + " → " +
           num(ib) + diverged(b->summary) + (penalty ? "" : " (" + change(ia, ib) + ")") +
           ", e_pos " + num(ea, 4) + " → " + num(eb, 4) + " m (" + change(ea, eb) + ")" +
           (ok ? "" : " ✗");
    }
    v.evidence.push_back(std::move(s));
  }
  if (ix.controllers().empty()) missing = true;
  if (missing && v.holds) v.holds = std::nullopt;
  return v;
}

ClaimVerdict pc_currents_feasible(const StudyIndex& ix, const std::string& profile,
                                  TaskKind task) {
  ClaimVerdict v{StudyClaim::PcCurrentsFeasible, profile, task, std::nullopt, {}, {}};
  const CaseRecord* pc = ix.find(profile, ControllerKind::PC, task, "TG-P");
  if (!pc) {
    v.evidence.push_back("TG-P of PC not evaluated");
    return v;
  }
  const QuadParams& q = pc->scenario.vehicle;
  const double limit = max_feasible_current(q);
  const RunSummary& s = pc->summary;
  v.holds = s.peak_current <= limit && s.infeasible_samples == 0;
  v.evidence.push_back("PC in TG-P: peak current " + num(s.peak_current) + " A, limit i(w_max) = " +
                       num(limit) + " A (w_max = " + num(q.w_max) + " rad/s); " +
                       std::to_string(s.infeasible_samples) + " infeasible samples of " +
                       std::to_string(s.samples) +
                       (s.infeasible_samples > 0 && s.samples > 0
                            ? " (" + report::format_significant(100.0 * static_cast<double>(s.infeasible_samples) /
                                                                static_cast<double>(s.samples), 3) +
                                  " %)"
                            : std::string()) +
                       diverged(s));
  std::string others;
  for (ControllerKind k : ix.controllers())
    if (k != ControllerKind::PC)
      if (const CaseRecord* o = ix.find(profile, k, task, "TG-P"))
        others += (others.empty() ? "" : ", ") + label(k) + " " + num(o->summary.peak_current) +
                  " A (" + std::to_string(o->summary.infeasible_samples) + " infeasible)";
  if (!others.empty()) v.evidence.push_back("other controllers in TG-P, for comparison: " + others);
  return v;
}

std::string duration(double s) {
  char buf[64];
  if (s < 120.0)
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  else if (s < 7200.0)
    std::snprintf(buf, sizeof buf, "%.1f min", s / 60.0);
  else
    std::snprintf(buf, sizeof buf, "%.2f h", s / 3600.0);
  return buf;
}

report::Table verdict_table(const StudyFindings& f) {
  report::Table t;
  t.header = {"claim"};
  std::vector<std::pair<std::string, TaskKind>> cols;
  for (const auto& v : f.verdicts) {
    const std::pair<std::string, TaskKind> key{v.profile, v.task};
    if (std::find(cols.begin(), cols.end(), key) == cols.end()) {
      cols.push_back(key);
      t.header.push_back(v.profile + ", " + std::string(task_kind_name(v.task)));
    }
  }
  for (StudyClaim c : kAllStudyClaims) {
    std::vector<std::string> row = {"(" + std::string(claim_letter(c)) + ") " +
                                    std::string(claim_statement(c))};
    for (const auto& [p, task] : cols) {
      const ClaimVerdict* v = f.find(c, p, task);
      row.push_back(v ? verdict_text(v->holds, v->per_seed) : "not evaluated");
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace

std::string_view claim_letter(StudyClaim c) {
  switch (c) {
    case StudyClaim::PcLowestIndex: return "a";
    case StudyClaim::DesignAndTuningLower: return "b";
    case StudyClaim::ScSmallestAttitude: return "c";
    case StudyClaim::PcCurrentsFeasible: return "d";
  }
  return "?";
}

std::string_view claim_statement(StudyClaim c) {
  switch (c) {
    case StudyClaim::PcLowestIndex: return "PC has the lowest index in every case";
    case StudyClaim::DesignAndTuningLower:
      return "trajectory design plus gain tuning lowers both the index and the errors of every "
             "controller";
    case StudyClaim::ScSmallestAttitude: return "SC has the smallest attitude errors";
    case StudyClaim::PcCurrentsFeasible: return "PC's motor currents are feasible";
  }
  return "?";
}

std::string_view claim_test(StudyClaim c) {
  switch (c) {
    case StudyClaim::PcLowestIndex:
      return "L_rms of PC is at most that of every other controller in each of NTNG, TG, "
             "NTNG-P and TG-P.";
    case StudyClaim::DesignAndTuningLower:
      return "for every controller, TG has a lower L_rms and a lower RMS position error norm "
             "than NTNG, and TG-P than NTNG-P.";
    case StudyClaim::ScSmallestAttitude:
      return "the RMS attitude error norm ||(e_phi, e_theta, e_psi)|| of SC is at most that of "
             "every other controller in each of NTNG, TG, NTNG-P and TG-P.";
    case StudyClaim::PcCurrentsFeasible:
      return "in TG-P, PC's peak motor current is at most i(w_max) = (d w_max^2 + c_v w_max) / "
             "k_m and no sample asks for a rotor speed outside [0, w_max]. (The power model "
             "clips w_k^2 to [0, w_max^2], so the peak cannot exceed i(w_max) and the count of "
             "infeasible samples decides.)";
  }
  return "?";
}

std::string_view verdict_word(const std::optional<bool>& holds) {
  if (!holds) return "not evaluated";
  return *holds ? "holds" : "does not hold";
}

std::string verdict_text(const std::optional<bool>& holds,
                         const std::vector<std::optional<bool>>& per_seed) {
  if (per_seed.empty()) return std::string(verdict_word(holds));
  long k = 0, missing = 0;
  for (const auto& h : per_seed) {
    k += h && *h;
    missing += !h;
  }
  std::string s = "holds in " + std::to_string(k) + " of " + std::to_string(per_seed.size());
  if (missing > 0) s += ", " + std::to_string(missing) + " not evaluated";
  return s;
}

std::string per_seed_note(const std::vector<std::optional<bool>>& per_seed) {
  if (per_seed.empty()) return {};
  std::string s = " (";
  for (std::size_t i = 0; i < per_seed.size(); ++i)
    s += (i ? ", " : "") + std::string("seed ") + std::to_string(i + 1) + " " +
         std::string(verdict_word(per_seed[i]));
  return s + "; the numbers below are seed 1's)";
}

StudyFindings evaluate_findings_over_seeds(const StudyResult& r) {
  const StudyIndex ix(r);
  StudyFindings f = evaluate_findings(ix);
  const int K = r.options.seeds;
  if (K <= 1) return f;
  for (auto& v : f.verdicts) v.per_seed.push_back(v.holds);
  for (int k = 2; k <= K; ++k) {
    StudyResult view;
    view.options = r.options;
    view.tunings = r.tunings;
    for (const CaseRecord& c : r.cases) {
      if (c.case_name == "TG" || c.case_name == "TG-P") {
        const auto it = std::find_if(r.repeat_cases.begin(), r.repeat_cases.end(), [&](const CaseRecord& x) {
          return x.repeat == k && x.profile == c.profile && x.controller == c.controller &&
                 x.task == c.task && x.case_name == c.case_name;
        });
        if (it == r.repeat_cases.end()) continue;  // that seed's record is missing
        CaseRecord copy;
        copy.profile = it->profile;
        copy.controller = it->controller;
        copy.task = it->task;
        copy.case_name = it->case_name;
        copy.scenario = it->scenario;
        copy.summary = it->summary;
        view.cases.push_back(std::move(copy));
      } else {
        CaseRecord copy;
        copy.profile = c.profile;
        copy.controller = c.controller;
        copy.task = c.task;
        copy.case_name = c.case_name;
        copy.scenario = c.scenario;
        copy.summary = c.summary;
        view.cases.push_back(std::move(copy));
      }
    }
    const StudyIndex vix(view);
    const StudyFindings fk = evaluate_findings(vix);
    for (auto& v : f.verdicts) {
      const ClaimVerdict* other = fk.find(v.claim, v.profile, v.task);
      v.per_seed.push_back(other ? other->holds : std::nullopt);
    }
  }
  return f;
}

const ClaimVerdict* StudyFindings::find(StudyClaim c, std::string_view profile,
                                        TaskKind task) const {
  for (const auto& v : verdicts)
    if (v.claim == c && v.profile == profile && v.task == task) return &v;
  return nullptr;
}

StudyFindings evaluate_findings(const StudyIndex& ix) {
  StudyFindings f;
  for (StudyClaim c : kAllStudyClaims)
    for (const auto& p : ix.profiles())
      for (TaskKind task : ix.tasks()) {
        switch (c) {
          case StudyClaim::PcLowestIndex:
            f.verdicts.push_back(lowest_in_every_case(
                ix, c, ControllerKind::PC, p, task, [](const RunSummary& s) { return s.L_rms; }, "", 6));
            break;
          case StudyClaim::DesignAndTuningLower:
            f.verdicts.push_back(design_and_tuning_lower(ix, p, task));
            break;
          case StudyClaim::ScSmallestAttitude:
            f.verdicts.push_back(lowest_in_every_case(ix, c, ControllerKind::SC, p, task,
                                                      &attitude_error_norm, " rad", 4));
            break;
          case StudyClaim::PcCurrentsFeasible:
            f.verdicts.push_back(pc_currents_feasible(ix, p, task));
            break;
        }
      }
  for (const auto& p : ix.profiles())
    for (TaskKind task : ix.tasks())
      for (ControllerKind k : ix.controllers()) {
        const CaseRecord* a = ix.find(p, k, task, "NTNG");
        const CaseRecord* b = ix.find(p, k, task, "TG");
        if (!a || !b) continue;
        f.reductions.push_back({p, task, k, a->summary.L_rms, b->summary.L_rms,
                                reduction_percent(a->summary.L_rms, b->summary.L_rms)});
      }
  return f;
}

report::Table findings_verdict_table(const StudyFindings& f) { return verdict_table(f); }

report::Table findings_reduction_table(const StudyFindings& f) {
  report::Table t;
  t.header = {"task", "controller"};
  std::vector<std::string> profiles;
  for (const auto& r : f.reductions)
    if (std::find(profiles.begin(), profiles.end(), r.profile) == profiles.end())
      profiles.push_back(r.profile);
  for (const auto& p : profiles)
    for (const char* col : {" NTNG", " TG", " reduction [%]"}) t.header.push_back(p + col);
  std::vector<std::pair<TaskKind, ControllerKind>> keys;
  for (const auto& r : f.reductions)
    if (std::find(keys.begin(), keys.end(), std::pair{r.task, r.controller}) == keys.end())
      keys.emplace_back(r.task, r.controller);
  for (const auto& [task, k] : keys) {
    std::vector<std::string> row = {std::string(task_kind_name(task)), label(k)};
    for (const auto& p : profiles) {
      const IndexReduction* hit = nullptr;
      for (const auto& r : f.reductions)
        if (r.profile == p && r.task == task && r.controller == k) hit = &r;
      if (hit) {
        row.push_back(num(hit->ntng));
        row.push_back(num(hit->tg));
        row.push_back(report::format_significant(hit->percent, 4));
      } else {
        row.insert(row.end(), 3, kMissingCell);
      }
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

std::string run_description(const StudyResult& r) {
  const StudyOptions& o = r.options;
  long evaluations = 0;
  for (const auto& t : r.tunings) evaluations += t.evaluations;
  std::string s;
  if (o.quick)
    s += "Quick run: small budgets, not the study's figures (" +
         std::to_string(o.effective_generations()) + " generations per tuning). ";
  else
    s += "Full study: " + std::to_string(o.effective_generations()) + " generations per tuning. ";
  if (r.interrupted) s += "Interrupted: the results hold only the runs finished so far. ";
  s += "Cuckoo search with " + std::to_string(o.nests) + " nests, pa = " +
       report::format_significant(o.pa, 3) + "; seed " + std::to_string(o.seed) + "; " +
       std::to_string(r.tunings.size()) + " tuning runs with " + std::to_string(evaluations) +
       " evaluations in all; " + std::to_string(r.cases.size()) + " cases evaluated; wall time " +
       (r.sessions > 1 ? duration(r.total_wall_s) + " over " + std::to_string(r.sessions) + " sessions (the last " +
                             duration(r.wall_s) + ")"
                       : duration(r.wall_s)) +
       ".";
  if (const std::string more = robust_run_description(r); !more.empty()) s += " " + more;
  return s;
}

std::string findings_markdown(const StudyFindings& f, const StudyResult& r) {
  std::string s = "# Findings: the paper's claims in this model\n\n" + run_description(r) + "\n\n";
  s += "Each claim of the paper (docs/reproduce.md#reading-the-findings) is checked per "
       "profile and task against this program's runs: \"paper\" is the reproduction proper, "
       "\"default\" shows what modern feed-forward changes. Whether a claim holds is a finding, "
       "not a target.\n\n";
  s += "## Summary\n\n" + report::to_markdown(findings_verdict_table(f)) + "\n";
  for (StudyClaim c : kAllStudyClaims) {
    s += "## (" + std::string(claim_letter(c)) + ") " + std::string(claim_statement(c)) + "\n\n";
    s += "Test: " + std::string(claim_test(c)) + "\n\n";
    for (const auto& v : f.verdicts) {
      if (v.claim != c) continue;
      s += "- " + v.profile + ", " + std::string(task_kind_name(v.task)) + ": **" +
           verdict_text(v.holds, v.per_seed) + "**" + per_seed_note(v.per_seed) + "\n";
      for (const auto& e : v.evidence) s += "  - " + e + "\n";
    }
    s += "\n";
  }
  s += "## Reduction of the index from NTNG to TG\n\n"
       "L_rms in NTNG (untuned gains, raw references) and TG (tuned gains, designed "
       "trajectories), and 100 (NTNG - TG) / NTNG in percent.\n\n";
  s += report::to_markdown(findings_reduction_table(f));
  return s;
}

std::string findings_html(const StudyFindings& f) {
  using report::xml_escape;
  std::string s;
  for (StudyClaim c : kAllStudyClaims) {
    s += "<h3>(" + std::string(claim_letter(c)) + ") " + xml_escape(claim_statement(c)) +
         "</h3>\n<p>Test: " + xml_escape(claim_test(c)) + "</p>\n<ul>\n";
    for (const auto& v : f.verdicts) {
      if (v.claim != c) continue;
      s += "<li>" + xml_escape(v.profile + ", " + std::string(task_kind_name(v.task))) +
           ": <strong>" + xml_escape(verdict_text(v.holds, v.per_seed)) + "</strong>" +
           xml_escape(per_seed_note(v.per_seed)) + "\n<ul>\n";
      for (const auto& e : v.evidence) s += "<li>" + xml_escape(e) + "</li>\n";
      s += "</ul></li>\n";
    }
    s += "</ul>\n";
  }
  return s;
}

}  // namespace quadtune
