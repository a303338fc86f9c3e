// The study's output side on a synthetic StudyResult: tables, gains, findings, report.html.
#include "study/study.hpp"

#include <gtest/gtest.h>

#include <charconv>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/gain_set.hpp"
#include "study/study_figures.hpp"
#include "study/study_findings.hpp"
#include "study/study_index.hpp"
#include "study/study_report.hpp"
#include "study/study_tables.hpp"
#include "test_support.hpp"
#include "xml_wellformed.hpp"

namespace quadtune {
namespace {

namespace fs = std::filesystem;
using ::quadtune::testing::read_file;
using ::quadtune::testing::TempDir;
using ::quadtune::testing::xml_problem;

int index_of(ControllerKind k) { return static_cast<int>(k); }

double case_offset(const std::string& c) {
  if (c == "NTNG") return 3.0;
  if (c == "TG") return 1.0;
  if (c == "NTNG-P") return 3.5;
  if (c == "TG-P") return 1.5;
  if (c == "PG") return 2.0;
  return 2.5;  // PG-P
}

// Made-up but plausible numbers. Under "paper" every claim of
// docs/reproduce.md#reading-the-findings is supported, except (d) on the helix (infeasible samples
// with a peak under the limit); under "default" every claim is contradicted:
//   (a) WC has a lower index than PC in TG; (b) MC's TG position error exceeds NTNG's;
//   (c) MC has the smallest attitude error in NTNG-P; (d) PC's peak current is 25 A > 20.16 A;
// and SC diverges in TG-P.
RunSummary synthetic_summary(const std::string& profile, ControllerKind k, TaskKind task,
                             const std::string& c) {
  const int i = index_of(k);
  const bool contra = profile == "default";
  RunSummary s;
  s.Ts = task_duration(task);
  s.t_end = s.Ts;
  s.samples = static_cast<long>(s.Ts * 1000) + 1;
  s.L_rms = 40.0 + 0.5 * i + case_offset(c);
  if (contra && c == "TG" && k == ControllerKind::WC) s.L_rms = 40.5;  // below PC's 41
  s.terms.L = s.L_rms + 0.7;
  s.terms.tracking = 0.3 + 0.1 * i;
  s.terms.mechanical = 0.4;
  s.terms.electrical = s.terms.L - s.terms.tracking - s.terms.mechanical;
  const bool designed = c == "TG" || c == "TG-P" || c == "PG" || c == "PG-P";
  double pos = (designed ? 0.02 : 0.2) + 0.001 * i;
  if (contra && k == ControllerKind::MC && c == "TG") pos = 0.3;
  s.rms_pos = Vec3(pos, 0.8 * pos, 0.5 * pos);
  double att = 0.01 * (4 - i) + 0.001 * case_offset(c);
  if (contra && k == ControllerKind::MC && c == "NTNG-P") att = 0.001;
  s.rms_att = Vec3(att, 0.9 * att, 2.0 * att);
  s.peak_current = 10.0 + i;
  if (k == ControllerKind::PC && c == "TG-P") {
    if (contra) {
      s.peak_current = 25.0;
      s.infeasible_samples = 10;
    } else if (task == TaskKind::Helix) {
      s.infeasible_samples = 3;
    }
  }
  if (contra && k == ControllerKind::SC && c == "TG-P") {  // a diverged run: penalty cost
    s.status = RunStatus::DivergedTilt;
    s.diverged = true;
    s.t_end = 12.5;
    s.L_rms = 1.5e6;
    s.terms.L = 1.5e6;
  }
  s.rms_current = 0.6 * s.peak_current;
  s.energy_J = s.terms.electrical * s.Ts;
  return s;
}

ThinSeries synthetic_series(double Ts, double L_end) {
  ThinSeries ts;
  for (int k = 0; k <= 10; ++k) {
    const double t = Ts * k / 10.0;
    ts.t.push_back(t);
    ts.L.push_back(L_end * t / Ts);
    ts.e_pos.push_back(Vec3(0.01 * std::sin(t), 0.01 * std::cos(t), 0.001 * t));
    ts.e_att.push_back(Vec3(0.002 * std::sin(2 * t), -0.002 * std::sin(t), 0.01));
    ts.currents.push_back(Vec4(9.8 + 0.1 * k, 9.9, 10.0, 10.1 - 0.1 * k));
  }
  return ts;
}

StudyResult synthetic_study(const fs::path& out, bool quick = false) {
  StudyResult r;
  r.options.out = out;
  r.options.quick = quick;
  r.options.seed = 7;
  r.wall_s = 123.4;
  for (const std::string profile : {"paper", "default"})
    for (ControllerKind k : kAllControllerKinds)
      for (TaskKind task : {TaskKind::P2P, TaskKind::Helix}) {
        TuningRecord t;
        t.profile = profile;
        t.controller = k;
        t.task = task;
        t.untuned = paper_gains(k);
        t.untuned.name = "untuned";
        t.untuned.values *= 0.5;
        t.tuned = paper_gains(k);
        t.tuned.name = "cuckoo seed 7";
        t.base_cost = 45.0 + index_of(k);
        t.best_cost = 41.0 + index_of(k);
        t.evaluations = 105;
        t.stop_reason = "max_generations";
        t.history = {{15, t.base_cost + 1.0}, {45, t.base_cost - 1.0}, {105, t.best_cost}};
        r.tunings.push_back(t);
        for (const std::string& c : study_case_names()) {
          CaseRecord cr;
          cr.profile = profile;
          cr.controller = k;
          cr.task = task;
          cr.case_name = c;
          cr.scenario.task.kind = task;
          cr.summary = synthetic_summary(profile, k, task, c);
          cr.series = synthetic_series(cr.summary.Ts, cr.summary.terms.L);
          r.cases.push_back(std::move(cr));
        }
      }
  for (TaskKind task : {TaskKind::P2P, TaskKind::Helix}) {
    ReferenceCurve c;
    c.task = task;
    for (int k = 0; k <= 20; ++k) {
      c.t.push_back(task_duration(task) * k / 20.0);
      c.x.push_back(0.4 * std::cos(0.3 * k));
      c.y.push_back(0.4 * std::sin(0.3 * k));
      c.z.push_back(0.05 * k);
    }
    r.references.push_back(std::move(c));
  }
  return r;
}

std::vector<std::string> split_lines(const std::string& text, const std::string& eol) {
  std::vector<std::string> out;
  std::size_t b = 0;
  for (std::size_t e = text.find(eol); e != std::string::npos; e = text.find(eol, b)) {
    out.push_back(text.substr(b, e - b));
    b = e + eol.size();
  }
  if (b < text.size()) out.push_back(text.substr(b));
  return out;
}

std::string trim(std::string s) {
  while (!s.empty() && s.front() == ' ') s.erase(s.begin());
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// Cells of a pipe-table line "| a | b |" ("\|" is a literal bar).
std::vector<std::string> pipe_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '\\' && i + 1 < line.size() && line[i + 1] == '|') {
      cur += '|';
      ++i;
    } else if (line[i] == '|') {
      cells.push_back(trim(cur));
      cur.clear();
    } else {
      cur += line[i];
    }
  }
  return cells;
}

