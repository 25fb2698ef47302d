#include "dextwin/sim/core/format.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <limits>

namespace dextwin::sim {
namespace {

// The text reads back as the same double: an error message shows the exact value refused.
TEST(FormatNumber, ReadsBackAsTheSameDouble) {
  for (double v : {0.1, 0.14, -5.0, 1.0 / 3.0, 48655.23, 2.98e-8, 1e300, 5e-324, -0.0}) {
    const std::string text = formatNumber(v);
    double back = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), back);
    ASSERT_EQ(r.ec, std::errc()) << text;
    EXPECT_EQ(r.ptr, text.data() + text.size()) << text;
    EXPECT_EQ(back, v) << text;
    EXPECT_EQ(std::signbit(back), std::signbit(v)) << text;
  }
}

TEST(FormatNumber, IsTheShortestForm) {
  EXPECT_EQ(formatNumber(0.1), "0.1");
  EXPECT_EQ(formatNumber(-5.0), "-5");
  EXPECT_EQ(formatNumber(100.0), "100");
  EXPECT_EQ(formatNumber(1e-5), "1e-05");
  EXPECT_EQ(formatNumber(1.0 / 3.0), "0.3333333333333333");
}

TEST(FormatNumber, GivesAFloatsShortestFormAsAFloat) {
  EXPECT_EQ(formatNumber(0.1f), "0.1");
  EXPECT_EQ(formatNumber(170.0f), "170");
  EXPECT_EQ(formatNumber(static_cast<double>(0.1f)), "0.10000000149011612");
}

TEST(FormatNumber, RoundsDerivedQuantitiesToSignificantDigits) {
  EXPECT_EQ(formatNumber(1.0 / 3.0, 6), "0.333333");
  EXPECT_EQ(formatNumber(123456789.0, 6), "1.23457e+08");
  EXPECT_EQ(formatNumber(2.5, 6), "2.5");
}

TEST(FormatNumber, NamesNonFiniteValues) {
  EXPECT_EQ(formatNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(formatNumber(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(formatNumber(std::numeric_limits<double>::quiet_NaN()), "nan");
}

TEST(FormatVector, ListsTheComponents) {
  EXPECT_EQ(formatVector(Vec3(1, -0.5, 1e-5)), "(1, -0.5, 1e-05)");
  EXPECT_EQ(formatVector(Vec2(0.25, std::numeric_limits<double>::infinity())), "(0.25, inf)");
}

}  // namespace
}  // namespace dextwin::sim
