#include "tuner/jobs/job_schema.hpp"

#include "core/enums.hpp"

namespace quadtune {

const schema::Schema<JobSpec>& job_schema() {
  using namespace schema;
  using J = JobSpec;
  auto table = [](std::string_view key, std::string_view type, std::string_view doc) {
    return custom<J>(key, type, "", "", "", doc);
  };
  static const Schema<J> s{
      "",
      {
          text("name", &J::name, "names the run in logs and outputs").docs("the file's stem"),
          integer("seed", &J::seed, at_least(0),
                  "the optimizer's seed; the result is a function of it (and the job) alone"),
          custom<J>("output", "string", "`runs/<name>`", "", "",
                    "output directory, relative to the working directory; `--out` overrides"),
          number("checkpoint_seconds", &J::checkpoint_seconds, non_negative(), "s",
                 "checkpoints follow the first batch, then the first batch to end this long after "
                 "the last checkpoint (0: every batch); a stop always checkpoints"),
          integer("checkpoint_every", &J::checkpoint_every, at_least(0),
                  "also checkpoint after this many batches, if sooner (0: by time alone)"),
          table("vehicle", "table", "the nominal vehicle (optional)"),
          table("controller", "table", "the controller and its free gains (required)"),
          table("task", "table", "the reference"),
          table("cost", "table", "the cost index"),
          table("simulation", "table", "solver, step and divergence rule"),
          table("scenarios", "array of tables", "what the objective averages"),
          table("uncertainty", "table", "what the true plant may be (optional)"),
          table("objective", "table", "how a candidate's cases become one cost (optional)"),
          table("constraints", "table", "Theorem 1 and per-run limits (optional)"),
          table("validation", "table", "the held-out check after tuning (optional)"),
          table("optimizer", "table", "the algorithm and its options"),
          table("budget", "table", "when the run stops (required)"),
      },
      {}};
  return s;
}

const schema::Schema<ControllerTable>& controller_table_schema() {
  using namespace schema;
  using C = ControllerTable;
  static const Schema<C> s{
      "controller",
      {
          enumeration("kind", &C::kind, &controller_kind_table, "the controller").mandatory(),
          text("base_gains", &C::base_gains,
               "the gain set the search starts from and that fixes the gains not tuned; a path is "
               "relative to the job file's folder")
              .docs("", "`\"paper\"` or a path"),
          custom<C>("free", "array of gain names", "all", "", "",
                    "the gains the optimizer moves (names in docs/gains.md)"),
          number("bounds_factor", &C::bounds_factor, {Bound{1.0, false}, std::nullopt, true, {}}, "",
                 "default bounds `[g0 / f, f g0]` around each base gain `g0`"),
          enumeration("scale", &C::scale, &scale_table, "how the unit cube maps to the bounds"),
          custom<C>("bounds", "table", "", "`name = [lower, upper]`, lower >= 0", "",
                    "`[controller.bounds]`: explicit bounds for some free gains (a zero lower "
                    "bound makes that gain linear)"),
          custom<C>("options", "table", "", "", "",
                    "`[controller.options]`: shared by all four controllers (below)"),
      },
      {}};
  return s;
}

}  // namespace quadtune