struct ParsedTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

// A GitHub pipe table: the one block of lines starting with '|': header, separator, rows,
// every line with as many cells as the header. Fails the test otherwise.
ParsedTable parse_markdown_table(const std::string& text, const std::string& what) {
  ParsedTable t;
  std::vector<std::string> lines;
  bool ended = false;
  for (const auto& l : split_lines(text, "\n")) {
    if (l.starts_with("|")) {
      EXPECT_FALSE(ended) << what << ": a second table block";
      lines.push_back(l);
    } else if (!lines.empty()) {
      ended = true;
    }
  }
  EXPECT_GE(lines.size(), 2u) << what;
  if (lines.size() < 2) return t;
  t.header = pipe_cells(lines[0]);
  const auto sep = pipe_cells(lines[1]);
  EXPECT_EQ(sep.size(), t.header.size()) << what;
  for (const auto& s : sep) {
    const std::string core = s.substr(s.starts_with(":") ? 1 : 0);
    EXPECT_FALSE(core.empty()) << what << ": separator cell '" << s << "'";
    EXPECT_EQ(core.find_first_not_of("-:"), std::string::npos) << what << ": separator '" << s << "'";
  }
  for (std::size_t i = 2; i < lines.size(); ++i) {
    t.rows.push_back(pipe_cells(lines[i]));
    EXPECT_EQ(t.rows.back().size(), t.header.size()) << what << " line " << i + 1;
  }
  return t;
}

