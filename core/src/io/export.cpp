// Picking a mesh format from a file name, checking a scene, writing a scene to a file atomically,
// and the streaming fabric export: courses swept and encoded in parallel, written in order. The
// formats themselves live in write_<format>.cpp beside this file.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <sstream>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

#include "knitsim/errors.hpp"
#include "knitsim/io/export.hpp"
#include "knitsim/io/io.hpp"
#include "mesh_writing.hpp"

namespace knitsim {

namespace {

constexpr std::uint32_t kNoMaterial = ~std::uint32_t{0};

constexpr std::array<std::pair<std::string_view, MeshFormat>, 5> kExtensions = {{
    {".glb", MeshFormat::Glb},
    {".gltf", MeshFormat::Gltf},
    {".ply", MeshFormat::Ply},
    {".obj", MeshFormat::Obj},
    {".stl", MeshFormat::Stl},
}};

std::string allowedExtensions() {
  std::string list;
  for (const auto& [ext, format] : kExtensions) {
    if (!list.empty()) list += ", ";
    list += ext;
  }
  return list;
}

bool isPlainName(const std::string& name) {
  return !name.empty() && std::none_of(name.begin(), name.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return std::isspace(u) != 0 || std::iscntrl(u) != 0;
  });
}

std::string pointText(const Vec3f& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", static_cast<double>(p.x()),
                static_cast<double>(p.y()), static_cast<double>(p.z()));
  return buf;
}

void checkMesh(const SceneMesh& part, std::size_t materialCount) {
  const auto fail = [&](const std::string& what) {
    throw InvalidInputError("mesh '" + part.name + "': " + what);
  };
  if (!isPlainName(part.name)) fail("a mesh name must be non-empty and hold no white space");
  const TriangleMesh& m = part.mesh;
  const std::size_t n = m.positions.size();
  if (m.normals.size() != n)
    fail(std::to_string(m.normals.size()) + " normals for " + std::to_string(n) + " positions");
  if (m.uvs.size() != n)
    fail(std::to_string(m.uvs.size()) + " uvs for " + std::to_string(n) + " positions");
  if (m.indices.size() % 3 != 0)
    fail(std::to_string(m.indices.size()) + " indices is not a whole number of triangles");
  if (part.material >= materialCount)
    fail("material " + std::to_string(part.material) + " of " + std::to_string(materialCount));
  for (std::size_t k = 0; k < m.indices.size(); ++k)
    if (m.indices[k] >= n)
      fail("index " + std::to_string(m.indices[k]) + " at " + std::to_string(k) + " is not below " +
           std::to_string(n));
  if (m.seamUvs.size() != m.seamVertices.size())
    fail(std::to_string(m.seamUvs.size()) + " seam uvs for " + std::to_string(m.seamVertices.size()) +
         " seam vertices");
  if (!m.uvIndices.empty() && m.uvIndices.size() != m.indices.size())
    fail(std::to_string(m.uvIndices.size()) + " uv indices for " + std::to_string(m.indices.size()) +
         " indices");
  if (m.uvIndices.empty() && !m.seamVertices.empty())
    fail(std::to_string(m.seamVertices.size()) + " seam vertices but no uv indices");
  for (std::size_t j = 0; j < m.seamVertices.size(); ++j) {
    if (m.seamVertices[j] >= n)
      fail("seam vertex " + std::to_string(m.seamVertices[j]) + " is not below " + std::to_string(n));
    if (!m.seamUvs[j].allFinite()) fail("seam uv " + std::to_string(j) + " is not finite");
  }
  // A corner takes its vertex's uv or a seam uv of that same vertex.
  for (std::size_t k = 0; k < m.uvIndices.size(); ++k) {
    const std::uint32_t t = m.uvIndices[k];
    const bool own = t == m.indices[k];
    const bool seam = t >= n && t - n < m.seamVertices.size() && m.seamVertices[t - n] == m.indices[k];
    if (!own && !seam)
      fail("uv index " + std::to_string(t) + " at " + std::to_string(k) +
           " is neither vertex " + std::to_string(m.indices[k]) + "'s uv nor one of its seam uvs");
  }
  for (std::size_t v = 0; v < n; ++v) {
    if (!m.positions[v].allFinite())
      fail("vertex " + std::to_string(v) + " is at " + pointText(m.positions[v]) +
           ", not a finite 32-bit float position");
    if (!m.normals[v].allFinite() || m.normals[v].squaredNorm() == 0.0F)
      fail("normal " + std::to_string(v) + " is zero or not finite");
    if (!m.uvs[v].allFinite()) fail("uv " + std::to_string(v) + " is not finite");
  }
}

}  // namespace

