#include "tuner/robust/distribution.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace quadtune {

namespace {

constexpr double kMaxTruncation = 8.0;

std::string message(const std::string& key, const std::string& field, double value,
                    const std::string& want) {
  std::ostringstream os;
  os << key << "." << field << " = " << value << ": " << want;
  return os.str();
}

}  // namespace

const EnumTable<DistributionKind>& distribution_kind_table() {
  static const EnumTable<DistributionKind> t({
      {DistributionKind::Uniform, "uniform", "uniform on nominal (1 +- rel), or on range"},
      {DistributionKind::Normal, "normal", "normal around the nominal, truncated at truncation sd"},
      {DistributionKind::List, "list", "one of the values, equally likely"},
  });
  return t;
}

const char* distribution_kind_name(DistributionKind kind) { return distribution_kind_table().name(kind).data(); }

std::span<const DistributionKey> distribution_keys() {
  using K = DistributionKind;
  static const DistributionKey keys[] = {
      {"dist", std::nullopt, "the distribution (required)"},
      {"rel", K::Uniform, "nominal x (1 +- rel); relative to the `[vehicle]` value"},
      {"range", K::Uniform, "`[lo, hi]`, absolute"},
      {"rel_sd", K::Normal, "sd as a fraction of the nominal (the mean)"},
      {"sd", K::Normal, "sd, absolute"},
      {"mean", K::Normal, "the mean, with sd only (default: the nominal)"},
      {"truncation", K::Normal, "truncated at mean +- truncation sd (default 3)"},
      {"rel_values", K::List, "multiples of the nominal"},
      {"values", K::List, "the values, absolute"},
  };
  return keys;
}

std::string distribution_key_list(DistributionKind kind) {
  std::string out;
  for (const DistributionKey& k : distribution_keys())
    if (!k.kind || *k.kind == kind) out += (out.empty() ? "" : ", ") + std::string(k.key);
  return out;
}

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