// RFC 4180 with CRLF record ends; every record as many fields as the header.
ParsedTable parse_csv(const std::string& text, const std::string& what) {
  std::vector<std::vector<std::string>> records(1);
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      records.back().push_back(field);
      field.clear();
    } else if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') {
      records.back().push_back(field);
      field.clear();
      records.emplace_back();
      ++i;
    } else {
      EXPECT_NE(c, '\n') << what << ": bare LF at offset " << i;
      field += c;
    }
  }
  EXPECT_FALSE(quoted) << what << ": unterminated quote";
  EXPECT_TRUE(records.back().empty() && field.empty()) << what << ": last record without CRLF";
  records.pop_back();
  ParsedTable t;
  EXPECT_FALSE(records.empty()) << what;
  if (records.empty()) return t;
  t.header = records.front();
  for (std::size_t i = 1; i < records.size(); ++i) {
    EXPECT_EQ(records[i].size(), t.header.size()) << what << " record " << i + 1;
    t.rows.push_back(records[i]);
  }
  return t;
}

bool finite_number(const std::string& s) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(v);
}

const std::set<std::string> kTextColumns = {"task", "controller", "case", "profile", "status",
                                            "stop_reason"};

// Every cell outside the label columns is a finite number.
void expect_numeric_cells_finite(const ParsedTable& t, const std::string& what) {
  EXPECT_FALSE(t.rows.empty()) << what;
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    for (std::size_t c = 0; c < t.rows[r].size() && c < t.header.size(); ++c)
      if (!kTextColumns.contains(t.header[c])) {
        EXPECT_TRUE(finite_number(t.rows[r][c]))
            << what << " row " << r + 1 << " column '" << t.header[c] << "': '" << t.rows[r][c] << "'";
      }
}

std::string cell(const ParsedTable& t, const std::vector<std::pair<std::string, std::string>>& key,
                 const std::string& column) {
  std::size_t col = t.header.size();
  for (std::size_t c = 0; c < t.header.size(); ++c)
    if (t.header[c] == column) col = c;
  if (col == t.header.size()) return "no column " + column;
  for (const auto& row : t.rows) {
    bool match = true;
    for (const auto& [k, v] : key)
      for (std::size_t c = 0; c < t.header.size(); ++c)
        if (t.header[c] == k && row[c] != v) match = false;
    if (match) return row[col];
  }
  return "no row";
}

// The lines of findings.md under the heading that starts with `heading`.
std::vector<std::string> section(const std::string& md, const std::string& heading) {
  std::vector<std::string> out;
  bool in = false;
  for (const auto& l : split_lines(md, "\n")) {
    if (l.starts_with("## ")) in = l.starts_with(heading);
    else if (in) out.push_back(l);
  }
  return out;
}

bool has_line(const std::vector<std::string>& lines, const std::string& line) {
  return std::find(lines.begin(), lines.end(), line) != lines.end();
}

const std::vector<std::string> kTableStems = {"cost_index", "cost_L", "errors_p2p", "errors_helix",
                                              "reduction", "tuning", "details"};

TEST(StudyOutputs, WritesEveryTableAsMarkdownAndCsvWithFiniteNumericCells) {
  TempDir dir("study-tables");
  write_study_outputs(synthetic_study(dir.path()));
  for (const auto& stem : kTableStems) {
    for (const char* ext : {".md", ".csv"}) {
      const fs::path f = dir.path() / "tables" / (stem + ext);
      ASSERT_TRUE(fs::exists(f)) << f;
      const std::string text = read_file(f);
      const ParsedTable t = std::string(ext) == ".md" ? parse_markdown_table(text, f.string())
                                                      : parse_csv(text, f.string());
      expect_numeric_cells_finite(t, f.string());
    }
  }
  const ParsedTable details = parse_csv(read_file(dir.path() / "tables/details.csv"), "details");
  EXPECT_EQ(details.rows.size(), 2u * 2u * 4u * 6u);
  EXPECT_EQ(cell(details, {{"profile", "default"}, {"task", "p2p"}, {"controller", "SC"}, {"case", "TG-P"}},
                 "status"),
            run_status_name(RunStatus::DivergedTilt));
  EXPECT_EQ(cell(details, {{"profile", "default"}, {"task", "p2p"}, {"controller", "SC"}, {"case", "TG-P"}},
                 "L_rms"),
            "1.5e+6");
  EXPECT_EQ(cell(details, {{"profile", "paper"}, {"task", "p2p"}, {"controller", "SC"}, {"case", "TG-P"}},
                 "status"),
            run_status_name(RunStatus::Completed));
  const ParsedTable errors = parse_csv(read_file(dir.path() / "tables/errors_p2p.csv"), "errors");
  EXPECT_EQ(errors.rows.size(), 4u * 6u * 2u);
  EXPECT_EQ(errors.header, (std::vector<std::string>{"controller", "case", "profile", "ex", "ey", "ez",
                                                     "ephi", "etheta", "epsi", "e_pos", "e_att"}));
  for (const auto& e : fs::recursive_directory_iterator(dir.path()))
    EXPECT_FALSE(e.path().string().ends_with(".tmp")) << e.path();
}

