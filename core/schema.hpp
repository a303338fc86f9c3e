#pragma once
// One schema per options struct: for each field the key as the user writes it in the job
// file, its type, constraint, unit and doc. From the schema come
//   - validate(): "<section>.<key> = <value>: must be <constraint>", the value in the one
//     number format (core/format.hpp) — Ceres's OPTION_GT idea, with the job-file key path;
//   - the TOML reader (tuner/jobs/table_reader.hpp: read_table), whose unknown-key message lists
//     the schema's keys;
//   - the key tables of docs/jobs.md (markdown_table; `quadtune schema --markdown` prints
//     them and a test keeps docs/jobs.md equal to them);
//   - JSON records of the struct (core/schema_json.hpp: the fields marked `json`);
//   - the messages of other front ends: a Violation keeps its value and its complaint apart
//     from the key, so a command-line flag or an indexed path (`scenarios[2]`) can name it.
// A schema is built once (a function-local static) and only read afterwards.
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/enum_table.hpp"
#include "core/format.hpp"
#include "core/types.hpp"

namespace quadtune::schema {

/// One end of a range; `text` replaces the number in messages and docs ("pi/2").
struct Bound {
  double value = 0.0;
  bool inclusive = true;
  std::string_view text = {};

  [[nodiscard]] std::string str() const { return text.empty() ? format_number(value) : std::string(text); }
};

/// What a number field admits: an optional lower and upper bound, finiteness, and a note
/// appended to the message ("(0 = no limit)").
struct Constraint {
  std::optional<Bound> lo, hi;
  bool finite = true;     ///< false: any number but NaN (infinities allowed)
  std::string_view note;  ///< e.g. "(0 = off)"

  [[nodiscard]] bool admits(double v) const {
    if (std::isnan(v)) return false;
    if (finite && !std::isfinite(v)) return false;
    if (lo && !(lo->inclusive ? v >= lo->value : v > lo->value)) return false;
    if (hi && !(hi->inclusive ? v <= hi->value : v < hi->value)) return false;
    return true;
  }

