#include "study/study_pareto.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "report/markdown_table.hpp"
#include "report/svg_plot.hpp"
#include "study/study_text.hpp"
#include "tuner/jobs/pareto_run.hpp"
#include "tuner/jobs/run_directory.hpp"
#include "tuner/pareto/hypervolume.hpp"

namespace quadtune {

// A named namespace, not an anonymous one: study/ is compiled in unity batches.
namespace study_pareto_detail {

using namespace study_text;

std::string task_label(TaskKind t) { return name(t) + "-T"; }

std::string plant_label(const std::string& plant) {
  return plant == "robust" ? "robust set (TG-R's draws)" : "nominal plant";
}

const ParetoFrontRecord* find_front(const StudyResult& r, ControllerKind c, TaskKind t, const std::string& plant) {
  for (const ParetoFrontRecord& f : r.pareto)
    if (f.controller == c && f.task == t && f.plant == plant) return &f;
  return nullptr;
}

// The tasks and controllers the fronts cover, in the study's order.
std::vector<TaskKind> tasks_of(const StudyResult& r) {
  std::vector<TaskKind> out;
  for (TaskKind t : {TaskKind::P2P, TaskKind::Helix})
    if (std::any_of(r.pareto.begin(), r.pareto.end(), [&](const ParetoFrontRecord& f) { return f.task == t; }))
      out.push_back(t);
  return out;
}
std::vector<ControllerKind> controllers_of(const StudyResult& r) {
  std::vector<ControllerKind> out;
  for (ControllerKind c : kAllControllerKinds)
    if (std::any_of(r.pareto.begin(), r.pareto.end(), [&](const ParetoFrontRecord& f) { return f.controller == c; }))
      out.push_back(c);
  return out;
}

std::string fmt_tracking(double v) { return num(v, 3) + " m s"; }
std::string fmt_watts(double v) { return num(v, 3) + " W"; }

std::string fmt_duration(double s) {
  char buf[64];
  if (s < 120.0)
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  else
    std::snprintf(buf, sizeof buf, "%.1f min", s / 60.0);
  return buf;
}

// A logarithmic axis when the values are positive and span more than a factor of 5: a front's
// low-tracking end and its low-power end differ by orders of magnitude in the other objective.
bool wants_log(const std::vector<double>& v) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (double x : v) {
    if (!(x > 0.0) || !std::isfinite(x)) return false;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  return !v.empty() && hi / lo > 5.0;
}

// One bullet of the findings: the task and plant, then compare_fronts' results in words.
std::string comparison_sentences(const StudyResult& r, TaskKind t, const std::string& plant) {
  const std::vector<NamedFront> fronts = pareto_named_fronts(r, t, plant);
  const FrontComparison c = compare_fronts(fronts);
  std::string s = "- " + task_label(t) + ", " + plant_label(plant) + ": ";
  if (c.fronts == 0) return s + "no controller's front has a feasible point; nothing to compare.\n";
  if (c.fronts == 1) {
    const auto it = std::find_if(fronts.begin(), fronts.end(), [](const NamedFront& f) { return !f.points.empty(); });
    return s + "only " + it->name + "'s front has feasible points; nothing to compare.\n";
  }
  for (std::size_t i = 0; i < c.leads.size(); ++i) {
    const FrontLead& l = c.leads[i];
    s += std::string(i ? "; for " : "For ") + "a tracking error of at most " + fmt_tracking(l.level) + ", " + l.leader +
         " needs " + fmt_watts(l.margin()) + " less than " + l.runner_up + ", the next best (" + fmt_watts(l.leader_y) +
         " against " + fmt_watts(l.runner_up_y) + " above hover; " + std::to_string(l.reaching) + " of " +
         std::to_string(c.fronts) + " fronts reach it)";
  }
  s += ".";
  if (!c.alone.empty())
    s += " Below " + fmt_tracking(c.lo) + " only " + c.alone + " reaches (down to " + fmt_tracking(c.alone_from) + ").";
  return s + "\n";
}

}  // namespace study_pareto_detail

std::string pareto_run_name(ControllerKind c, TaskKind t, const std::string& plant) {
  return std::string(controller_kind_name(c)) + "-" + std::string(task_kind_name(t)) + "-" + plant;
}

const std::vector<std::string>& pareto_plants() {
  static const std::vector<std::string> plants = {"nominal", "robust"};
  return plants;
}

ParetoFrontRecord read_pareto_front(const std::filesystem::path& run_dir) {
  const nlohmann::json j = read_front_json(run_dir);
  const std::string file = (run_dir / "front.json").string();
  const std::vector<std::string> expected = {"tracking", "electrical"};
  if (j.value("objectives", std::vector<std::string>{}) != expected)
    throw std::runtime_error(file + ": objectives " + j.value("objectives", nlohmann::json::array()).dump() +
                             "; expected [\"tracking\",\"electrical\"]");
  ParetoFrontRecord rec;
  auto pair_of = [](const nlohmann::json& o) {
    return std::array<double, 2>{o.at("tracking").get<double>(), o.at("electrical").get<double>()};
  };
  try {
    for (const nlohmann::json& p : j.at("points"))
      if (p.at("feasible").get<bool>()) rec.points.push_back(pair_of(p.at("objectives")));
    const nlohmann::json& base = j.at("base");
    if (base.at("feasible").get<bool>()) rec.untuned = pair_of(base.at("objectives"));
    if (j.at("knee").is_number_unsigned()) rec.knee = j.at("knee").get<std::size_t>();
    rec.evaluations = j.at("evaluations").get<long>();
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
  rec.run_dir = run_dir;
  return rec;
}

std::vector<NamedFront> pareto_named_fronts(const StudyResult& r, TaskKind task, const std::string& plant) {
  using namespace study_pareto_detail;
  std::vector<NamedFront> out;
  for (ControllerKind c : controllers_of(r))
    if (const ParetoFrontRecord* f = find_front(r, c, task, plant)) out.push_back({label(c), f->points});
  return out;
}

std::optional<std::array<double, 2>> pareto_reference(const StudyResult& r, TaskKind task, const std::string& plant) {
  std::optional<std::array<double, 2>> nadir;
  for (const ParetoFrontRecord& f : r.pareto)
    if (f.task == task && f.plant == plant)
      for (const auto& p : f.points) {
        if (!nadir) nadir = p;
        for (int k = 0; k < 2; ++k) (*nadir)[k] = std::max((*nadir)[k], p[k]);
      }
  if (nadir)
    for (double& v : *nadir) v += 0.1 * std::abs(v);
  return nadir;
}

StudyFigure pareto_front_figure(const StudyResult& r, TaskKind task, const std::string& plant) {
  using namespace study_pareto_detail;
  StudyFigure f{"front-" + name(task) + "-" + plant, {}, {}};
  std::vector<report::Series> series;
  std::vector<double> xs, ys;
  std::string unmarked;
  for (ControllerKind c : controllers_of(r)) {
    const ParetoFrontRecord* rec = find_front(r, c, task, plant);
    if (!rec) continue;
    const std::string colour = controller_color(c);
    if (!rec->points.empty()) {
      report::Series s;
      s.label = label(c) + " (" + std::to_string(rec->points.size()) + (rec->points.size() == 1 ? " point)" : " points)");
      s.color = colour;
      s.markers = true;
      s.width = 1.4;
      for (const auto& p : rec->points) {
        s.x.push_back(p[0]);
        s.y.push_back(p[1]);
        xs.push_back(p[0]);
        ys.push_back(p[1]);
      }
      series.push_back(std::move(s));
    }
    if (rec->untuned) {
      // A ringed dot: a black disc under a smaller one of the controller's colour.
      report::Series ring, dot;
      ring.x = dot.x = {(*rec->untuned)[0]};
      ring.y = dot.y = {(*rec->untuned)[1]};
      ring.line = dot.line = false;
      ring.markers = dot.markers = true;
      ring.color = "#000000";
      ring.width = 4.5;
      dot.color = colour;
      dot.width = 3.0;
      dot.label = label(c) + " untuned";
      series.push_back(std::move(ring));
      series.push_back(std::move(dot));
      xs.push_back((*rec->untuned)[0]);
      ys.push_back((*rec->untuned)[1]);
    } else {
      unmarked += (unmarked.empty() ? "" : ", ") + label(c);
    }
  }
  if (xs.empty()) return f;
  report::PlotOptions o;
  o.title = "Power-tracking fronts, " + task_label(task) + ", " + plant_label(plant);
  o.x.label = "tracking [m s]";
  o.y.label = "electrical power above hover [W]";
  o.x.log = wants_log(xs);
  o.y.log = wants_log(ys);
  o.width = 820;
  o.height = 460;
  o.legend_position = report::LegendPosition::outside_right;  // never over a front
  f.svg = report::render_svg(o, series);
  f.caption = "Each controller's front of tracking against the mean electrical power above hover, " +
              task_label(task) + ", " + plant_label(plant) +
              (plant == "robust" ? " (each objective the CVaR over the draws)" : "") +
              ": every gain set no other of its controller's runs beats in both. Colours: " +
              controller_colour_key() + "; a ringed dot marks the untuned gains" +
              (unmarked.empty() ? "" : " (not drawn for " + unmarked + ": infeasible there)") + ". " +
              (o.x.log || o.y.log ? std::string("Logarithmic ") + (o.x.log && o.y.log ? "axes" : o.x.log ? "x axis" : "y axis") +
                                        ": the values span more than a factor of 5."
                                  : "Linear axes.");
  return f;
}

StudyTable pareto_fronts_table(const StudyResult& r) {
  using namespace study_pareto_detail;
  StudyTable t;
  t.stem = "fronts";
  t.title = "The power-tracking fronts: size, hypervolume and knee of each controller's front";
  t.note = "Per task, plant (nominal: TG's problem; robust: TG-R's draws, each objective their CVaR) "
           "and controller, the front of tracking [m s] against the mean electrical power above hover "
           "[W] found by NSGA-II: points = its size (feasible, non-dominated); hypervolume [m s W] = "
           "the area it dominates up to the reference, one per task and plant (per objective 1.1 x the "
           "nadir over the controllers' fronts), so the controllers of a task and plant compare; "
           "knee = the run's knee point (docs/pareto.md#the-knee); untuned = the untuned gains' "
           "objectives (n/a when infeasible); evaluations = the run's.";
  t.md_digits = 4;
  t.header = {"task", "plant", "controller", "points", "hypervolume", "ref tracking", "ref power [W]",
              "knee tracking", "knee power [W]", "untuned tracking", "untuned power [W]", "evaluations"};
  for (TaskKind task : tasks_of(r))
    for (const std::string& plant : pareto_plants()) {
      const auto ref = pareto_reference(r, task, plant);
      for (ControllerKind c : controllers_of(r)) {
        const ParetoFrontRecord* f = find_front(r, c, task, plant);
        if (!f) continue;
        std::vector<std::vector<double>> pts;
        for (const auto& p : f->points) pts.push_back({p[0], p[1]});
        const std::vector<double> reference = ref ? std::vector<double>{(*ref)[0], (*ref)[1]} : std::vector<double>{};
        const bool knee = f->knee && *f->knee < f->points.size();
        t.rows.push_back({name(task), plant, label(c), static_cast<double>(f->points.size()),
                          ref ? StudyCell(hypervolume(pts, reference)) : StudyCell(kMissingCell),
                          ref ? StudyCell((*ref)[0]) : StudyCell(kMissingCell),
                          ref ? StudyCell((*ref)[1]) : StudyCell(kMissingCell),
                          knee ? StudyCell(f->points[*f->knee][0]) : StudyCell(kMissingCell),
                          knee ? StudyCell(f->points[*f->knee][1]) : StudyCell(kMissingCell),
                          f->untuned ? StudyCell((*f->untuned)[0]) : StudyCell(kMissingCell),
                          f->untuned ? StudyCell((*f->untuned)[1]) : StudyCell(kMissingCell),
                          static_cast<double>(f->evaluations)});
      }
    }
  return t;
}

std::string pareto_findings_markdown(const StudyResult& r) {
  using namespace study_pareto_detail;
  if (r.pareto.empty()) return {};
  long evaluations = 0;
  for (const ParetoFrontRecord& f : r.pareto) evaluations += f.evaluations;
  std::string s = "\n## The power–tracking fronts\n\n";
  s += "Instead of one weighted number, L, each controller's front of tracking against the mean "
       "electrical power above hover: " + std::to_string(r.pareto.size()) + " NSGA-II runs (" +
       std::to_string(evaluations) + " evaluations in all" +
       (r.options.quick ? ", a quick budget: not the study's figures" : "") +
       "), on TG's problem (the nominal plant) and on TG-R's robust set (each objective the CVaR over "
       "its draws, Theorem 1 for PC), paper profile; " + fmt_duration(r.pareto_wall_s) +
       " in this session. Figures pareto/front-<task>-<plant>.svg, sizes, hypervolumes and knees in "
       "pareto/fronts.md.\n\n";
  s += "Who dominates where (study/front_dominance.hpp): at the 25th, 50th and 75th percentiles of the "
       "fronts' tracking values where at least two fronts reach, the controller with the lowest power "
       "among its gain sets that track at least that well, and by how much it beats the next best.\n\n";
  for (TaskKind task : tasks_of(r))
    for (const std::string& plant : pareto_plants()) s += comparison_sentences(r, task, plant);
  return s;
}

void write_pareto_outputs(const StudyResult& r) {
  using namespace study_pareto_detail;
  if (r.pareto.empty()) return;
  const std::filesystem::path dir = r.options.out / "pareto";
  std::filesystem::create_directories(dir);
  for (TaskKind task : tasks_of(r))
    for (const std::string& plant : pareto_plants()) {
      const StudyFigure f = pareto_front_figure(r, task, plant);
      if (!f.svg.empty()) write_file_atomically(dir / (f.stem + ".svg"), f.svg + "\n");
    }
  const StudyTable t = pareto_fronts_table(r);
  write_file_atomically(dir / (t.stem + ".md"), table_markdown_file(t));
  write_file_atomically(dir / (t.stem + ".csv"), table_csv_file(t));
}

}  // namespace quadtune
