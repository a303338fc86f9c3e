#include "report/html_report.hpp"

#include <stdexcept>

#include "report/svg_plot.hpp"

namespace quadtune::report {

namespace {

// No '<', '>' or '&' anywhere in here: the document must stay XML-parseable as it is.
constexpr std::string_view kCss = R"(
:root { color-scheme: light; }
body { margin: 0; background: #f6f7f9; color: #1f2328;
  font: 15px/1.55 system-ui, -apple-system, 'Segoe UI', Roboto, 'Helvetica Neue', Arial, sans-serif; }
main { max-width: 1080px; margin: 0 auto; padding: 28px 36px 48px; background: #ffffff;
  min-height: 100vh; box-sizing: border-box; }
h1, h2, h3, h4, h5, h6 { line-height: 1.25; margin: 1.6em 0 0.5em; font-weight: 600; }
h1 { font-size: 1.8em; margin-top: 0.4em; }
h1.title { border-bottom: 1px solid #d8dee4; padding-bottom: 0.3em; }
h2 { font-size: 1.4em; border-bottom: 1px solid #eaeef2; padding-bottom: 0.2em; }
h3 { font-size: 1.15em; }
p { margin: 0.6em 0; }
nav.toc { background: #f6f8fa; border: 1px solid #eaeef2; border-radius: 6px;
  padding: 8px 18px; margin: 1em 0; display: inline-block; }
nav.toc ol { margin: 0.3em 0; padding-left: 1.4em; }
nav.toc a { color: #0969da; text-decoration: none; }
figure { margin: 1.2em 0; text-align: center; }
figure svg { max-width: 100%; height: auto; }
figcaption { font-size: 0.9em; color: #57606a; margin-top: 0.3em; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.92em;
  font-variant-numeric: tabular-nums; }
caption { caption-side: top; text-align: left; color: #57606a; padding-bottom: 0.3em; }
th, td { border: 1px solid #d0d7de; padding: 4px 10px; text-align: left; }
th { background: #f6f8fa; font-weight: 600; }
tbody tr:nth-child(even) td { background: #fafbfc; }
td.num, th.num { text-align: right; }
.scroll { overflow-x: auto; max-width: 100%; }
p, li, figcaption, summary { overflow-wrap: anywhere; }
.glance { display: flex; flex-wrap: wrap; gap: 0 16px; align-items: flex-start; }
.glance figure { flex: 1 1 440px; min-width: 0; margin: 0.6em 0; }
details { margin: 0.8em 0; }
summary { cursor: pointer; color: #0969da; }
pre { background: #f6f8fa; border: 1px solid #eaeef2; border-radius: 6px; padding: 10px 14px;
  overflow-x: auto; font: 0.88em/1.45 ui-monospace, SFMono-Regular, Menlo, Consolas, monospace; }
@media print { body { background: #ffffff; } main { padding: 0; } figure { break-inside: avoid; } }
)";

std::string_view trim_left(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\n' || s.front() == '\r' ||
                        s.front() == '\t'))
    s.remove_prefix(1);
  return s;
}

// Drops "<?xml ...?>", "<!DOCTYPE ...>" and comments before the root element.
std::string_view strip_prolog(std::string_view s) {
  for (;;) {
    s = trim_left(s);
    std::string_view close;
    if (s.starts_with("<?")) {
      close = "?>";
    } else if (s.starts_with("<!--")) {
      close = "-->";
    } else if (s.starts_with("<!")) {
      close = ">";
    } else {
      return s;
    }
    const std::size_t end = s.find(close);
    if (end == std::string_view::npos) return s;
    s.remove_prefix(end + close.size());
  }
}

}  // namespace

void HtmlReport::add_heading(int level, std::string_view text) {
  if (level < 1 || level > 6)
    throw std::invalid_argument("heading level = " + std::to_string(level) +
                                ": must be between 1 and 6");
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&&.
  const char tag[3] = {'h', static_cast<char>('0' + level), '\0'};
  std::string block = "<";
  block += tag;
  if (level == 2) {
    std::string id = "sec-";
    id += std::to_string(toc_.size() + 1);
    block += " id=\"";
    block += id;
    block += '"';
    toc_.push_back({std::move(id), std::string(text)});
  }
  block += '>';
  block += xml_escape(text);
  block += "</";
  block += tag;
  block += '>';
  blocks_.push_back(std::move(block));
}

void HtmlReport::add_paragraph(std::string_view text) {
  blocks_.push_back("<p>" + xml_escape(text) + "</p>");
}

void HtmlReport::add_html(std::string raw) { blocks_.push_back(std::move(raw)); }

void HtmlReport::add_svg(std::string_view svg, std::string_view caption) {
  const std::string_view body = strip_prolog(svg);
  if (!body.starts_with("<svg"))
    throw std::invalid_argument("add_svg: the text does not start with an <svg> element");
  std::string block = "<figure>";
  block += body;
  if (!caption.empty()) block += "<figcaption>" + xml_escape(caption) + "</figcaption>";
  block += "</figure>";
  blocks_.push_back(std::move(block));
}

void HtmlReport::add_table(const std::vector<std::string>& header,
                           const std::vector<std::vector<std::string>>& rows,
                           std::string_view caption) {
  add_table(Table{header, rows}, caption);
}

void HtmlReport::add_table(const Table& table, std::string_view caption) {
  if (auto err = table.validate()) throw std::invalid_argument(*err);
  const std::size_t n = table.header.size();
  std::vector<bool> numeric(n, false);
  for (std::size_t c = 0; c < n; ++c) {
    bool any = false, all = true;
    for (const auto& row : table.rows) {
      if (c >= row.size() || row[c].empty()) continue;
      any = true;
      all = all && looks_numeric(row[c]);
    }
    numeric[c] = any && all;
  }
  // In a scrolling box: a table wider than the page scrolls by itself, the page never sideways.
  std::string s = "<div class=\"scroll\"><table>";
  if (!caption.empty()) s += "<caption>" + xml_escape(caption) + "</caption>";
  s += "<thead><tr>";
  for (std::size_t c = 0; c < n; ++c)
    s += std::string(numeric[c] ? "<th class=\"num\">" : "<th>") + xml_escape(table.header[c]) +
         "</th>";
  s += "</tr></thead><tbody>";
  for (const auto& row : table.rows) {
    s += "<tr>";
    for (std::size_t c = 0; c < n; ++c)
      s += std::string(numeric[c] ? "<td class=\"num\">" : "<td>") +
           (c < row.size() ? xml_escape(row[c]) : std::string()) + "</td>";
    s += "</tr>";
  }
  s += "</tbody></table></div>";
  blocks_.push_back(std::move(s));
}

void HtmlReport::add_preformatted(std::string_view text) {
  blocks_.push_back("<pre>" + xml_escape(text) + "</pre>");
}

std::string HtmlReport::render(std::string_view title) const {
  std::string s;
  std::size_t size = 4096;
  for (const std::string& b : blocks_) size += b.size() + 1;
  s.reserve(size);
  s += "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\" xml:lang=\"en\">\n";
  s += "<head>\n<meta charset=\"utf-8\"/>\n";
  s += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n";
  s += "<title>" + xml_escape(title) + "</title>\n";
  s += "<style>";
  s += kCss;
  s += "</style>\n</head>\n<body>\n<main>\n";
  s += "<h1 class=\"title\">" + xml_escape(title) + "</h1>\n";
  if (toc_.size() >= 2) {
    s += "<nav class=\"toc\"><strong>Contents</strong><ol>";
    for (const TocEntry& e : toc_)
      s += "<li><a href=\"#" + e.id + "\">" + xml_escape(e.text) + "</a></li>";
    s += "</ol></nav>\n";
  }
  for (const std::string& b : blocks_) {
    s += b;
    s += '\n';
  }
  s += "</main>\n</body>\n</html>\n";
  return s;
}

}  // namespace quadtune::report