  /// "finite and > 0", "in [0, 1)", "at least 5" (integers), "finite", "a number".
  [[nodiscard]] std::string text(bool integer) const {
    std::string s;
    if (lo && hi) {
      s = std::string("in ") + (lo->inclusive ? "[" : "(") + lo->str() + ", " + hi->str() +
          (hi->inclusive ? "]" : ")");
    } else if (lo || hi) {
      const Bound& b = lo ? *lo : *hi;
      if (integer && b.inclusive) {
        s = std::string(lo ? "at least " : "at most ") + b.str();
      } else {
        s = std::string(finite && !integer ? "finite and " : "") + (lo ? ">" : "<") +
            (b.inclusive ? "= " : " ") + b.str();
      }
    } else {
      s = finite ? "finite" : "a number";
    }
    if (!note.empty()) s += " " + std::string(note);
    return s;
  }
};

inline Constraint positive(std::string_view note = {}) { return {Bound{0.0, false}, std::nullopt, true, note}; }
inline Constraint non_negative(std::string_view note = {}) { return {Bound{0.0, true}, std::nullopt, true, note}; }
inline Constraint at_least(double lo, std::string_view note = {}) { return {Bound{lo, true}, std::nullopt, true, note}; }
inline Constraint in_range(Bound lo, Bound hi, std::string_view note = {}) { return {lo, hi, true, note}; }
inline Constraint finite_number(std::string_view note = {}) { return {std::nullopt, std::nullopt, true, note}; }
inline Constraint any_number(std::string_view note = {}) { return {std::nullopt, std::nullopt, false, note}; }

enum class Type {
  Number, Integer, Boolean, String, Enum, OptionalNumber,
  OptionalBoolean,  ///< unset = "as something else says" (e.g. the plant preset)
  OptionalInteger,  ///< unset = "as something else says" (e.g. a seed that defaults to another)
  Vector3,          ///< three numbers, `[x, y, z]`; the constraint holds for each
  Custom,           ///< read by hand (arrays, tables, keys that act on others); documented only
};

/// When a field goes into the struct's JSON record (core/schema_json.hpp).
enum class Json {
  Off,      ///< not written
  Always,
  WhenSet,  ///< optionals when set, numbers and vectors when not zero: a record without the
            ///< feature reads exactly as before the feature existed
};

/// "[1, 0, -0.5]": a vector in the one number format.
inline std::string vector_text(const Vec3& v) {
  return "[" + format_number(v[0]) + ", " + format_number(v[1]) + ", " + format_number(v[2]) + "]";
}

/// A field's access, erased: a reference to the member inside a struct (nested members too).
template <class S, class T>
using Ref = std::function<T&(S&)>;

template <class S>
struct EnumRef {
  std::function<std::string_view(const S&)> name_of;
  std::function<bool(S&, std::string_view)> set;  ///< false: not a name of the enum
  std::function<std::string()> expected;          ///< "\"p2p\" or \"helix\""
  std::function<std::vector<std::string_view>()> names;
};

// Unsigned integers are std::uint64_t (seeds; std::size_t is the same type on the platforms
// quadtune builds on).
template <class S>
using Access = std::variant<Ref<S, double>, Ref<S, int>, Ref<S, long>, Ref<S, bool>,
                            Ref<S, std::optional<double>>, Ref<S, std::string>, EnumRef<S>,
                            Ref<S, std::optional<bool>>, Ref<S, std::uint64_t>,
                            Ref<S, std::optional<std::uint64_t>>, Ref<S, Vec3>, std::monostate>;

template <class S>
struct Field {
  std::string_view key;   ///< as the user writes it, relative to the schema's section
  Type type = Type::Number;
  Access<S> access;
  Constraint constraint;  ///< numbers and integers only
  std::string_view unit;  ///< SI unit for docs ("kg", "rad/s"); empty when unitless
  std::string_view doc;
  bool in_file = true;    ///< false: validated, but not a job-file key (and not documented)
  std::string_view default_text = {};  ///< docs: replaces the default read from S{}
  std::string_view type_text = {};     ///< docs: replaces the type column (Custom fields)
  std::string_view allowed_text = {};  ///< docs: replaces the allowed column
  bool required = false;               ///< the reader refuses a table without it
  /// When the key means something (null: always). A key written where it does not apply is
  /// refused with `applies_text` (it would change nothing), and validate() skips its constraint.
  std::function<bool(const S&)> applies = {};
  std::string_view applies_text = {};
  Json json = Json::Off;
  std::string_view json_key = {};      ///< the record's name when it differs from `key`

  [[nodiscard]] bool applies_to(const S& s) const { return !applies || applies(s); }

  // Refinements, chained on a built field: number(...).only_when(...).in_json(Json::Always).
  Field only_when(std::function<bool(const S&)> p, std::string_view text) && {
    applies = std::move(p);
    applies_text = text;
    return std::move(*this);
  }
  Field in_json(Json j, std::string_view name = {}) && {
    json = j;
    json_key = name;
    return std::move(*this);
  }
  Field mandatory() && {
    required = true;
    return std::move(*this);
  }
  Field docs(std::string_view default_t, std::string_view allowed_t = {}, std::string_view type_t = {}) && {
    if (!default_t.empty()) default_text = default_t;
    if (!allowed_t.empty()) allowed_text = allowed_t;
    if (!type_t.empty()) type_text = type_t;
    return std::move(*this);
  }

  // Typed access; each asserts nothing: call the one matching `type`.
  [[nodiscard]] double number(const S& s) const {
    S& m = const_cast<S&>(s);
    if (auto* r = std::get_if<Ref<S, double>>(&access)) return (*r)(m);
    if (auto* r = std::get_if<Ref<S, int>>(&access)) return (*r)(m);
    if (auto* r = std::get_if<Ref<S, long>>(&access)) return static_cast<double>((*r)(m));
    if (auto* r = std::get_if<Ref<S, std::optional<double>>>(&access)) return (*r)(m).value_or(0.0);
    if (auto* r = std::get_if<Ref<S, std::uint64_t>>(&access)) return static_cast<double>((*r)(m));
    if (auto* r = std::get_if<Ref<S, std::optional<std::uint64_t>>>(&access))
      return static_cast<double>((*r)(m).value_or(0));
    return 0.0;
  }