MeshFormat meshFormatFromPath(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](char c) {
    return static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  });
  for (const auto& [known, format] : kExtensions)
    if (ext == known) return format;
  throw InvalidParameterError("output", "'" + path.string() + "' has " +
                                            (ext.empty() ? std::string("no extension")
                                                         : "the unknown extension '" + ext + "'") +
                                            "; the mesh formats are " + allowedExtensions());
}

std::string_view meshFormatExtension(MeshFormat format) {
  for (const auto& [ext, known] : kExtensions)
    if (known == format) return ext;
  return {};
}

void MeshScene::validate() const {
  for (const MeshMaterial& material : materials) {
    if (!isPlainName(material.name))
      throw InvalidInputError("material '" + material.name +
                              "': a material name must be non-empty and hold no white space");
    for (const float c : {material.color.r, material.color.g, material.color.b})
      if (!(c >= 0.0F && c <= 1.0F))
        throw InvalidInputError("material '" + material.name + "': colour outside [0, 1]");
  }
  for (const SceneMesh& part : meshes) checkMesh(part, materials.size());
}

std::size_t MeshScene::vertexCount() const noexcept {
  std::size_t count = 0;
  for (const SceneMesh& part : meshes) count += part.mesh.vertexCount();
  return count;
}

std::size_t MeshScene::triangleCount() const noexcept {
  std::size_t count = 0;
  for (const SceneMesh& part : meshes) count += part.mesh.triangleCount();
  return count;
}

namespace {

// --- OBJ with its MTL -----------------------------------------------------------------------------
// Two files cannot be renamed into place at once, so the MTL is named after its content:
// `<stem>.<16 hex digits of its FNV-1a hash>.mtl`. A name, once it exists, always holds the same
// materials, so an OBJ never refers to an MTL that lacks its materials, whichever writer replaced
// it last. The MTL is renamed first, then the OBJ; writers to one folder take turns over the two
// renames and the clean-up of the stem's older MTLs (a lock on the folder), so the last OBJ's MTL
// is the one left. A reader who opened the old OBJ just before may find its MTL gone, never a
// different one.

std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

// At most `limit` bytes of a name, not cutting a UTF-8 sequence.
std::string shortenedName(const std::string& name, std::size_t limit) {
  if (name.size() <= limit) return name;
  std::size_t n = limit;
  while (n > 0 && (static_cast<unsigned char>(name[n]) & 0xC0U) == 0x80U) --n;
  return name.substr(0, n);
}

constexpr std::size_t kHashDigits = 16;
constexpr std::size_t kNameMax = 255;

// The stem the MTL names of an OBJ start with: short enough that `.<hash>.mtl` still fits NAME_MAX.
std::string mtlStem(const std::filesystem::path& objPath) {
  return shortenedName(objPath.stem().string(), kNameMax - 1 - kHashDigits - 4);
}

std::string mtlFileName(const std::filesystem::path& objPath, const std::string& mtlText) {
  char hex[kHashDigits + 1];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a(mtlText)));
  return mtlStem(objPath) + "." + hex + ".mtl";
}

bool isStaleMtlName(const std::string& name, const std::string& stem, const std::string& keep) {
  if (name == keep || name.size() != stem.size() + 1 + kHashDigits + 4) return false;
  if (name.compare(0, stem.size(), stem) != 0 || name[stem.size()] != '.') return false;
  if (name.compare(name.size() - 4, 4, ".mtl") != 0) return false;
  return std::all_of(name.begin() + static_cast<std::ptrdiff_t>(stem.size() + 1),
                     name.end() - 4, [](char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0 &&
                                                         std::isupper(static_cast<unsigned char>(c)) == 0; });
}

// An exclusive lock on a folder for as long as it lives; none (best effort) where the file system
// does not lock folders.
class FolderLock {
 public:
  explicit FolderLock(const std::filesystem::path& folder)
      : fd_(::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)) {
    if (fd_ >= 0)
      while (::flock(fd_, LOCK_EX) != 0 && errno == EINTR) {
      }
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock() {
    if (fd_ >= 0) ::close(fd_);  // closing releases the lock
  }

 private:
  int fd_;
};

