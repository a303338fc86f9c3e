#pragma once
// The integration methods a simulation may choose (docs/model.md#4-simulation). Each method lives in its own
// header (bs3.hpp, rk4.hpp, dp45.hpp) as a template over a fixed-size state, so that a
// step allocates nothing.
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace quadtune {

template <int N>
using StateVec = Eigen::Matrix<double, N, 1>;

enum class IntegratorMethod { BS3, RK4, DP45 };

/// "bs3" | "rk4" | "dp45"; integrator_table() (core/enums.hpp) parses them.
std::string_view integrator_name(IntegratorMethod m);

}  // namespace quadtune
