#pragma once
// front.svg: a Pareto run's front as the user reads it. Two objectives: one panel, the front as
// a line through its points in order of the first objective. Three or more: one panel per pair
// of objectives, each showing the front's points projected (a projection of a 3-D front is not
// a line, so markers only). The base gains and the knee are marked in every panel; so is a
// single-objective optimum when one is given (the benchmark's check, docs/pareto.md).
#include <optional>
#include <string>
#include <vector>

namespace quadtune {

struct FrontPlot {
  std::string title;
  std::vector<std::string> axes;                ///< one label per objective, with its unit
  std::vector<std::vector<double>> front;       ///< the points, each m objectives
  std::optional<std::vector<double>> base;      ///< the base gains' objectives (feasible only)
  std::optional<std::size_t> knee;              ///< index into `front`
  std::optional<std::vector<double>> single;    ///< a single-objective optimum's objectives
  std::string single_label = "single-objective optimum";
};

/// The SVG document; throws std::invalid_argument when the axes and points disagree in size.
[[nodiscard]] std::string front_svg(const FrontPlot& p);

}  // namespace quadtune
