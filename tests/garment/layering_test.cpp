// The drape order of garments worn together (garment/layering.hpp).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "garment/layering.hpp"

namespace figurine::garment {
namespace {

TEST(Layering, InnerLayersFirstEqualLayersInTheOrderGiven) {
  // T-shirt (2) given before a skirt (1) and shorts (1): skirt, shorts, then the T-shirt.
  const std::vector<int> layers = {2, 1, 1, 3, 2};
  const std::vector<std::size_t> order = layerOrder(layers);
  EXPECT_EQ(order, (std::vector<std::size_t>{1, 2, 0, 4, 3}));
}

TEST(Layering, EmptyAndSingleGarment) {
  EXPECT_TRUE(layerOrder(std::vector<int>{}).empty());
  EXPECT_EQ(layerOrder(std::vector<int>{5}), (std::vector<std::size_t>{0}));
}

TEST(Layering, AnyItemsByTheirLayer) {
  struct Item { std::string name; int layer; };
  const std::vector<Item> items = {{"tshirt", 2}, {"skirt", 1}, {"dress", 1}};
  const auto order = layerOrder(items, [](const Item& i) { return i.layer; });
  ASSERT_EQ(order.size(), 3u);
  EXPECT_EQ(items[order[0]].name, "skirt");
  EXPECT_EQ(items[order[1]].name, "dress");
  EXPECT_EQ(items[order[2]].name, "tshirt");
}

}  // namespace
}  // namespace figurine::garment
