#pragma once
// A small XML 1.0 well-formedness checker shared by the tests that write SVG or XHTML
// (svg_plot_test, html_report_test, study_report_test): a dependency-free stand-in for
// `xmllint --noout`, strict enough to catch what breaks a browser's XML parser.
#include <algorithm>
#include <cctype>
#include <cstddef>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace quadtune::testing {

// A small XML 1.0 well-formedness checker: balanced and properly nested tags, one root,
// quoted and unique attributes, no raw '<' or stray '&' in text or attribute values.
// Returns empty when the document is well-formed, else the first problem and its offset.
inline std::string xml_problem(std::string_view doc) {
  std::size_t i = 0;
  std::vector<std::string> stack;
  bool root_seen = false;
  auto at = [&](const std::string& what) { return what + " at offset " + std::to_string(i); };
  auto name_start = [](char c) {
    return std::isalpha(static_cast<unsigned char>(c)) || c == '_' || c == ':' ||
           static_cast<unsigned char>(c) >= 0x80;
  };
  auto name_char = [&](char c) {
    return name_start(c) || std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.';
  };
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  auto read_name = [&]() {
    const std::size_t b = i;
    if (i < doc.size() && name_start(doc[i]))
      while (i < doc.size() && name_char(doc[i])) ++i;
    return std::string(doc.substr(b, i - b));
  };
  // doc[i] == '&': advances past a valid reference or reports the problem.
  auto entity = [&]() -> std::string {
    const std::size_t semi = doc.find(';', i);
    if (semi == std::string_view::npos || semi - i > 12) return at("unterminated '&'");
    const std::string_view ref = doc.substr(i + 1, semi - i - 1);
    bool ok = ref == "amp" || ref == "lt" || ref == "gt" || ref == "quot" || ref == "apos";
    if (!ok && ref.size() >= 2 && ref[0] == '#') {
      const bool hex = ref[1] == 'x';
      const std::string_view digits = ref.substr(hex ? 2 : 1);
      ok = !digits.empty() && std::all_of(digits.begin(), digits.end(), [&](char c) {
        return hex ? std::isxdigit(static_cast<unsigned char>(c)) != 0
                   : std::isdigit(static_cast<unsigned char>(c)) != 0;
      });
    }
    if (!ok) return at("unknown entity '&" + std::string(ref) + ";'");
    i = semi + 1;
    return {};
  };
  auto skip_to = [&](std::string_view close) {
    const std::size_t e = doc.find(close, i);
    if (e == std::string_view::npos) return false;
    i = e + close.size();
    return true;
  };
  while (i < doc.size()) {
    const char c = doc[i];
    if (c != '<') {
      if (stack.empty() && !space(c)) return at("text outside the root element");
      if (c == '&') {
        if (auto e = entity(); !e.empty()) return e;
        continue;
      }
      ++i;
      continue;
    }
    const std::string_view rest = doc.substr(i);
    if (rest.starts_with("<?")) {
      if (!skip_to("?>")) return at("unterminated processing instruction");
    } else if (rest.starts_with("<!--")) {
      i += 4;
      if (!skip_to("-->")) return at("unterminated comment");
    } else if (rest.starts_with("<![CDATA[")) {
      if (stack.empty()) return at("CDATA outside the root element");
      if (!skip_to("]]>")) return at("unterminated CDATA");
    } else if (rest.starts_with("<!DOCTYPE")) {
      if (root_seen) return at("DOCTYPE after the root element");
      if (!skip_to(">")) return at("unterminated DOCTYPE");
    } else if (rest.starts_with("</")) {
      i += 2;
      const std::string name = read_name();
      while (i < doc.size() && space(doc[i])) ++i;
      if (i >= doc.size() || doc[i] != '>') return at("malformed end tag </" + name);
      ++i;
      if (stack.empty() || stack.back() != name)
        return at("end tag </" + name + "> does not match <" +
                  (stack.empty() ? std::string("(none)") : stack.back()) + ">");
      stack.pop_back();
    } else {
      ++i;
      const std::string name = read_name();
      if (name.empty()) return at("raw '<' or bad tag name");
      if (stack.empty() && root_seen) return at("second root element <" + name + ">");
      root_seen = true;
      std::set<std::string> attrs;
      for (;;) {
        const std::size_t before = i;
        while (i < doc.size() && space(doc[i])) ++i;
        if (i >= doc.size()) return at("unterminated tag <" + name);
        if (doc[i] == '>') {
          ++i;
          stack.push_back(name);
          break;
        }
        if (doc.substr(i).starts_with("/>")) {
          i += 2;
          break;
        }
        if (i == before) return at("no space before an attribute in <" + name);
        const std::string attr = read_name();
        if (attr.empty()) return at("bad attribute name in <" + name);
        if (!attrs.insert(attr).second) return at("duplicate attribute " + attr);
        while (i < doc.size() && space(doc[i])) ++i;
        if (i >= doc.size() || doc[i] != '=') return at("attribute " + attr + " without '='");
        ++i;
        while (i < doc.size() && space(doc[i])) ++i;
        if (i >= doc.size() || (doc[i] != '"' && doc[i] != '\'')) return at("unquoted attribute " + attr);
        const char q = doc[i++];
        while (i < doc.size() && doc[i] != q) {
          if (doc[i] == '<') return at("'<' in attribute " + attr);
          if (doc[i] == '&') {
            if (auto e = entity(); !e.empty()) return e;
            continue;
          }
          ++i;
        }
        if (i >= doc.size()) return at("unterminated attribute " + attr);
        ++i;
      }
    }
  }
  if (!stack.empty()) return "unclosed element <" + stack.back() + ">";
  if (!root_seen) return "no root element";
  return {};
}

}  // namespace quadtune::testing
