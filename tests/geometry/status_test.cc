// Tests for geometry/status.h: Status and StatusOr.
#include "geometry/status.h"

#include <memory>
#include <string>

#include <gtest/gtest.h>

namespace activecal {
namespace {

StatusOr<int> ParsePositive(int x) {
  if (x <= 0) return Status::Error("observations[3].joints: not positive");
  return x;
}

TEST(Status, OkAndError) {
  EXPECT_TRUE(Status().ok());
  EXPECT_TRUE(Status::Ok().ok());
  EXPECT_TRUE(Status::Ok().message().empty());
  const Status e = Status::Error("dataset.yaml: camera.focal_length: missing");
  EXPECT_FALSE(e.ok());
  EXPECT_EQ(e.message(), "dataset.yaml: camera.focal_length: missing");
}

TEST(StatusOr, ValueOrError) {
  const StatusOr<int> good = ParsePositive(3);
  ASSERT_TRUE(good.ok());
  EXPECT_TRUE(good.status().ok());
  EXPECT_EQ(good.value(), 3);
  EXPECT_EQ(*good, 3);

  const StatusOr<int> bad = ParsePositive(-1);
  EXPECT_FALSE(bad.ok());
  EXPECT_FALSE(bad.status().ok());
  EXPECT_EQ(bad.message(), "observations[3].joints: not positive");
}

TEST(StatusOr, MoveOnlyValuesAndMutation) {
  StatusOr<std::unique_ptr<std::string>> p(std::make_unique<std::string>("abc"));
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(*p.value(), "abc");
  p->get()->append("d");
  EXPECT_EQ(**p, "abcd");
  std::unique_ptr<std::string> taken = std::move(p).value();
  EXPECT_EQ(*taken, "abcd");

  StatusOr<std::string> s(std::string("x"));
  s.value() += "y";
  EXPECT_EQ(s->size(), 2u);
}

// Reading the value of an error is a programmer error: glog CHECK.
TEST(StatusOrDeathTest, ValueOfAnErrorAborts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const StatusOr<int> bad = ParsePositive(0);
  EXPECT_DEATH((void)bad.value(), "not positive");
  EXPECT_DEATH(StatusOr<int>{Status::Ok()}, "OK status");
}

}  // namespace
}  // namespace activecal
