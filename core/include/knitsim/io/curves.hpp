#pragma once
// Fibre curves as files: Cem Yuksel's BCC hair format (binary curves), the format of the hair
// models that hair-rendering research shares. docs/rendering.md ("Fibre curves") says why BCC.
//
// Layout (little-endian): a 64-byte header
//   char sign[3] = "BCC"; uint8 byteCount = 0x44 (4-byte integers, 4-byte floats);
//   char curveType[2] = "PL" (polylines); uint8 dimensions = 3; uint8 upDimension = 1 (y);
//   uint64 curveCount; uint64 totalControlPointCount; char fileInfo[40];
// then per curve an int32 point count (negative would be a closed loop; ours are open) and its
// points as float x y z, in millimetres as the PLY and OBJ files are.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <span>
#include <string>
#include <vector>

#include "knitsim/surface/fibre.hpp"

namespace knitsim {

inline constexpr std::size_t kBccHeaderBytes = 64;

//! Every curve of every set, in order, as one BCC file. Throws IoError when the stream fails and
//! InvalidInputError when a point is not finite in 32-bit floats.
void writeBcc(std::ostream& out, std::span<const FibreCurves> sets);

//! writeBcc to `path`, atomically (AtomicFileWriter).
void writeBccFile(const std::filesystem::path& path, std::span<const FibreCurves> sets);

//! A BCC file read back (any byteCount-0x44 polyline or Catmull-Rom file): each curve's points.
//! Throws InvalidInputError when it is not one.
[[nodiscard]] std::vector<std::vector<Vec3f>> readBcc(std::istream& in);

}  // namespace knitsim
