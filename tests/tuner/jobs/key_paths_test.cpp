// Every documented job-file key, given a value of the wrong type, is refused with a message
// that names the file, the line and the key path exactly as the file writes it
// (`optimizer.nests`, `scenarios[0].noise_variance`, `controller.options.tilt_limit`). The test
// walks the schema tables themselves, so a key added to a schema is covered without a new line
// here.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/controller.hpp"
#include "core/cost.hpp"
#include "core/params.hpp"
#include "core/scenario_schema.hpp"
#include "core/schema.hpp"
#include "tuner/optimizers/cma_es.hpp"
#include "tuner/robust/constraints.hpp"
#include "tuner/optimizers/cuckoo_search.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/job_error.hpp"
#include "tuner/jobs/job_schema.hpp"
#include "tuner/optimizers/nlopt_optimizer.hpp"
#include "tuner/robust/robust_aggregate.hpp"
#include "tuner/optimizers/stop_criteria.hpp"
#include "tuner/robust/uncertainty_set.hpp"

namespace quadtune {
namespace {

struct Key {
  std::string key;
  schema::Type type;
};

template <class S>
std::vector<Key> keys_of(const schema::Schema<S>& s) {
  std::vector<Key> out;
  for (const auto& f : s.fields)
    if (f.in_file && f.type != schema::Type::Custom) out.push_back({std::string(f.key), f.type});
  return out;
}

/// A value of another TOML type than the key takes.
std::string wrong_value(schema::Type t) {
  switch (t) {
    case schema::Type::String:
    case schema::Type::Enum: return "1";
    default: return "\"x\"";
  }
}

/// Where a section's keys go in a minimal valid job, and what else that table needs.
struct Section {
  std::string header;    ///< the table's header line(s), "" for the top level
  std::string needs;     ///< lines the table needs besides the key under test
  std::string path;      ///< the key path prefix the messages must use
  std::vector<Key> keys;
};

std::vector<Section> sections() {
  return {
      {"", "", "", keys_of(job_schema())},
      {"[vehicle]", "", "vehicle.", keys_of(quad_params_schema())},
      {"[controller]", "kind = \"pc\"", "controller.", keys_of(controller_table_schema())},
      {"[controller.options]", "", "controller.options.", keys_of(controller_options_schema())},
      {"[task]", "", "task.", keys_of(task_schema())},
      {"[cost]", "", "cost.", keys_of(cost_options_schema())},
      {"[simulation]", "", "simulation.", keys_of(simulation_schema())},
      {"[[scenarios]]", "", "scenarios[0].", keys_of(scenario_entry_schema())},
      {"[uncertainty]", "samples = 4", "uncertainty.", keys_of(uncertainty_schema())},
      {"[objective]", "", "objective.", keys_of(aggregate_options_schema())},
      {"[constraints]", "", "constraints.", keys_of(constraint_options_schema())},
      {"[validation]", "", "validation.", keys_of(validation_options_schema())},
      {"[optimizer]", "algorithm = \"csa\"", "optimizer.", keys_of(cuckoo_options_schema())},
      {"[optimizer]", "algorithm = \"cmaes\"", "optimizer.", keys_of(cmaes_options_schema())},
      {"[optimizer]", "algorithm = \"LN_SBPLX\"", "optimizer.", keys_of(nlopt_options_schema())},
      {"[budget]", "", "budget.", keys_of(stop_criteria_schema())},
  };
}

TEST(KeyPaths, EveryDocumentedKeyWithAValueOfTheWrongTypeIsNamedAsTheFileWritesIt) {
  int checked = 0;
  for (const Section& sec : sections()) {
    ASSERT_FALSE(sec.keys.empty()) << sec.path;
    for (const Key& k : sec.keys) {
      // The key under test on line 1 (top level) or right under its table's header; the
      // rest of a minimal job after it.
      std::string text;
      int line = 1;
      if (!sec.header.empty()) {
        text += sec.header + "\n";
        ++line;
        if (!sec.needs.empty() && k.key + " = " != sec.needs.substr(0, k.key.size() + 3)) {
          text += sec.needs + "\n";
          ++line;
        }
      }
      text += k.key + " = " + wrong_value(k.type) + "\n";
      if (sec.header != "[controller]") text += "[controller]\nkind = \"pc\"\n";
      if (sec.header != "[budget]") text += "[budget]\nmax_evaluations = 100\n";
      std::string message = "(no error)";
      try {
        (void)parse_job_text(text, "j.toml", ".");
      } catch (const JobError& e) {
        message = e.what();
      }
      const std::string where = "j.toml:" + std::to_string(line) + ":";
      const std::string path = sec.path + k.key;
      SCOPED_TRACE(text);
      EXPECT_EQ(message.rfind(where, 0), 0u) << message;
      EXPECT_NE(message.find(" " + path + ":"), std::string::npos)
          << "expected the key path '" << path << "' in: " << message;
      ++checked;
    }
  }
  EXPECT_GE(checked, 90) << "the walk must cover the documented keys (98 when written)";
}

}  // namespace
}  // namespace quadtune
