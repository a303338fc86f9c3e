#include "study/study_report.hpp"

#include <string_view>
#include <vector>

#include "report/html_report.hpp"
#include "study/study_auto.hpp"
#include "study/study_figures.hpp"
#include "study/study_findings.hpp"
#include "study/study_index.hpp"
#include "study/study_robust.hpp"
#include "study/study_pareto.hpp"
#include "study/study_tables.hpp"
#include "tuner/evaluation/checkpoint.hpp"

namespace quadtune {
namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  write_file_atomically(file, text);
}

std::vector<StudyFigure> all_figures(const StudyIndex& ix) {
  std::vector<StudyFigure> out = {reference_figure(ix), convergence_figure(ix)};
  for (const auto& p : ix.profiles())
    for (TaskKind task : ix.tasks()) out.push_back(glance_figure(ix, p, task));
  for (const auto& p : ix.profiles())
    for (TaskKind task : ix.tasks()) out.push_back(cost_over_time_figure(ix, p, task));
  for (const auto& p : ix.profiles())
    for (TaskKind task : ix.tasks()) out.push_back(tgp_error_figure(ix, p, task));
  out.push_back(pc_current_figure(ix));
  std::erase_if(out, [](const StudyFigure& f) { return f.svg.empty(); });
  return out;
}

void add_figures(report::HtmlReport& html, const std::vector<StudyFigure>& figures,
                 std::string_view prefix) {
  for (const auto& f : figures)
    if (f.stem.starts_with(prefix)) html.add_svg(f.svg, f.caption);
}

const StudyTable* table(const std::vector<StudyTable>& tables, std::string_view stem) {
  for (const auto& t : tables)
    if (t.stem == stem) return &t;
  return nullptr;
}

void add_table(report::HtmlReport& html, const StudyTable* t) {
  if (!t || t->rows.empty()) return;
  html.add_table(t->formatted(t->md_digits), t->title + ". " + t->note);
}

std::string file_list(const StudyIndex& ix, const std::vector<StudyTable>& tables,
                      const std::vector<StudyFigure>& figures) {
  std::string s = "report.html      this page\nfindings.md      the findings section as Markdown\n";
  for (const auto& t : tables)
    s += "tables/" + t.stem + ".md, .csv\n";
  for (const auto* list : {&ix.result().tunings, &ix.result().repeats, &ix.result().robust, &ix.result().auto_tunings})
    for (const auto& t : *list) s += tuned_gains_path(t).string() + "\n";
  if (!ix.result().validations.empty())
    s += "gains/published/<controller>.json  the paper's gains, as validated\n"
         "validation/<job>/<gain set>/validation.json, .html  each held-out validation\n";
  for (const auto& f : figures) s += "figures/" + f.stem + ".svg\n";
  return s;
}

}  // namespace

fs::path tuned_gains_path(const TuningRecord& t) {
  fs::path dir = "gains";
  if (t.gain_set == "TG-R") dir /= "robust";
  if (t.gain_set == "TG-A") dir /= "auto";
  if (t.repeat > 1) dir /= "seed-" + std::to_string(t.repeat);
  return dir / t.profile /
         (std::string(controller_kind_name(t.controller)) + "-" +
          std::string(task_kind_name(t.task)) + ".json");
}

nlohmann::json tuned_gains_json(const TuningRecord& t, std::uint64_t seed) {
  nlohmann::json j = to_json(t.tuned);
  j["cost"] = t.best_cost;
  j["base_cost"] = t.base_cost;
  j["evaluations"] = t.evaluations;
  j["stop_reason"] = t.stop_reason;
  j["seed"] = seed;
  j["profile"] = t.profile;
  j["task"] = std::string(task_kind_name(t.task));
  if (t.gain_set != "TG") j["gain_set"] = t.gain_set;
  if (t.repeat > 1) j["optimizer_seed_index"] = t.repeat;
  j["untuned"] = to_json(t.untuned)["gains"];
  if (!t.job_file.empty()) j["job_file"] = t.job_file.string();
  if (!t.run_dir.empty()) j["run_dir"] = t.run_dir.string();
  return j;
}

