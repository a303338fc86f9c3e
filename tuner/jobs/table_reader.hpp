#pragma once
// Reads one TOML table of a job file: typed getters that name the file, line, column and the
// key path the user wrote in every error, a reader driven by a schema (core/schema.hpp), and
// the unknown-key check, which lists the keys the table was asked for.
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "core/schema.hpp"
#include "tuner/jobs/job_error.hpp"

namespace quadtune {

class TableReader {
 public:
  /// `path` is the table's dotted key path ("" at the top level, "controller.options").
  TableReader(const toml::table& t, std::string path, const std::string& origin);

  /// "<file>:<line>:<column>" of `n` (or of the table when null).
  [[nodiscard]] std::string where(const toml::node* n) const;
  /// The key path the user wrote: "<path>.<k>".
  [[nodiscard]] std::string key(const std::string& k) const;

  /// Throws JobError("<where>: <path>.<k>: <msg>").
  [[noreturn]] void fail(const toml::node* n, const std::string& k, const std::string& msg) const;
  /// Throws JobError("<where>: <msg>"); `msg` names the key itself (a schema violation).
  [[noreturn]] void fail_at(const toml::node* n, const std::string& msg) const;

  const toml::node* get(const std::string& k);
  bool has(const std::string& k);
  /// The node of `k` without marking it asked for (for error positions).
  [[nodiscard]] const toml::node* peek(const std::string& k) const { return t_.get(k); }

  std::optional<double> number(const std::string& k);
  double number(const std::string& k, double def) { return number(k).value_or(def); }
  std::optional<std::int64_t> integer(const std::string& k);
  std::optional<std::string> string(const std::string& k);
  std::optional<bool> boolean(const std::string& k);
  const toml::table* table(const std::string& k);
  const toml::array* array(const std::string& k);

  /// Throws on the first key nobody asked for: "unknown key; expected one of <the keys
  /// asked for, in the order asked>" (or `expected` when given).
  void reject_unknown(const std::string& expected = {}) const;
  /// The keys present in the table that nobody asked for, in file order.
  [[nodiscard]] std::vector<std::string> unasked() const;

  [[nodiscard]] static std::string type_name(const toml::node& n);