  /// The value as text: shortest round-trip numbers, integers in full, enum names quoted.
  [[nodiscard]] std::string value_text(const S& s, bool quote_strings = false) const {
    S& m = const_cast<S&>(s);
    return std::visit(
        [&](const auto& r) -> std::string {
          using R = std::decay_t<decltype(r)>;
          const std::string q = quote_strings ? "\"" : "";
          if constexpr (std::is_same_v<R, Ref<S, double>>) return format_number(r(m));
          else if constexpr (std::is_same_v<R, Ref<S, int>> || std::is_same_v<R, Ref<S, long>> ||
                             std::is_same_v<R, Ref<S, std::uint64_t>>)
            return std::to_string(r(m));
          else if constexpr (std::is_same_v<R, Ref<S, std::optional<std::uint64_t>>>)
            return r(m) ? std::to_string(*r(m)) : std::string("unset");
          else if constexpr (std::is_same_v<R, Ref<S, Vec3>>)
            return vector_text(r(m));
          else if constexpr (std::is_same_v<R, Ref<S, bool>>) return r(m) ? "true" : "false";
          else if constexpr (std::is_same_v<R, Ref<S, std::optional<double>>>)
            return r(m) ? format_number(*r(m)) : std::string("none");
          else if constexpr (std::is_same_v<R, Ref<S, std::string>>) return q + r(m) + q;
          else if constexpr (std::is_same_v<R, Ref<S, std::optional<bool>>>)
            return r(m) ? (*r(m) ? "true" : "false") : std::string("unset");
          else if constexpr (std::is_same_v<R, std::monostate>) return std::string(default_text);
          else return q + std::string(r.name_of(s)) + q;
        },
        access);
  }
};

/// What is wrong, and with which key (relative to the section; empty for the whole table).
/// `message` names the job-file key path; `value` and `what` let another front end name the
/// same violation its own way (named()).
struct Violation {
  std::string key;
  std::string message;  ///< "<section>.<key> = <value>: <what>"
  std::string value = {};  ///< the value as text; empty when the message shows none
  std::string what = {};   ///< "must be finite and > 0"; empty: only `message` is known

  /// The message with `name` in place of the key path ("--nests", "scenarios[2].step").
  [[nodiscard]] std::string named(std::string_view name) const {
    if (what.empty()) return message;
    return std::string(name) + (value.empty() ? "" : " = " + value) + ": " + what;
  }
};

template <class S>
struct Schema {
  std::string section;  ///< the job-file table: "vehicle", "controller.options", "budget"
  std::vector<Field<S>> fields;
  /// Rules across fields, checked after every field passed; may be empty.
  std::function<std::optional<Violation>(const S&, const Schema&)> check;

  [[nodiscard]] std::string path(std::string_view key) const {
    return section.empty() ? std::string(key) : section + "." + std::string(key);
  }

  [[nodiscard]] const Field<S>* find(std::string_view key) const {
    for (const Field<S>& f : fields)
      if (f.key == key) return &f;
    return nullptr;
  }

  /// "<section>.<key> = <value>: <what>", the message every schema violation uses.
  [[nodiscard]] Violation violation(const S& s, std::string_view key, std::string_view what) const {
    const Field<S>* f = find(key);
    Violation v{std::string(key), "", f ? f->value_text(s) : std::string(), std::string(what)};
    v.message = v.named(path(key));
    return v;
  }