TEST(StudyTables, CostIndexHasOneColumnPerProfileAndCaseAndOneRowPerTaskAndController) {
  TempDir dir("study-cost");
  write_study_outputs(synthetic_study(dir.path()));
  const ParsedTable t = parse_csv(read_file(dir.path() / "tables/cost_index.csv"), "cost_index");
  ASSERT_EQ(t.header.size(), 2u + 2u * 6u);
  EXPECT_EQ(t.header[0], "task");
  EXPECT_EQ(t.header[2], "paper NTNG");
  EXPECT_EQ(t.header[8], "default NTNG");
  EXPECT_EQ(t.header[13], "default PG-P");
  ASSERT_EQ(t.rows.size(), 8u);
  EXPECT_EQ(t.rows[0][0], "p2p");
  EXPECT_EQ(t.rows[0][1], "PC");
  EXPECT_EQ(t.rows[7][0], "helix");
  EXPECT_EQ(t.rows[7][1], "SC");
  // L_rms = 40 + 0.5 i + case offset; SC (i = 3), NTNG-P (3.5): 45.
  EXPECT_EQ(cell(t, {{"task", "helix"}, {"controller", "SC"}}, "default NTNG-P"), "45");
  EXPECT_EQ(cell(t, {{"task", "p2p"}, {"controller", "WC"}}, "default TG"), "40.5");
  EXPECT_EQ(cell(t, {{"task", "p2p"}, {"controller", "WC"}}, "paper TG"), "41.5");
  const ParsedTable L = parse_csv(read_file(dir.path() / "tables/cost_L.csv"), "cost_L");
  EXPECT_EQ(cell(L, {{"task", "p2p"}, {"controller", "WC"}}, "paper TG"), "42.2");
}

TEST(StudyTables, AMissingCaseReadsNotAvailable) {
  TempDir dir("study-missing");
  StudyResult r = synthetic_study(dir.path());
  std::erase_if(r.cases, [](const CaseRecord& c) {
    return c.controller == ControllerKind::MC && c.case_name == "TG-P" && c.profile == "paper";
  });
  const StudyIndex ix(r);
  const report::Table t = cost_index_table(ix).formatted(6);
  EXPECT_EQ(t.rows[2][1], "MC");
  EXPECT_EQ(t.rows[2][2 + 3], kMissingCell);  // paper TG-P
  EXPECT_NE(t.rows[2][2 + 6 + 3], kMissingCell);  // default TG-P
}

TEST(StudyOutputs, WritesTheTunedGainsAsGainSetFilesWithTheirRun) {
  TempDir dir("study-gains");
  write_study_outputs(synthetic_study(dir.path()));
  for (const std::string profile : {"paper", "default"})
    for (ControllerKind k : kAllControllerKinds)
      for (const std::string task : {"p2p", "helix"}) {
        const fs::path f = dir.path() / "gains" / profile /
                           (std::string(controller_kind_name(k)) + "-" + task + ".json");
        ASSERT_TRUE(fs::exists(f)) << f;
        const GainSet g = read_gain_set(f);
        EXPECT_EQ(g.controller, k);
        EXPECT_TRUE(g.values.isApprox(paper_gains(k).values)) << f;
        const auto j = nlohmann::json::parse(read_file(f));
        EXPECT_EQ(j.at("cost").get<double>(), 41.0 + index_of(k));
        EXPECT_EQ(j.at("base_cost").get<double>(), 45.0 + index_of(k));
        EXPECT_EQ(j.at("evaluations").get<long>(), 105);
        EXPECT_EQ(j.at("stop_reason"), "max_generations");
        EXPECT_EQ(j.at("seed").get<std::uint64_t>(), 7u);
        EXPECT_EQ(j.at("profile"), profile);
        EXPECT_EQ(j.at("task"), task);
        EXPECT_EQ(j.at("schema"), "quadtune-gains/1");
      }
}

