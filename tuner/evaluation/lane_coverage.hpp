#pragma once
// Which of a job's cases run outside the SIMD lanes, and why. A setup the lanes refuse
// (lanes_unsupported: an effect or solver the lane path lacks) runs one run at a time, 2-7x
// slower than in lanes, with the same results; a user planning an overnight run should hear
// that from `tune --dry-run`, the first progress line and tune.log rather than find it out.
// One report for any job, built from the lanes' own reasons, so a new refusal (or one that
// goes away) needs no change here.
#include <string>
#include <vector>

namespace quadtune {

class CaseSet;
struct JobSpec;

/// One sentence per job scenario whose cases run outside the lanes, e.g.
/// `scenario "check" (8 cases) runs one run at a time, outside the SIMD lanes: the adaptive DP45
/// solver steps each run alone`, or a
/// single sentence for every case under `--simd off`. Empty when every case runs in lanes.
/// `cases` is the job's tuning case set (its scenarios are the job's, in order).
[[nodiscard]] std::vector<std::string> outside_lanes(const CaseSet& cases, const JobSpec& job);

}  // namespace quadtune