double normal_quantile(double p) {
  if (!(p > 0.0)) return -INFINITY;
  if (!(p < 1.0)) return INFINITY;
  // P. J. Acklam's coefficients (2003), relative error 1.15e-9 before the Halley step.
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  constexpr double p_low = 0.02425;
  double x;
  if (p < p_low) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else if (p <= 1.0 - p_low) {
    const double q = p - 0.5;
    const double r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  } else {
    const double q = std::sqrt(-2.0 * std::log1p(-p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  // Halley step on Phi(x) - p; for x > 0 the residual is taken on the upper tail, where
  // erfc keeps the digits that 1 - Phi would lose.
  const double e = x <= 0.0 ? normal_cdf(x) - p : (1.0 - p) - normal_cdf(-x);
  const double u = e * std::sqrt(2.0 * 3.14159265358979323846) * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

std::optional<std::string> DistributionOptions::validate() const {
  const std::string kind_name = distribution_kind_name(kind);
  if (!std::isfinite(nominal)) return message(key, "nominal", nominal, "must be finite");
  // A relative spread around zero is no spread at all: almost surely a slip in the job.
  if (relative && nominal == 0.0)
    return message(key, "nominal", nominal,
                   "a relative " + kind_name + " distribution needs a nonzero nominal (" +
                       (kind == DistributionKind::Uniform ? "give lo and hi" : "make it absolute") +
                       ")");
  // The normal's mean is the nominal in both modes, so it too must be positive.
  if (positive && (relative || kind == DistributionKind::Normal) && nominal <= 0.0)
    return message(key, "nominal", nominal, "must be > 0 (the parameter must stay positive)");
  switch (kind) {
    case DistributionKind::Uniform:
      if (relative) {
        if (!(std::isfinite(fraction) && fraction >= 0.0))
          return message(key, "fraction", fraction, "must be finite and >= 0");
        if (positive && !(fraction < 1.0))
          return message(key, "fraction", fraction,
                         "must be in [0, 1): the parameter must stay positive");
      } else {
        if (!std::isfinite(lo)) return message(key, "lo", lo, "must be finite");
        if (!std::isfinite(hi)) return message(key, "hi", hi, "must be finite");
        if (!(lo < hi)) {
          std::ostringstream want;
          want << "must be > lo = " << lo;
          return message(key, "hi", hi, want.str());
        }
        if (positive && !(lo > 0.0))
          return message(key, "lo", lo, "must be > 0: the parameter must stay positive");
      }
      return std::nullopt;
    case DistributionKind::Normal: {
      if (!(std::isfinite(sd) && sd > 0.0)) return message(key, "sd", sd, "must be > 0");
      if (!(std::isfinite(truncation) && truncation > 0.0 && truncation <= kMaxTruncation))
        return message(key, "truncation", truncation, "must be in (0, 8] standard deviations");
      const double sd_abs = relative ? sd * std::abs(nominal) : sd;
      if (positive && !(nominal - truncation * sd_abs > 0.0)) {
        std::ostringstream want;
        want << "with truncation " << truncation << " the support reaches "
             << nominal - truncation * sd_abs << "; a positive parameter needs sd < "
             << (relative ? 1.0 / truncation : nominal / truncation);
        return message(key, "sd", sd, want.str());
      }
      return std::nullopt;
    }
    case DistributionKind::List:
      if (values.empty()) return key + ".values: must list at least one value";
      for (std::size_t i = 0; i < values.size(); ++i) {
        const std::string field = "values[" + std::to_string(i) + "]";
        if (!std::isfinite(values[i])) return message(key, field, values[i], "must be finite");
        const double v = relative ? nominal * values[i] : values[i];
        if (positive && !(v > 0.0))
          return message(key, field, values[i],
                         relative ? "must be > 0 (a multiplier of a positive parameter)"
                                  : "must be > 0: the parameter must stay positive");
      }
      return std::nullopt;
  }
  return key + ": unknown distribution kind";
}

Distribution::Distribution(DistributionOptions options) : options_(std::move(options)) {
  if (auto err = options_.validate()) throw std::invalid_argument(*err);
  const DistributionOptions& o = options_;
  switch (o.kind) {
    case DistributionKind::Uniform:
      if (o.relative) {
        const double a = o.nominal * (1.0 - o.fraction), b = o.nominal * (1.0 + o.fraction);
        lower_ = std::min(a, b);
        upper_ = std::max(a, b);
      } else {
        lower_ = o.lo;
        upper_ = o.hi;
      }
      break;
    case DistributionKind::Normal:
      mean_ = o.nominal;
      sd_ = o.relative ? o.sd * std::abs(o.nominal) : o.sd;
      tail_ = normal_cdf(-o.truncation);
      mass_ = 1.0 - 2.0 * tail_;
      lower_ = mean_ - o.truncation * sd_;
      upper_ = mean_ + o.truncation * sd_;
      break;
    case DistributionKind::List: {
      const double scale = o.relative ? o.nominal : 1.0;
      const auto [mn, mx] = std::minmax_element(o.values.begin(), o.values.end());
      lower_ = std::min(scale * *mn, scale * *mx);
      upper_ = std::max(scale * *mn, scale * *mx);
      break;
    }
  }
}

double Distribution::sample(double u) const {
  u = std::clamp(std::isnan(u) ? 0.0 : u, 0.0, 1.0);
  const DistributionOptions& o = options_;
  switch (o.kind) {
    case DistributionKind::Uniform:
      return std::min(upper_, lower_ + u * (upper_ - lower_));
    case DistributionKind::Normal: {
      // Each half works from its own tail, so the quantile sees probabilities that are not
      // rounded against 1 and the map is antisymmetric about u = 1/2.
      const double z = u <= 0.5 ? normal_quantile(tail_ + u * mass_)
                                : -normal_quantile(tail_ + (1.0 - u) * mass_);
      return std::clamp(mean_ + sd_ * z, lower_, upper_);
    }
    case DistributionKind::List: {
      const std::size_t n = o.values.size();
      const auto i = std::min(n - 1, static_cast<std::size_t>(u * static_cast<double>(n)));
      return o.relative ? o.nominal * o.values[i] : o.values[i];
    }
  }
  return o.nominal;
}

std::string Distribution::describe() const {
  std::ostringstream os;
  const DistributionOptions& o = options_;
  switch (o.kind) {
    case DistributionKind::Uniform:
      os << "uniform[" << lower_ << ", " << upper_ << "]";
      break;
    case DistributionKind::Normal:
      os << "normal(mean " << mean_ << ", sd " << sd_ << ", truncated at " << o.truncation
         << " sd)";
      break;
    case DistributionKind::List:
      os << "list{";
      for (std::size_t i = 0; i < o.values.size(); ++i)
        os << (i ? ", " : "") << (o.relative ? o.nominal * o.values[i] : o.values[i]);
      os << "}";
      break;
  }
  return os.str();
}

}  // namespace quadtune
