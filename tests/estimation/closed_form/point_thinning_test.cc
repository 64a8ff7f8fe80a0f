// SpreadPoints (estimation/closed_form/point_thinning.h): a 24 x 17 board's
// corners, listed row by row or column by column, thinned to 24 that span
// the board in both directions (never one row or column), in list order.
#include "estimation/closed_form/point_thinning.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <gtest/gtest.h>

namespace activecal {
namespace {

constexpr int kCols = 24, kRows = 17;
constexpr size_t kKept = 24;
// The kept corners must reach this fraction of the board's extent in u and
// in v (a grid of 24 cells over it puts them within a cell of each border).
constexpr double kMinSpan = 0.7;

// A slightly tilted board in the image, corner id = row * kCols + col.
std::vector<PointObservation> Board(bool column_major) {
  std::vector<PointObservation> out;
  for (int a = 0; a < (column_major ? kCols : kRows); ++a) {
    for (int b = 0; b < (column_major ? kRows : kCols); ++b) {
      const int row = column_major ? b : a, col = column_major ? a : b;
      PointObservation p;
      p.id = row * kCols + col;
      p.uv = Eigen::Vector2d(300.0 + 40.0 * col + 3.0 * row, 200.0 + 38.0 * row - 2.0 * col + 0.01 * col * row);
      out.push_back(p);
    }
  }
  return out;
}

void ExpectSpread(const std::vector<PointObservation>& all, const std::vector<PointObservation>& kept) {
  ASSERT_LE(kept.size(), kKept);
  ASSERT_GE(kept.size(), kKept - 4) << "cells left empty must give their places to other points";
  std::set<int> rows, cols;
  for (const PointObservation& p : kept) {
    rows.insert(p.id / kCols);
    cols.insert(p.id % kCols);
  }
  EXPECT_GE(rows.size(), 3u) << "the kept corners lie on too few rows";
  EXPECT_GE(cols.size(), 3u) << "the kept corners lie on too few columns";
  EXPECT_GE((*rows.rbegin() - *rows.begin()) / double(kRows - 1), kMinSpan);
  EXPECT_GE((*cols.rbegin() - *cols.begin()) / double(kCols - 1), kMinSpan);
  // In the list's order, each point once.
  size_t at = 0;
  for (const PointObservation& p : kept) {
    while (at < all.size() && all[at].id != p.id) ++at;
    ASSERT_LT(at, all.size()) << "point " << p.id << " out of order or repeated";
    ++at;
  }
}

TEST(SpreadPoints, RowMajorBoard) {
  const auto all = Board(false);
  ExpectSpread(all, SpreadPoints(all, kKept));
}

TEST(SpreadPoints, ColumnMajorBoard) {
  // 408 / 24 = 17 = the column length: a stride over this list would keep
  // one row of the board only.
  const auto all = Board(true);
  ExpectSpread(all, SpreadPoints(all, kKept));
}

TEST(SpreadPoints, FewPointsAreKeptAsTheyAre) {
  auto all = Board(false);
  all.resize(10);
  const auto kept = SpreadPoints(all, kKept);
  ASSERT_EQ(kept.size(), all.size());
  for (size_t i = 0; i < all.size(); ++i) EXPECT_EQ(kept[i].id, all[i].id);
}

TEST(SpreadPoints, PointsOnOneLineAndNonFiniteOnesDoNotBreakIt) {
  std::vector<PointObservation> line;
  for (int i = 0; i < 100; ++i) {
    PointObservation p;
    p.id = i;
    p.uv = Eigen::Vector2d(10.0 * i, 50.0);
    line.push_back(p);
  }
  line[5].uv.x() = std::nan("");
  const auto kept = SpreadPoints(line, kKept);
  EXPECT_EQ(kept.size(), kKept);
  int lo = 1000, hi = -1;
  for (const PointObservation& p : kept) {
    lo = std::min(lo, p.id);
    hi = std::max(hi, p.id);
  }
  EXPECT_LE(lo, 5);
  EXPECT_GE(hi, 94);
}

}  // namespace
}  // namespace activecal
