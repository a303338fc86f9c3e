#include "service/dashboard_api.hpp"

#include <algorithm>
#include <charconv>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "service/job_view.hpp"
#include "tuner/jobs/gain_export.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/pareto_run.hpp"
#include "tuner/jobs/run_history.hpp"
#include "tuner/pareto/pareto_history.hpp"

namespace quadtune {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::optional<std::string> read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A JSON file of the run directory: null when absent, a problem noted when unreadable.
json read_json_file(const fs::path& file, json& problems) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return nullptr;
  const auto text = read_text(file);
  if (!text) {
    problems.push_back(file.string() + ": cannot read");
    return nullptr;
  }
  json j = json::parse(*text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    problems.push_back(file.string() + ": not a JSON object");
    return nullptr;
  }
  return j;
}

// Per batch of evaluations.log: its evaluations so far and its costs' order statistics.
struct BatchSpread {
  long evaluations = 0;
  double min = 0, q1 = 0, median = 0, q3 = 0, max = 0;
};

double quantile_sorted(const std::vector<double>& v, double p) {
  const double at = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// "<points hash> <elapsed s> <n> <c_1..c_n>" per line (tuner/evaluation/checkpoint.hpp). A running job's
// last line may be half written: a line that does not parse ends the read.
std::vector<BatchSpread> read_spread(const fs::path& file) {
  std::vector<BatchSpread> out;
  const auto text = read_text(file);
  if (!text) return out;
  const char* p = text->data();
  const char* end = p + text->size();
  long evaluations = 0;
  std::vector<double> costs;
  auto skip_spaces = [&] {
    while (p < end && *p == ' ') ++p;
  };
  auto skip_token = [&] {
    while (p < end && *p != ' ' && *p != '\n') ++p;
  };
  while (p < end) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    if (eol == nullptr) break;  // the last line is not complete yet
    skip_token();  // hash
    skip_spaces();
    skip_token();  // elapsed
    skip_spaces();
    long n = 0;
    auto r = std::from_chars(p, eol, n);
    if (r.ec != std::errc() || n <= 0) break;
    p = r.ptr;
    costs.clear();
    for (long i = 0; i < n; ++i) {
      skip_spaces();
      double c = 0;
      r = std::from_chars(p, eol, c);
      if (r.ec != std::errc()) break;
      p = r.ptr;
      costs.push_back(c);
    }
    if (static_cast<long>(costs.size()) != n) break;
    std::sort(costs.begin(), costs.end());
    evaluations += n;
    out.push_back({evaluations, costs.front(), quantile_sorted(costs, 0.25),
                   quantile_sorted(costs, 0.5), quantile_sorted(costs, 0.75), costs.back()});
    p = eol + 1;
  }
  return out;
}

// Half-open index ranges of `n` items in `buckets` consecutive groups.
std::vector<std::pair<std::size_t, std::size_t>> buckets_of(std::size_t n, std::size_t buckets) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  if (n == 0) return out;
  buckets = std::max<std::size_t>(1, std::min(buckets, n));
  for (std::size_t b = 0; b < buckets; ++b) out.emplace_back(b * n / buckets, (b + 1) * n / buckets);
  return out;
}

std::string_view extension_of(ExportFormat f) {
  switch (f) {
    case ExportFormat::Json: return ".json";
    case ExportFormat::Csv: return ".csv";
    case ExportFormat::Yaml: return ".yaml";
    case ExportFormat::Cpp: return ".hpp";
    case ExportFormat::Ros2: return "-ros2.yaml";
    case ExportFormat::Matlab: return ".m";
    case ExportFormat::Px4Params: return ".params";
    case ExportFormat::Px4Shell: return "-px4-shell.txt";
  }
  return ".txt";
}

constexpr ExportFormat kExportFormats[] = {ExportFormat::Json, ExportFormat::Csv,
                                           ExportFormat::Yaml, ExportFormat::Cpp,
                                           ExportFormat::Ros2, ExportFormat::Matlab};

