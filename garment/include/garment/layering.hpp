// The order in which garments are draped when worn together: from the skin outwards by their
// layer (Pattern::layer: 1 next to the skin, a T-shirt worn over a waistband 2), garments of one
// layer in the order they were given. One definition for every caller (figurine drape / tryon,
// figurine animate), so a dressed figurine is layered the same way whichever command made it.
#pragma once

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <span>
#include <vector>

namespace figurine::garment {

/// Drape order of garments with the given layers (one per garment, in the order given): indices
/// into `layers`, by layer ascending, equal layers in their given order (a stable sort). The
/// result is a permutation of 0..layers.size()-1; empty for no garments.
inline std::vector<std::size_t> layerOrder(std::span<const int> layers) {
  std::vector<std::size_t> order(layers.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return layers[a] < layers[b]; });
  return order;
}

/// The same for any sequence of garments: `layer_of(item)` gives each one's layer (e.g. a garment
/// request's `pattern.layer`).
template <class Items, class LayerOf>
std::vector<std::size_t> layerOrder(const Items& items, LayerOf layer_of) {
  std::vector<int> layers;
  layers.reserve(std::size(items));
  for (const auto& item : items) layers.push_back(static_cast<int>(layer_of(item)));
  return layerOrder(std::span<const int>(layers));
}

}  // namespace figurine::garment
