#pragma once
// The study's tables (the paper's Tables 2-5 and what the reproduction adds), kept as numbers
// until they are written, so that Markdown gets a readable number of digits and CSV enough
// for scripts. Every table has a stem: DIR/tables/<stem>.md and DIR/tables/<stem>.csv.
//
//   cost_index     rows task x controller; a column per profile and case: L_rms, the RMS of
//                  the running index L(t) (what the paper's tables report)
//   cost_L         the same layout with L = L(Ts)
//   errors_<task>  rows controller x case x profile; RMS e_x, e_y, e_z [m], e_phi, e_theta,
//                  e_psi [rad] and the two norms
//   reduction      rows task x controller; per profile 100 (NTNG - TG) / NTNG of L_rms, and
//                  the same for NTNG-P -> TG-P [%]
//   tuning         rows profile x task x controller; untuned and tuned cost (the tuner's L),
//                  its reduction [%], evaluations, why the tuning stopped
//   details        rows profile x task x controller x case; status, cost terms, currents,
//                  counts (CSV only in the file list of the brief; the .md is written too)
//
// A cell the study has no record for reads "n/a"; every other numeric cell is a number.
#include <string>
#include <optional>
#include <vector>

#include "report/markdown_table.hpp"
#include "study/study_index.hpp"

namespace quadtune {

/// Text, or a number formatted when the table is written. (A plain struct, not std::variant:
/// GCC 12 warns falsely about variant<string, double> moves under -O2.)
struct StudyCell {
  StudyCell(double v) : number(v) {}  // NOLINT: implicit, so rows read as brace lists
  StudyCell(std::string t) : text(std::move(t)) {}  // NOLINT
  StudyCell(const char* t) : text(t) {}  // NOLINT
  std::optional<double> number;
  std::string text;
};

struct StudyTable {
  std::string stem;     ///< file name without extension, under tables/
  std::string title;    ///< one line
  std::string note;     ///< what the numbers are, with units
  int md_digits = 6;    ///< significant digits in Markdown and HTML (CSV: kCsvDigits)
  std::vector<std::string> header;
  std::vector<std::vector<StudyCell>> rows;

  /// Numbers written with `significant` significant digits (report::format_significant).
  [[nodiscard]] report::Table formatted(int significant) const;
};

inline constexpr int kCsvDigits = 10;
inline constexpr const char* kMissingCell = "n/a";

StudyTable cost_index_table(const StudyIndex& ix);
StudyTable cost_L_table(const StudyIndex& ix);
StudyTable error_table(const StudyIndex& ix, TaskKind task);
StudyTable reduction_table(const StudyIndex& ix);
StudyTable tuning_table(const StudyIndex& ix);
StudyTable details_table(const StudyIndex& ix);

/// Every table above, in the order of the report.
std::vector<StudyTable> study_tables(const StudyIndex& ix);

/// "# title\n\nnote\n\n" followed by the pipe table: the table is the only block of lines
/// starting with '|'.
std::string table_markdown_file(const StudyTable& t);
std::string table_csv_file(const StudyTable& t);

/// 100 (before - after) / before; 0 when before is 0.
double reduction_percent(double before, double after);

}  // namespace quadtune