  /// The first field outside its constraint, then the first failed cross-field rule.
  [[nodiscard]] std::optional<Violation> first_violation(const S& s) const {
    for (const Field<S>& f : fields) {
      if (!f.applies_to(s)) continue;
      bool ok = true;
      S& m = const_cast<S&>(s);
      if (f.type == Type::Number || f.type == Type::Integer) {
        ok = f.constraint.admits(f.number(s));
      } else if (f.type == Type::OptionalNumber) {
        const auto& v = std::get<Ref<S, std::optional<double>>>(f.access)(m);
        ok = !v || f.constraint.admits(*v);
      } else if (f.type == Type::OptionalInteger) {
        const auto& v = std::get<Ref<S, std::optional<std::uint64_t>>>(f.access)(m);
        ok = !v || f.constraint.admits(static_cast<double>(*v));
      } else if (f.type == Type::Vector3) {
        const Vec3& v = std::get<Ref<S, Vec3>>(f.access)(m);
        for (int i = 0; i < 3; ++i) ok = ok && f.constraint.admits(v[i]);
      }
      const bool integer = f.type == Type::Integer || f.type == Type::OptionalInteger;
      if (!ok) return violation(s, f.key, "must be " + f.constraint.text(integer));
    }
    if (check) return check(s, *this);
    return std::nullopt;
  }

