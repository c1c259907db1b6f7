#include "core/status.hpp"

#include <gtest/gtest.h>

namespace figurine::core {
namespace {

Result<int> half(int x) {
  if (x % 2) return Status::invalidArgument("x = " + std::to_string(x) + ": must be even");
  return x / 2;
}

Result<int> quarter(int x) {
  FIG_ASSIGN_OR_RETURN(int h, half(x));
  FIG_ASSIGN_OR_RETURN(int q, half(h));
  return q;
}

TEST(Status, DefaultIsOk) {
  Status s;
  EXPECT_TRUE(s.isOk());
  EXPECT_EQ(s.code(), StatusCode::kOk);
}

TEST(Status, CarriesCodeAndMessageWithContext) {
  Status s = Status::outOfRange("hip_girth = 160 cm: too large").withContext("person.json");
  EXPECT_FALSE(s.isOk());
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
  EXPECT_EQ(s.message(), "person.json: hip_girth = 160 cm: too large");
  EXPECT_STREQ(statusCodeName(s.code()), "out of range");
}

TEST(Result, PropagatesErrorsThroughMacros) {
  auto ok = quarter(12);
  ASSERT_TRUE(ok.isOk());
  EXPECT_EQ(*ok, 3);
  auto bad = quarter(6);
  ASSERT_FALSE(bad.isOk());
  EXPECT_EQ(bad.status().message(), "x = 3: must be even");
}

}  // namespace
}  // namespace figurine::core
