// BCC hair curves (knitsim/io/curves.hpp).

#include <cstring>
#include <istream>
#include <ostream>
#include <string>

#include "knitsim/errors.hpp"
#include "knitsim/io/curves.hpp"
#include "knitsim/io/io.hpp"
#include "mesh_writing.hpp"

namespace knitsim {

namespace {

void appendU64(std::string& bytes, std::uint64_t v) {
  char* p = io_detail::grow(bytes, 8);
  std::memcpy(p, &v, 8);
}

}  // namespace

void writeBcc(std::ostream& out, std::span<const FibreCurves> sets) {
  std::uint64_t curves = 0, points = 0;
  for (const FibreCurves& set : sets) {
    curves += set.curveCount();
    for (const std::uint32_t c : set.count) points += c;
    for (const Vec3f& p : set.points)
      if (!p.allFinite()) throw InvalidInputError("BCC: a fibre point is not a finite 32-bit float");
  }
  io_detail::ChunkedOutput file(out);
  std::string header("BCC\x44PL\x03\x01", 8);
  appendU64(header, curves);
  appendU64(header, points);
  std::string info = "knitsim fibres and hairs, mm";
  info.resize(40, '\0');
  header += info;
  file.write(header);
  for (const FibreCurves& set : sets) {
    for (std::size_t c = 0; c < set.curveCount(); ++c) {
      std::string& b = file.buffer();
      io_detail::appendU32(b, set.count[c]);  // positive: an open curve
      char* p = io_detail::grow(b, 12 * std::size_t{set.count[c]});
      for (std::uint32_t i = 0; i < set.count[c]; ++i) p = io_detail::put(p, set.points[set.first[c] + i]);
      file.maybeFlush();
    }
  }
  file.finish();
}

void writeBccFile(const std::filesystem::path& path, std::span<const FibreCurves> sets) {
  AtomicFileWriter file(path);
  writeBcc(file.stream(), sets);
  file.commit();
}

std::vector<std::vector<Vec3f>> readBcc(std::istream& in) {
  char header[kBccHeaderBytes];
  if (!in.read(header, sizeof header)) throw InvalidInputError("BCC: shorter than its header");
  if (std::memcmp(header, "BCC", 3) != 0 || static_cast<unsigned char>(header[3]) != 0x44)
    throw InvalidInputError("BCC: not a BCC file with 4-byte integers and floats");
  if (header[6] != 3) throw InvalidInputError("BCC: not three-dimensional");
  std::uint64_t curves = 0, points = 0;
  std::memcpy(&curves, header + 8, 8);
  std::memcpy(&points, header + 16, 8);
  std::vector<std::vector<Vec3f>> out;
  std::uint64_t seen = 0;
  for (std::uint64_t c = 0; c < curves; ++c) {
    std::int32_t n = 0;
    if (!in.read(reinterpret_cast<char*>(&n), 4)) throw InvalidInputError("BCC: the curves end early");
    const auto count = static_cast<std::uint64_t>(n < 0 ? -static_cast<std::int64_t>(n) : n);
    if (seen + count > points) throw InvalidInputError("BCC: more points than the header says");
    std::vector<Vec3f>& curve = out.emplace_back(count);
    for (Vec3f& p : curve)
      if (!in.read(reinterpret_cast<char*>(p.data()), 12)) throw InvalidInputError("BCC: a curve ends early");
    seen += count;
  }
  if (seen != points) throw InvalidInputError("BCC: fewer points than the header says");
  return out;
}

}  // namespace knitsim
