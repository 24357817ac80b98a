// knitsim._knitsim: the library for Python scripts and notebooks. One call per CLI capability;
// the spec goes through the library's own spec reader, so every key a spec file takes is a
// keyword argument, with the same checks and messages. knitsim/__init__.py re-exports it.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>

#include "arrays.hpp"
#include "convert.hpp"
#include "knitsim/analysis/analysis.hpp"
#include "knitsim/analysis/engineering.hpp"
#include "knitsim/errors.hpp"
#include "knitsim/io/export.hpp"
#include "knitsim/machine/machine_settings.hpp"
#include "knitsim/mechanics/free_boundary.hpp"
#include "knitsim/mechanics/physical.hpp"
#include "knitsim/mechanics/relax.hpp"
#include "knitsim/render/image.hpp"
#include "knitsim/render/offscreen.hpp"
#include "knitsim/render/render_error.hpp"
#include "knitsim/spec/spec.hpp"
#include "render_worker.hpp"

namespace py = pybind11;

namespace knitsim::python {

namespace {

// --- Errors -------------------------------------------------------------------------------------

// Raises knitsim._errors.<name>(message[, field]); the classes live in Python so that they
// pickle and carry docstrings. If even that fails, a plain RuntimeError with the message.
void raise(const char* name, const std::string& message, const std::string* field = nullptr) {
  try {
    const py::object cls = py::module_::import("knitsim._errors").attr(name);
    const py::object error = field ? cls(message, *field) : cls(message);
    PyErr_SetObject(cls.ptr(), error.ptr());
  } catch (const py::error_already_set&) {
    PyErr_Clear();
    PyErr_SetString(PyExc_RuntimeError, message.c_str());
  }
}

void translateErrors(std::exception_ptr error) {
  // Children before parents. What is not knitsim's falls through to pybind11's own translation
  // (std::bad_alloc: MemoryError, other std::exception: RuntimeError).
  try {
    std::rethrow_exception(error);
  } catch (const InvalidParameterError& e) {
    raise("InvalidParameterError", e.what(), &e.field());
  } catch (const SpecFileError& e) {
    raise("SpecFileError", e.what());
  } catch (const ChartError& e) {
    raise("ChartError", e.what());
  } catch (const InvalidInputError& e) {
    raise("InvalidInputError", e.what());
  } catch (const render::RenderError& e) {
    raise("RenderError", e.what());
  } catch (const NumericalError& e) {
    raise("NumericalError", e.what());
  } catch (const PhysicalValidityError& e) {
    raise("PhysicalValidityError", e.what());
  } catch (const IoError& e) {
    raise("IoError", e.what());
  } catch (const Error& e) {
    raise("RuntimeFailure", e.what());
  }
}

// --- Keyword options ----------------------------------------------------------------------------

// Python's own message for a keyword a function does not take.
void checkKeywords(const py::kwargs& kwargs, const char* function,
                   std::initializer_list<std::string_view> allowed) {
  for (const auto& [key, value] : kwargs) {
    const auto name = key.cast<std::string>();
    bool known = false;
    for (const std::string_view a : allowed) known = known || a == name;
    if (!known)
      throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" +
                           name + "'");
  }
}

#define KNITSIM_SWEEP_KEYWORDS "samples_per_loop", "sides", "cross_section", "aspect", "style"

const py::handle get(const py::kwargs& kwargs, const char* key) {
  return kwargs.contains(key) ? py::handle(kwargs[key]) : py::handle();
}

// The sweep options the CLI's --samples-per-loop, --sides, --cross-section, --aspect and --style
// set, checked by the library (SweepOptions::validate).
SweepOptions sweepOptions(const py::kwargs& kwargs) {
  SweepOptions o;
  if (auto v = get(kwargs, "samples_per_loop")) o.samplesPerLoop = toInt(v, "samples_per_loop");
  if (auto v = get(kwargs, "sides")) o.sides = toInt(v, "sides");
  if (auto v = get(kwargs, "cross_section"))
    o.section.shape = parseCrossSectionShape(toText(v, "cross_section"));
  if (auto v = get(kwargs, "aspect")) o.section.aspect = toDouble(v, "aspect");
  if (auto v = get(kwargs, "style")) o.style = parseYarnStyle(toText(v, "style"));
  o.validate();
  return o;
}

std::string pathText(const py::handle& path) {
  // str, bytes or os.PathLike, as open() takes them.
  return py::module_::import("os").attr("fsdecode")(path).cast<std::string>();
}

// --- Fabric -------------------------------------------------------------------------------------

// As the CLI: the spec file, then the keys given over it, then the machine settings resolved
// (stitch length, relaxation state, yarn count -> W, C, H, d), then validation.
std::unique_ptr<Fabric> makeFabric(const nlohmann::json& keys, const std::string* specFile) {
  FabricSpec spec;
  if (specFile) spec = loadSpecFile(*specFile, spec);
  spec = applySpecJson(keys, spec);
  spec = resolveFabricSpec(spec);
  spec.validate();
  py::gil_scoped_release release;  // --relax can take seconds
  return std::make_unique<Fabric>(std::move(spec));
}

nlohmann::json dictToJson(const py::dict& dict) {
  for (const auto& [key, value] : dict)
    if (!PyUnicode_Check(key.ptr()))
      throw SpecFileError("a spec's keys are text (the spec file's names), got " + describe(key));
  return kwargsToJson(dict);
}

std::unique_ptr<Fabric> fabricFromSpec(const py::object& source, const py::kwargs& overrides) {
  nlohmann::json keys = dictToJson(overrides);
  if (PyDict_Check(source.ptr())) {
    nlohmann::json merged = dictToJson(source.cast<py::dict>());
    merged.update(keys);  // the keywords win, as the command line wins over --spec
    return makeFabric(merged, nullptr);
  }
  if (!py::isinstance<py::str>(source) && !py::isinstance<py::bytes>(source) &&
      !py::hasattr(source, "__fspath__"))
    throw py::type_error("Fabric.from_spec() takes a spec file's path or a dict, got " +
                         describe(source));
  const std::string path = pathText(source);
  return makeFabric(keys, &path);
}

py::object analyze(const Fabric& fabric) {
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    j = analysisToJson(analyzeFabric(fabric));
    const auto& relaxation = fabric.relaxation();
    j["relaxation"] = relaxation ? relaxationToJson(*relaxation) : nlohmann::json(nullptr);
    // The physical relaxation's report (relax="physical", or relax=True on a pattern), with the
    // relaxed loop's figures, as `analyze --json` has it.
    if (const auto& physical = fabric.physicalRelaxation()) {
      nlohmann::json r = physicalRelaxationToJson(*physical);
      r["loop_width_mm"] = j.at("loop_width_mm");
      r["course_spacing_mm"] = j.at("course_spacing_mm");
      r["wales_per_cm"] = j.at("wales_per_cm");
      r["courses_per_cm"] = j.at("courses_per_cm");
      j["relaxation"] = r;
    }
    if (const FreeRelaxation* free = fabric.freeRelaxation()) j["relaxation"] = freeRelaxationToJson(*free);
    // The machine, weight, width and shrinkage with Munden's constants, as `analyze --json`.
    const FabricSpec& spec = fabric.spec();
    j["engineering"] = spec.stitchLength && spec.yarnCount
                           ? engineeringToJson(analyzeEngineering(engineeringInputs(spec),
                                                                  loadDimensionalConstants("")))
                           : nlohmann::json(nullptr);
  }
  return fromJson(j);
}