// The OBJ's materials as MTL text.
std::string mtlText(const std::vector<MeshMaterial>& materials) {
  std::ostringstream out;
  writeMtl(out, MeshScene{materials, {}});
  return out.str();
}

// Writes an OBJ at `path` and its MTL beside it: `writeObjTo(stream, mtlName)` writes the OBJ.
void writeObjPair(const std::filesystem::path& path, const std::vector<MeshMaterial>& materials,
                  const std::function<void(std::ostream&, const std::string&)>& writeObjTo) {
  const std::string text = mtlText(materials);
  const std::string mtlName = mtlFileName(path, text);
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  AtomicFileWriter obj(path);
  AtomicFileWriter mtl(folder / mtlName);
  writeObjTo(obj.stream(), mtlName);
  mtl.stream() << text;
  obj.stream().flush();  // a failed OBJ leaves no MTL behind
  const FolderLock lock(folder);
  mtl.commit();
  obj.commit();
  // Older MTLs of this stem: no OBJ of this name refers to them any more.
  const std::string stem = mtlStem(path);
  std::error_code ec;
  for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (isStaleMtlName(name, stem, mtlName)) std::filesystem::remove(it->path(), ec);
  }
}

}  // namespace

void writeMeshFile(const std::filesystem::path& path, const MeshScene& scene) {
  const MeshFormat format = meshFormatFromPath(path);
  if (format == MeshFormat::Obj) {
    scene.validate();
    writeObjPair(path, scene.materials, [&](std::ostream& out, const std::string& mtlName) {
      writeObj(out, scene, mtlName);
    });
    return;
  }
  AtomicFileWriter file(path);
  switch (format) {
    case MeshFormat::Glb: writeGlb(file.stream(), scene); break;
    case MeshFormat::Gltf: writeGltf(file.stream(), scene); break;
    case MeshFormat::Ply: writePly(file.stream(), scene); break;
    case MeshFormat::Stl: writeStl(file.stream(), scene); break;
    case MeshFormat::Obj: break;
  }
  file.commit();
}

