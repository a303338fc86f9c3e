#include "tuner/robust/validation_summary.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace quadtune {

namespace {

/// Checks the keys of one summary document; every message names the source and the key.
class SummaryKeys {
 public:
  SummaryKeys(const nlohmann::json& j, const std::string& source, std::string prefix = "")
      : j_(j), source_(source), prefix_(std::move(prefix)) {}

  void require(const char* key) const {
    if (!j_.contains(key)) fail(key, "missing");
  }
  void whole(const char* key) const {
    if (!j_.contains(key)) return;
    const nlohmann::json& v = j_[key];
    if (!(v.is_number_unsigned() || (v.is_number_integer() && v.get<long long>() >= 0)))
      wrong(key, "a whole number >= 0");
  }
  void number(const char* key) const {
    if (j_.contains(key) && !j_[key].is_number()) wrong(key, "a number");
  }
  void number_or_null(const char* key) const {
    if (j_.contains(key) && !j_[key].is_number() && !j_[key].is_null()) wrong(key, "a number or null");
  }
  void boolean(const char* key) const {
    if (j_.contains(key) && !j_[key].is_boolean()) wrong(key, "true or false");
  }
  void string(const char* key) const {
    if (j_.contains(key) && !j_[key].is_string()) wrong(key, "a string");
  }
  /// The figures of one set (validation_verdict.hpp: figures_json).
  void figures() const {
    for (const char* k : {"runs", "failures", "completed"}) whole(k);
    for (const char* k : {"failure_upper_95", "infeasible_fraction"}) number(k);
    for (const char* k : {"median_L", "worst_L"}) number_or_null(k);
    if (!j_.contains("failure_reasons")) return;
    const nlohmann::json& r = j_["failure_reasons"];
    if (!r.is_object()) wrong("failure_reasons", "an object of counts");
    const SummaryKeys counts(r, source_, prefix_ + "failure_reasons.");
    for (const auto& item : r.items()) counts.whole(item.key().c_str());
  }
  /// "<source>: <key>: <what>".
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error(source_ + ": " + prefix_ + key + ": " + what);
  }
  /// "<source>: <key> = <value>: expected <expected>".
  [[noreturn]] void wrong(const std::string& key, const nlohmann::json& value, const std::string& expected) const {
    throw std::runtime_error(source_ + ": " + prefix_ + key + " = " + value.dump() + ": expected " + expected);
  }

 private:
  [[noreturn]] void wrong(const std::string& key, const std::string& expected) const {
    wrong(key, j_[key], expected);
  }

  const nlohmann::json& j_;
  const std::string& source_;
  std::string prefix_;
};

nlohmann::json limits_to_json(const ValidationLimits& l) {
  nlohmann::json j;
  j["max_infeasible_fraction"] = l.max_infeasible_fraction;
  j["theorem1"] = l.theorem1;
  if (l.theorem1)
    j["theorem1_epsilon"] = {l.theorem1_options.epsilon1, l.theorem1_options.epsilon2,
                             l.theorem1_options.epsilon3};
  return j;
}

ValidationLimits limits_from_json(const nlohmann::json& j, const std::string& source) {
  const SummaryKeys keys(j, source, "limits.");
  keys.number("max_infeasible_fraction");
  keys.boolean("theorem1");
  ValidationLimits l;
  l.max_infeasible_fraction = j.value("max_infeasible_fraction", l.max_infeasible_fraction);
  l.theorem1 = j.value("theorem1", l.theorem1);
  if (j.contains("theorem1_epsilon")) {
    const nlohmann::json& e = j["theorem1_epsilon"];
    if (!e.is_array() || e.size() != 3 || !e[0].is_number() || !e[1].is_number() || !e[2].is_number())
      keys.wrong("theorem1_epsilon", e, "three numbers");
    l.theorem1_options = {e[0].get<double>(), e[1].get<double>(), e[2].get<double>()};
  }
  return l;
}

}  // namespace

nlohmann::json to_json(const ValidationSummary& s) {
  nlohmann::json j = verdict_summary_json(s.verdict);
  j["seed"] = s.seed;
  if (s.limits) j["limits"] = limits_to_json(*s.limits);
  if (s.base_gains_file) j["base"]["gains_file"] = *s.base_gains_file;
  return j;
}

ValidationSummary validation_summary_from_json(const nlohmann::json& j, const std::string& source) {
  const SummaryKeys keys(j, source);
  if (!j.is_object()) throw std::runtime_error(source + ": not a validation summary (a JSON object)");
  for (const char* k : {"runs", "failures", "completed", "failure_upper_95", "median_L", "worst_L",
                        "infeasible_fraction", "seed"})
    keys.require(k);
  keys.figures();
  keys.whole("seed");
  keys.boolean("uncertainty");
  keys.boolean("same_as_base");
  keys.string("subject");
  if (j.contains("base") && !j["base"].is_null()) {
    const nlohmann::json& b = j["base"];
    if (!b.is_object()) keys.wrong("base", b, "an object or null");
    const SummaryKeys base(b, source, "base.");
    base.figures();
    base.string("gains_file");
  }

  ValidationSummary s;
  s.verdict = *verdict_of_summary(j);  // `runs` is a number: a verdict
  s.seed = j["seed"].get<std::uint64_t>();
  if (j.contains("limits")) {
    if (!j["limits"].is_object()) keys.wrong("limits", j["limits"], "an object");
    s.limits = limits_from_json(j["limits"], source);
  }
  if (j.contains("base") && j["base"].is_object() && j["base"].contains("gains_file"))
    s.base_gains_file = j["base"]["gains_file"].get<std::string>();
  return s;
}

ValidationSummary read_validation_summary(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot read");
  std::ostringstream text;
  text << in.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
  if (j.is_discarded()) throw std::runtime_error(file.string() + ": not JSON");
  return validation_summary_from_json(j, file.string());
}

}  // namespace quadtune