// A name made of [A-Za-z0-9._-] only, for Content-Disposition (as the run folder's name).
std::string safe_name(const std::string& name) {
  std::string s = name.empty() ? "job" : name;
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') c = '_';
  }
  return s;
}

}  // namespace

json job_summary_json(const JobRecord& j, double now) {
  json o = job_record_json(j, now);
  o["display_status"] = j.status == JobStatus::Running && j.cancel_requested
                            ? std::string("stopping")
                            : std::string(job_status_name(j.status));
  o["progress"] = j.planned_evaluations > 0
                      ? json(std::min(1.0, static_cast<double>(j.progress_evaluations) /
                                               static_cast<double>(j.planned_evaluations)))
                      : json();
  return o;
}

json jobs_json(JobStore& store, const JobQuery& query, double now) {
  const JobPage page = store.list_page(query);
  json o;
  o["total"] = page.total;
  o["offset"] = query.offset;
  o["limit"] = query.limit;
  json counts = json::object();
  for (std::size_t s = 0; s < page.counts.size(); ++s) {
    counts[std::string(job_status_name(static_cast<JobStatus>(s)))] = page.counts[s];
  }
  o["counts"] = counts;
  json jobs = json::array();
  for (const JobRecord& j : page.jobs) jobs.push_back(job_summary_json(j, now));
  o["jobs"] = std::move(jobs);
  return o;
}

std::string tail_of_file(const fs::path& file, std::size_t max_lines) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return {};
  constexpr std::streamoff kWindow = 64 * 1024;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - kWindow);
  in.seekg(from);
  std::string text(static_cast<std::size_t>(size - from), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (from > 0) {  // the window starts inside a line: drop that part
    const auto nl = text.find('\n');
    text.erase(0, nl == std::string::npos ? text.size() : nl + 1);
  }
  std::size_t begin = text.size();
  std::size_t lines = 0;
  if (!text.empty() && text.back() == '\n') --begin;
  while (begin > 0 && lines < max_lines) {
    const auto nl = text.rfind('\n', begin - 1);
    ++lines;
    if (nl == std::string::npos) {
      begin = 0;
      break;
    }
    if (lines == max_lines) {
      begin = nl + 1;
      break;
    }
    begin = nl;
  }
  return text.substr(begin);
}