namespace {

// Materials for a list of course yarns: one per distinct colour (yarns that differ only in
// diameter look the same), named "yarn_<rrggbb>", in order of first use; unused ones dropped.
struct MaterialAssignment {
  std::vector<MeshMaterial> materials;
  std::vector<std::uint32_t> ofCourse;  // parallel to the list given
};

MaterialAssignment assignMaterials(const Fabric& fabric,
                                   const std::vector<std::pair<int, std::uint16_t>>& courseYarns) {
  MaterialAssignment out;
  std::vector<std::uint32_t> materialOfYarn(fabric.yarns().size(), kNoMaterial);
  for (const auto& [course, yarn] : courseYarns) {
    if (yarn >= fabric.yarns().size())
      throw InvalidInputError("course " + std::to_string(course) + ": yarn " +
                              std::to_string(yarn) + " of " + std::to_string(fabric.yarns().size()));
    if (materialOfYarn[yarn] == kNoMaterial) {
      const Rgb& color = fabric.yarns()[yarn].color;
      const auto known = std::find_if(out.materials.begin(), out.materials.end(),
                                      [&](const MeshMaterial& m) { return m.color == color; });
      materialOfYarn[yarn] = static_cast<std::uint32_t>(known - out.materials.begin());
      if (known == out.materials.end()) {
        std::string hex = toHex(color);
        out.materials.push_back({"yarn_" + hex.substr(hex.front() == '#' ? 1 : 0), color});
      }
    }
    out.ofCourse.push_back(materialOfYarn[yarn]);
  }
  return out;
}

// The yarn each course is exported with, and the materials that gives.
// The materials of every yarn piece (courseYarnPieces order): the pattern says which yarn each is.
MaterialAssignment fabricMaterials(const Fabric& fabric) {
  std::vector<std::pair<int, std::uint16_t>> yarns;
  for (const auto& [i, slot] : courseYarnPieces(fabric)) yarns.emplace_back(i, fabric.courseYarnIndex(i, slot));
  return assignMaterials(fabric, yarns);
}

// A swept course must be finite before a byte of it is written: the files hold 32-bit floats, and
// a coordinate past their range (a far origin, a huge yarn) would be written as inf or NaN.
// `positionsOnly`: the normals and uvs were checked before (a course of the same repeat course,
// slot and diameter has the same ones), only the positions moved.
void checkCourseMesh(const Fabric& fabric, int course, const TriangleMesh& m,
                     bool positionsOnly = false) {
  const auto fail = [&](std::size_t v, const Vec3f& p, const char* what) {
    const Vec3& o = fabric.spec().origin;
    char origin[96];
    std::snprintf(origin, sizeof origin, "(%g, %g, %g)", o.x(), o.y(), o.z());
    throw InvalidInputError("course " + std::to_string(course) + ": the yarn surface's " + what +
                            " at vertex " + std::to_string(v) + " is " + pointText(p) +
                            ", past a 32-bit float; keep origin " + origin +
                            " and the fabric's size (loops, yarn diameter) within 3.4e38 mm");
  };
  for (std::size_t v = 0; v < m.positions.size(); ++v)
    if (!m.positions[v].allFinite()) fail(v, m.positions[v], "position");
  if (positionsOnly) return;
  for (std::size_t v = 0; v < m.normals.size(); ++v)
    if (!m.normals[v].allFinite() || m.normals[v].squaredNorm() == 0.0F)
      fail(v, m.normals[v], "normal");
  for (std::size_t v = 0; v < m.uvs.size(); ++v)
    if (!m.uvs[v].allFinite()) fail(v, Vec3f(m.uvs[v].x(), m.uvs[v].y(), 0.0F), "texture coordinate");
}

// Runs produce(k, w) for k in [0, jobs) on threads w = 0 .. workers-1, at most `window` jobs ahead of the
// consumer, and hands each result to consume(k, result) on the calling thread in order of k. The
// first exception, from either side, stops the rest and is rethrown here.
template <class Result>
void orderedPipeline(std::size_t jobs, unsigned workers, std::size_t window,
                     const std::function<Result(std::size_t, unsigned)>& produce,
                     const std::function<void(std::size_t, Result&)>& consume) {
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<std::optional<Result>> results(jobs);
  std::size_t next = 0;
  std::size_t consumed = 0;
  bool stop = false;
  std::exception_ptr error;
  const auto fail = [&](std::exception_ptr e) {
    const std::lock_guard lock(mutex);
    if (!error) error = std::move(e);
    stop = true;
    changed.notify_all();
  };
  const auto work = [&](unsigned worker) {
    for (;;) {
      std::size_t k = 0;
      {
        std::unique_lock lock(mutex);
        changed.wait(lock, [&] { return stop || next >= jobs || next < consumed + window; });
        if (stop || next >= jobs) return;
        k = next++;
      }
      try {
        Result r = produce(k, worker);
        const std::lock_guard lock(mutex);
        results[k] = std::move(r);
        changed.notify_all();
      } catch (...) {
        fail(std::current_exception());
        return;
      }
    }
  };
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < workers; ++t) threads.emplace_back(work, t);
  for (std::size_t k = 0; k < jobs; ++k) {
    Result r;
    {
      std::unique_lock lock(mutex);
      changed.wait(lock, [&] { return stop || results[k].has_value(); });
      if (!results[k].has_value()) break;
      r = std::move(*results[k]);
      results[k].reset();
    }
    try {
      consume(k, r);
    } catch (...) {
      fail(std::current_exception());
      break;
    }
    const std::lock_guard lock(mutex);
    consumed = k + 1;
    changed.notify_all();
  }
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
}

// A yarn piece's mesh name: "course_<i>" for a course of one yarn, "course_<i>_yarn_<k>" (k the
// yarn's index) in colourwork.
std::string pieceName(const Fabric& fabric, int course, int slot) {
  std::string name = "course_" + std::to_string(course);
  if (fabric.courseYarnCount(course) > 1)
    name += "_yarn_" + std::to_string(fabric.courseYarnIndex(course, slot));
  return name;
}

// Courses [first, first + count) of a job.
struct CourseRange {
  int first;
  int count;
};

