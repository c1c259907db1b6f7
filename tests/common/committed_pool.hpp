// The committed default pools (assets/pools/<sex>.glb), loaded once per test process. They are
// byte for byte what generateDefaultPool() makes (CommittedPool.RegenerationReproducesTheCommitted
// File), so testing them tests the generator without regenerating in every test process.
#pragma once

#include <map>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "avatar/pool.hpp"

namespace figurine::testing_util {

/// The committed pool of `sex`; a load failure is reported as a test failure and gives an
/// empty pool (so callers fail on their own checks instead of crashing).
inline const avatar::Pool& committedPool(avatar::Sex sex) {
  static std::map<avatar::Sex, avatar::Pool> cache;
  auto it = cache.find(sex);
  if (it == cache.end()) {
    const std::string path =
        std::string(FIGURINE_SOURCE_DIR) + "/assets/pools/" + avatar::sexName(sex) + ".glb";
    core::Result<avatar::Pool> p = avatar::loadPool(path);
    EXPECT_TRUE(p.isOk()) << p.status().message();
    it = cache.emplace(sex, p.isOk() ? std::move(p).value() : avatar::Pool{}).first;
  }
  return it->second;
}

}  // namespace figurine::testing_util
