// Mesh export of an n × n fabric at the default sweep (64 rings × 16 sides a loop): flattened PLY,
// STL and GLB (streamed course by course) and instanced GLB, written to a file in /dev/shm (memory,
// so the figure is the exporter's, not a disk's), plus PLY into a stream that discards the bytes,
// for sizes whose file would not fit in memory. Compare bytes_per_second with BM_Memcpy of the
// same run.

#include <unistd.h>

#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <ostream>
#include <streambuf>

#include "bench_support.hpp"
#include "knitsim/io/export.hpp"

namespace {

using namespace knitsim;
namespace fs = std::filesystem;

enum Kind { kPly, kStl, kGlb, kGlbInstanced, kObj };

const char* extensionOf(Kind kind) {
  switch (kind) {
    case kPly: return ".ply";
    case kStl: return ".stl";
    case kGlb:
    case kGlbInstanced: return ".glb";
    case kObj: return ".obj";
  }
  return ".ply";
}

Fabric squareFabric(int n) {
  FabricSpec spec;
  spec.courses = spec.wales = n;
  return Fabric(spec);
}

void countersFor(benchmark::State& state, const Fabric& fabric, double bytes, double triangles) {
  const double loops = static_cast<double>(fabric.loopCount());
  state.SetBytesProcessed(static_cast<int64_t>(bytes) * static_cast<int64_t>(state.iterations()));
  state.SetItemsProcessed(static_cast<int64_t>(loops) * static_cast<int64_t>(state.iterations()));
  state.counters["loops"] = loops;
  state.counters["bytes_per_loop"] = bytes / loops;
  if (triangles > 0.0) {
    state.counters["triangles"] = triangles;
    state.counters["triangles_per_second"] =
        benchmark::Counter(triangles, benchmark::Counter::kIsIterationInvariantRate);
  }
  bench::reportPeakResident(state);
}

// args: kind, n
void BM_ExportFile(benchmark::State& state) {
  const auto kind = static_cast<Kind>(state.range(0));
  const Fabric fabric = squareFabric(static_cast<int>(state.range(1)));
  const SweepOptions options;
  ExportOptions how;
  how.instancing = kind == kGlbInstanced;
  const fs::path path = fs::path("/dev/shm") /
                        ("knitsim_bench_" + std::to_string(::getpid()) + extensionOf(kind));
  double bytes = 0.0;
  bench::resetPeakResident();
  for (auto _ : state) {
    exportFabric(fabric, options, path, how);
    state.PauseTiming();
    bytes = static_cast<double>(fs::file_size(path));
    fs::remove(path);
    if (kind == kObj) fs::remove(fs::path(path).replace_extension(".mtl"));
    state.ResumeTiming();
  }
  const TriangleMesh course = sweepCourse(fabric, 0, options);
  const double triangles = kind == kGlbInstanced
                               ? 0.0
                               : static_cast<double>(course.triangleCount()) * fabric.courses();
  countersFor(state, fabric, bytes, triangles);
}

void exportSizes(benchmark::internal::Benchmark* b) {
  for (const int n : {10, 30, 100, 300}) b->Args({kPly, n});
  for (const int n : {10, 30, 100, 300}) b->Args({kStl, n});
  // 300 × 300 flattened passes glTF's 4 GiB limit at this sweep.
  for (const int n : {10, 30, 100}) b->Args({kGlb, n});
  for (const int n : {10, 30, 100, 300, 1000}) b->Args({kGlbInstanced, n});
  for (const int n : {10, 100}) b->Args({kObj, n});
}
BENCHMARK(BM_ExportFile)->Apply(exportSizes)->Unit(benchmark::kMillisecond)->UseRealTime();

// The kernel's side alone: the same number of bytes of zeros written to a file in /dev/shm in 4 MiB
// pieces, as dd would. What tmpfs can take on this machine: the ceiling for BM_ExportFile.
void BM_ShmWrite(benchmark::State& state) {
  const auto bytes = static_cast<std::size_t>(state.range(0)) << 20;
  const std::string piece(std::size_t{4} << 20, '\0');
  const fs::path path = fs::path("/dev/shm") / ("knitsim_bench_" + std::to_string(::getpid()));
  for (auto _ : state) {
    {
      std::ofstream out(path, std::ios::binary);
      for (std::size_t done = 0; done < bytes; done += piece.size())
        out.write(piece.data(), static_cast<std::streamsize>(piece.size()));
    }
    state.PauseTiming();
    fs::remove(path);
    state.ResumeTiming();
  }
  state.SetBytesProcessed(static_cast<int64_t>(bytes) * static_cast<int64_t>(state.iterations()));
}
// MiB: about the PLY of 100 × 100 and of 300 × 300 loops.
BENCHMARK(BM_ShmWrite)->Arg(560)->Arg(5040)->Unit(benchmark::kMillisecond)->UseRealTime();

// args: n. PLY of 1000 × 1000 loops is 55 GB at this sweep: more than the machine's memory, so it
// goes to a stream that discards it; the peak memory shows the export holds a few courses only.
void BM_ExportPlyDiscarded(benchmark::State& state) {
  const Fabric fabric = squareFabric(static_cast<int>(state.range(0)));
  const SweepOptions options;
  double bytes = 0.0;
  bench::resetPeakResident();
  for (auto _ : state) {
    bench::DiscardingBuffer sink;
    std::ostream out(&sink);
    writeFabric(out, fabric, options, MeshFormat::Ply);
    bytes = static_cast<double>(sink.count());
  }
  const TriangleMesh course = sweepCourse(fabric, 0, options);
  countersFor(state, fabric, bytes, static_cast<double>(course.triangleCount()) * fabric.courses());
}
BENCHMARK(BM_ExportPlyDiscarded)->Arg(100)->Arg(300)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ExportPlyDiscarded)->Arg(1000)->Iterations(1)->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