std::optional<json> job_detail_json(JobStore& store, std::int64_t id, double now) {
  const auto found = store.get(id);
  if (!found) return std::nullopt;
  const JobRecord& job = *found;
  json o = job_summary_json(job, now);
  o["job_toml"] = job.job_toml;
  json problems = json::array();

  // What the job asks for: its scenarios and base gains, from the stored text read as the
  // worker reads it (relative paths against the folder it was submitted from).
  json scenarios = json::array();
  json gains = json::array();
  std::optional<JobSpec> spec;
  try {
    spec = parse_job_text(job.job_toml, "job " + std::to_string(job.id), job.base_dir);
  } catch (const std::exception& e) {
    problems.push_back(std::string("the job's text: ") + e.what());
  }

  const fs::path dir = job.result_dir;
  json best = nullptr, summary = nullptr, validation = nullptr;
  if (!dir.empty()) {
    best = read_json_file(dir / "best.json", problems);
    summary = read_json_file(dir / "summary.json", problems);
    validation = read_json_file(dir / "validation.json", problems);
  }

  if (spec) {
    o["controller"] = std::string(controller_kind_name(spec->controller));
    o["algorithm"] = spec->algorithm;
    o["seed"] = spec->seed;
    for (std::size_t s = 0; s < spec->scenarios.size(); ++s) {
      json sc;
      sc["label"] = spec->scenarios[s].label;
      sc["weight"] = spec->scenarios[s].weight;
      // The tuned gains' cost per scenario, in the job's order, once the run has finished.
      if (best.is_object() && best.contains("scenarios") && best["scenarios"].is_array() &&
          s < best["scenarios"].size()) {
        const json& r = best["scenarios"][s];
        sc["L"] = r.value("L", json());
        sc["diverged"] = r.value("diverged", false);
      }
      scenarios.push_back(std::move(sc));
    }
    const GainSet& base = spec->base_gains;
    const json tuned = best.is_object() && best.contains("gains") ? best["gains"] : json::object();
    const auto& free = spec->space.names;
    for (std::size_t g = 0; g < base.names.size(); ++g) {
      const std::string& name = base.names[g];
      // A px4 gain set holds every PX4 parameter the cascade reads (194): the page lists the
      // tuned ones, the rest are settings the run did not change.
      if (spec->controller == ControllerKind::PX4 && std::find(free.begin(), free.end(), name) == free.end()) continue;
      json row;
      row["name"] = name;
      row["base"] = base.values[static_cast<Eigen::Index>(g)];
      row["free"] = std::find(free.begin(), free.end(), name) != free.end();
      row["tuned"] = tuned.contains(name) ? tuned[name] : json();
      gains.push_back(std::move(row));
    }
  }
  o["scenarios"] = std::move(scenarios);
  o["gains"] = std::move(gains);

  if (best.is_object()) {
    json b;
    b["cost"] = best.value("cost", json());
    b["base_cost"] = best.value("base_cost", json());
    if (best["cost"].is_number() && best["base_cost"].is_number() &&
        best["base_cost"].get<double>() > 0) {
      const double c = best["cost"], base = best["base_cost"];
      b["improvement_percent"] = 100.0 * (base - c) / base;
    }
    b["evaluations"] = best.value("evaluations", json());
    b["stop_reason"] = best.value("stop_reason", json());
    o["best"] = std::move(b);
  } else {
    o["best"] = nullptr;
  }
  o["stop_sentence"] = summary.is_object() ? summary.value("stop_sentence", json()) : json();

  if (validation.is_object()) {
    json v;
    for (const char* key : {"runs", "completed", "failures", "failure_upper_95", "median_L",
                            "worst_L", "infeasible_fraction", "seed", "draws", "failure_reasons",
                            "limits"}) {
      v[key] = validation.value(key, json());
    }
    v["histogram_L"] = validation.value("histogram_L", json());
    // The base gains on the same draws: their figures, not their run lists.
    const json base = validation.value("base", json());
    if (base.is_object()) {
      json b;
      for (const char* key : {"gains_file", "runs", "completed", "failures", "failure_upper_95",
                              "median_L", "worst_L", "infeasible_fraction", "failure_reasons"})
        b[key] = base.value(key, json());
      v["base"] = std::move(b);
    } else {
      v["base"] = nullptr;
    }
    o["validation"] = std::move(v);
  } else {
    o["validation"] = nullptr;
  }
  // The verdict from the summary best.json carries, recomputed from its figures, as `status`,
  // `results` and the exports read it (so the page and a download never disagree).
  std::optional<ValidationVerdict> verdict;
  if (best.is_object() && best.contains("validation")) verdict = verdict_of_summary(best["validation"]);
  o["verdict"] = verdict ? verdict_summary_json(*verdict) : json();
  std::optional<std::string> refusal;
  if (verdict) refusal = export_refusal(ExportValidation{verdict, {}, false}, "best.json");
  o["export_refused"] = refusal ? json(*refusal) : json();

  o["log_tail"] = dir.empty() ? std::string() : tail_of_file(dir / "tune.log", 40);

  json downloads = json::array();
  std::error_code ec;
  const std::string base_href = "/jobs/" + std::to_string(job.id) + "/";
  if (!dir.empty() && fs::is_regular_file(dir / "best.json", ec)) {
    downloads.push_back({{"label", "best.json"}, {"href", base_href + "best.json"}});
    // A set its validation refuses is not offered as an export: `quadtune export --force` is
    // the deliberate way to get one.
    // A px4 run also offers the files PX4 loads: QGroundControl's .params and shell lines.
    const bool px4 = best.is_object() && best.value("controller", std::string()) == "px4";
    for (ExportFormat f : kExportFormats) {
      if (refusal) break;
      const std::string name(export_format_table().name(f));
      downloads.push_back({{"label", name}, {"href", base_href + "export/" + name}});
    }
    for (ExportFormat f : {ExportFormat::Px4Params, ExportFormat::Px4Shell}) {
      if (refusal || !px4) break;
      const std::string name(export_format_table().name(f));
      downloads.push_back({{"label", name}, {"href", base_href + "export/" + name}});
    }
  }
  if (!dir.empty() && fs::is_regular_file(dir / "history.csv", ec)) {
    downloads.push_back({{"label", "history.csv"}, {"href", base_href + "history.csv"}});
  }
  for (const char* name : {"front.csv", "front.json", "front.svg"})  // a Pareto run's (docs/pareto.md)
    if (!dir.empty() && fs::is_regular_file(dir / name, ec))
      downloads.push_back({{"label", name}, {"href", base_href + name}});
  o["downloads"] = std::move(downloads);
  o["problems"] = std::move(problems);
  return o;
}