  [[nodiscard]] const toml::table& raw() const { return t_; }
  [[nodiscard]] const std::string& origin() const { return origin_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  void ask(const std::string& k);

  const toml::table& t_;
  std::string path_;
  const std::string& origin_;
  std::set<std::string> asked_;
  std::vector<std::string> asked_order_;
};

/// The message of an integer out of its field's range, at read time (an unsigned field cannot
/// hold the value to complain about it later): "<path> = -1: must be at least 0".
template <class S>
[[noreturn]] void fail_integer(TableReader& r, const schema::Field<S>& f, std::int64_t v) {
  const std::string k(f.key);
  schema::Violation bad{k, "", std::to_string(v), "must be " + f.constraint.text(true)};
  r.fail_at(r.get(k), bad.named(r.key(k)));
}

/// Reads one field of a schema from the table, if present (type and enum names checked).
template <class S>
void read_field(TableReader& r, const schema::Field<S>& f, S& out) {
  using namespace schema;
  const std::string k(f.key);
  switch (f.type) {
    case Type::Number:
      if (auto v = r.number(k)) std::get<Ref<S, double>>(f.access)(out) = *v;
      break;
    case Type::OptionalNumber:
      if (auto v = r.number(k)) std::get<Ref<S, std::optional<double>>>(f.access)(out) = *v;
      break;
    case Type::Integer:
      if (auto v = r.integer(k)) {
        if (auto* ri = std::get_if<Ref<S, int>>(&f.access)) {
          if (*v < INT32_MIN || *v > INT32_MAX)
            r.fail(r.get(k), k, "expected an integer between " + std::to_string(INT32_MIN) +
                                    " and " + std::to_string(INT32_MAX));
          (*ri)(out) = static_cast<int>(*v);
        } else if (auto* ru = std::get_if<Ref<S, std::uint64_t>>(&f.access)) {
          if (!f.constraint.admits(static_cast<double>(*v)) || *v < 0) fail_integer(r, f, *v);
          (*ru)(out) = static_cast<std::uint64_t>(*v);
        } else {
          std::get<Ref<S, long>>(f.access)(out) = static_cast<long>(*v);
        }
      }
      break;
    case Type::OptionalInteger:
      if (auto v = r.integer(k)) {
        if (!f.constraint.admits(static_cast<double>(*v)) || *v < 0) fail_integer(r, f, *v);
        std::get<Ref<S, std::optional<std::uint64_t>>>(f.access)(out) = static_cast<std::uint64_t>(*v);
      }
      break;
    case Type::Vector3:
      if (const toml::array* a = r.array(k)) {
        bool ok = a->size() == 3;
        for (std::size_t i = 0; ok && i < 3; ++i) ok = (*a)[i].is_number();
        if (!ok)
          r.fail(r.get(k), k, "expected an array of three numbers" +
                                  (f.unit.empty() ? std::string() : " [" + std::string(f.unit) + "]"));
        Vec3& v = std::get<Ref<S, Vec3>>(f.access)(out);
        for (int i = 0; i < 3; ++i) v[i] = (*a)[static_cast<std::size_t>(i)].value<double>().value();
      }
      break;
    case Type::Boolean:
      if (auto v = r.boolean(k)) std::get<Ref<S, bool>>(f.access)(out) = *v;
      break;
    case Type::OptionalBoolean:
      if (auto v = r.boolean(k)) std::get<Ref<S, std::optional<bool>>>(f.access)(out) = *v;
      break;
    case Type::Custom:
      break;
    case Type::String:
      if (auto v = r.string(k)) std::get<Ref<S, std::string>>(f.access)(out) = *v;
      break;
    case Type::Enum:
      if (auto v = r.string(k)) {
        const auto& e = std::get<EnumRef<S>>(f.access);
        if (!e.set(out, *v)) r.fail(r.get(k), k, "\"" + *v + "\" is not valid; expected " + e.expected());
      }
      break;
  }
}

/// What a missing required key should have been: "\"pc\", \"wc\", \"mc\" or \"sc\"", "an
/// integer, at least 1 (the number of draws)".
template <class S>
std::string expected_text(const schema::Field<S>& f) {
  using namespace schema;
  switch (f.type) {
    case Type::Enum: return std::get<EnumRef<S>>(f.access).expected();
    case Type::Integer: return "an integer, " + f.constraint.text(true) + " (" + std::string(f.doc) + ")";
    case Type::Number: return "a number, " + f.constraint.text(false) + " (" + std::string(f.doc) + ")";
    default: return std::string(f.doc);
  }
}

/// The rules of a table that are about which keys it holds: a required key that is missing
/// (reported at the table), a key written where it does not apply (at the key). Call after
/// reading the fields the rules depend on.
template <class S>
void check_keys(TableReader& r, const schema::Schema<S>& sc, const S& s) {
  for (const auto& f : sc.fields) {
    if (!f.in_file) continue;
    const std::string k(f.key);
    if (f.required && !r.peek(k)) r.fail(nullptr, k, "missing; expected " + expected_text(f));
    if (r.peek(k) && !f.applies_to(s)) r.fail(r.peek(k), k, std::string(f.applies_text));
  }
}

/// Throws JobError at the offending key's line (or the table's) when `s` violates the schema:
/// "<file>:<line>:<column>: <path>.<key> = <value>: must be ...", the path as the reader names
/// it (so an entry of an array of tables reads `scenarios[2].step`).
template <class S>
void check_schema(const TableReader& r, const schema::Schema<S>& sc, const S& s) {
  if (auto v = sc.first_violation(s))
    r.fail_at(v->key.empty() ? nullptr : r.peek(v->key), v->named(r.key(v->key)));
}

/// Reads the field `key` of the schema (which must list it).
template <class S>
void read_field(TableReader& r, const schema::Schema<S>& sc, std::string_view key, S& out) {
  read_field(r, *sc.find(key), out);
}

/// "a, b, c": the job-file keys of a schema, in its order (for the unknown-key message).
template <class S>
std::string schema_keys(const schema::Schema<S>& sc) {
  std::string out;
  for (const auto& f : sc.fields)
    if (f.in_file) out += (out.empty() ? "" : ", ") + std::string(f.key);
  return out;
}

/// The schema's fields of a table, for a table that also holds Custom keys read by the caller:
/// every non-Custom field, the key rules, then validate. The caller reads its Custom keys and
/// then calls r.reject_unknown(schema_keys(sc)).
template <class S>
void read_fields(TableReader& r, const schema::Schema<S>& sc, S& out) {
  for (const auto& f : sc.fields)
    if (f.in_file && f.type != schema::Type::Custom) read_field(r, f, out);
  check_keys(r, sc, out);
  check_schema(r, sc, out);
}

/// The whole table from its schema: every job-file field, then the key rules (required,
/// applies), unknown keys (listed from the schema), then validate. Custom fields are the
/// caller's (read them before).
template <class S>
void read_table(TableReader& r, const schema::Schema<S>& sc, S& out) {
  for (const auto& f : sc.fields)
    if (f.in_file) read_field(r, f, out);
  for (const auto& f : sc.fields)
    if (f.in_file) (void)r.has(std::string(f.key));
  check_keys(r, sc, out);
  r.reject_unknown(schema_keys(sc));
  check_schema(r, sc, out);
}
template <class S>
void read_table(TableReader&& r, const schema::Schema<S>& sc, S& out) {
  read_table(r, sc, out);
}

}  // namespace quadtune
