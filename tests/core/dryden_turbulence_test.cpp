// Dryden turbulence (docs/robust.md#dryden-turbulence): parameters from the specification's
// formulas, the sampled series against the spectrum's variance and autocorrelation,
// determinism from the seed, no allocation per step, and every lane of the lane form equal to
// the scalar run of its options bit for bit.
#include "core/dryden_turbulence.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "counting_allocator.hpp"

namespace quadtune {
namespace {

struct Series {
  std::vector<double> c[3];
};

Series run(const DrydenOptions& o, std::size_t n) {
  DrydenTurbulence t(o);
  Series s;
  for (auto& v : s.c) v.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    for (int i = 0; i < 3; ++i) s.c[i].push_back(t.gust_wind_axes()[i]);
    t.step();
  }
  return s;
}

// The process mean is zero by construction, so the estimators use it rather than the sample
// mean (which would bias the long-lag autocorrelation of the slow u component).
double variance(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v * v;
  return s / static_cast<double>(x.size());
}

double autocorrelation(const std::vector<double>& x, std::size_t lag) {
  double num = 0.0;
  for (std::size_t i = 0; i + lag < x.size(); ++i) num += x[i] * x[i + lag];
  return num / static_cast<double>(x.size() - lag) / variance(x);
}

double first_order_rho(double V, double L, double tau) { return std::exp(-V * tau / L); }
double second_order_rho(double V, double L, double tau) {
  return (1.0 - V * tau / (2.0 * L)) * std::exp(-V * tau / L);
}

DrydenOptions moderate() {
  DrydenOptions o;
  o.w20 = 7.72;  // 15 kt: the specification's "light" low-altitude turbulence
  o.altitude = 10.0;
  o.airspeed = 10.0;
  return o;
}

TEST(Dryden, ParametersFollowTheLowAltitudeFormulas) {
  // Reference values computed independently from the ft formulas (python, math only).
  const DrydenParameters p = dryden_parameters(moderate());
  EXPECT_NEAR(p.L_u, 67.365951224315, 1e-9);
  EXPECT_DOUBLE_EQ(p.L_v, p.L_u);
  EXPECT_DOUBLE_EQ(p.L_w, 10.0);
  EXPECT_NEAR(p.sigma_w, 0.772, 1e-12);
  EXPECT_NEAR(p.sigma_u, 1.4580221301466363, 1e-12);
  EXPECT_DOUBLE_EQ(p.sigma_v, p.sigma_u);
}

TEST(Dryden, FloorsRaiseLowAltitudeAndAirspeed) {
  DrydenOptions o = moderate();
  o.altitude = 0.5;
  o.airspeed = 0.0;
  const DrydenParameters p = dryden_parameters(o);
  EXPECT_DOUBLE_EQ(p.altitude, 3.048);
  EXPECT_DOUBLE_EQ(p.airspeed, 1.0);
  EXPECT_NEAR(p.L_u, 23.05480061160221, 1e-9);
  EXPECT_NEAR(p.sigma_u / p.sigma_w, 1.9629781673305167, 1e-12);
}

TEST(Dryden, ValidateNamesTheKey) {
  DrydenOptions o;
  EXPECT_FALSE(o.validate());
  o.w20 = -1.0;
  EXPECT_EQ(o.validate().value_or(""), "wind.turbulence.w20 = -1: must be finite and >= 0");
  EXPECT_THROW(DrydenTurbulence{o}, std::invalid_argument);
  o = DrydenOptions{};
  o.altitude = 400.0;
  ASSERT_TRUE(o.validate());
  EXPECT_NE(o.validate()->find("wind.turbulence.altitude = 400"), std::string::npos);
  o = DrydenOptions{};
  o.key = "scenario.turbulence";
  o.dt = 0.0;
  EXPECT_EQ(o.validate().value_or(""), "scenario.turbulence.dt = 0: must be finite and > 0");
  o = DrydenOptions{};
  o.airspeed_floor = 0.0;
  EXPECT_TRUE(o.validate());
}

// 1e6 samples at 0.1 s cover 1e5 s, about 15,000 time constants of u (6.7 s); the sample
// variance then has a relative standard deviation of about 1.2 % (u, v) and 0.5 % (w), so
// 6 % is over four standard deviations. The autocorrelations' errors are below 0.01.
TEST(Dryden, VarianceAndAutocorrelationMatchTheSpectrum) {
  DrydenOptions o = moderate();
  o.dt = 0.1;
  o.seed = 7;
  const Series s = run(o, 1'000'000);
  const DrydenParameters p = dryden_parameters(o);
  const double sigma[3] = {p.sigma_u, p.sigma_v, p.sigma_w};
  const double L[3] = {p.L_u, p.L_v, p.L_w};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(variance(s.c[i]) / (sigma[i] * sigma[i]), 1.0, 0.06) << "component " << i;
    for (double f : {0.5, 1.0, 2.0}) {
      const double tau = f * L[i] / p.airspeed;
      const auto lag = static_cast<std::size_t>(std::lround(tau / o.dt));
      const double tau_grid = static_cast<double>(lag) * o.dt;
      const double expected = i == 0 ? first_order_rho(p.airspeed, L[i], tau_grid)
                                     : second_order_rho(p.airspeed, L[i], tau_grid);
      EXPECT_NEAR(autocorrelation(s.c[i], lag), expected, 0.03)
          << "component " << i << " lag " << tau_grid << " s";
    }
  }
  // The three components are independent processes.
  double uw = 0.0, uv = 0.0;
  for (std::size_t k = 0; k < s.c[0].size(); ++k) {
    uw += s.c[0][k] * s.c[2][k];
    uv += s.c[0][k] * s.c[1][k];
  }
  const double n = static_cast<double>(s.c[0].size());
  EXPECT_LT(std::abs(uw / n) / (p.sigma_u * p.sigma_w), 0.03);
  EXPECT_LT(std::abs(uv / n) / (p.sigma_u * p.sigma_v), 0.03);
}