void exportMesh(const Fabric& fabric, const py::object& path, const py::kwargs& kwargs) {
  checkKeywords(kwargs, "export", {KNITSIM_SWEEP_KEYWORDS, "instancing"});
  const std::string file = pathText(path);
  static_cast<void>(meshFormatFromPath(file));  // a bad extension fails before anything is swept
  const SweepOptions sweep = sweepOptions(kwargs);
  ExportOptions how;
  if (auto v = get(kwargs, "instancing")) how.instancing = toBool(v, "instancing");
  py::gil_scoped_release release;
  exportFabric(fabric, sweep, file, how);
}

std::string fabricRepr(const Fabric& fabric) {
  std::string text = "knitsim.Fabric(";
  bool first = true;
  const nlohmann::json spec = specToJson(fabric.spec());
  for (const auto& [key, value] : spec.items()) {
    text += (first ? "" : ", ") + key + "=" + describe(fromJson(value));
    first = false;
  }
  return text + ")";
}

// --- Rendering ----------------------------------------------------------------------------------

render::RenderOptions renderOptions(const py::kwargs& kwargs) {
  checkKeywords(
      kwargs, "render",
      {KNITSIM_SWEEP_KEYWORDS, "width", "height", "camera", "view", "azimuth", "elevation", "zoom",
       "background", "msaa", "control_polygon", "occlusion", "full_detail", "impostor"});
  render::RenderOptions o;
  auto& image = o.image;
  if (auto v = get(kwargs, "width")) image.width = toInt(v, "width");
  if (auto v = get(kwargs, "height")) image.height = toInt(v, "height");
  if (auto v = get(kwargs, "msaa")) image.samples = toInt(v, "msaa");
  // The CLI's default as text, parsed as the CLI parses it, so that the pixels are the CLI's.
  image.background = parseHexColor("background", kwargs.contains("background")
                                                     ? toText(kwargs["background"], "background")
                                                     : std::string("#1e2228"));
  image.validate();
  auto& camera = o.camera;
  if (auto v = get(kwargs, "camera"))
    camera.preset = render::parseCameraPreset(toText(v, "camera"));
  if (auto v = get(kwargs, "azimuth")) camera.azimuthDegrees = toDouble(v, "azimuth");
  if (auto v = get(kwargs, "elevation")) camera.elevationDegrees = toDouble(v, "elevation");
  if (auto v = get(kwargs, "zoom")) camera.zoom = toDouble(v, "zoom");
  camera.validate();
  auto& scene = o.scene;
  scene.sweep = sweepOptions(kwargs);
  if (auto v = get(kwargs, "view")) scene.view = render::parseView(toText(v, "view"));
  if (auto v = get(kwargs, "control_polygon")) scene.controlPolygon = toBool(v, "control_polygon");
  if (auto v = get(kwargs, "occlusion")) scene.ambientOcclusion = toBool(v, "occlusion");
  if (auto v = get(kwargs, "full_detail")) scene.adaptiveDetail = !toBool(v, "full_detail");
  if (auto v = get(kwargs, "impostor")) scene.impostor = toBool(v, "impostor");
  return o;
}