// What the streaming export knows before it starts (the first course's mesh gives every course's
// counts and, for PLY, the face list), and what each worker keeps from course to course: a
// CourseSweeper, the unit normals of its yarns, and byte buffers handed back after writing.
class CourseStream {
 public:
  CourseStream(const Fabric& fabric, const SweepOptions& options, const ExportOptions& how,
               std::size_t bytesPerVertex)
      : fabric_(fabric), pieces_(courseYarnPieces(fabric)) {
    // Each "course" of the stream is one yarn piece: a (course, slot) of the pattern.
    materials_ = fabricMaterials(fabric);
    const unsigned hardware = std::max(1U, std::thread::hardware_concurrency());
    workers_ = how.workers > 0 ? how.workers : hardware;
    for (unsigned w = 0; w < workers_; ++w)
      perWorker_.push_back({CourseSweeper(fabric, options), {}, {}});
    const TriangleMesh& first = perWorker_[0].sweeper.sweep(0, 0);
    checkCourseMesh(fabric, 0, first);
    vertices_ = first.vertexCount();
    seamCopies_ = first.seamVertices.size();
    firstIndices_ = first.indices;
    // Jobs of about 4 MiB: few enough hand-overs, small enough that a few in flight stay small.
    const std::size_t courseBytes = std::max<std::size_t>(1, bytesPerVertex * vertices_);
    perJob_ = static_cast<int>(std::clamp<std::size_t>((std::size_t{4} << 20) / courseBytes, 1,
                                                       pieces_.size()));
    progress_ = how.progress;
  }

  //! How many yarn pieces (tubes) the stream writes; the "courses" below are indices into them.
  [[nodiscard]] std::size_t courses() const { return pieces_.size(); }
  //! The name of piece i's mesh: "course_<i>", or "course_<i>_yarn_<k>" in colourwork.
  [[nodiscard]] std::string name(int i) const {
    const auto [course, slot] = pieces_[static_cast<std::size_t>(i)];
    return pieceName(fabric_, course, slot);
  }
  [[nodiscard]] std::size_t vertices() const { return vertices_; }
  //! Vertices a course has in glTF, where each seam uv needs a copy of its vertex.
  [[nodiscard]] std::size_t gltfVertices() const { return vertices_ + seamCopies_; }
  [[nodiscard]] std::size_t triangles() const { return firstIndices_.size() / 3; }
  [[nodiscard]] const std::vector<std::uint32_t>& firstIndices() const { return firstIndices_; }
  [[nodiscard]] const MaterialAssignment& materials() const { return materials_; }
  [[nodiscard]] const Rgb& color(int course) const {
    return materials_.materials[materials_.ofCourse[static_cast<std::size_t>(course)]].color;
  }
  [[nodiscard]] std::uint32_t material(int course) const {
    return materials_.ofCourse[static_cast<std::size_t>(course)];
  }
  //! How many passes over the courses progress is split into.
  void setPasses(int passes) { passes_ = passes; }

  //! Course i's mesh on worker w, valid until that worker's next call, checked against course 0.
  [[nodiscard]] const TriangleMesh& course(int i, unsigned w) {
    const auto [course, slot] = pieces_[static_cast<std::size_t>(i)];
    const TriangleMesh& m = perWorker_[w].sweeper.sweep(course, slot);
    if (m.vertexCount() != vertices_ || m.indices.size() != firstIndices_.size() ||
        m.seamVertices.size() != seamCopies_)
      throw Error("course " + std::to_string(i) + " does not have course 0's topology");
    // Normals and uvs depend on the repeat course, slot and diameter only: checked once each.
    auto& checked = perWorker_[w].checked;
    const NormalsKey key{course % fabric_.repeatCourses(), slot,
                         fabric_.courseYarn(course, slot).diameter};
    const bool seen = std::find(checked.begin(), checked.end(), key) != checked.end();
    checkCourseMesh(fabric_, course, m, seen);
    if (!seen) checked.push_back(key);
    return m;
  }
  //! The unit normals of course i's yarn, as the files hold them, after course(i, w).
  [[nodiscard]] std::span<const Vec3f> unitNormals(int i, const TriangleMesh& mesh, unsigned w) {
    auto& cache = perWorker_[w].normals;
    const auto [course, slot] = pieces_[static_cast<std::size_t>(i)];
    // Courses of one repeat course, yarn and diameter have the same normals (spheres too).
    const NormalsKey key{course % fabric_.repeatCourses(), slot, fabric_.courseYarn(course, slot).diameter};
    for (const auto& [k, normals] : cache)
      if (k == key) return normals;
    cache.emplace_back(key, io_detail::unitNormals(mesh));
    return cache.back().second;
  }

  //! An empty buffer, with the capacity of one written before when there is one.
  [[nodiscard]] std::string takeBuffer() {
    const std::lock_guard lock(poolMutex_);
    if (pool_.empty()) return {};
    std::string b = std::move(pool_.back());
    pool_.pop_back();
    b.clear();
    return b;
  }
  void giveBack(std::string& bytes) {
    const std::lock_guard lock(poolMutex_);
    pool_.push_back(std::move(bytes));
  }

