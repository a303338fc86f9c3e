#pragma once
#include <stdexcept>

namespace quadtune {

/// A bad job file: "<file>:<line>:<column>: <key>: <problem>".
struct JobError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace quadtune