TEST(StudyOutputs, ReportIsWellFormedXmlAndReferencesNoExternalResource) {
  TempDir dir("study-html");
  write_study_outputs(synthetic_study(dir.path()));
  const std::string html = read_file(dir.path() / "report.html");
  ASSERT_FALSE(html.empty());
  EXPECT_EQ(xml_problem(html), "");
  std::string rest = html;
  for (const std::string ns : {"xmlns=\"http://www.w3.org/1999/xhtml\"",
                               "xmlns=\"http://www.w3.org/2000/svg\""})
    for (std::size_t p = rest.find(ns); p != std::string::npos; p = rest.find(ns)) rest.erase(p, ns.size());
  for (const char* bad : {"http://", "https://", "<script", "<link", "<img", "<iframe", "url("})
    EXPECT_EQ(rest.find(bad), std::string::npos) << bad;
  // at a glance x 2 (the paper profile's tasks), references, convergence, L(t) x 4,
  // errors x 4, currents
  std::size_t svgs = 0;
  for (std::size_t p = html.find("<svg "); p != std::string::npos; p = html.find("<svg ", p + 1)) ++svgs;
  EXPECT_EQ(svgs, 13u);
  // It shows before it tells: the first figure comes before the first verdict's evidence,
  // which is folded.
  EXPECT_LT(html.find("<svg "), html.find("Summary of the verdicts"));
  EXPECT_LT(html.find("At a glance"), html.find("<svg "));
  EXPECT_NE(html.find("<details><summary>The evidence for each verdict</summary>"), std::string::npos);
  for (const char* text : {"Findings", "Cost index", "Tracking errors", "Motor currents", "Tuning",
                           "References", "paper NTNG", "errors_helix", "<strong>does not hold</strong>",
                           "<strong>holds</strong>", "seed 7"})
    EXPECT_NE(html.find(text), std::string::npos) << text;
  for (const char* fig : {"glance_paper_p2p", "glance_default_helix", "references", "convergence",
                          "cost_paper_p2p", "errors_default_helix", "currents"})
    EXPECT_EQ(xml_problem(read_file(dir.path() / "figures" / (std::string(fig) + ".svg"))), "") << fig;
}

/// The report as headless Chromium lays it out at `width` px: the document's scroll and client
/// widths and the top of the first <svg>, measured by a script appended to a copy of the page
/// (the report itself carries no script).
struct BrowserLayout {
  long scroll_width = -1, client_width = -1;
  double first_svg_top = -1;
};

BrowserLayout lay_out_in_chromium(const fs::path& html_file, int width, const fs::path& dir) {
  std::string page = read_file(html_file);
  const std::string probe =
      "<script>(function(){var d=document.documentElement;var s=document.querySelector('svg');"
      "var p=document.createElement('pre');p.id='qt-layout';p.textContent='qt-layout-'+'probe '+d.scrollWidth+"
      "' '+d.clientWidth+' '+(s?s.getBoundingClientRect().top+window.scrollY:-1)+' end';"
      "document.body.appendChild(p);})();</script>";
  const std::size_t body_end = page.rfind("</body>");
  EXPECT_NE(body_end, std::string::npos);
  page.insert(body_end, probe);
  const fs::path probed = dir / "probed.html";
  testing::write_file(probed, page);
  const fs::path dump = dir / "dom.html";
  // As root (CI) Chromium needs --no-sandbox; a fresh profile directory keeps runs apart.
  const std::string cmd = "chromium --headless --no-sandbox --disable-gpu --hide-scrollbars "
                          "--user-data-dir=" + (dir / "profile").string() +
                          " --window-size=" + std::to_string(width) + ",900 --dump-dom 'file://" +
                          probed.string() + "' > '" + dump.string() + "' 2> '" +
                          (dir / "chromium.err").string() + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << read_file(dir / "chromium.err");
  const std::string dom = read_file(dump);
  BrowserLayout l;
  const std::string marker = "qt-layout-probe ";
  const std::size_t at = dom.find(marker);
  EXPECT_NE(at, std::string::npos) << "the probe did not run; chromium said: "
                                   << read_file(dir / "chromium.err");
  if (at != std::string::npos) {
    std::istringstream in(dom.substr(at + marker.size()));
    in >> l.scroll_width >> l.client_width >> l.first_svg_top;
  }
  return l;
}

