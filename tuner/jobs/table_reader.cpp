#include "tuner/jobs/table_reader.hpp"

#include <cmath>
#include <sstream>

#include "core/join.hpp"

namespace quadtune {

TableReader::TableReader(const toml::table& t, std::string path, const std::string& origin)
    : t_(t), path_(std::move(path)), origin_(origin) {}

std::string TableReader::where(const toml::node* n) const {
  std::ostringstream os;
  os << origin_;
  const auto& src = n ? n->source() : t_.source();
  if (src.begin.line > 0) os << ":" << src.begin.line << ":" << src.begin.column;
  return os.str();
}

std::string TableReader::key(const std::string& k) const {
  if (k.empty()) return path_;
  return path_.empty() ? k : path_ + "." + k;
}

void TableReader::fail(const toml::node* n, const std::string& k, const std::string& msg) const {
  throw JobError(where(n) + ": " + key(k) + ": " + msg);
}

void TableReader::fail_at(const toml::node* n, const std::string& msg) const {
  throw JobError(where(n) + ": " + msg);
}

void TableReader::ask(const std::string& k) {
  if (asked_.insert(k).second) asked_order_.push_back(k);
}

const toml::node* TableReader::get(const std::string& k) {
  ask(k);
  return t_.get(k);
}

bool TableReader::has(const std::string& k) {
  ask(k);
  return t_.contains(k);
}

std::optional<double> TableReader::number(const std::string& k) {
  const toml::node* n = get(k);
  if (!n) return std::nullopt;
  if (!n->is_number()) fail(n, k, "expected a number, got " + type_name(*n));
  const double v = n->value<double>().value();
  if (!std::isfinite(v)) fail(n, k, "expected a finite number");
  return v;
}

std::optional<std::int64_t> TableReader::integer(const std::string& k) {
  const toml::node* n = get(k);
  if (!n) return std::nullopt;
  if (!n->is_integer()) fail(n, k, "expected an integer, got " + type_name(*n));
  return n->value<std::int64_t>().value();
}

std::optional<std::string> TableReader::string(const std::string& k) {
  const toml::node* n = get(k);
  if (!n) return std::nullopt;
  if (!n->is_string()) fail(n, k, "expected a string, got " + type_name(*n));
  return n->value<std::string>().value();
}

std::optional<bool> TableReader::boolean(const std::string& k) {
  const toml::node* n = get(k);
  if (!n) return std::nullopt;
  if (!n->is_boolean()) fail(n, k, "expected true or false, got " + type_name(*n));
  return n->value<bool>().value();
}

const toml::table* TableReader::table(const std::string& k) {
  const toml::node* n = get(k);
  if (!n) return nullptr;
  if (!n->is_table()) fail(n, k, "expected a table, got " + type_name(*n));
  return n->as_table();
}

const toml::array* TableReader::array(const std::string& k) {
  const toml::node* n = get(k);
  if (!n) return nullptr;
  if (!n->is_array()) fail(n, k, "expected an array, got " + type_name(*n));
  return n->as_array();
}

std::vector<std::string> TableReader::unasked() const {
  std::vector<std::string> out;
  for (auto&& [k, v] : t_) {
    std::string name(k.str());
    if (!asked_.count(name)) out.push_back(std::move(name));
  }
  return out;
}

void TableReader::reject_unknown(const std::string& expected) const {
  for (auto&& [k, v] : t_) {
    const std::string name(k.str());
    if (!asked_.count(name))
      fail(&v, name, "unknown key; expected one of " + (expected.empty() ? join(asked_order_) : expected));
  }
}

std::string TableReader::type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date or time";
  }
}

}  // namespace quadtune
