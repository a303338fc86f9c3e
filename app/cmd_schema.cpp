// quadtune schema (hidden): the generated key tables of docs/jobs.md (tuner/jobs/job_docs.hpp).
//   quadtune schema --markdown          prints every table
//   quadtune schema --update FILE       rewrites FILE's marked blocks in place
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/command_registry.hpp"
#include "tuner/jobs/job_docs.hpp"

namespace quadtune::app {
namespace {

struct SchemaFlags {
  bool markdown = false;
  std::string update;
};

int run_schema(const SchemaFlags& f) {
  if (!f.update.empty()) {
    std::ifstream in(f.update, std::ios::binary);
    if (!in) throw UsageError("--update = " + f.update + ": cannot read it");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text;
    try {
      text = update_job_doc_tables(ss.str());
    } catch (const std::invalid_argument& e) {
      throw UsageError(f.update + ": " + e.what());
    }
    std::ofstream out(f.update, std::ios::binary);
    out << text;
    if (!out) throw UsageError("--update = " + f.update + ": cannot write it");
    std::cerr << "quadtune schema: updated " << f.update << "\n";
    return 0;
  }
  for (const auto& [name, table] : job_doc_tables())
    std::cout << "<!-- schema:" << name << " -->\n" << table << "<!-- /schema:" << name << " -->\n\n";
  return 0;
}

CommandRegistrar register_schema(95, [](Command& root, int& exit_code) {
  auto f = std::make_shared<SchemaFlags>();
  Command* cmd = root.add_subcommand("schema", "The job-file key tables of docs/jobs.md");
  cmd->group("");  // hidden: a developer tool
  cmd->add_flag("--markdown", f->markdown, "print the generated tables (the default)");
  cmd->add_option("--update", f->update, "rewrite the marked tables of this file (docs/jobs.md)");
  cmd->callback([f, &exit_code] { exit_code = run_schema(*f); });
});

}  // namespace
}  // namespace quadtune::app