TEST(StudyOutputs, InABrowserAt1280PxTheReportNeverScrollsSidewaysAndShowsAFigureFirst) {
  TempDir dir("study-browser");
  write_study_outputs(synthetic_study(dir.path() / "out"));
  for (int width : {1280, 1400}) {
    const BrowserLayout l = lay_out_in_chromium(dir.path() / "out" / "report.html", width, dir.path());
    SCOPED_TRACE("window " + std::to_string(width) + " px");
    ASSERT_GT(l.client_width, 0);
    EXPECT_LE(l.scroll_width, l.client_width) << "the page scrolls sideways";
    EXPECT_GE(l.first_svg_top, 0.0);
    EXPECT_LT(l.first_svg_top, 800.0) << "no figure within the first 800 px";
  }
}

TEST(StudyOutputs, AQuickRunSaysSoInTheReportAndTheFindings) {
  for (bool quick : {true, false}) {
    TempDir dir("study-quick");
    write_study_outputs(synthetic_study(dir.path(), quick));
    const std::string html = read_file(dir.path() / "report.html");
    const std::string md = read_file(dir.path() / "findings.md");
    const std::string sentence = "Quick run: small budgets, not the study's figures";
    EXPECT_EQ(md.find(sentence) != std::string::npos, quick) << md.substr(0, 300);
    EXPECT_EQ(html.find("Quick run: small budgets, not the study&#39;s figures") != std::string::npos, quick);
    EXPECT_EQ(html.find("(quick run)</title>") != std::string::npos, quick);
    EXPECT_EQ(md.find("Full study: 200 generations per tuning") != std::string::npos, !quick);
    EXPECT_NE(md.find("seed 7; 16 tuning runs with 1680 evaluations in all; 96 cases evaluated; "
                      "wall time 2.1 min"),
              std::string::npos);
  }
}

TEST(StudyFindings, EachClaimHoldsWhereTheNumbersSupportIt) {
  TempDir dir("study-f1");
  const StudyResult r = synthetic_study(dir.path());
  const StudyFindings f = evaluate_findings(StudyIndex(r));
  EXPECT_EQ(f.verdicts.size(), 4u * 2u * 2u);
  for (TaskKind task : {TaskKind::P2P, TaskKind::Helix})
    for (StudyClaim c : {StudyClaim::PcLowestIndex, StudyClaim::DesignAndTuningLower,
                         StudyClaim::ScSmallestAttitude}) {
      const ClaimVerdict* v = f.find(c, "paper", task);
      ASSERT_NE(v, nullptr);
      EXPECT_EQ(v->holds, std::optional<bool>(true)) << claim_letter(c) << " " << task_kind_name(task);
    }
  const ClaimVerdict* d = f.find(StudyClaim::PcCurrentsFeasible, "paper", TaskKind::P2P);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->holds, std::optional<bool>(true));
  ASSERT_FALSE(d->evidence.empty());
  EXPECT_EQ(d->evidence[0], "PC in TG-P: peak current 10 A, limit i(w_max) = 20.1629 A (w_max = 340 "
                            "rad/s); 0 infeasible samples of 25001");
  const ClaimVerdict* dh = f.find(StudyClaim::PcCurrentsFeasible, "paper", TaskKind::Helix);
  EXPECT_EQ(dh->evidence[0], "PC in TG-P: peak current 10 A, limit i(w_max) = 20.1629 A (w_max = 340 "
                             "rad/s); 3 infeasible samples of 30001 (0.01 %)");
  const ClaimVerdict* a = f.find(StudyClaim::PcLowestIndex, "paper", TaskKind::P2P);
  ASSERT_GE(a->evidence.size(), 4u);
  EXPECT_EQ(a->evidence[1], "TG: PC 41 vs WC 41.5, MC 42, SC 42.5 (PC lowest)");
}

