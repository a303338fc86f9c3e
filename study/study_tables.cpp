#include "study/study_tables.hpp"

#include <cmath>
#include <string_view>

#include "core/cost.hpp"
#include "core/join.hpp"
#include "study/study_text.hpp"

namespace quadtune {
namespace {

using namespace study_text;


// Cost-index layout shared by cost_index and cost_L: rows task x controller, one column per
// (profile, case), so the two profiles stand side by side.
StudyTable case_columns_table(const StudyIndex& ix, double (*value)(const RunSummary&)) {
  StudyTable t;
  t.header = {"task", "controller"};
  for (const auto& p : ix.profiles())
    for (const auto& c : ix.cases()) t.header.push_back(p + " " + c);
  for (TaskKind task : ix.tasks())
    for (ControllerKind k : ix.controllers()) {
      std::vector<StudyCell> row = {name(task), label(k)};
      for (const auto& p : ix.profiles())
        for (const auto& c : ix.cases()) {
          const CaseRecord* rec = ix.find(p, k, task, c);
          row.push_back(rec ? StudyCell(value(rec->summary)) : StudyCell(kMissingCell));
        }
      t.rows.push_back(std::move(row));
    }
  return t;
}

std::string cases_sentence(const StudyIndex& ix) { return join(ix.cases()); }

}  // namespace

report::Table StudyTable::formatted(int significant) const {
  report::Table out;
  out.header = header;
  for (const auto& row : rows) {
    std::vector<std::string> cells;
    cells.reserve(row.size());
    for (const auto& cell : row) {
      cells.push_back(cell.number ? report::format_significant(*cell.number, significant) : cell.text);
    }
    out.rows.push_back(std::move(cells));
  }
  return out;
}

double reduction_percent(double before, double after) {
  return before == 0.0 ? 0.0 : 100.0 * (before - after) / before;
}

StudyTable cost_index_table(const StudyIndex& ix) {
  StudyTable t = case_columns_table(ix, [](const RunSummary& s) { return s.L_rms; });
  t.stem = "cost_index";
  t.title = "Cost index L_rms per controller and case (paper's Tables 2 and 4)";
  t.note = "L_rms = sqrt(mean_k L(t_k)^2), the RMS of the running index L(t) of eq. 54, which "
           "the paper's tables report. Columns: profile and case (" + cases_sentence(ix) +
           "; PG, PG-P = the paper's published gains in TG, TG-P). A diverged run carries its "
           "finite penalty 1e6 (2 - t_div / Ts); see details.csv for the status.";
  return t;
}

StudyTable cost_L_table(const StudyIndex& ix) {
  StudyTable t = case_columns_table(ix, [](const RunSummary& s) { return s.terms.L; });
  t.stem = "cost_L";
  t.title = "Cost index L = L(Ts) per controller and case";
  t.note = "L = L(Ts), eq. 54 over the whole task: what the tuner minimises. Same layout as "
           "cost_index.";
  return t;
}

StudyTable error_table(const StudyIndex& ix, TaskKind task) {
  StudyTable t;
  t.stem = "errors_" + name(task);
  t.title = "RMS tracking errors, task " + name(task) + " (paper's Tables 3 and 5)";
  t.note = "RMS over the run of each error component, true state against the reference the "
           "controller received: ex, ey, ez [m], ephi, etheta, epsi [rad]; e_pos and e_att are "
           "the norms of the position and attitude triples.";
  t.md_digits = 4;
  t.header = {"controller", "case", "profile", "ex", "ey", "ez", "ephi", "etheta", "epsi",
              "e_pos", "e_att"};
  for (ControllerKind k : ix.controllers())
    for (const auto& c : ix.cases())
      for (const auto& p : ix.profiles()) {
        std::vector<StudyCell> row = {label(k), c, p};
        if (const CaseRecord* rec = ix.find(p, k, task, c)) {
          const RunSummary& s = rec->summary;
          for (int i = 0; i < 3; ++i) row.push_back(s.rms_pos[i]);
          for (int i = 0; i < 3; ++i) row.push_back(s.rms_att[i]);
          row.push_back(position_error_norm(s));
          row.push_back(attitude_error_norm(s));
        } else {
          row.resize(t.header.size(), StudyCell(kMissingCell));
        }
        t.rows.push_back(std::move(row));
      }
  return t;
}

StudyTable reduction_table(const StudyIndex& ix) {
  StudyTable t;
  t.stem = "reduction";
  t.title = "Reduction of the index by trajectory design and tuning";
  t.note = "100 (L_rms(NTNG) - L_rms(TG)) / L_rms(NTNG) and the same for NTNG-P -> TG-P, in "
           "percent; positive = TG is better.";
  t.md_digits = 4;
  t.header = {"task", "controller"};
  const std::pair<const char*, const char*> pairs[] = {{"NTNG", "TG"}, {"NTNG-P", "TG-P"}};
  for (const auto& p : ix.profiles())
    for (const auto& [from, to] : pairs)
      t.header.push_back(p + " " + from + " to " + to + " [%]");
  for (TaskKind task : ix.tasks())
    for (ControllerKind k : ix.controllers()) {
      std::vector<StudyCell> row = {name(task), label(k)};
      for (const auto& p : ix.profiles())
        for (const auto& [from, to] : pairs) {
          const CaseRecord* a = ix.find(p, k, task, from);
          const CaseRecord* b = ix.find(p, k, task, to);
          row.push_back(a && b ? StudyCell(reduction_percent(a->summary.L_rms, b->summary.L_rms))
                               : StudyCell(kMissingCell));
        }
      t.rows.push_back(std::move(row));
    }
  return t;
}

StudyTable tuning_table(const StudyIndex& ix) {
  StudyTable t;
  t.stem = "tuning";
  t.title = "Tuning runs (cuckoo search on the T references, from the untuned gains)";
  t.note = "untuned and tuned: the tuner's objective L of the untuned and of the best gains; "
           "reduction = 100 (untuned - tuned) / untuned [%].";
  t.header = {"profile", "task", "controller", "untuned", "tuned", "reduction [%]",
              "evaluations", "stop_reason"};
  for (const auto& p : ix.profiles())
    for (TaskKind task : ix.tasks())
      for (ControllerKind k : ix.controllers()) {
        const TuningRecord* tr = ix.tuning(p, k, task);
        if (!tr) continue;
        t.rows.push_back({p, name(task), label(k), tr->base_cost, tr->best_cost,
                          reduction_percent(tr->base_cost, tr->best_cost),
                          static_cast<double>(tr->evaluations),
                          tr->stop_reason.empty() ? std::string("-") : tr->stop_reason});
      }
  return t;
}

StudyTable details_table(const StudyIndex& ix) {
  StudyTable t;
  t.stem = "details";
  t.title = "Every evaluated case in detail";
  t.note = "status: completed or why the run diverged (t_end = time reached [s]); L and L_rms "
           "as in cost_index; tracking = (1/Ts) int t ||r~|| dt, mechanical = RMS of Pm [W], "
           "electrical = mean Pe [W] (unweighted terms); currents [A]; energy = int Pe dt [J]; "
           "infeasible = samples with some w_k^2 outside [0, w_max^2].";
  t.header = {"profile", "task", "controller", "case", "status", "t_end", "L", "L_rms",
              "tracking", "mechanical", "electrical", "peak_current", "rms_current", "energy_J",
              "samples", "infeasible", "clipped"};
  for (const auto& p : ix.profiles())
    for (TaskKind task : ix.tasks())
      for (ControllerKind k : ix.controllers())
        for (const auto& c : ix.cases()) {
          const CaseRecord* rec = ix.find(p, k, task, c);
          if (!rec) continue;
          const RunSummary& s = rec->summary;
          t.rows.push_back({p, name(task), label(k), c, std::string(run_status_name(s.status)),
                            s.t_end, s.terms.L, s.L_rms, s.terms.tracking, s.terms.mechanical,
                            s.terms.electrical, s.peak_current, s.rms_current, s.energy_J,
                            static_cast<double>(s.samples),
                            static_cast<double>(s.infeasible_samples),
                            static_cast<double>(s.clipped_samples)});
        }
  return t;
}

std::vector<StudyTable> study_tables(const StudyIndex& ix) {
  std::vector<StudyTable> out = {cost_index_table(ix), cost_L_table(ix)};
  for (TaskKind task : ix.tasks()) out.push_back(error_table(ix, task));
  out.push_back(reduction_table(ix));
  out.push_back(tuning_table(ix));
  out.push_back(details_table(ix));
  return out;
}

std::string table_markdown_file(const StudyTable& t) {
  return "# " + t.title + "\n\n" + t.note + "\n\n" + report::to_markdown(t.formatted(t.md_digits));
}

std::string table_csv_file(const StudyTable& t) { return report::to_csv(t.formatted(kCsvDigits)); }

}  // namespace quadtune