  //! One pass: produce(range, worker) on the workers, consume(result) here in course order.
  template <class Result>
  void pass(const std::function<Result(CourseRange, unsigned)>& produce,
            const std::function<void(Result&)>& consume) {
    const int m = static_cast<int>(pieces_.size());
    const std::size_t jobs = static_cast<std::size_t>((m + perJob_ - 1) / perJob_);
    const auto range = [&](std::size_t k) {
      const int first = static_cast<int>(k) * perJob_;
      return CourseRange{first, std::min(perJob_, m - first)};
    };
    orderedPipeline<Result>(
        jobs, workers_, 2 * std::size_t{workers_} + 2,
        [&](std::size_t k, unsigned w) { return produce(range(k), w); },
        [&](std::size_t k, Result& r) {
          consume(r);
          report((static_cast<double>(k) + 1.0) / static_cast<double>(jobs));
        });
    ++passDone_;
  }

  void report(double fractionOfPass) const {
    if (progress_)
      progress_((static_cast<double>(passDone_) + fractionOfPass) / static_cast<double>(passes_));
  }

 private:
  struct NormalsKey {
    int row;
    int slot;
    double diameter;
    bool operator==(const NormalsKey&) const = default;
  };
  struct Worker {
    CourseSweeper sweeper;
    std::vector<std::pair<NormalsKey, std::vector<Vec3f>>> normals;
    std::vector<NormalsKey> checked;  // whose normals and uvs checkCourseMesh has seen
  };
  const Fabric& fabric_;
  std::vector<std::pair<int, int>> pieces_;
  MaterialAssignment materials_;
  std::vector<Worker> perWorker_;
  std::size_t vertices_ = 0;
  std::size_t seamCopies_ = 0;
  std::vector<std::uint32_t> firstIndices_;
  unsigned workers_ = 1;
  int perJob_ = 1;
  int passes_ = 1;
  int passDone_ = 0;
  ProgressCallback progress_;
  std::mutex poolMutex_;
  std::vector<std::string> pool_;
};


// Two passes (vertices, then faces), after writeFabric's check: setPasses(3) there.
void streamPly(std::ostream& out, CourseStream& s) {
  const std::size_t v = s.vertices();
  const std::size_t total = v * s.courses();
  io_detail::ChunkedOutput file(out);
  file.write(io_detail::plyHeader(total, s.triangles() * s.courses()));
  const std::function<void(std::string&)> written = [&](std::string& bytes) {
    file.write(bytes);
    s.giveBack(bytes);
  };
  s.pass<std::string>(
      [&](CourseRange r, unsigned w) {
        std::string bytes = s.takeBuffer();
        bytes.reserve(io_detail::kPlyVertexBytes * v * static_cast<std::size_t>(r.count));
        for (int i = r.first; i < r.first + r.count; ++i) {
          const TriangleMesh& mesh = s.course(i, w);
          io_detail::appendPlyVertices(bytes, mesh, s.unitNormals(i, mesh, w), s.color(i));
        }
        return bytes;
      },
      written);
  // Every course's faces are the first course's, moved by the course's first vertex.
  s.pass<std::string>(
      [&](CourseRange r, unsigned) {
        std::string bytes = s.takeBuffer();
        bytes.reserve(io_detail::kPlyFaceBytes * s.triangles() * static_cast<std::size_t>(r.count));
        for (int i = r.first; i < r.first + r.count; ++i)
          io_detail::appendPlyFaces(bytes, s.firstIndices(),
                                    static_cast<std::uint32_t>(v * static_cast<std::size_t>(i)));
        return bytes;
      },
      written);
  file.finish();
}

void streamStl(std::ostream& out, CourseStream& s) {
  const std::size_t triangles = s.triangles() * s.courses();
  if (triangles > std::numeric_limits<std::uint32_t>::max())
    throw InvalidInputError("STL: " + std::to_string(triangles) +
                            " triangles do not fit the 32-bit triangle count");
  io_detail::ChunkedOutput file(out);
  file.write(io_detail::stlHeader(static_cast<std::uint32_t>(triangles)));
  s.pass<std::string>(
      [&](CourseRange r, unsigned w) {
        std::string bytes = s.takeBuffer();
        bytes.reserve(io_detail::kStlTriangleBytes * s.triangles() * static_cast<std::size_t>(r.count));
        for (int i = r.first; i < r.first + r.count; ++i)
          io_detail::appendStlTriangles(bytes, s.course(i, w));
        return bytes;
      },
      [&](std::string& bytes) {
        file.write(bytes);
        s.giveBack(bytes);
      });
  file.finish();
}