TEST(StudyFindings, EachClaimDoesNotHoldWhereTheNumbersContradictIt) {
  TempDir dir("study-f2");
  const StudyResult r = synthetic_study(dir.path());
  const StudyFindings f = evaluate_findings(StudyIndex(r));
  for (TaskKind task : {TaskKind::P2P, TaskKind::Helix})
    for (StudyClaim c : kAllStudyClaims) {
      const ClaimVerdict* v = f.find(c, "default", task);
      ASSERT_NE(v, nullptr);
      EXPECT_EQ(v->holds, std::optional<bool>(false)) << claim_letter(c) << " " << task_kind_name(task);
    }
  // Peak under the limit but infeasible samples: not feasible.
  EXPECT_EQ(f.find(StudyClaim::PcCurrentsFeasible, "paper", TaskKind::Helix)->holds,
            std::optional<bool>(false));
  const ClaimVerdict* a = f.find(StudyClaim::PcLowestIndex, "default", TaskKind::P2P);
  EXPECT_EQ(a->evidence[1], "TG: PC 41 vs WC 40.5, MC 42, SC 42.5 (lowest: WC)");
  EXPECT_EQ(a->evidence[3], "TG-P: PC 41.5 vs WC 42, MC 42.5, SC 1.5e+6 (diverged at t = 12.5 s) (PC lowest)");
  const ClaimVerdict* c = f.find(StudyClaim::ScSmallestAttitude, "default", TaskKind::P2P);
  EXPECT_NE(c->evidence[2].find("(lowest: MC)"), std::string::npos) << c->evidence[2];
  const ClaimVerdict* b = f.find(StudyClaim::DesignAndTuningLower, "default", TaskKind::P2P);
  ASSERT_EQ(b->evidence.size(), 4u);
  EXPECT_NE(b->evidence[2].find("✗"), std::string::npos) << b->evidence[2];
  EXPECT_EQ(b->evidence[0].find("✗"), std::string::npos) << b->evidence[0];
}

TEST(StudyFindings, FindingsFileMarksEveryVerdictPerProfileAndTask) {
  TempDir dir("study-f3");
  write_study_outputs(synthetic_study(dir.path()));
  const std::string md = read_file(dir.path() / "findings.md");
  const auto a = section(md, "## (a) PC has the lowest index in every case");
  EXPECT_TRUE(has_line(a, "- paper, p2p: **holds**"));
  EXPECT_TRUE(has_line(a, "- paper, helix: **holds**"));
  EXPECT_TRUE(has_line(a, "- default, p2p: **does not hold**"));
  EXPECT_TRUE(has_line(a, "- default, helix: **does not hold**"));
  EXPECT_TRUE(has_line(a, "  - TG: PC 41 vs WC 40.5, MC 42, SC 42.5 (lowest: WC)"));
  const auto d = section(md, "## (d) PC's motor currents are feasible");
  EXPECT_TRUE(has_line(d, "- paper, p2p: **holds**"));
  EXPECT_TRUE(has_line(d, "- paper, helix: **does not hold**"));
  for (const char* h : {"## (b) trajectory design plus gain tuning", "## (c) SC has the smallest attitude errors"}) {
    const auto s = section(md, h);
    EXPECT_TRUE(has_line(s, "- paper, p2p: **holds**")) << h;
    EXPECT_TRUE(has_line(s, "- default, helix: **does not hold**")) << h;
  }
  const ParsedTable summary = parse_markdown_table(
      [&] {
        std::string s;
        for (const auto& l : section(md, "## Summary")) s += l + "\n";
        return s;
      }(),
      "summary");
  ASSERT_EQ(summary.header.size(), 5u);
  EXPECT_EQ(summary.header[1], "paper, p2p");
  EXPECT_EQ(summary.rows.size(), 4u);
  EXPECT_EQ(summary.rows[3][2], "does not hold");  // (d), paper, helix
}

