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
#include "xml_wellformed.hpp"

namespace quadtune::report {
namespace {

using ::quadtune::testing::xml_problem;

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