namespace {

/// A Pareto run's history (tuner/pareto/pareto_history.hpp) and, once written, its front
/// (front.json): the hypervolume per generation and the front's objective vectors, the knee
/// and the base gains marked (docs/pareto.md#outputs).
json pareto_history_json(const fs::path& result_dir, std::size_t max_points) {
  json o = json::object();
  std::vector<ParetoHistoryRow> rows;
  for (int attempt = 0; attempt < 3; ++attempt) {  // a running writer may be mid-row
    try {
      rows = read_pareto_history(result_dir / "history.csv");
      break;
    } catch (const std::exception& e) {
      o["problem"] = e.what();
    }
  }
  if (!rows.empty()) o.erase("problem");
  json p;
  json gens = json::array();
  for (const auto& [b, e] : buckets_of(rows.size(), max_points)) {
    const ParetoRecord& r = rows[e - 1].record;
    gens.push_back({{"generation", r.generation}, {"evaluations", r.evaluations}, {"hypervolume", r.hypervolume},
                    {"front_size", r.front_size}});
  }
  p["generations"] = std::move(gens);
  p["reference"] = rows.empty() ? json::array() : json(rows.back().reference);
  std::error_code ec;
  if (fs::is_regular_file(result_dir / "front.json", ec)) {
    try {
      const json f = read_front_json(result_dir);
      json front;
      front["objectives"] = f["objectives"];
      front["knee"] = f["knee"];
      json pts = json::array();
      for (const json& pt : f["points"]) {
        json v = json::array();
        for (const json& name : f["objectives"]) v.push_back(pt["objectives"][name.get<std::string>()]);
        pts.push_back(std::move(v));
      }
      front["points"] = std::move(pts);
      if (f["base"].value("feasible", false)) {
        json v = json::array();
        for (const json& name : f["objectives"]) v.push_back(f["base"]["objectives"][name.get<std::string>()]);
        front["base"] = std::move(v);
      }
      p["front"] = std::move(front);
    } catch (const std::exception& e) {
      o["problem"] = e.what();
    }
  }
  o["pareto"] = std::move(p);
  o["rows"] = rows.size();
  o["downsampled"] = rows.size() > max_points;
  o["points"] = json::array();
  o["spread"] = json::array();
  return o;
}

}  // namespace

