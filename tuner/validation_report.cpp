// validation.html and the terminal summary of a validation (tuner/validation.hpp).
#include <cstdio>
#include <sstream>

#include "report/html_report.hpp"
#include "report/markdown_table.hpp"
#include "report/svg_plot.hpp"
#include "tuner/validation.hpp"

namespace quadtune {

namespace {

std::string significant(double v, int digits = 4) { return report::format_significant(v, digits); }

std::string percent(double fraction) { return report::format_significant(100.0 * fraction, 3) + " %"; }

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
          percent(v.infeasible_fraction),
          significant(v.t_end)};
}

/// The command of each listed run, one per line, as preformatted text: a table cell wraps a
/// command at its hyphens ("--" at a line's end, "validation-run" on the next), a <pre> keeps
/// each command on one line (scrolling when it is wider than the page) and copies as it is.
std::string commands_of(const ValidationResult& r, const std::vector<std::size_t>& runs) {
  std::string text;
  for (std::size_t i : runs) {
    const ValidationRun& v = r.run[i];
    if (!text.empty()) text += '\n';
    text += "# run " + std::to_string(v.run) + "\n" +
            reproduce_command(r.job_file, r.gains_file, v.run, r.runs, r.seed);
  }
  return text;
}

}  // namespace

std::string validation_html(const ValidationResult& r) {
  report::HtmlReport html;
  std::ostringstream head;
  head << "Gains " << (r.gains_file.empty() ? std::string("(unnamed)") : r.gains_file) << " ("
       << r.controller << ") on job " << r.job << " (" << r.job_file << "): " << r.runs
       << " held-out runs from seed " << r.seed << ", "
       << (r.uncertainty ? "drawn from the job's uncertainty set"
                         : "the job's scenarios under the paper's perturbation with fresh noise seeds")
       << ".";
  html.add_paragraph(head.str());

  html.add_heading(2, "Summary");
  html.add_table(
      {"quantity", "value"},
      {{"runs", std::to_string(r.runs)},
       {"failures", std::to_string(r.failures.size())},
       {"failure probability (estimate)", percent(r.bound.estimate)},
       {"failure probability, one-sided 95 % upper bound", percent(r.bound.upper)},
       {"median L (completed runs)", optional_num(r.median_L)},
       {"worst L (completed runs)", optional_num(r.worst_L)},
       {"infeasible samples", percent(r.infeasible_fraction)},
       {"seed", std::to_string(r.seed)}});
  html.add_paragraph(
      "A failure is a run that diverged (non-finite state, tilt or position limit), whose "
      "solver failed, or that threw. The bound is the one-sided Clopper-Pearson upper bound at "
      "95 % confidence (docs/jobs.md#validation). Median and worst L are over the completed "
      "runs; the infeasible fraction is over all scored samples of all runs.");

  html.add_heading(2, "Cost");
  if (r.completed > 0) html.add_svg(histogram_svg(r), "L of every completed run.");
  else html.add_paragraph("No run completed: there is no L to show.");

  html.add_heading(2, "Position error");
  if (!r.envelope.t.empty())
    html.add_svg(envelope_svg(r),
                 "Per time bin of " + significant(r.envelope.dt) +
                     " s: median, 95th percentile and maximum of ||e_pos|| over the runs still "
                     "flying at that time.");
  else html.add_paragraph("The envelope was not recorded.");

  const std::vector<std::string> header = {"run", "label", "status", "L", "peak current [A]",
                                           "infeasible", "t_end [s]"};
  html.add_heading(2, "Worst runs");
  std::vector<std::vector<std::string>> worst;
  for (std::size_t i : r.worst) worst.push_back(run_row(r, i));
  html.add_table(header, worst, "The runs with the highest objective (failures first).");
  html.add_paragraph("Each of them alone, rebuilt exactly:");
  html.add_preformatted(commands_of(r, r.worst));

  html.add_heading(2, "Failures");
  if (r.failures.empty()) {
    html.add_paragraph("No run failed.");
  } else {
    std::vector<std::vector<std::string>> rows;
    for (std::size_t i : r.failures) {
      auto row = run_row(r, i);
      row[2] += ": " + r.run[i].sentence;
      rows.push_back(std::move(row));
    }
    html.add_table(header, rows, "Every failed run.");
    html.add_paragraph("The command that reproduces each failed run:");
    html.add_preformatted(commands_of(r, r.failures));
  }
  return html.render("Validation of " + r.controller + " gains: " + r.job);
}

std::string validation_text(const ValidationResult& r) {
  std::ostringstream o;
  o << "  runs          " << r.runs << " (seed " << r.seed << ", "
    << (r.uncertainty ? "uncertainty set" : "paper's perturbation, fresh noise seeds") << ")\n"
    << "  failures      " << r.failures.size() << " of " << r.runs << "  (failure probability <= "
    << percent(r.bound.upper) << ", one-sided 95 % Clopper-Pearson)\n"
    << "  median L      " << optional_num(r.median_L) << "\n"
    << "  worst L       " << optional_num(r.worst_L) << "  (completed runs)\n"
    << "  infeasible    " << percent(r.infeasible_fraction) << " of samples\n";
  const std::size_t shown = std::min<std::size_t>(r.failures.size(), 10);
  for (std::size_t k = 0; k < shown; ++k) {
    const ValidationRun& v = r.run[r.failures[k]];
    o << "  failed run " << v.run << " (" << v.label << "): " << status_of(v) << ", "
      << v.sentence << "\n    " << reproduce_command(r.job_file, r.gains_file, v.run, r.runs, r.seed)
      << "\n";
  }
  if (r.failures.size() > shown)
    o << "  ... and " << r.failures.size() - shown << " more failed runs (validation.json)\n";
  return o.str();
}

}  // namespace quadtune