void streamObj(std::ostream& out, CourseStream& s, std::ostream* mtl, const std::string& mtlName) {
  io_detail::ChunkedOutput file(out);
  file.write(io_detail::objHeader(mtlName));
  s.pass<std::string>(
      [&](CourseRange r, unsigned w) {
        std::string text = s.takeBuffer();
        for (int i = r.first; i < r.first + r.count; ++i)
          io_detail::appendObjMesh(text, s.course(i, w), s.name(i),
                                   s.materials().materials[s.material(i)].name,
                                   1 + s.vertices() * static_cast<std::size_t>(i),
                                   1 + s.gltfVertices() * static_cast<std::size_t>(i));
        return text;
      },
      [&](std::string& text) {
        file.write(text);
        s.giveBack(text);
      });
  file.finish();
  if (mtl != nullptr) writeMtl(*mtl, MeshScene{s.materials().materials, {}});
}

// The first of a glTF stream's two passes: every course's mesh layout, bounds included, which
// the JSON needs before the first byte of the buffer.
std::vector<io_detail::GltfMeshLayout> gltfLayouts(CourseStream& s) {
  using io_detail::GltfMeshLayout;
  std::vector<GltfMeshLayout> layouts;
  s.pass<std::vector<GltfMeshLayout>>(
      [&](CourseRange r, unsigned w) {
        std::vector<GltfMeshLayout> part;
        for (int i = r.first; i < r.first + r.count; ++i)
          part.push_back(io_detail::gltfMeshLayout(s.course(i, w), s.name(i), s.material(i)));
        return part;
      },
      [&](std::vector<GltfMeshLayout>& part) {
        for (GltfMeshLayout& l : part) layouts.push_back(std::move(l));
      });
  return layouts;
}

void streamGlb(std::ostream& out, CourseStream& s) {
  const std::size_t meshBytes = io_detail::gltfMeshBytes(s.gltfVertices(), 3 * s.triangles());
  if (meshBytes * s.courses() > std::numeric_limits<std::uint32_t>::max())
    throw InvalidInputError("GLB: " + std::to_string(meshBytes * s.courses()) +
                            " bytes of meshes pass glTF's 4 GiB limit; write .ply or .obj "
                            "instead, or --instancing");
  // The JSON comes first and holds every course's bounds: one pass for them, one to write.
  s.setPasses(2);
  const std::vector<io_detail::GltfMeshLayout> layouts = gltfLayouts(s);
  io_detail::ChunkedOutput file(out);
  file.write(io_detail::glbPrologue(io_detail::gltfDocument(s.materials().materials, layouts),
                                    meshBytes * s.courses()));
  s.pass<std::string>(
      [&](CourseRange r, unsigned w) {
        std::string bytes = s.takeBuffer();
        bytes.reserve(meshBytes * static_cast<std::size_t>(r.count));
        for (int i = r.first; i < r.first + r.count; ++i) {
          const TriangleMesh& mesh = s.course(i, w);
          io_detail::appendGltfMesh(bytes, mesh, s.unitNormals(i, mesh, w));
        }
        return bytes;
      },
      [&](std::string& bytes) {
        file.write(bytes);
        s.giveBack(bytes);
      });
  file.finish();
}

// .gltf: the same document and buffer as .glb, the buffer as base64 text inside the JSON. Streamed
// like .glb (bounds first, then the bytes), encoded to base64 here as the courses arrive in order.
void streamGltf(std::ostream& out, CourseStream& s) {
  const std::size_t meshBytes = io_detail::gltfMeshBytes(s.gltfVertices(), 3 * s.triangles());
  s.setPasses(2);
  const std::vector<io_detail::GltfMeshLayout> layouts = gltfLayouts(s);
  const io_detail::GltfText text =
      io_detail::gltfText(io_detail::gltfDocument(s.materials().materials, layouts));
  io_detail::ChunkedOutput file(out);
  file.write(text.head);
  io_detail::Base64Encoder base64;
  s.pass<std::string>(
      [&](CourseRange r, unsigned w) {
        std::string bytes = s.takeBuffer();
        bytes.reserve(meshBytes * static_cast<std::size_t>(r.count));
        for (int i = r.first; i < r.first + r.count; ++i) {
          const TriangleMesh& mesh = s.course(i, w);
          io_detail::appendGltfMesh(bytes, mesh, s.unitNormals(i, mesh, w));
        }
        return bytes;
      },
      [&](std::string& bytes) {
        base64.append(file.buffer(), bytes);
        file.maybeFlush();
        s.giveBack(bytes);
      });
  base64.finish(file.buffer());
  file.write(text.tail);
  file.finish();
}

