#pragma once
// A single-file HTML5 report: inline CSS and inline SVG only, so it opens in a browser with no
// network, and serialised as XHTML-compatible markup (every tag closed, text escaped) so that
// an XML parser reads it too. Blocks appear in the order they were added.
#include <string>
#include <string_view>
#include <vector>

#include "report/markdown_table.hpp"

namespace quadtune::report {

class HtmlReport {
 public:
  /// <h1>..<h6>; throws std::invalid_argument outside 1..6. Level-2 headings get anchors and,
  /// when there are at least two, a table of contents under the title.
  void add_heading(int level, std::string_view text);
  void add_paragraph(std::string_view text);
  /// Inserted as given: the caller keeps it well-formed and self-contained.
  void add_html(std::string raw);
  /// An inline <svg> element (an XML declaration or doctype before it is dropped) in a
  /// <figure>, with an optional caption. Throws std::invalid_argument if the text is no <svg>.
  void add_svg(std::string_view svg, std::string_view caption = {});
  /// Every cell escaped; columns of numbers are right-aligned. Throws as Table::validate.
  void add_table(const std::vector<std::string>& header,
                 const std::vector<std::vector<std::string>>& rows, std::string_view caption = {});
  void add_table(const Table& table, std::string_view caption = {});
  /// Monospaced text kept as typed (configuration, command lines, summaries).
  void add_preformatted(std::string_view text);

  [[nodiscard]] bool empty() const { return blocks_.empty(); }

  /// The whole document; `title` becomes <title> and the top <h1>.
  [[nodiscard]] std::string render(std::string_view title) const;

 private:
  struct TocEntry {
    std::string id, text;
  };
  std::vector<std::string> blocks_;
  std::vector<TocEntry> toc_;
};

}  // namespace quadtune::report
