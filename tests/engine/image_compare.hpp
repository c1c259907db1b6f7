// Comparing two rendered images in the engine tests: the mean absolute difference per 8-bit
// colour channel and the share of pixels whose worst channel differs by more than
// kImageBigDiff. Each test states its own tolerances for the two figures.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdlib>

#include "engine/image.hpp"

namespace figurine::engine {

/// A pixel counts as "off" when one of its colour channels differs by more than this.
constexpr int kImageBigDiff = 24;

struct ImageDiff {
  double mean_abs = 0.0;   ///< mean |a - b| over the RGB channels of all pixels
  double big_share = 0.0;  ///< share of pixels off by more than kImageBigDiff
};

/// Images of different sizes, or empty ones, compare as entirely different.
inline ImageDiff compareImages(const Rgba8Image& a, const Rgba8Image& b) {
  if (a.pixels.size() != b.pixels.size() || a.pixels.empty()) return {255.0, 1.0};
  const std::size_t n = a.pixels.size() / 4;
  double sum = 0.0;
  std::size_t big = 0;
  for (std::size_t i = 0; i < n; ++i) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(a.pixels[i * 4 + c] - b.pixels[i * 4 + c]);
      sum += d;
      worst = std::max(worst, d);
    }
    big += worst > kImageBigDiff;
  }
  return {sum / static_cast<double>(n * 3), static_cast<double>(big) / static_cast<double>(n)};
}

}  // namespace figurine::engine
