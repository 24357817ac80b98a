#pragma once
// What a render gives back: RGBA8 pixels, and optionally which course covers each pixel, so that
// tests and tools can measure an image instead of comparing it with a stored one.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "knitsim/fabric.hpp"

namespace knitsim::render {

//! Top row first, 4 bytes a pixel (straight, not premultiplied alpha).
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;
  //! Empty, or one per pixel: 0 for background, course + 1 where a course's yarn is nearest.
  std::vector<std::uint32_t> courseIds;

  [[nodiscard]] size_t pixelIndex(int x, int y) const {
    return static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x);
  }
  [[nodiscard]] Rgb color(int x, int y) const;
  [[nodiscard]] std::uint32_t courseId(int x, int y) const { return courseIds.at(pixelIndex(x, y)); }
};

//! Encodes the image as PNG (RGBA) and writes it atomically. Throws IoError.
void writePng(const std::filesystem::path& path, const Image& image);

//! The PNG bytes of the image.
[[nodiscard]] std::vector<std::uint8_t> encodePng(const Image& image);

}  // namespace knitsim::render