// The spectrum itself: Welch's estimate (Hann window, 1024-sample segments, 976 of them, so a
// relative standard error near 1/sqrt(976) = 3 %) against the Dryden spectra in temporal form,
// two-sided in Hz, with Omega = 2 pi f / V:
//   S_u(f) = 2 sigma^2 (L/V) / (1 + (2 pi f L/V)^2)
//   S_w(f) = sigma^2 (L/V) (1 + 3 (2 pi f L/V)^2) / (1 + (2 pi f L/V)^2)^2
// At 0.5 Hz, a tenth of the 5 Hz Nyquist frequency, aliasing adds under 1 %.
TEST(Dryden, PowerSpectrumMatchesDryden) {
  DrydenOptions o = moderate();
  o.dt = 0.1;
  o.seed = 21;
  const std::size_t M = 1024, segments = 976;
  const Series s = run(o, M * segments);
  const DrydenParameters p = dryden_parameters(o);
  std::vector<double> hann(M);
  double w2 = 0.0;
  for (std::size_t n = 0; n < M; ++n) {
    hann[n] = 0.5 - 0.5 * std::cos(2.0 * kPi * static_cast<double>(n) / static_cast<double>(M));
    w2 += hann[n] * hann[n];
  }
  const double sigma[3] = {p.sigma_u, p.sigma_v, p.sigma_w};
  const double L[3] = {p.L_u, p.L_v, p.L_w};
  for (int i = 0; i < 3; ++i) {
    for (double f_want : {0.01, 0.1, 0.5}) {
      const double bin = std::round(f_want * static_cast<double>(M) * o.dt);
      const double f = bin / (static_cast<double>(M) * o.dt);
      double estimate = 0.0;
      for (std::size_t seg = 0; seg < segments; ++seg) {
        double re = 0.0, im = 0.0;
        for (std::size_t n = 0; n < M; ++n) {
          const double phase = 2.0 * kPi * bin * static_cast<double>(n) / static_cast<double>(M);
          const double x = hann[n] * s.c[i][seg * M + n];
          re += x * std::cos(phase);
          im -= x * std::sin(phase);
        }
        estimate += o.dt / w2 * (re * re + im * im);
      }
      estimate /= static_cast<double>(segments);
      const double T = L[i] / p.airspeed, a = 2.0 * kPi * f * T;
      const double model = i == 0 ? 2.0 * sigma[i] * sigma[i] * T / (1.0 + a * a)
                                  : sigma[i] * sigma[i] * T * (1.0 + 3.0 * a * a) /
                                        ((1.0 + a * a) * (1.0 + a * a));
      EXPECT_NEAR(estimate / model, 1.0, 0.15) << "component " << i << " f " << f << " Hz";
    }
  }
}