TEST(StudyFindings, ReportsTheReductionOfTheIndexFromNtngToTgInPercent) {
  TempDir dir("study-f4");
  const StudyResult r = synthetic_study(dir.path());
  const StudyFindings f = evaluate_findings(StudyIndex(r));
  ASSERT_EQ(f.reductions.size(), 16u);
  const IndexReduction& pc = f.reductions.front();
  EXPECT_EQ(pc.profile, "paper");
  EXPECT_EQ(pc.controller, ControllerKind::PC);
  EXPECT_DOUBLE_EQ(pc.percent, 100.0 * (43.0 - 41.0) / 43.0);
  write_study_outputs(r);
  const ParsedTable t = parse_csv(read_file(dir.path() / "tables/reduction.csv"), "reduction");
  EXPECT_EQ(cell(t, {{"task", "p2p"}, {"controller", "PC"}}, "paper NTNG to TG [%]"), "4.651162791");
  const std::string md = read_file(dir.path() / "findings.md");
  const auto red = section(md, "## Reduction of the index from NTNG to TG");
  std::string block;
  for (const auto& l : red) block += l + "\n";
  const ParsedTable m = parse_markdown_table(block, "findings reduction");
  EXPECT_EQ(cell(m, {{"task", "p2p"}, {"controller", "PC"}}, "paper reduction [%]"), "4.651");
}

TEST(StudyFindings, AClaimWithoutTheRecordsItNeedsIsNotEvaluated) {
  TempDir dir("study-f5");
  StudyResult r = synthetic_study(dir.path());
  std::erase_if(r.cases, [](const CaseRecord& c) { return c.case_name == "TG-P"; });
  const StudyFindings f = evaluate_findings(StudyIndex(r));
  EXPECT_EQ(f.find(StudyClaim::PcCurrentsFeasible, "paper", TaskKind::P2P)->holds, std::nullopt);
  EXPECT_EQ(f.find(StudyClaim::DesignAndTuningLower, "paper", TaskKind::P2P)->holds, std::nullopt);
  // A contradiction found in the cases that exist still decides.
  EXPECT_EQ(f.find(StudyClaim::PcLowestIndex, "default", TaskKind::P2P)->holds, std::optional<bool>(false));
  write_study_outputs(r);
  const auto d = section(read_file(dir.path() / "findings.md"), "## (d)");
  EXPECT_TRUE(has_line(d, "- paper, p2p: **not evaluated**"));
}

TEST(StudyFigures, ConvergenceUsesALinearAxisUnlessTheCostsSpanMoreThanAFactorOfFive) {
  TempDir dir("study-fig");
  StudyResult r = synthetic_study(dir.path());
  StudyFigure lin = convergence_figure(StudyIndex(r));
  EXPECT_NE(lin.caption.find("Linear y axis"), std::string::npos) << lin.caption;
  r.tunings[0].history.front().best = 1e6;  // a diverged first batch
  StudyFigure log = convergence_figure(StudyIndex(r));
  EXPECT_NE(log.caption.find("logarithmic"), std::string::npos) << log.caption;
  EXPECT_EQ(xml_problem(log.svg), "");
}

TEST(StudyIndex, MaxFeasibleCurrentIsTheCurrentAtTheSpeedLimit) {
  const QuadParams q;
  EXPECT_NEAR(max_feasible_current(q), (7.5e-7 * 340.0 * 340.0 + 1e-9 * 340.0) / 4.3e-3, 1e-12);
  EXPECT_NEAR(max_feasible_current(q), 20.16, 0.01);
}

TEST(StudyIndex, ListsProfilesPaperFirstAndCasesInTableOrder) {
  TempDir dir("study-ix");
  StudyResult r = synthetic_study(dir.path());
  std::reverse(r.cases.begin(), r.cases.end());
  std::reverse(r.tunings.begin(), r.tunings.end());
  const StudyIndex ix(r);
  EXPECT_EQ(ix.profiles(), (std::vector<std::string>{"paper", "default"}));
  EXPECT_EQ(ix.cases(), study_case_names());
  EXPECT_EQ(ix.tasks(), (std::vector<TaskKind>{TaskKind::P2P, TaskKind::Helix}));
  EXPECT_EQ(ix.controllers().size(), 4u);
  EXPECT_EQ(ix.controllers().front(), ControllerKind::PC);
}

}  // namespace
}  // namespace quadtune
