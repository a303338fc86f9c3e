#pragma once
// A struct's JSON record from its schema (core/schema.hpp): every field marked `json`, under
// its json_key (or key), numbers as numbers, enums by their canonical name. Kept apart from
// core/schema.hpp so that the simulation, which includes the schemas, does not pull JSON.
#include <nlohmann/json.hpp>

#include "core/schema.hpp"

namespace quadtune::schema {

/// Adds the `json` fields of `s` to `j` (Json::WhenSet ones only when set, non-zero or, for an
/// enum, not the default).
template <class S>
void add_to_json(const Schema<S>& schema, const S& s, nlohmann::json& j) {
  S& m = const_cast<S&>(s);
  for (const Field<S>& f : schema.fields) {
    if (f.json == Json::Off) continue;
    const bool always = f.json == Json::Always;
    const std::string name(f.json_key.empty() ? f.key : f.json_key);
    std::visit(
        [&](const auto& r) {
          using R = std::decay_t<decltype(r)>;
          if constexpr (std::is_same_v<R, EnumRef<S>>) {
            // WhenSet: only a value other than the struct's default (a record without the
            // feature reads as before the feature existed).
            if (always || r.name_of(s) != r.name_of(S{})) j[name] = r.name_of(s);
          } else if constexpr (std::is_same_v<R, std::monostate>) {
            // a Custom field has no value to write
          } else {
            const auto& v = r(m);
            using V = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<V, Vec3>) {
              if (always || !v.isZero(0.0)) j[name] = {v[0], v[1], v[2]};
            } else if constexpr (std::is_same_v<V, std::optional<bool>> ||
                                 std::is_same_v<V, std::optional<double>> ||
                                 std::is_same_v<V, std::optional<std::uint64_t>>) {
              if (v) j[name] = *v;
              else if (always) j[name] = nullptr;
            } else if constexpr (std::is_arithmetic_v<V>) {
              if (always || v != V{}) j[name] = v;
            } else {
              j[name] = v;
            }
          }
        },
        f.access);
  }
}

}  // namespace quadtune::schema