py::array_t<std::uint8_t> renderArray(const Fabric& fabric, const py::kwargs& kwargs) {
  const render::RenderOptions options = renderOptions(kwargs);
  render::Rendering r;
  {
    py::gil_scoped_release release;
    r = renderOnWorker(fabric, options);
  }
  // The pixels' vector is handed to numpy as it is: no copy.
  auto* pixels = new std::vector<std::uint8_t>(std::move(r.image.rgba));
  const py::capsule owner(pixels,
                          [](void* p) { delete static_cast<std::vector<std::uint8_t>*>(p); });
  return py::array_t<std::uint8_t>(
      {py::ssize_t{r.image.height}, py::ssize_t{r.image.width}, py::ssize_t{4}}, pixels->data(),
      owner);
}

py::object reprPng(const Fabric& fabric) {
  render::RenderOptions options;
  options.image.width = 640;
  options.image.height = 400;
  std::vector<std::uint8_t> png;
  try {
    py::gil_scoped_release release;
    png = render::encodePng(renderOnWorker(fabric, options).image);
  } catch (const render::RenderError&) {
    return py::none();  // no OpenGL here: the notebook shows the text form
  }
  return py::bytes(reinterpret_cast<const char*>(png.data()), png.size());
}

// --- Docstrings ---------------------------------------------------------------------------------

const char* fabricDoc() {
  static const std::string doc = [] {
    std::string d =
        "Fabric(**spec)\n\n"
        "A knitted fabric, built from the spec's keys (the names of a spec file and of\n"
        "`knitsim --help`), checked as the CLI checks them: a bad value raises\n"
        "InvalidParameterError naming the key. Unset keys keep their defaults (a dry-relaxed\n"
        "20 tex cotton single jersey, 12 x 12 loops). The keys:\n\n";
    for (const SpecKey& key : specKeys())
      d += "  " + std::string(key.key) + ": " + std::string(key.help) + "\n";
    d += "\nExample: knitsim.Fabric(courses=20, wales=30, stitch_length=3.0, yarn_count='30Ne')";
    return d;
  }();
  return doc.c_str();
}

}  // namespace

}  // namespace knitsim::python

