#include "tuner/optimizers/search_space.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/format.hpp"

namespace quadtune {

const EnumTable<Scale>& scale_table() {
  static const EnumTable<Scale> t({
      {Scale::Log, "log", "p = lower (upper / lower)^u: equal unit steps are equal factors"},
      {Scale::Linear, "linear", "p = lower + u (upper - lower)"},
  });
  return t;
}

const char* scale_name(Scale scale) { return scale_table().name(scale).data(); }

SearchSpace SearchSpace::around(const std::vector<std::string>& names, const Eigen::VectorXd& base,
                                double factor, bool log) {
  if (static_cast<Eigen::Index>(names.size()) != base.size()) {
    std::ostringstream os;
    os << "SearchSpace::around: " << names.size() << " names but " << base.size() << " base values";
    throw std::invalid_argument(os.str());
  }
  if (!(factor > 1.0) || !std::isfinite(factor)) {
    std::ostringstream os;
    os << "SearchSpace::around: factor = " << format_number(factor) << ": must be finite and > 1";
    throw std::invalid_argument(os.str());
  }
  SearchSpace s;
  s.names = names;
  const Eigen::Index n = base.size();
  s.lower.resize(n);
  s.upper.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double a = base[i] / factor;
    const double b = base[i] * factor;
    s.lower[i] = std::min(a, b);
    s.upper[i] = std::max(a, b);
  }
  s.scales.assign(names.size(), log ? Scale::Log : Scale::Linear);
  return s;
}

Eigen::VectorXd SearchSpace::to_params(const Eigen::VectorXd& unit) const {
  Eigen::VectorXd p(unit.size());
  for (Eigen::Index i = 0; i < unit.size(); ++i) {
    const double u = unit[i];
    const double lo = lower[i];
    const double hi = upper[i];
    if (u == 0.0) {
      p[i] = lo;
    } else if (u == 1.0) {
      p[i] = hi;
    } else if (scales[static_cast<std::size_t>(i)] == Scale::Log) {
      p[i] = lo * std::exp(u * std::log(hi / lo));
    } else {
      p[i] = lo + u * (hi - lo);
    }
  }
  return p;
}

Eigen::VectorXd SearchSpace::to_unit(const Eigen::VectorXd& params) const {
  Eigen::VectorXd u(params.size());
  for (Eigen::Index i = 0; i < params.size(); ++i) {
    const double lo = lower[i];
    const double hi = upper[i];
    if (scales[static_cast<std::size_t>(i)] == Scale::Log) {
      u[i] = std::log(params[i] / lo) / std::log(hi / lo);
    } else {
      u[i] = (params[i] - lo) / (hi - lo);
    }
  }
  return u;
}

std::optional<std::string> SearchSpace::validate() const {
  std::ostringstream os;
  if (static_cast<Eigen::Index>(names.size()) != lower.size() ||
      static_cast<Eigen::Index>(names.size()) != upper.size() || names.size() != scales.size()) {
    os << "bounds: " << names.size() << " names, " << lower.size() << " lower bounds, "
       << upper.size() << " upper bounds, " << scales.size() << " scales: the sizes must agree";
    return os.str();
  }
  if (names.empty()) return std::string("bounds: no dimensions: at least one gain must be tuned");
  std::set<std::string> seen;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::string& name = names[k];
    const auto i = static_cast<Eigen::Index>(k);
    if (name.empty()) {
      os << "bounds: dimension " << k << " has an empty name";
      return os.str();
    }
    if (!seen.insert(name).second) {
      os << "bounds." << name << ": the name appears more than once";
      return os.str();
    }
    if (!std::isfinite(lower[i]) || !std::isfinite(upper[i])) {
      os << "bounds." << name << ": lower " << format_number(lower[i]) << ", upper " << format_number(upper[i])
         << ": both must be finite";
      return os.str();
    }
    if (lower[i] > upper[i]) {
      os << "bounds." << name << ": lower " << format_number(lower[i]) << " > upper " << format_number(upper[i]);
      return os.str();
    }
    if (lower[i] == upper[i]) {
      os << "bounds." << name << ": lower " << format_number(lower[i]) << " = upper " << format_number(upper[i])
         << ": the interval is empty (leave the gain out of the search instead)";
      return os.str();
    }
    if (scales[k] == Scale::Log && lower[i] <= 0.0) {
      os << "bounds." << name << ": lower " << format_number(lower[i])
         << " on a log scale: must be > 0 (use a linear scale for signed gains)";
      return os.str();
    }
  }
  return std::nullopt;
}

}  // namespace quadtune