namespace {

std::string render_report(const StudyIndex& ix, const std::vector<StudyTable>& tables,
                          const std::vector<StudyFigure>& figures, const StudyFindings& findings,
                          const std::vector<RobustVerdict>& robust) {
  const StudyResult& r = ix.result();
  report::HtmlReport html;
  html.add_paragraph(run_description(r));
  html.add_paragraph(
      "Miranda-Colorado & Aguilar, \"Robust PID control of quadrotors with power reduction "
      "analysis\" (ISA Transactions, 2019): PC, WC, MC and SC tuned by cuckoo search on the "
      "point-to-point (p2p) and helix tasks, evaluated in NTNG (untuned gains, raw reference), "
      "TG (tuned gains, designed trajectory), their perturbed versions NTNG-P and TG-P, and "
      "with the paper's published gains (PG, PG-P). Profile \"paper\" is the reproduction "
      "proper (yaw steps, no feed-forward on p2p); profile \"default\" shows what modern "
      "feed-forward changes.");

  // At a glance, before any text: L_rms per controller and case for each task (the first
  // profile, the paper's), and the verdicts beside them.
  html.add_heading(2, "At a glance");
  html.add_html("<div class=\"glance\">");
  const std::string first_profile = ix.profiles().empty() ? "paper" : ix.profiles().front();
  for (TaskKind task : ix.tasks())
    add_figures(html, figures, "glance_" + first_profile + "_" + std::string(task_kind_name(task)));
  html.add_html("</div>");
  html.add_table(findings_verdict_table(findings), "Summary of the verdicts");
  if (!robust.empty())
    html.add_table(robust_verdict_table(robust), "Summary of the robustness verdicts");

  html.add_heading(2, "Findings");
  html.add_paragraph("Each claim of the paper checked against this model's runs, per profile "
                     "and task. Whether a claim holds is a finding, not a target.");
  html.add_html("<details><summary>The evidence for each verdict</summary>");
  html.add_html(findings_html(findings));
  html.add_html("</details>");
  html.add_heading(3, "Reduction of the index from NTNG to TG");
  html.add_table(findings_reduction_table(findings),
                 "L_rms in NTNG and TG, and 100 (NTNG - TG) / NTNG in percent");

  html.add_heading(2, "Cost index");
  add_table(html, table(tables, "cost_index"));
  add_table(html, table(tables, "cost_L"));
  add_table(html, table(tables, "reduction"));
  add_figures(html, figures, "cost_");

  html.add_heading(2, "Tracking errors");
  for (TaskKind task : ix.tasks())
    add_table(html, table(tables, "errors_" + std::string(task_kind_name(task))));
  add_figures(html, figures, "errors_");

  html.add_heading(2, "Motor currents");
  add_figures(html, figures, "currents");

  html.add_heading(2, "Tuning");
  add_table(html, table(tables, "tuning"));
  add_figures(html, figures, "convergence");
  if (const std::string summary = auto_comparison_summary(r); !summary.empty()) {
    html.add_heading(3, "Cuckoo search against auto");
    html.add_paragraph(summary);
    add_table(html, table(tables, "auto_vs_csa"));
  }

  if (!robust.empty() || table(tables, "fragility")) {
    html.add_heading(2, "Robustness on a held-out draw");
    html.add_paragraph(
        "TG-R: gains tuned on the paper's perturbed plant crossed with an uncertainty set of " +
        std::to_string(r.options.robust_draws) +
        " draws of the true vehicle and a wind (Theorem 1 enforced for PC). The untuned, TG, "
        "TG-R and the paper's gains of each controller and task are validated on the same " +
        std::to_string(r.options.effective_validation_runs()) +
        " held-out runs, drawn from the same set with a seed no tuning saw.");
    if (!robust.empty()) {
      html.add_html("<details><summary>The evidence for each robustness verdict</summary>");
      html.add_html(robust_findings_html(robust));
      html.add_html("</details>");
    }
    add_table(html, table(tables, "fragility"));
    add_table(html, table(tables, "robust_tuning"));
  }

  html.add_heading(2, "References");
  add_figures(html, figures, "references");

  html.add_heading(2, "Every case");
  add_table(html, table(tables, "details"));

  html.add_heading(2, "Files");
  html.add_preformatted(file_list(ix, tables, figures));
  return html.render(std::string("quadtune reproduce: the paper's study") +
                     (r.options.quick ? " (quick run)" : ""));
}

std::vector<StudyTable> all_tables(const StudyIndex& ix) {
  std::vector<StudyTable> tables = study_tables(ix);
  for (auto& t : robust_tables(ix.result())) tables.push_back(std::move(t));
  if (!ix.result().auto_tunings.empty()) tables.push_back(auto_comparison_table(ix.result()));
  return tables;
}

}  // namespace

std::string study_report_html(const StudyResult& r) {
  const StudyIndex ix(r);
  return render_report(ix, all_tables(ix), all_figures(ix), evaluate_findings_over_seeds(r),
                       evaluate_robust_findings(r));
}

void write_study_outputs(const StudyResult& r) {
  const fs::path& out = r.options.out;
  const StudyIndex ix(r);

  const std::vector<StudyTable> tables = all_tables(ix);
  const std::vector<StudyFigure> figures = all_figures(ix);
  const StudyFindings findings = evaluate_findings_over_seeds(r);
  const std::vector<RobustVerdict> robust = evaluate_robust_findings(r);
  for (const auto& t : tables) {
    write_text(out / "tables" / (t.stem + ".md"), table_markdown_file(t));
    write_text(out / "tables" / (t.stem + ".csv"), table_csv_file(t));
  }
  for (const auto* list : {&r.tunings, &r.repeats, &r.robust, &r.auto_tunings})
    for (const auto& t : *list)
      write_text(out / tuned_gains_path(t), tuned_gains_json(t, r.options.seed).dump(2) + "\n");
  for (const auto& f : figures) write_text(out / "figures" / (f.stem + ".svg"), f.svg + "\n");
  std::string auto_md;
  if (const std::string summary = auto_comparison_summary(r); !summary.empty())
    auto_md = "\n## Cuckoo search against auto\n\n" + summary + "\n";
  write_pareto_outputs(r);
  write_text(out / "findings.md",
             findings_markdown(findings, r) + robust_findings_markdown(robust, r) + auto_md + pareto_findings_markdown(r));
  // Last: a complete report.html means every other file is in place.
  write_text(out / "report.html", render_report(ix, tables, figures, findings, robust));
}

}  // namespace quadtune
