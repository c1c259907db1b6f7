#include "cloth/fabric.hpp"

#include <gtest/gtest.h>

namespace figurine::cloth {
namespace {

TEST(Fabric, GridBuilds) {
  auto f = Fabric::build(gridFabricDesc(4, 3, 1.0f, 1.0f, 0.2f));
  ASSERT_TRUE(f.isOk()) << f.status().message();
  EXPECT_EQ(f->particleCount(), 12u);
}

}  // namespace
}  // namespace figurine::cloth
