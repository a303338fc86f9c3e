#pragma once
// Chooses an optimizer by name: "csa" (or "cuckoo") for cuckoo search, or one of the NLopt
// algorithm names of nlopt_algorithm_names() ("GN_DIRECT_L", "LN_SBPLX"...),
// case-insensitive.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tuner/cuckoo_search.hpp"
#include "tuner/nlopt_optimizer.hpp"
#include "tuner/optimizer.hpp"

namespace quadtune {

struct OptimizerOptions {
  std::uint64_t seed = 1;  ///< the run's seed: the result is a function of it alone
  CuckooOptions cuckoo;
  NloptOptions nlopt;

  /// Validates both option sets (whichever algorithm is chosen).
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// "csa", "cuckoo", then the NLopt names.
[[nodiscard]] std::vector<std::string> optimizer_names();

/// Throws std::invalid_argument for an unknown name ("algorithm = foo: expected one of csa,
/// cuckoo, GN_DIRECT, ...") or invalid options (their validate() message).
[[nodiscard]] std::unique_ptr<Optimizer> make_optimizer(const std::string& algorithm,
                                                        const OptimizerOptions& options);

}  // namespace quadtune