PYBIND11_MODULE(_knitsim, m) {
  using namespace knitsim;
  using namespace knitsim::python;
  m.doc() = "knitsim: yarn-level 3D models of knitted fabric (the C++ library, from Python)";
  m.attr("__version__") = KNITSIM_VERSION;
  py::register_exception_translator(&translateErrors);

  py::class_<Fabric>(m, "Fabric", fabricDoc())
      .def(py::init([](const py::kwargs& spec) { return makeFabric(dictToJson(spec), nullptr); }))
      .def_static("from_spec", &fabricFromSpec, py::arg("spec"),
                  "Fabric.from_spec(spec, **overrides)\n\n"
                  "A fabric from a spec file (a path) or a dict of the same keys, with keyword\n"
                  "overrides on top, as `knitsim --spec FILE` with options after it. A missing or\n"
                  "malformed file raises SpecFileError.")
      .def_static(
          "from_knitout",
          [](const py::object& path, const py::kwargs& spec) {
            nlohmann::json keys = dictToJson(spec);
            keys["knitout"] = pathText(path);
            return makeFabric(keys, nullptr);
          },
          py::arg("path"),
          "Fabric.from_knitout(path, **spec)\n\n"
          "The fabric a knitout program knits, of one layer or two (spec key `knitout`, as\n"
          "`knitsim --knitout FILE.k`): the program's courses and needles are the fabric's m\n"
          "and n unless given, its ;;Gauge: the needle pitch W unless loop_width is given. A\n"
          "malformed program, or a two-layer body it cannot lay out, raises ChartError naming\n"
          "FILE:LINE.")
      .def_property_readonly(
          "spec", [](const Fabric& f) { return fromJson(specToJson(f.spec())); },
          "The resolved spec as a dict of spec keys, as a spec file would hold it: what was\n"
          "given, and W, C, H, d unless they were derived from the machine settings.\n"
          "Fabric(**f.spec) builds the same fabric.")
      .def_property_readonly("courses", &Fabric::courses, "m, the number of courses (rows).")
      .def_property_readonly("wales", &Fabric::wales, "n, the number of wales (columns).")
      .def(
          "path",
          [](const Fabric& f, const py::object& samplesPerLoop) {
            return pathArrays(f, toInt(samplesPerLoop, "samples_per_loop"));
          },
          py::arg("samples_per_loop") = 64,
          "path(samples_per_loop=64) -> dict\n\n"
          "Dense samples along each course's centreline, the rows of `knitsim path`:\n"
          "course, yarn, wale (int32, N) and xyz (float64, N x 3, mm), N = m (n S + 1),\n"
          "samples_per_loop S from 1 to 4096.")
      .def("curves", &curveArrays,
           "curves() -> list[dict]\n\n"
           "Each course's cubic NURBS, as `knitsim curve --format json`: course, degree, knots,\n"
           "weights, control_points (K x 3), data_points (16 n + 1 x 3) and data_parameters,\n"
           "numpy float64 arrays.")
      .def(
          "mesh",
          [](const Fabric& f, const py::kwargs& kwargs) {
            checkKeywords(kwargs, "mesh", {KNITSIM_SWEEP_KEYWORDS});
            return meshArrays(f, sweepOptions(kwargs));
          },
          "mesh(*, samples_per_loop=64, sides=16, cross_section='circle', aspect=1.0,\n"
          "     style='tube') -> dict\n\n"
          "The swept yarn surfaces as one indexed triangle mesh, the vertices and triangles of\n"
          "`knitsim export FILE.ply` in the same order: positions, normals (float32, V x 3, mm),\n"
          "uvs (float32, V x 2), colors (float32, V x 3, the yarn's sRGB in [0, 1]) and\n"
          "indices (uint32, F x 3, counter-clockwise seen from outside).")
      .def("export", &exportMesh, py::arg("path"),
           "export(path, *, samples_per_loop=64, sides=16, cross_section='circle', aspect=1.0,\n"
           "       style='tube', instancing=False) -> None\n\n"
           "Writes the yarn surfaces as .glb, .gltf, .ply, .obj (+ .mtl) or .stl, picked by the\n"
           "extension, atomically (a failure leaves no file), as `knitsim export`.")
      .def("analyze", &analyze,
           "analyze() -> dict\n\n"
           "Loop length, densities, Munden's constants, tightness, GSM, cover, clearance and\n"
           "interpenetration (and the relaxation, when relax=True or relax='physical': energies,\n"
           "gradient norm, iterations, seconds, converged, accepted): the keys and values of\n"
           "`knitsim analyze --json`.")
      .def("_repr_png_", &reprPng,
           "A 640 x 400 PNG of the fabric for notebooks (None where no OpenGL can be had).")
      .def("__repr__", &fabricRepr);

  m.def("render", &renderArray, py::arg("fabric"),
        "render(fabric, *, width=1280, height=720, camera='front', view='fabric', azimuth=0.0,\n"
        "       elevation=0.0, zoom=1.0, background='#1e2228', msaa=8, control_polygon=False,\n"
        "       occlusion=True, full_detail=False, impostor=True, samples_per_loop=64,\n"
        "       sides=16, cross_section='circle', aspect=1.0, style='tube') -> numpy.ndarray\n\n"
        "The picture `knitsim render` draws, as uint8 RGBA, height x width x 4, top row first.\n"
        "Headless (EGL); one renderer per process, on a thread of its own. Raises RenderError\n"
        "when no OpenGL 3.3 can be had.");
  m.def("renderer_description", &rendererDescription,
        "renderer_description() -> str\n\nThe GL driver the renderer runs on.");
}