// The discretisation is exact: a step longer than w's time constant (1 s) and the 1 ms step
// of the simulation both keep the stationary variance and the one-step correlation.
TEST(Dryden, ExactAtCoarseAndFineSteps) {
  {
    DrydenOptions o = moderate();
    o.dt = 0.5;
    o.seed = 11;
    const Series s = run(o, 400'000);
    const DrydenParameters p = dryden_parameters(o);
    EXPECT_NEAR(variance(s.c[2]) / (p.sigma_w * p.sigma_w), 1.0, 0.03);
    EXPECT_NEAR(autocorrelation(s.c[2], 1), second_order_rho(p.airspeed, p.L_w, 0.5), 0.01);
    EXPECT_NEAR(autocorrelation(s.c[0], 1), first_order_rho(p.airspeed, p.L_u, 0.5), 0.01);
  }
  {
    // Fast turbulence (floor altitude, 20 m/s: tau_w = 0.15 s, tau_u = 1.15 s) so that
    // 2e6 steps of 1 ms hold many time constants.
    DrydenOptions o;
    o.w20 = 10.0;
    o.altitude = 3.048;
    o.airspeed = 20.0;
    o.dt = 1e-3;
    o.seed = 12;
    const Series s = run(o, 2'000'000);
    const DrydenParameters p = dryden_parameters(o);
    EXPECT_NEAR(variance(s.c[0]) / (p.sigma_u * p.sigma_u), 1.0, 0.15);
    EXPECT_NEAR(variance(s.c[2]) / (p.sigma_w * p.sigma_w), 1.0, 0.06);
    EXPECT_NEAR(autocorrelation(s.c[2], 150), second_order_rho(p.airspeed, p.L_w, 0.15), 0.04);
  }
}

TEST(Dryden, SameSeedSameSeriesOtherSeedDifferent) {
  DrydenOptions o = moderate();
  o.seed = 3;
  const Series a = run(o, 2000);
  const Series b = run(o, 2000);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(a.c[i], b.c[i]);
  o.seed = 4;
  const Series c = run(o, 2000);
  for (int i = 0; i < 3; ++i) EXPECT_NE(a.c[i], c.c[i]);

  DrydenTurbulence t(moderate());
  const Vec3 first = t.gust_I();
  for (int k = 0; k < 100; ++k) t.step();
  EXPECT_EQ(t.index(), 100u);
  t.reset();
  EXPECT_EQ(t.index(), 0u);
  EXPECT_EQ(t.gust_I(), first);
}

TEST(Dryden, InertialFrameFollowsTheHeading) {
  DrydenOptions o = moderate();
  o.heading = kPi / 2.0;  // mean wind blowing toward +y
  DrydenTurbulence t(o);
  for (int k = 0; k < 50; ++k) {
    const Vec3& uvw = t.gust_wind_axes();
    const Vec3& g = t.gust_I();
    EXPECT_NEAR(g.x(), -uvw.y(), 1e-12);
    EXPECT_NEAR(g.y(), uvw.x(), 1e-12);
    EXPECT_EQ(g.z(), uvw.z());
    t.step();
  }
}

TEST(Dryden, CalmAirGivesNoGust) {
  DrydenOptions o;
  o.w20 = 0.0;
  DrydenTurbulence t(o);
  for (int k = 0; k < 100; ++k) {
    EXPECT_EQ(t.gust_I(), Vec3::Zero());
    t.step();
  }
}

// Eight runs as different as a batch can make them: seeds, intensities (calm air in two lanes),
// altitudes (one below the floor), airspeeds (hover, raised to the floor), headings, steps.
DrydenOptions lane_options(int i) {
  const double w20[8] = {7.72, 0.0, 3.0, 12.0, 1.5, 20.0, 5.0, 0.0};
  const double altitude[8] = {10.0, 5.0, 1.0, 50.0, 300.0, 3.048, 20.0, 8.0};
  const double airspeed[8] = {10.0, 2.0, 0.0, 25.0, 0.5, 40.0, 3.0, 7.0};
  const double heading[8] = {0.0, 1.0, -2.5, kPi / 2.0, 3.0, -0.3, 6.0, 0.7};
  DrydenOptions o;
  o.w20 = w20[i];
  o.altitude = altitude[i];
  o.airspeed = airspeed[i];
  o.heading = heading[i];
  o.dt = i % 3 == 0 ? 1e-3 : (i % 3 == 1 ? 1e-2 : 0.1);
  o.seed = derive_seed(77, {static_cast<std::uint64_t>(i)});
  return o;
}

template <int W>
void expect_lanes_equal_scalar_runs() {
  DrydenOptions options[W];
  std::vector<DrydenTurbulence> scalar;
  for (int i = 0; i < W; ++i) {
    options[i] = lane_options(i);
    scalar.emplace_back(options[i]);
  }
  DrydenTurbulenceOf<Lanes<W>> lanes(options);
  for (int i = 0; i < W; ++i) {
    EXPECT_EQ(lanes.parameters(i).L_u, scalar[i].parameters().L_u);
    EXPECT_EQ(lanes.parameters(i).sigma_w, scalar[i].parameters().sigma_w);
  }
  auto same = [](double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); };
  long mismatches = 0;
  auto compare = [&] {
    for (int i = 0; i < W; ++i)
      for (int c = 0; c < 3; ++c)
        mismatches += !same(lanes.gust_I()[c][i], scalar[i].gust_I()[c]) +
                      !same(lanes.gust_wind_axes()[c][i], scalar[i].gust_wind_axes()[c]);
  };
  compare();
  for (int k = 0; k < 3000; ++k) {
    lanes.step();
    for (auto& t : scalar) t.step();
    compare();
  }
  EXPECT_EQ(lanes.index(), 3000u);
  lanes.reset();
  for (auto& t : scalar) t.reset();
  compare();
  for (int k = 0; k < 101; ++k) {
    lanes.step();
    for (auto& t : scalar) t.step();
    compare();
  }
  EXPECT_EQ(mismatches, 0) << "W = " << W;
  // The calm lane is calm in the lanes too.
  EXPECT_EQ(lanes.gust_I()[0][1], 0.0);
  EXPECT_NE(lanes.gust_I()[0][0], 0.0);
}

TEST(Dryden, EveryLaneEqualsTheScalarRunOfItsOptions) {
  expect_lanes_equal_scalar_runs<2>();
  expect_lanes_equal_scalar_runs<4>();
  expect_lanes_equal_scalar_runs<8>();
}

TEST(Dryden, LaneConstructorNamesTheUnusableLanesKey) {
  DrydenOptions options[4] = {lane_options(0), lane_options(1), lane_options(2), lane_options(3)};
  options[2].key = "scenarios[2].turbulence";
  options[2].w20 = -1.0;
  try {
    DrydenTurbulenceOf<Lanes<4>> lanes(options);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "scenarios[2].turbulence.w20 = -1: must be finite and >= 0");
  }
}

TEST(Dryden, StepDoesNotAllocate) {
  DrydenTurbulence t(moderate());
  const long before = g_allocations.load();
  double sum = 0.0;
  for (int k = 0; k < 10000; ++k) {
    t.step();
    sum += t.gust_I().norm();
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace quadtune
