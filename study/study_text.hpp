#pragma once
// The few words and numbers every study table, finding and figure is written with, in one
// place so that they read the same everywhere.
#include <algorithm>
#include <string>
#include <vector>

#include "core/controllers/controller_kind.hpp"
#include "report/markdown_table.hpp"
#include "trajgen/task.hpp"

namespace quadtune::study_text {

/// "PC", "WC", ... as the paper names the controllers.
inline std::string label(ControllerKind c) { return std::string(controller_kind_label(c)); }
/// "p2p", "helix".
inline std::string name(TaskKind t) { return std::string(task_kind_name(t)); }
/// `digits` significant digits, as the tables print them.
inline std::string num(double v, int digits = 6) { return report::format_significant(v, digits); }

template <class T>
void add_unique(std::vector<T>& v, const T& x) {
  if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
}

}  // namespace quadtune::study_text
