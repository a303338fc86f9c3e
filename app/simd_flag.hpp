#pragma once
// `--simd TARGET` of the commands that evaluate many runs (tune, validate, reproduce, serve):
// which instruction set the lane path uses (docs/model.md#simulations-in-lanes), or `off` for
// the scalar path. Results are the same bit for bit whatever it says; only the speed changes.
#include <memory>
#include <string>

#include "app/cli.hpp"

namespace quadtune::app {

/// Adds --simd to `cmd`, storing its value in *value (default "auto").
void add_simd_flag(Command* cmd, std::string* value);

/// Applies a --simd value; UsageError (exit 2) for an unknown name or a target the machine
/// lacks.
void apply_simd_flag(const std::string& value);

}  // namespace quadtune::app
