#pragma once
// The one guard every evaluation goes through: an evaluation that throws or returns a cost
// that is not finite gets the caller's penalty, a finite number an optimizer can compare, and
// says why. A batch never fails because one of its points did.
#include <cmath>
#include <exception>
#include <string>

#include "core/controllers/gain_vector.hpp"

namespace quadtune {

struct Guarded {
  enum Failure : unsigned char { None, NonFinite, Threw };
  double cost = 0.0;
  Failure failure = None;
  std::string what;  ///< empty unless failed
};

template <class F>
Guarded guarded(F&& evaluate, double penalty) noexcept {
  Guarded g;
  try {
    const double c = evaluate();
    if (std::isfinite(c)) {
      g.cost = c;
      return g;
    }
    g.failure = Guarded::NonFinite;
    g.what = "cost " + format_number(c);
  } catch (const std::exception& e) {
    g.failure = Guarded::Threw;
    g.what = e.what();
  } catch (...) {
    g.failure = Guarded::Threw;
    g.what = "unknown exception";
  }
  g.cost = penalty;
  return g;
}

}  // namespace quadtune