  [[nodiscard]] std::optional<std::string> validate(const S& s) const {
    if (auto v = first_violation(s)) return v->message;
    return std::nullopt;
  }
};

// ---- building fields -------------------------------------------------------------------

template <class S, class T>
Ref<S, T> member(T S::*m) {
  return [m](S& s) -> T& { return s.*m; };
}

template <class S>
Field<S> number(std::string_view key, Ref<S, double> r, Constraint c, std::string_view unit,
                std::string_view doc) {
  return {key, Type::Number, std::move(r), c, unit, doc};
}
template <class S>
Field<S> number(std::string_view key, double S::*m, Constraint c, std::string_view unit,
                std::string_view doc) {
  return number<S>(key, member(m), c, unit, doc);
}
template <class S>
Field<S> optional_number(std::string_view key, std::optional<double> S::*m, Constraint c,
                         std::string_view unit, std::string_view doc) {
  return {key, Type::OptionalNumber, member(m), c, unit, doc};
}
template <class S, class I>
Field<S> integer(std::string_view key, Ref<S, I> r, Constraint c, std::string_view doc) {
  return {key, Type::Integer, std::move(r), c, {}, doc};
}
template <class S, class I>
Field<S> integer(std::string_view key, I S::*m, Constraint c, std::string_view doc) {
  return integer<S, I>(key, member(m), c, doc);
}
template <class S>
Field<S> optional_integer(std::string_view key, Ref<S, std::optional<std::uint64_t>> r, Constraint c,
                          std::string_view default_text, std::string_view doc) {
  Field<S> f{key, Type::OptionalInteger, std::move(r), c, {}, doc};
  f.default_text = default_text;
  return f;
}
template <class S>
Field<S> optional_integer(std::string_view key, std::optional<std::uint64_t> S::*m, Constraint c,
                          std::string_view default_text, std::string_view doc) {
  return optional_integer<S>(key, member(m), c, default_text, doc);
}
/// Three numbers `[x, y, z]`, each within `c`.
template <class S>
Field<S> vector3(std::string_view key, Ref<S, Vec3> r, Constraint c, std::string_view unit,
                 std::string_view doc) {
  return {key, Type::Vector3, std::move(r), c, unit, doc};
}
template <class S>
Field<S> vector3(std::string_view key, Vec3 S::*m, Constraint c, std::string_view unit,
                 std::string_view doc) {
  return vector3<S>(key, member(m), c, unit, doc);
}
template <class S>
Field<S> boolean(std::string_view key, Ref<S, bool> r, std::string_view doc) {
  return {key, Type::Boolean, std::move(r), {}, {}, doc};
}
template <class S>
Field<S> boolean(std::string_view key, bool S::*m, std::string_view doc) {
  return boolean<S>(key, member(m), doc);
}
template <class S>
Field<S> optional_boolean(std::string_view key, Ref<S, std::optional<bool>> r,
                          std::string_view default_text, std::string_view doc) {
  Field<S> f{key, Type::OptionalBoolean, std::move(r), {}, {}, doc};
  f.default_text = default_text;
  return f;
}
template <class S>
Field<S> text(std::string_view key, std::string S::*m, std::string_view doc) {
  return {key, Type::String, member(m), {}, {}, doc};
}
template <class S>
Field<S> text(std::string_view key, Ref<S, std::string> r, std::string_view doc) {
  return {key, Type::String, std::move(r), {}, {}, doc};
}
/// A key the reader handles by hand; the schema lists it (unknown-key message, docs).
template <class S>
Field<S> custom(std::string_view key, std::string_view type_text, std::string_view default_text,
                std::string_view allowed_text, std::string_view unit, std::string_view doc) {
  Field<S> f{key, Type::Custom, std::monostate{}, {}, unit, doc};
  f.default_text = default_text;
  f.type_text = type_text;
  f.allowed_text = allowed_text;
  return f;
}
/// An enum field read and written through its EnumTable (`table` is e.g. &task_kind_table).
template <class S, class E>
Field<S> enumeration(std::string_view key, Ref<S, E> r, const EnumTable<E>& (*table)(),
                     std::string_view doc) {
  EnumRef<S> e;
  e.name_of = [r, table](const S& s) { return table().name(r(const_cast<S&>(s))); };
  e.set = [r, table](S& s, std::string_view name) {
    auto v = table().parse(name);
    if (v) r(s) = *v;
    return v.has_value();
  };
  e.expected = [table] { return table().expected(); };
  e.names = [table] {
    std::vector<std::string_view> v;
    for (const auto& en : table().entries()) v.push_back(en.name);
    return v;
  };
  return {key, Type::Enum, std::move(e), {}, {}, doc};
}
template <class S, class E>
Field<S> enumeration(std::string_view key, E S::*m, const EnumTable<E>& (*table)(),
                     std::string_view doc) {
  return enumeration<S, E>(key, member(m), table, doc);
}

// ---- docs ------------------------------------------------------------------------------

/// The docs/jobs.md table of a schema: | key | type | default | allowed | unit | meaning |,
/// defaults taken from `defaults` (usually S{}) unless a field gives default_text.
template <class S>
std::string markdown_table(const Schema<S>& schema, const S& defaults) {
  std::string out = "| key | type | default | allowed | unit | meaning |\n|---|---|---|---|---|---|\n";
  for (const Field<S>& f : schema.fields) {
    if (!f.in_file) continue;
    std::string type, allowed;
    switch (f.type) {
      case Type::Number: type = "number"; allowed = f.constraint.text(false); break;
      case Type::OptionalNumber: type = "number"; allowed = f.constraint.text(false); break;
      case Type::Integer: type = "integer"; allowed = f.constraint.text(true); break;
      case Type::Boolean: type = "bool"; allowed = "true, false"; break;
      case Type::String: type = "string"; break;
      case Type::OptionalBoolean: type = "bool"; allowed = "true, false"; break;
      case Type::OptionalInteger: type = "integer"; allowed = f.constraint.text(true); break;
      case Type::Vector3: type = "[x, y, z]"; allowed = "three numbers, each " + f.constraint.text(false); break;
      case Type::Custom: break;
      case Type::Enum: {
        type = "string";
        const auto names = std::get<EnumRef<S>>(f.access).names();
        for (std::size_t i = 0; i < names.size(); ++i)
          allowed += (i ? ", " : "") + std::string("`\"") + std::string(names[i]) + "\"`";
        break;
      }
    }
    if (!f.type_text.empty()) type = f.type_text;
    if (!f.allowed_text.empty()) allowed = f.allowed_text;
    std::string def = f.default_text.empty() ? f.value_text(defaults, true) : std::string(f.default_text);
    if (f.default_text.empty() && f.type != Type::Custom) def = "`" + def + "`";
    if (f.required) def = "required";
    out += "| `" + std::string(f.key) + "` | " + type + " | " + def + " | " + allowed + " | " +
           std::string(f.unit) + " | " + std::string(f.doc) + " |\n";
  }
  return out;
}

}  // namespace quadtune::schema
