#include "tuner/optimizer_factory.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

#include "core/join.hpp"

namespace quadtune {

std::optional<std::string> OptimizerOptions::validate() const {
  if (auto err = cuckoo.validate()) return err;
  return nlopt.validate();
}

std::vector<std::string> optimizer_names() {
  std::vector<std::string> names{"csa", "cuckoo"};
  const auto& nl = nlopt_algorithm_names();
  names.insert(names.end(), nl.begin(), nl.end());
  return names;
}

std::unique_ptr<Optimizer> make_optimizer(const std::string& algorithm,
                                          const OptimizerOptions& options) {
  std::string lower = algorithm;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower == "csa" || lower == "cuckoo") return std::make_unique<CuckooSearch>(options.cuckoo, options.seed);
  std::string upper = algorithm;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const auto& nl = nlopt_algorithm_names();
  if (std::find(nl.begin(), nl.end(), upper) != nl.end())
    return std::make_unique<NloptOptimizer>(upper, options.nlopt, options.seed);
  throw std::invalid_argument("algorithm = " + algorithm + ": expected one of " +
                              join(optimizer_names()));
}

}  // namespace quadtune
