#include "tuner/jobs/airframe_table.hpp"

#include <algorithm>
#include <vector>

#include "core/format.hpp"
#include "core/schema.hpp"

namespace quadtune {

// A named namespace, not an anonymous one: tuner/ is compiled in unity batches.
namespace airframe_table_detail {

constexpr std::string_view kListedBy = "`quadtune airframes` lists them";

void read_rotors(TableReader& r, const toml::array& rotors, px4::Airframe& a) {
  if (rotors.size() != a.rotors.size()) {
    const std::string n = std::to_string(rotors.size());
    r.fail(r.peek("rotors"), "rotors",
           n + (rotors.size() == 1 ? " rotor" : " rotors") + "; exactly " +
               std::to_string(a.rotors.size()) + " are supported in this version");
  }
  for (std::size_t i = 0; i < rotors.size(); ++i) {
    const toml::node& n = rotors[i];
    const std::string key = "rotors[" + std::to_string(i) + "]";
    if (!n.is_table())
      r.fail(&n, key, "expected a table { position = [x, y, z], spin = 1 or -1 }, got " + TableReader::type_name(n));
    TableReader rr(*n.as_table(), r.key(key), r.origin());
    // Both keys are required: a rotor is its place and its direction, and neither has a default
    // that would be right for the other three.
    if (!rr.peek("position"))
      rr.fail(&n, "position", "missing; expected [x, y, z], the hub from the CG in body FRD [m]");
    if (!rr.peek("spin"))
      rr.fail(&n, "spin", "missing; expected 1 (counter-clockwise seen from above) or -1 (clockwise)");
    px4::Rotor rotor;
    read_table(rr, px4::rotor_schema(), rotor);
    a.rotors[i] = rotor;
  }
}

/// Where a whole-airframe violation points: the key's line, the rotors' for a rule about them,
/// the table's for a key the table does not write.
const toml::node* node_of(const TableReader& r, const std::string& key) {
  if (key.rfind("rotors", 0) == 0) return r.peek("rotors");
  return key.empty() ? nullptr : r.peek(key);
}

std::string origin_of(const toml::table& t, const std::string& origin) {
  if (!origin.empty()) return origin;
  if (t.source().path && !t.source().path->empty()) return *t.source().path;
  return "job";
}

/// "key = value" lines with their comments lined up.
struct CommentedLines {
  std::vector<std::pair<std::string, std::string>> lines;

  void add(std::string text, std::string comment) { lines.emplace_back(std::move(text), std::move(comment)); }

  [[nodiscard]] std::string str() const {
    std::size_t width = 0;
    for (const auto& [text, comment] : lines) width = std::max(width, text.size());
    std::string out;
    for (const auto& [text, comment] : lines) {
      out += text;
      if (!comment.empty()) out += std::string(width - text.size() + 2, ' ') + "# " + comment;
      out += "\n";
    }
    return out;
  }
};

template <class S>
std::string comment_of(const schema::Field<S>& f) {
  return (f.unit.empty() ? std::string() : "[" + std::string(f.unit) + "] ") + std::string(f.doc);
}

}  // namespace airframe_table_detail

px4::Airframe read_airframe_table(TableReader& r) {
  using namespace airframe_table_detail;
  const auto& sc = px4::airframe_schema();
  const std::optional<std::string> name = r.string("preset");
  if (!name)
    r.fail(nullptr, "preset",
           "missing; expected " + px4::airframe_preset_names() +
               ", the airframe every key not written here comes from (" + std::string(kListedBy) + ")");
  std::optional<px4::Airframe> a = px4::airframe_preset(*name);
  if (!a)
    r.fail(r.get("preset"), "preset",
           "\"" + *name + "\" is not a preset; expected " + px4::airframe_preset_names() + " (" +
               std::string(kListedBy) + ")");
  for (const auto& f : sc.fields)
    if (f.in_file && f.type != schema::Type::Custom) read_field(r, f, *a);
  if (const toml::array* rotors = r.array("rotors")) read_rotors(r, *rotors, *a);
  r.reject_unknown(schema_keys(sc));
  if (auto v = sc.first_violation(*a)) r.fail_at(node_of(r, v->key), v->named(r.key(v->key)));
  return *a;
}

px4::Airframe read_airframe_table(const toml::table& t, std::string_view path, const std::string& origin) {
  const std::string o = airframe_table_detail::origin_of(t, origin);
  TableReader r(t, std::string(path), o);
  return read_airframe_table(r);
}

std::string airframe_table_toml(const px4::Airframe& a, std::string_view preset, std::string_view path) {
  using namespace airframe_table_detail;
  const auto& sc = px4::airframe_schema();
  CommentedLines head;
  for (const auto& f : sc.fields) {
    if (!f.in_file) continue;
    if (f.key == "preset")
      head.add("preset = \"" + std::string(preset) + "\"", std::string(f.doc) + " (" + std::string(kListedBy) + ")");
    else if (f.type != schema::Type::Custom)
      head.add(std::string(f.key) + " = " + f.value_text(a), comment_of(f));
  }
  std::string out = "[" + std::string(path) + "]\n" + head.str();
  const auto& rs = px4::rotor_schema();
  out += "\n# " + std::string(sc.find("rotors")->doc) + "; exactly " + std::to_string(a.rotors.size()) +
         " entries, replacing all of the preset's\n";
  for (std::size_t i = 0; i < a.rotors.size(); ++i) {
    CommentedLines rotor;
    for (const auto& f : rs.fields)
      rotor.add(std::string(f.key) + " = " + f.value_text(a.rotors[i]), i == 0 ? comment_of(f) : std::string());
    out += "[[" + std::string(path) + ".rotors]]\n" + rotor.str();
  }
  return out;
}

}  // namespace quadtune
