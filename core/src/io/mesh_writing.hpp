#pragma once
// What the mesh writers share: little-endian binary output through a buffer, colour conversion
// and the unit normal a writer puts in the file. Private to core/src/io.

#include <bit>
#include <cmath>
#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>

#include "knitsim/errors.hpp"
#include "knitsim/export.hpp"

namespace knitsim::io_detail {

//! Appends a little-endian uint32 to a byte string.
inline void appendU32(std::string& bytes, std::uint32_t v) {
  for (int shift = 0; shift < 32; shift += 8)
    bytes.push_back(static_cast<char>(static_cast<unsigned char>((v >> shift) & 0xFFu)));
}
inline void appendF32(std::string& bytes, float v) { appendU32(bytes, std::bit_cast<std::uint32_t>(v)); }

//! Appends little-endian values to a byte buffer and hands it to the stream in large pieces.
class BinaryWriter {
 public:
  explicit BinaryWriter(std::ostream& out) : out_(out) { buffer_.reserve(kFlushSize + 64); }
  BinaryWriter(const BinaryWriter&) = delete;
  BinaryWriter& operator=(const BinaryWriter&) = delete;

  void u8(std::uint8_t v) {
    buffer_.push_back(static_cast<char>(v));
    maybeFlush();
  }
  void u16(std::uint16_t v) {
    put(v & 0xFFu);
    put(v >> 8);
    maybeFlush();
  }
  void u32(std::uint32_t v) {
    for (int shift = 0; shift < 32; shift += 8) put((v >> shift) & 0xFFu);
    maybeFlush();
  }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void bytes(std::string_view s) {
    buffer_.append(s);
    maybeFlush();
  }
  //! Writes what is buffered; throws IoError if the stream has failed.
  void finish() {
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.clear();
    if (!out_) throw IoError("writing the mesh failed");
  }

 private:
  static constexpr std::size_t kFlushSize = std::size_t{1} << 20;
  void put(unsigned v) { buffer_.push_back(static_cast<char>(static_cast<unsigned char>(v))); }
  void maybeFlush() {
    if (buffer_.size() >= kFlushSize) finish();
  }

  std::ostream& out_;
  std::string buffer_;
};

//! The sRGB transfer function undone: what glTF's baseColorFactor and a linear Kd hold.
inline float srgbToLinear(float c) {
  return c <= 0.04045F ? c / 12.92F : std::pow((c + 0.055F) / 1.055F, 2.4F);
}

//! An sRGB component in [0, 1] as a byte, rounded to nearest.
inline std::uint8_t srgbByte(float c) {
  const float clamped = c < 0.0F ? 0.0F : (c > 1.0F ? 1.0F : c);
  return static_cast<std::uint8_t>(std::lround(clamped * 255.0F));
}

//! A normal of unit length in single precision (validate() has ruled out zero normals).
inline Vec3f unitNormal(const Vec3f& n) {
  const Eigen::Vector3d d = n.cast<double>();
  return (d / d.norm()).cast<float>();
}

}  // namespace knitsim::io_detail
