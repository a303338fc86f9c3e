#include "report/markdown_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace quadtune::report {
namespace {

std::size_t unescaped_pipes(const std::string& line) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < line.size(); ++i)
    if (line[i] == '|' && (i == 0 || line[i - 1] != '\\')) ++n;
  return n;
}

TEST(Table, RejectsARowWiderThanTheHeader) {
  const Table t{{"a", "b"}, {{"1", "2"}, {"1", "2", "3"}}};
  EXPECT_EQ(t.validate(), "table row 2 has 3 cells, the header has 2");
  try {
    (void)to_markdown(t);
    FAIL() << "to_markdown accepted a row wider than the header";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "table row 2 has 3 cells, the header has 2");
  }
  EXPECT_THROW((void)to_csv(t), std::invalid_argument);
  EXPECT_EQ(Table{}.validate(), "table.header: must have at least one column");
}

TEST(ToMarkdown, PadsColumnsAndRightAlignsNumbers) {
  const Table t{{"controller", "L_rms [W]"}, {{"PC", "41.2"}, {"WC", "1234"}}};
  EXPECT_EQ(to_markdown(t),
            "| controller | L_rms [W] |\n"
            "| ---------- | --------: |\n"
            "| PC         |      41.2 |\n"
            "| WC         |      1234 |\n");
}

TEST(ToMarkdown, EscapesPipesAndFlattensLineBreaks) {
  const Table t{{"a|b", "c"}, {{"x | y", "one\ntwo\r\nthree"}}};
  const std::string md = to_markdown(t);
  EXPECT_NE(md.find("a\\|b"), std::string::npos);
  EXPECT_NE(md.find("x \\| y"), std::string::npos);
  EXPECT_NE(md.find("one two three"), std::string::npos);
  std::size_t lines = 0;
  for (std::size_t b = 0, e; (e = md.find('\n', b)) != std::string::npos; b = e + 1) {
    EXPECT_EQ(unescaped_pipes(md.substr(b, e - b)), 3u) << md.substr(b, e - b);
    ++lines;
  }
  EXPECT_EQ(lines, 3u);
}

TEST(ToMarkdown, PadsShortRowsWithEmptyCells) {
  const Table t{{"a", "b", "c"}, {{"1"}}};
  EXPECT_EQ(to_markdown(t),
            "| a   | b   | c   |\n"
            "| --: | --- | --- |\n"
            "|   1 |     |     |\n");
}

TEST(ToCsv, QuotesCommasQuotesAndLineBreaksPerRfc4180) {
  const Table t{{"name", "value"}, {{"a,b", "say \"hi\""}, {"plain", "two\nlines"}, {" pad", ""}}};
  EXPECT_EQ(to_csv(t),
            "name,value\r\n"
            "\"a,b\",\"say \"\"hi\"\"\"\r\n"
            "plain,\"two\nlines\"\r\n"
            "\" pad\",\r\n");
}

TEST(ToCsv, EveryRecordHasTheHeaderWidth) {
  const Table t{{"a", "b", "c"}, {{"1"}, {}}};
  EXPECT_EQ(to_csv(t), "a,b,c\r\n1,,\r\n,,\r\n");
}

TEST(FormatNumber, GivesSignificantDigitsWithoutTrailingZeros) {
  EXPECT_EQ(format_number(40.6), "40.6");
  EXPECT_EQ(format_number(1234.5678), "1235");
  EXPECT_EQ(format_number(123456.7), "123457");
  EXPECT_EQ(format_number(0.1 + 0.2), "0.3");
  EXPECT_EQ(format_number(-2.5), "-2.5");
  EXPECT_EQ(format_number(9.99996), "10");
  EXPECT_EQ(format_number(0.00123456), "0.001235");
  EXPECT_EQ(format_number(0.000123456), "1.235e-4");
  EXPECT_EQ(format_number(4e7), "4e+7");
  EXPECT_EQ(format_number(999999.7), "1e+6");
  EXPECT_EQ(format_number(3.14159, 2), "3.1");
  EXPECT_EQ(format_number(0.0), "0");
  EXPECT_EQ(format_number(-0.0), "0");
  EXPECT_EQ(format_number(-1e-12), "-1e-12");
}

TEST(FormatNumber, NamesNonFiniteValues) {
  EXPECT_EQ(format_number(std::nan("")), "NaN");
  EXPECT_EQ(format_number(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(format_number(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST(LooksNumeric, ReadsWhatFormatNumberWrites) {
  for (double v : {40.6, -2.5, 1.235e-4, 4e7, 0.0, std::nan("")})
    EXPECT_TRUE(looks_numeric(format_number(v))) << format_number(v);
  EXPECT_FALSE(looks_numeric("PC"));
  EXPECT_FALSE(looks_numeric("12 W"));
  EXPECT_FALSE(looks_numeric(""));
}

}  // namespace
}  // namespace quadtune::report
