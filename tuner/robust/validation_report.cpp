// validation.html and the terminal summary of a validation (tuner/robust/validation.hpp).
#include <cstdio>
#include <functional>
#include <sstream>

#include "report/html_report.hpp"
#include "report/markdown_table.hpp"
#include "report/svg_plot.hpp"
#include "tuner/robust/validation.hpp"

namespace quadtune {

namespace {

std::string significant(double v, int digits = 4) { return report::format_significant(v, digits); }


std::string optional_num(const std::optional<double>& v) { return v ? significant(*v, 6) : "none"; }

std::string status_of(const ValidationRun& v) {
  return v.error.empty() ? std::string(run_status_name(v.status)) : std::string("error");
}

std::string histogram_svg(const ValidationResult& r) {
  report::Series s;
  s.label = "";
  s.width = 1.5;
  const auto& e = r.histogram.edges;
  const auto& c = r.histogram.counts;
  // The outline of the bars, as a step line from the first edge to the last.
  s.x.push_back(e.front());
  s.y.push_back(0.0);
  for (std::size_t b = 0; b < c.size(); ++b) {
    s.x.push_back(e[b]);
    s.y.push_back(static_cast<double>(c[b]));
    s.x.push_back(e[b + 1]);
    s.y.push_back(static_cast<double>(c[b]));
  }
  s.x.push_back(e.back());
  s.y.push_back(0.0);
  report::PlotOptions p;
  p.title = "Histogram of L (" + std::to_string(r.completed) + " completed runs)";
  p.x.label = "L";
  p.y.label = "runs";
  p.y.min = 0.0;
  p.legend = false;
  return report::render_svg(p, {s});
}

std::string envelope_svg(const ValidationResult& r) {
  const auto& e = r.envelope;
  report::Series med{"median", e.t, e.median, "", 1.8, false, false};
  report::Series p95{"95th percentile", e.t, e.p95, "", 1.5, true, false};
  report::Series mx{"maximum", e.t, e.max, "", 1.2, false, false};
  report::PlotOptions p;
  p.title = "Position error ||r_d - r|| over the runs";
  p.x.label = "t [s]";
  p.x.margin = 0.0;
  p.y.label = "||e_pos|| [m]";
  p.y.min = 0.0;
  return report::render_svg(p, {med, p95, mx});
}

std::vector<std::string> run_row(const ValidationResult& r, std::size_t i) {
  const ValidationRun& v = r.run[i];
  return {std::to_string(v.run),
          v.label,
          status_of(v),
          significant(v.L, 6),
          significant(v.peak_current),
          report::format_percent(v.infeasible_fraction),
          significant(v.mass),
          significant(v.t_end)};
}

/// "diverged: ...; infeasible current 38.2 % of the flight > limit 1 %".
std::string reasons_of(const ValidationRun& v) {
  std::string s;
  for (const ValidationFailureReason& f : v.reasons) s += (s.empty() ? "" : "; ") + f.text;
  return s;
}

/// The command of each listed run, one per line, as preformatted text: a table cell wraps a
/// command at its hyphens ("--" at a line's end, "validation-run" on the next), a <pre> keeps
/// each command on one line (scrolling when it is wider than the page) and copies as it is.
std::string commands_of(const ValidationResult& r, const std::vector<std::size_t>& runs) {
  std::string text;
  for (std::size_t i : runs) {
    const ValidationRun& v = r.run[i];
    if (!text.empty()) text += '\n';
    text += "# run " + std::to_string(v.run) + "\n" + reproduce_command(r, v.run);
  }
  return text;
}

const std::vector<std::string>& run_header() {
  static const std::vector<std::string> h = {"run", "label", "status", "L", "peak current [A]",
                                             "infeasible", "mass [kg]", "t_end [s]"};
  return h;
}

void add_failures(report::HtmlReport& html, const ValidationResult& r, const std::string& whose) {
  if (r.failures.empty()) {
    html.add_paragraph("No run of " + whose + " failed.");
    return;
  }
  std::vector<std::vector<std::string>> rows;
  for (std::size_t i : r.failures) {
    auto row = run_row(r, i);
    row[2] += ": " + reasons_of(r.run[i]);
    rows.push_back(std::move(row));
  }
  html.add_table(run_header(), rows, "Every failed run of " + whose + ", with its reasons.");
  html.add_paragraph("The command that reproduces each failed run:");
  html.add_preformatted(commands_of(r, r.failures));
}

std::string limits_text(const ValidationLimits& l) {
  std::string s = "A failure is a run that diverged (non-finite state, tilt or position limit), whose "
                  "solver failed or that threw";
  if (l.max_infeasible_fraction < 1.0)
    s += ", or that flew with a rotor speed outside [0, w_max] (a motor current above the "
         "motors' i(w_max), or reverse thrust) for more than " +
         report::format_percent(l.max_infeasible_fraction) + " of its samples";
  if (l.theorem1) s += ", or whose drawn true mass breaks a condition (41)-(43) of Theorem 1";
  return s + ". The bound is the one-sided Clopper-Pearson upper bound at 95 % confidence of all "
             "failures (docs/jobs.md#validation). Median and worst L are over the runs that flew "
             "to the end; the infeasible fraction is over all scored samples of all runs.";
}

}  // namespace

std::string validation_html(const ValidationComparison& c) {
  const ValidationResult& r = c.gains;
  const ValidationVerdict verdict = verdict_of(c);
  const std::string label = verdict.subject.starts_with("the ") ? verdict.subject.substr(4) : verdict.subject;
  report::HtmlReport html;
  std::ostringstream head;
  head << "Gains " << (r.gains_file.empty() ? std::string("(unnamed)") : r.gains_file) << " ("
       << r.controller << ") on job " << r.job << " (" << r.job_file << "): " << r.runs
       << " held-out runs from seed " << r.seed << ", "
       << (r.uncertainty ? "drawn from the job's uncertainty set"
                         : "the job's scenarios under the paper's perturbation with fresh noise seeds");
  if (c.base) head << "; the job's base gains (" << c.base->gains_file << ") on the same draws";
  head << ".";
  html.add_paragraph(head.str());

  html.add_heading(2, "Verdict");
  html.add_paragraph(verdict.headline());
  for (const std::string& w : verdict.warnings()) html.add_paragraph(w);

  html.add_heading(2, "Summary");
  std::vector<std::string> header = {"quantity", label};
  if (c.base) header.push_back("base gains");
  std::vector<std::vector<std::string>> rows;
  auto row = [&](const std::string& q, const std::function<std::string(const ValidationResult&)>& f) {
    std::vector<std::string> x = {q, f(r)};
    if (c.base) x.push_back(f(*c.base));
    rows.push_back(std::move(x));
  };
  row("runs", [](const ValidationResult& x) { return std::to_string(x.runs); });
  row("failures", [](const ValidationResult& x) { return std::to_string(x.failures.size()); });
  const ValidationFigures gf = figures_of(r);
  const std::optional<ValidationFigures> bf = c.base ? std::optional(figures_of(*c.base)) : std::nullopt;
  for (std::size_t k = 0; k < gf.reasons.size(); ++k) {
    std::vector<std::string> x = {"  failed: " + failure_kind_text(gf.reasons[k].first),
                                  std::to_string(gf.reasons[k].second)};
    if (bf) x.push_back(std::to_string(bf->reasons[k].second));
    rows.push_back(std::move(x));
  }
  row("failure probability (estimate)", [](const ValidationResult& x) { return report::format_percent(x.bound.estimate); });
  row("failure probability, one-sided 95 % upper bound",
      [](const ValidationResult& x) { return report::format_percent(x.bound.upper); });
  row("completed runs", [](const ValidationResult& x) { return std::to_string(x.completed); });
  row("median L (completed runs)", [](const ValidationResult& x) { return optional_num(x.median_L); });
  row("worst L (completed runs)", [](const ValidationResult& x) { return optional_num(x.worst_L); });
  row("infeasible samples", [](const ValidationResult& x) { return report::format_percent(x.infeasible_fraction); });
  row("seed", [](const ValidationResult& x) { return std::to_string(x.seed); });
  html.add_table(header, rows);
  html.add_paragraph(limits_text(r.limits));

  html.add_heading(2, "Cost");
  if (r.completed > 0) html.add_svg(histogram_svg(r), "L of every completed run of " + verdict.subject + ".");
  else html.add_paragraph("No run completed: there is no L to show.");

  html.add_heading(2, "Position error");
  if (!r.envelope.t.empty())
    html.add_svg(envelope_svg(r),
                 "Per time bin of " + significant(r.envelope.dt) +
                     " s: median, 95th percentile and maximum of ||e_pos|| over the runs still "
                     "flying at that time.");
  else html.add_paragraph("The envelope was not recorded.");

  html.add_heading(2, "Worst runs");
  std::vector<std::vector<std::string>> worst;
  for (std::size_t i : r.worst) worst.push_back(run_row(r, i));
  html.add_table(run_header(), worst, "The runs with the highest objective (those that did not fly to the end first).");
  html.add_paragraph("Each of them alone, rebuilt exactly:");
  html.add_preformatted(commands_of(r, r.worst));

  html.add_heading(2, "Failures");
  add_failures(html, r, verdict.subject);
  if (c.base) {
    html.add_heading(2, "Failures of the base gains");
    add_failures(html, *c.base, "the base gains");
  }
  return html.render("Validation of " + r.controller + " gains: " + r.job);
}

std::string validation_text(const ValidationComparison& c) {
  const ValidationResult& r = c.gains;
  const ValidationVerdict verdict = verdict_of(c);
  std::ostringstream o;
  o << "  verdict       " << verdict.headline() << "\n";
  for (const std::string& l : verdict.figure_lines()) o << "                " << l << "\n";
  for (const std::string& w : verdict.warnings()) o << "  " << w << "\n";
  o << "  runs          " << r.runs << " (seed " << r.seed << ", "
    << (r.uncertainty ? "uncertainty set" : "paper's perturbation, fresh noise seeds")
    << (c.base ? "; the base gains on the same draws" : "") << ")\n"
    << "  failures      " << r.failures.size() << " of " << r.runs << "  (failure probability <= "
    << report::format_percent(r.bound.upper) << ", one-sided 95 % Clopper-Pearson)\n"
    << "  median L      " << optional_num(r.median_L) << "\n"
    << "  worst L       " << optional_num(r.worst_L) << "  (completed runs)\n"
    << "  infeasible    " << report::format_percent(r.infeasible_fraction) << " of samples\n";
  const std::size_t shown = std::min<std::size_t>(r.failures.size(), 10);
  for (std::size_t k = 0; k < shown; ++k) {
    const ValidationRun& v = r.run[r.failures[k]];
    o << "  failed run " << v.run << " (" << v.label << "): " << reasons_of(v) << "\n    "
      << reproduce_command(r, v.run) << "\n";
  }
  if (r.failures.size() > shown)
    o << "  ... and " << r.failures.size() - shown << " more failed runs (validation.json)\n";
  return o.str();
}

}  // namespace quadtune
