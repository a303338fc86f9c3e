// Latin hypercube (docs/robust.md#sampling): one point per stratum in every column,
// determinism from the seed, columns independent of how many there are.
#include "tuner/optimizers/latin_hypercube.hpp"

#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace quadtune {
namespace {

LatinHypercube design(std::size_t n, std::size_t d, std::uint64_t seed) {
  LatinHypercubeOptions o;
  o.samples = n;
  o.dimensions = d;
  o.seed = seed;
  return LatinHypercube(o);
}

TEST(LatinHypercube, EachColumnHasOnePointPerStratum) {
  for (std::size_t n : {1u, 2u, 3u, 7u, 8u, 16u, 1000u}) {
    const LatinHypercube lh = design(n, 5, 42);
    ASSERT_EQ(lh.samples(), n);
    ASSERT_EQ(lh.dimensions(), 5u);
    ASSERT_EQ(lh.data().size(), n * 5);
    for (std::size_t d = 0; d < 5; ++d) {
      std::vector<int> hits(n, 0);
      for (std::size_t i = 0; i < n; ++i) {
        const double x = lh(i, d);
        ASSERT_GE(x, 0.0);
        ASSERT_LT(x, 1.0);
        ++hits[static_cast<std::size_t>(x * static_cast<double>(n))];
      }
      for (std::size_t k = 0; k < n; ++k) EXPECT_EQ(hits[k], 1) << "n " << n << " d " << d;
    }
  }
}

TEST(LatinHypercube, SameSeedSameDesignOtherSeedDifferent) {
  const LatinHypercube a = design(32, 4, 9);
  const LatinHypercube b = design(32, 4, 9);
  EXPECT_EQ(a.data(), b.data());
  const LatinHypercube c = design(32, 4, 10);
  EXPECT_NE(a.data(), c.data());
  // A column's values depend on its index and the seed only.
  const LatinHypercube wider = design(32, 6, 9);
  for (std::size_t i = 0; i < 32; ++i)
    for (std::size_t d = 0; d < 4; ++d) EXPECT_EQ(wider(i, d), a(i, d));
  // Columns are not copies of each other.
  bool differ = false;
  for (std::size_t i = 0; i < 32; ++i) differ = differ || a(i, 0) != a(i, 1);
  EXPECT_TRUE(differ);
  const auto row = a.row(3);
  ASSERT_EQ(row.size(), 4u);
  EXPECT_EQ(row[2], a(3, 2));
}

TEST(LatinHypercube, ValidateNamesTheKey) {
  LatinHypercubeOptions o;
  EXPECT_FALSE(o.validate());
  o.samples = 0;
  EXPECT_EQ(o.validate().value_or(""), "uncertainty.samples = 0: must be >= 1");
  EXPECT_THROW(LatinHypercube{o}, std::invalid_argument);
  o.samples = 4;
  o.dimensions = 0;
  EXPECT_EQ(o.validate().value_or(""), "uncertainty.dimensions = 0: must be >= 1");
}

}  // namespace
}  // namespace quadtune