std::size_t bytesPerVertex(MeshFormat format) {
  switch (format) {
    case MeshFormat::Ply: return io_detail::kPlyVertexBytes;
    case MeshFormat::Stl: return 50;  // about one triangle's worth: two triangles a vertex
    case MeshFormat::Obj: return 150;
    case MeshFormat::Glb:
    case MeshFormat::Gltf: return 32;
  }
  return 32;
}

}  // namespace

MeshScene fabricScene(const Fabric& fabric, std::vector<CourseMesh> courses) {
  std::vector<std::pair<int, std::uint16_t>> yarns;
  yarns.reserve(courses.size());
  for (const CourseMesh& course : courses) yarns.emplace_back(course.course, course.yarn);
  MaterialAssignment assigned = assignMaterials(fabric, yarns);
  MeshScene scene;
  scene.materials = std::move(assigned.materials);
  scene.meshes.reserve(courses.size());
  for (std::size_t k = 0; k < courses.size(); ++k)
    scene.meshes.push_back({pieceName(fabric, courses[k].course, courses[k].slot), std::move(courses[k].mesh),
                            assigned.ofCourse[k]});
  return scene;
}

void writeFabric(std::ostream& out, const Fabric& fabric, const SweepOptions& options,
                 MeshFormat format, const ExportOptions& how, std::ostream* mtl,
                 const std::string& mtlFileName) {
  options.validate();
  if (how.instancing) {
    if (format != MeshFormat::Glb)
      throw InvalidParameterError("instancing", "instances are written to .glb only, not " +
                                                    std::string(meshFormatExtension(format)));
    writeInstancedGlb(out, fabric, options);
    if (how.progress) how.progress(1.0);
    return;
  }
  CourseStream stream(fabric, options, how, bytesPerVertex(format));
  if (format == MeshFormat::Ply || format == MeshFormat::Stl || format == MeshFormat::Obj) {
    // Every course checked (CourseStream::course) before the header goes out: the stream may be
    // a FIFO or standard output, where a mesh cut short by a bad course cannot be taken back.
    // .glb and .gltf check in their first pass, for the bounds, anyway.
    stream.setPasses(format == MeshFormat::Ply ? 3 : 2);
    stream.pass<char>(
        [&](CourseRange r, unsigned w) {
          for (int i = r.first; i < r.first + r.count; ++i) static_cast<void>(stream.course(i, w));
          return char{0};
        },
        [](char&) {});
  }
  switch (format) {
    case MeshFormat::Ply: streamPly(out, stream); break;
    case MeshFormat::Stl: streamStl(out, stream); break;
    case MeshFormat::Obj: streamObj(out, stream, mtl, mtlFileName); break;
    case MeshFormat::Glb: streamGlb(out, stream); break;
    case MeshFormat::Gltf: streamGltf(out, stream); break;
  }
}

void exportFabric(const Fabric& fabric, const SweepOptions& options,
                  const std::filesystem::path& path, const ExportOptions& how) {
  // Fail on a bad extension or a missing folder before the sweep, not after it.
  const MeshFormat format = meshFormatFromPath(path);
  options.validate();
  if (how.instancing && format != MeshFormat::Glb)
    throw InvalidParameterError("instancing", "instances are written to .glb only, not '" +
                                                  path.string() + "'");
  if (format != MeshFormat::Obj) {
    AtomicFileWriter file(path);
    writeFabric(file.stream(), fabric, options, format, how);
    file.commit();
    return;
  }
  writeObjPair(path, fabricMaterials(fabric).materials,
               [&](std::ostream& out, const std::string& mtlName) {
                 writeFabric(out, fabric, options, format, how, nullptr, mtlName);
               });
}

}  // namespace knitsim
