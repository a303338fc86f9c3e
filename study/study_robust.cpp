#include "study/study_robust.hpp"

#include <algorithm>

#include "report/svg_plot.hpp"
#include "study/study_findings.hpp"
#include "study/study_text.hpp"

namespace quadtune {
namespace {

using namespace study_text;


// The profiles, tasks and controllers the validations cover, in the tables' order.
struct Keys {
  std::vector<std::string> profiles;
  std::vector<TaskKind> tasks;
  std::vector<ControllerKind> controllers;
};

Keys keys_of(const StudyResult& r) {
  std::vector<std::string> profiles;
  std::vector<TaskKind> tasks;
  std::vector<ControllerKind> controllers;
  auto see = [&](const std::string& p, ControllerKind c, TaskKind t) {
    add_unique(profiles, p);
    add_unique(tasks, t);
    add_unique(controllers, c);
  };
  for (const auto& v : r.validations) see(v.profile, v.controller, v.task);
  for (const auto& t : r.robust) see(t.profile, t.controller, t.task);
  Keys k;
  for (const char* p : {"paper", "default"})
    if (std::find(profiles.begin(), profiles.end(), p) != profiles.end()) k.profiles.push_back(p);
  for (const auto& p : profiles) add_unique(k.profiles, p);
  for (TaskKind t : {TaskKind::P2P, TaskKind::Helix})
    if (std::find(tasks.begin(), tasks.end(), t) != tasks.end()) k.tasks.push_back(t);
  for (ControllerKind c : kAllControllerKinds)
    if (std::find(controllers.begin(), controllers.end(), c) != controllers.end())
      k.controllers.push_back(c);
  return k;
}

bool seed_dependent(const std::string& set) { return set == "TG" || set == "TG-R"; }


std::string median_text(const ValidationRecord& v) {
  return v.median_L ? num(*v.median_L) : std::string("none (every run failed)");
}

// One controller's line: failures and median L of each gain set of seed `repeat`.
std::string controller_line(const StudyResult& r, const std::string& p, ControllerKind c,
                            TaskKind t, int repeat) {
  std::string s = label(c) + ":";
  bool first = true;
  for (const std::string& set : study_validation_sets()) {
    const ValidationRecord* v = find_validation(r, p, c, t, set, seed_dependent(set) ? repeat : 1);
    s += first ? " " : "; ";
    first = false;
    if (!v) {
      s += set + " not validated";
      continue;
    }
    s += set + " " + std::to_string(v->failures) + " of " + std::to_string(v->runs) +
         " failed (upper bound " + report::format_percent(v->failure_upper_95) + "), median L " + median_text(*v);
  }
  return s;
}

// The verdict of `claim` for (p, t) with seed `repeat`: nullopt when a record is missing and
// nothing contradicts the claim.
std::optional<bool> verdict_of(const StudyResult& r, RobustClaim claim, const std::string& p,
                               TaskKind t, int repeat, const Keys& keys) {
  bool missing = keys.controllers.empty(), contradicted = false;
  for (ControllerKind c : keys.controllers) {
    const ValidationRecord* tgr = find_validation(r, p, c, t, "TG-R", repeat);
    const ValidationRecord* other =
        claim == RobustClaim::BelowUntuned         ? find_validation(r, p, c, t, "untuned", 1)
        : claim == RobustClaim::NoMoreFragileThanTG ? find_validation(r, p, c, t, "TG", repeat)
                                                    : tgr;
    if (!tgr || !other) {
      missing = true;
      continue;
    }
    bool ok = true;
    switch (claim) {
      case RobustClaim::NoHeldOutFailure: ok = tgr->failures == 0; break;
      case RobustClaim::BelowUntuned:
        ok = tgr->median_L && (!other->median_L || *tgr->median_L < *other->median_L);
        break;
      case RobustClaim::NoMoreFragileThanTG: ok = tgr->failures <= other->failures; break;
    }
    if (!ok) contradicted = true;
  }
  if (contradicted) return false;
  if (missing) return std::nullopt;
  return true;
}

}  // namespace

bool has_robust_part(const StudyResult& r) { return !r.robust.empty() || !r.validations.empty(); }

const ValidationRecord* find_validation(const StudyResult& r, const std::string& profile,
                                        ControllerKind c, TaskKind t, const std::string& set,
                                        int repeat) {
  for (const auto& v : r.validations)
    if (v.profile == profile && v.controller == c && v.task == t && v.gain_set == set &&
        v.repeat == repeat)
      return &v;
  return nullptr;
}

StudyTable fragility_table(const StudyResult& r) {
  StudyTable t;
  t.stem = "fragility";
  t.title = "Fragility on the held-out draw: untuned, TG, TG-R and the paper's gains side by side";
  t.note = "Every gain set of a controller and task is simulated on the same held-out runs: the "
           "paper's perturbed plant with the true vehicle and a wind drawn from the TG-R "
           "uncertainty set by a Latin hypercube from a seed the tuning never saw "
           "(docs/reproduce.md#robustness). failures = runs that diverged or whose solver failed; "
           "upper_95 = one-sided 95 % Clopper-Pearson upper bound of the failure probability [%]; "
           "median_L, worst_L = over the completed runs (n/a when every run failed); "
           "infeasible = samples with a rotor speed outside [0, w_max], over all samples [%]. "
           "seed = the optimizer seed of TG and TG-R (- for the untuned and the paper's gains).";
  t.md_digits = 6;
  t.header = {"profile", "task", "controller", "gain set", "seed", "runs", "failures",
              "upper_95 [%]", "median_L", "worst_L", "infeasible [%]"};
  const Keys k = keys_of(r);
  for (const auto& p : k.profiles)
    for (TaskKind task : k.tasks)
      for (ControllerKind c : k.controllers)
        for (const std::string& set : study_validation_sets())
          for (int repeat = 1; repeat <= (seed_dependent(set) ? r.options.seeds : 1); ++repeat) {
            const ValidationRecord* v = find_validation(r, p, c, task, set, repeat);
            if (!v) continue;
            t.rows.push_back({p, name(task), label(c), set,
                              seed_dependent(set) ? StudyCell(static_cast<double>(repeat)) : StudyCell("-"),
                              static_cast<double>(v->runs), static_cast<double>(v->failures),
                              100.0 * v->failure_upper_95,
                              v->median_L ? StudyCell(*v->median_L) : StudyCell(kMissingCell),
                              v->worst_L ? StudyCell(*v->worst_L) : StudyCell(kMissingCell),
                              100.0 * v->infeasible_fraction});
          }
  return t;
}

StudyTable robust_tuning_table(const StudyResult& r) {
  StudyTable t;
  t.stem = "robust_tuning";
  t.title = "Robust tuning runs (TG-R: cuckoo search on the uncertainty set, from the untuned gains)";
  t.note = "untuned and tuned: the TG-R objective, the CVaR (level 0.75: the mean of the worst "
           "quarter) of L over the uncertainty set's draws, of the untuned and of the best gains; "
           "reduction = 100 (untuned - tuned) / untuned [%]; seed = the optimizer seed of K.";
  t.header = {"profile", "task", "controller", "seed", "untuned", "tuned", "reduction [%]",
              "evaluations", "stop_reason"};
  const Keys k = keys_of(r);
  for (const auto& p : k.profiles)
    for (TaskKind task : k.tasks)
      for (ControllerKind c : k.controllers)
        for (const TuningRecord& tr : r.robust)
          if (tr.profile == p && tr.task == task && tr.controller == c)
            t.rows.push_back({p, name(task), label(c), static_cast<double>(tr.repeat), tr.base_cost,
                              tr.best_cost, reduction_percent(tr.base_cost, tr.best_cost),
                              static_cast<double>(tr.evaluations),
                              tr.stop_reason.empty() ? std::string("-") : tr.stop_reason});
  return t;
}

std::vector<StudyTable> robust_tables(const StudyResult& r) {
  if (!has_robust_part(r)) return {};
  return {fragility_table(r), robust_tuning_table(r)};
}

std::string_view robust_claim_letter(RobustClaim c) {
  switch (c) {
    case RobustClaim::NoHeldOutFailure: return "e";
    case RobustClaim::BelowUntuned: return "f";
    case RobustClaim::NoMoreFragileThanTG: return "g";
  }
  return "?";
}

std::string_view robust_claim_statement(RobustClaim c) {
  switch (c) {
    case RobustClaim::NoHeldOutFailure: return "robust-tuned gains (TG-R) never fail on the held-out draw";
    case RobustClaim::BelowUntuned:
      return "robust-tuned gains have a lower median held-out L than the untuned gains";
    case RobustClaim::NoMoreFragileThanTG:
      return "robust-tuned gains fail no more often than the nominally tuned gains (TG)";
  }
  return "?";
}

std::string_view robust_claim_test(RobustClaim c) {
  switch (c) {
    case RobustClaim::NoHeldOutFailure:
      return "for every controller, TG-R has 0 failures in the held-out runs (with 1000 runs the "
             "one-sided 95 % upper bound of the failure probability is then 0.30 %).";
    case RobustClaim::BelowUntuned:
      return "for every controller, the median L over the completed held-out runs of TG-R is "
             "below that of the untuned gains.";
    case RobustClaim::NoMoreFragileThanTG:
      return "for every controller, TG-R has at most as many held-out failures as TG tuned with "
             "the same optimizer seed.";
  }
  return "?";
}

std::vector<RobustVerdict> evaluate_robust_findings(const StudyResult& r) {
  std::vector<RobustVerdict> out;
  if (!has_robust_part(r)) return out;
  const Keys k = keys_of(r);
  const int K = r.options.seeds;
  for (RobustClaim c : kAllRobustClaims)
    for (const auto& p : k.profiles)
      for (TaskKind task : k.tasks) {
        RobustVerdict v;
        v.claim = c;
        v.profile = p;
        v.task = task;
        v.holds = verdict_of(r, c, p, task, 1, k);
        if (K > 1)
          for (int s = 1; s <= K; ++s) v.per_seed.push_back(verdict_of(r, c, p, task, s, k));
        for (ControllerKind ctrl : k.controllers) v.evidence.push_back(controller_line(r, p, ctrl, task, 1));
        out.push_back(std::move(v));
      }
  return out;
}

report::Table robust_verdict_table(const std::vector<RobustVerdict>& verdicts) {
  report::Table t;
  t.header = {"claim"};
  std::vector<std::pair<std::string, TaskKind>> cols;
  for (const auto& v : verdicts) {
    const std::pair<std::string, TaskKind> key{v.profile, v.task};
    if (std::find(cols.begin(), cols.end(), key) == cols.end()) {
      cols.push_back(key);
      t.header.push_back(v.profile + ", " + name(v.task));
    }
  }
  for (RobustClaim c : kAllRobustClaims) {
    std::vector<std::string> row = {"(" + std::string(robust_claim_letter(c)) + ") " +
                                    std::string(robust_claim_statement(c))};
    for (const auto& [p, task] : cols) {
      const auto it = std::find_if(verdicts.begin(), verdicts.end(), [&](const RobustVerdict& v) {
        return v.claim == c && v.profile == p && v.task == task;
      });
      row.push_back(it != verdicts.end() ? verdict_text(it->holds, it->per_seed) : "not evaluated");
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

std::string robust_findings_markdown(const std::vector<RobustVerdict>& verdicts, const StudyResult& r) {
  if (verdicts.empty()) return {};
  std::string s = "\n## Robustness on a held-out draw\n\n";
  s += "The untuned, TG, TG-R and the paper's gains of each controller and task are validated on "
       "the same " + std::to_string(r.options.effective_validation_runs()) +
       " held-out runs (tables/fragility.md). These are not the paper's claims but what a user "
       "exporting the gains to a vehicle needs to know" +
       std::string(r.options.seeds > 1 ? "; each verdict is counted over the " +
                                             std::to_string(r.options.seeds) + " optimizer seeds"
                                       : "") + ".\n\n";
  s += report::to_markdown(robust_verdict_table(verdicts)) + "\n";
  for (RobustClaim c : kAllRobustClaims) {
    s += "### (" + std::string(robust_claim_letter(c)) + ") " + std::string(robust_claim_statement(c)) + "\n\n";
    s += "Test: " + std::string(robust_claim_test(c)) + "\n\n";
    for (const auto& v : verdicts) {
      if (v.claim != c) continue;
      s += "- " + v.profile + ", " + name(v.task) + ": **" + verdict_text(v.holds, v.per_seed) + "**" +
           per_seed_note(v.per_seed) + "\n";
      for (const auto& e : v.evidence) s += "  - " + e + "\n";
    }
    s += "\n";
  }
  return s;
}

std::string robust_findings_html(const std::vector<RobustVerdict>& verdicts) {
  using report::xml_escape;
  std::string s;
  for (RobustClaim c : kAllRobustClaims) {
    s += "<h3>(" + std::string(robust_claim_letter(c)) + ") " + xml_escape(robust_claim_statement(c)) +
         "</h3>\n<p>Test: " + xml_escape(robust_claim_test(c)) + "</p>\n<ul>\n";
    for (const auto& v : verdicts) {
      if (v.claim != c) continue;
      s += "<li>" + xml_escape(v.profile + ", " + name(v.task)) + ": <strong>" +
           xml_escape(verdict_text(v.holds, v.per_seed)) + "</strong>" +
           xml_escape(per_seed_note(v.per_seed)) + "\n<ul>\n";
      for (const auto& e : v.evidence) s += "<li>" + xml_escape(e) + "</li>\n";
      s += "</ul></li>\n";
    }
    s += "</ul>\n";
  }
  return s;
}

std::string robust_run_description(const StudyResult& r) {
  const StudyOptions& o = r.options;
  std::string s;
  if (!r.repeats.empty())
    s += "TG repeated with " + std::to_string(o.seeds) + " optimizer seeds (" +
         std::to_string(r.repeats.size()) + " more tuning runs). ";
  if (has_robust_part(r)) {
    long evaluations = 0;
    for (const auto& t : r.robust) evaluations += t.evaluations;
    s += "Robust part: " + std::to_string(r.robust.size()) + " TG-R tuning runs on " +
         std::to_string(o.robust_draws) + " draws each (" + std::to_string(evaluations) +
         " evaluations in all), " + std::to_string(r.validations.size()) +
         " held-out validations of " + std::to_string(o.effective_validation_runs()) + " runs.";
  }
  return s;
}

}  // namespace quadtune