json history_json(const fs::path& result_dir, std::size_t max_points) {
  max_points = std::max<std::size_t>(2, max_points);
  std::error_code pareto_ec;
  if (!result_dir.empty() && fs::is_regular_file(result_dir / "history.csv", pareto_ec) &&
      is_pareto_history(result_dir / "history.csv"))
    return pareto_history_json(result_dir, max_points);
  json o;
  std::vector<HistoryRow> rows;
  std::error_code ec;
  if (!result_dir.empty() && fs::is_regular_file(result_dir / "history.csv", ec)) {
    // A running job's writer may be in the middle of a row; such a read is tried again.
    for (int attempt = 0; attempt < 3; ++attempt) {
      try {
        rows = read_history(result_dir / "history.csv");
        o.erase("problem");
        break;
      } catch (const std::exception& e) {
        o["problem"] = e.what();
      }
    }
  }
  std::vector<BatchSpread> spread =
      result_dir.empty() ? std::vector<BatchSpread>{} : read_spread(result_dir / "evaluations.log");
  if (spread.empty()) {  // no log (or not yet): the history's median is all there is
    for (const HistoryRow& r : rows) {
      spread.push_back({r.evaluations, r.median, r.median, r.median, r.median, r.median});
    }
  }
  o["rows"] = rows.size();
  o["downsampled"] = rows.size() > max_points || spread.size() > max_points;

  json points = json::array();
  for (const auto& [b, e] : buckets_of(rows.size(), max_points)) {
    const HistoryRow& last = rows[e - 1];
    double median = rows[b].median;
    for (std::size_t i = b; i < e; ++i) median = std::min(median, rows[i].median);
    points.push_back({{"evaluations", last.evaluations}, {"best", last.best}, {"median", median}});
  }
  o["points"] = std::move(points);

  json spreads = json::array();
  for (const auto& [b, e] : buckets_of(spread.size(), max_points)) {
    BatchSpread s = spread[b];
    for (std::size_t i = b + 1; i < e; ++i) {
      s.min = std::min(s.min, spread[i].min);
      s.q1 = std::min(s.q1, spread[i].q1);
      s.q3 = std::max(s.q3, spread[i].q3);
      s.max = std::max(s.max, spread[i].max);
    }
    s.median = spread[(b + e - 1) / 2].median;
    s.evaluations = spread[e - 1].evaluations;
    spreads.push_back({{"evaluations", s.evaluations}, {"min", s.min}, {"q1", s.q1},
                       {"median", s.median}, {"q3", s.q3}, {"max", s.max}});
  }
  o["spread"] = std::move(spreads);
  return o;
}

std::optional<Download> job_download(const JobRecord& job, std::string_view what) {
  if (job.result_dir.empty()) return std::nullopt;
  const fs::path dir = job.result_dir;
  const std::string stem = safe_name(job.name);
  if (what == "best.json" || what == "history.csv" || what == "front.csv" || what == "front.json" ||
      what == "front.svg") {
    auto text = read_text(dir / std::string(what));
    if (!text) return std::nullopt;
    const std::string type = what.ends_with(".json") ? "application/json"
                             : what.ends_with(".svg") ? "image/svg+xml"
                                                      : "text/csv; charset=utf-8";
    return Download{stem + "-" + std::string(what), type, std::move(*text)};
  }
  constexpr std::string_view kExport = "export/";
  if (what.substr(0, kExport.size()) != kExport) return std::nullopt;
  const auto format = export_format_table().parse(std::string(what.substr(kExport.size())));
  std::error_code ec;
  if (!format || !fs::is_regular_file(dir / "best.json", ec)) return std::nullopt;
  // As `quadtune export` does: the verdict in the file, a refused set not at all.
  const ExportSource src = read_export_source(dir / "best.json");
  const std::string filename = stem + "-tuned" + std::string(extension_of(*format));
  if (auto mismatch = export_mismatch(src.gains, *format, "best.json"))
    return Download{filename, "text/plain; charset=utf-8", "", *mismatch};
  if (auto refusal = export_refusal(src.validation, "best.json"))
    return Download{filename, "text/plain; charset=utf-8", "", *refusal};
  ExportOptions o = export_options_for(src);
  o.validation = src.validation;
  const std::string body = export_gain_set(src.gains, *format, o);
  const std::string type = *format == ExportFormat::Json ? "application/json"
                                                         : "text/plain; charset=utf-8";
  return Download{filename, type, body};
}

}  // namespace quadtune
