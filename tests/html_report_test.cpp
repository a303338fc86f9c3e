#include "report/html_report.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "report/svg_plot.hpp"

namespace quadtune::report {
namespace {

// The same checker as in svg_plot_test.cpp (each test file is its own executable).
// A small XML 1.0 well-formedness checker: balanced and properly nested tags, one root,
// quoted and unique attributes, no raw '<' or stray '&' in text or attribute values.
// Returns empty when the document is well-formed, else the first problem and its offset.
std::string xml_problem(std::string_view doc) {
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

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

std::string example_svg(const std::string& title) {
  Series s;
  s.label = "L(t) <PC>";
  for (int i = 0; i <= 100; ++i) {
    s.x.push_back(0.3 * i);
    s.y.push_back(40.6 + 5.0 * std::exp(-0.1 * i) * std::cos(0.5 * i));
  }
  PlotOptions o;
  o.title = title;
  o.x.label = "t [s]";
  o.y.label = "L(t) [W]";
  return render_svg(o, {s});
}

HtmlReport full_report() {
  HtmlReport r;
  r.add_heading(2, "Trajectories & errors");
  r.add_paragraph("Case 1 <nominal>: \"PC\" vs 'WC' & MC.");
  r.add_svg(example_svg("Power L(t)"), "Figure 1: L(t) for PC & WC");
  r.add_heading(2, "Tables");
  r.add_table({"controller", "L_rms [W]", "note"},
              {{"PC", "41.2", "<b>bold?</b>"}, {"WC", "40.9", "a & b"}, {"MC"}}, "Table 1");
  r.add_heading(3, "Configuration");
  r.add_preformatted("[tuner]\nalgorithm = \"cuckoo\"  # <default>\n");
  return r;
}

TEST(HtmlReport, RendersWellFormedXhtmlCompatibleHtml5) {
  const std::string html = full_report().render("quadtune report: PC & friends");
  EXPECT_EQ(xml_problem(html), "");
  EXPECT_TRUE(html.starts_with("<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\""));
  EXPECT_NE(html.find("<meta charset=\"utf-8\"/>"), std::string::npos);
  EXPECT_NE(html.find("<title>quadtune report: PC &amp; friends</title>"), std::string::npos);
  EXPECT_NE(html.find("<style>"), std::string::npos);
  EXPECT_EQ(count(html, "<svg xmlns=\"http://www.w3.org/2000/svg\""), 1u);
}

TEST(HtmlReport, ReferencesNothingOutsideTheFile) {
  const std::string html = full_report().render("report");
  std::string rest = replace_all(html, "xmlns=\"http://www.w3.org/1999/xhtml\"", "");
  rest = replace_all(rest, "xmlns=\"http://www.w3.org/2000/svg\"", "");
  for (const char* bad : {"http://", "https://", "<script", "<link", "<img", "src=", "url(",
                          "@import", "<iframe", "<object"})
    EXPECT_EQ(rest.find(bad), std::string::npos) << bad;
  // Only in-page anchors.
  for (std::size_t p = rest.find("href=\""); p != std::string::npos; p = rest.find("href=\"", p + 1))
    EXPECT_EQ(rest[p + 6], '#') << rest.substr(p, 40);
}

TEST(HtmlReport, EscapesTextAndTableCells) {
  const std::string html = full_report().render("r");
  EXPECT_NE(html.find("Case 1 &lt;nominal&gt;: &quot;PC&quot; vs &#39;WC&#39; &amp; MC."),
            std::string::npos);
  EXPECT_NE(html.find("<td>&lt;b&gt;bold?&lt;/b&gt;</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>a &amp; b</td>"), std::string::npos);
  EXPECT_EQ(html.find("<b>"), std::string::npos);
  EXPECT_NE(html.find("<h2 id=\"sec-1\">Trajectories &amp; errors</h2>"), std::string::npos);
  EXPECT_NE(html.find("# &lt;default&gt;"), std::string::npos);
}

TEST(HtmlReport, RightAlignsNumericColumnsAndPadsShortRows) {
  const std::string html = full_report().render("r");
  EXPECT_NE(html.find("<th class=\"num\">L_rms [W]</th>"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"num\">41.2</td>"), std::string::npos);
  EXPECT_NE(html.find("<tr><td>MC</td><td class=\"num\"></td><td></td></tr>"), std::string::npos);
}

TEST(HtmlReport, ListsLevelTwoHeadingsInTheContents) {
  const std::string html = full_report().render("r");
  EXPECT_NE(html.find("<a href=\"#sec-1\">Trajectories &amp; errors</a>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"#sec-2\">Tables</a>"), std::string::npos);
  EXPECT_EQ(html.find("Configuration</a>"), std::string::npos);
  HtmlReport one;
  one.add_heading(2, "Only");
  EXPECT_EQ(one.render("r").find("<nav"), std::string::npos);
}

TEST(HtmlReport, DropsTheXmlDeclarationOfAnInlinedSvg) {
  HtmlReport r;
  r.add_svg("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- made elsewhere -->\n"
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"10\"/>");
  const std::string html = r.render("r");
  EXPECT_EQ(xml_problem(html), "");
  EXPECT_EQ(html.find("<?xml"), std::string::npos);
  EXPECT_NE(html.find("<figure><svg xmlns"), std::string::npos);
}

TEST(HtmlReport, RejectionsSayWhatIsWrong) {
  HtmlReport r;
  try {
    r.add_heading(7, "x");
    FAIL() << "heading level 7 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "heading level = 7: must be between 1 and 6");
  }
  try {
    r.add_svg("<div>not a plot</div>");
    FAIL() << "non-SVG accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "add_svg: the text does not start with an <svg> element");
  }
  try {
    r.add_table({"a"}, {{"1", "2"}});
    FAIL() << "row wider than header accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "table row 1 has 2 cells, the header has 1");
  }
  EXPECT_TRUE(r.empty());
}

TEST(HtmlReport, KeepsBlocksInTheOrderAdded) {
  HtmlReport r;
  r.add_paragraph("first");
  r.add_html("<hr/>");
  r.add_paragraph("second");
  const std::string html = r.render("r");
  const std::size_t a = html.find("first"), b = html.find("<hr/>"), c = html.find("second");
  ASSERT_NE(c, std::string::npos);
  EXPECT_LT(a, b);
  EXPECT_LT(b, c);
}

// Leaves a complete example under /tmp for a person to open in a browser.
TEST(HtmlReport, WritesAnExampleReportForViewing) {
  HtmlReport r = full_report();
  std::vector<Panel> panels(2);
  for (std::size_t k = 0; k < panels.size(); ++k) {
    panels[k].options.title = k == 0 ? "x(t)" : "z(t)";
    panels[k].options.width = 480;
    panels[k].options.height = 300;
    panels[k].options.x.label = "t [s]";
    Series s;
    s.label = "PC";
    for (int i = 0; i <= 300; ++i) {
      s.x.push_back(0.1 * i);
      s.y.push_back(k == 0 ? std::sin(0.2 * i) : 1.0 - std::exp(-0.05 * i));
    }
    panels[k].series = {s};
  }
  r.add_heading(2, "Panels");
  r.add_svg(render_grid(panels, 2), "Figure 2: two panels side by side");
  const std::string html = r.render("quadtune example report");
  ASSERT_EQ(xml_problem(html), "");
  const auto dir = std::filesystem::temp_directory_path() / "quadtune_report_examples";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "report.html") << html;
  EXPECT_TRUE(std::filesystem::exists(dir / "report.html"));
}

}  // namespace
}  // namespace quadtune::report
