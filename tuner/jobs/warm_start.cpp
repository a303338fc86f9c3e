#include "tuner/jobs/warm_start.hpp"

#include <algorithm>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/join.hpp"
#include "tuner/jobs/run_directory.hpp"

namespace quadtune {

namespace {

nlohmann::json read_json(const std::filesystem::path& file, const std::string& what) {
  std::ifstream in(file);
  if (!in) throw TuneRefused(what + ": " + file.string() + " is missing: warm_start takes the folder of a finished run");
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw TuneRefused(what + ": " + file.string() + " is not JSON (" + e.what() + ")");
  }
}

}  // namespace

std::optional<WarmStart> load_warm_start(const JobSpec& job) {
  if (job.optimizer.warm_start.empty()) return std::nullopt;
  WarmStart w;
  w.dir = std::filesystem::path(job.optimizer.warm_start);
  if (w.dir.is_relative()) w.dir = job.base_dir / w.dir;
  const std::string what = "optimizer.warm_start = \"" + job.optimizer.warm_start + "\"";
  const nlohmann::json best = read_json(w.dir / "best.json", what);

  // The same controller and the same free gains: a point of another space means nothing here.
  std::vector<nlohmann::json> sets{best};
  if (std::filesystem::exists(w.dir / "front.json")) {
    const nlohmann::json front = read_json(w.dir / "front.json", what);
    if (front.contains("points") && front["points"].is_array())
      for (const nlohmann::json& p : front["points"])
        if (p.contains("gains")) sets.push_back(p["gains"]);
  }
  const std::string controller(controller_kind_name(job.controller));
  const std::string theirs = best.value("controller", std::string());
  if (theirs != controller)
    throw TuneRefused(what + ": that run tuned the " + (theirs.empty() ? std::string("unknown") : theirs) +
                      " controller, this job the " + controller + " one; warm-start from a run of the same controller");
  std::vector<std::string> free;
  if (best.contains("free") && best["free"].is_array())
    for (const nlohmann::json& n : best["free"])
      if (n.is_string()) free.push_back(n.get<std::string>());
  std::vector<std::string> a = free, b = job.space.names;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  if (a != b)
    throw TuneRefused(what + ": that run's free gains are [" + join(free) + "], this job's [" +
                      join(job.space.names) + "]; warm-start from a run of the same search space");
  for (const nlohmann::json& set : sets) {
    const nlohmann::json& g = set.contains("gains") ? set["gains"] : nlohmann::json();
    Eigen::VectorXd v(job.space.dim());
    for (int i = 0; i < job.space.dim(); ++i) {
      const std::string& name = job.space.names[static_cast<std::size_t>(i)];
      if (!g.contains(name) || !g[name].is_number())
        throw TuneRefused(what + ": " + (w.dir / "best.json").string() + " has no value of " + name);
      v[i] = g[name].get<double>();
      const double lo = job.space.lower[i], hi = job.space.upper[i];
      if (!(v[i] >= lo && v[i] <= hi))
        throw TuneRefused(what + ": its " + name + " = " + std::to_string(v[i]) + " lies outside this job's bounds [" +
                          std::to_string(lo) + ", " + std::to_string(hi) +
                          "]; warm-start from a run of the same search space");
    }
    const Eigen::VectorXd u = job.space.to_unit(v).cwiseMax(0.0).cwiseMin(1.0);
    if (std::none_of(w.points.begin(), w.points.end(), [&](const Eigen::VectorXd& p) { return p == u; }))
      w.points.push_back(u);
  }
  return w;
}

}  // namespace quadtune
