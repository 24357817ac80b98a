#include "knitsim/viewer/viewer.hpp"

// GLFW would include the system GL header; epoxy must come first and provides the declarations.
#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>

#include "knitsim/analysis/analysis.hpp"
#include "knitsim/errors.hpp"
#include "knitsim/io/export.hpp"
#include "knitsim/machine/knitting_machine.hpp"
#include "knitsim/machine/machine_settings.hpp"
#include "knitsim/render/headless_context.hpp"
#include "knitsim/render/renderer.hpp"
#include "knitsim/spec/spec.hpp"
#include "knitsim/spec/yarn_structure.hpp"
#include "knitsim/stitch/chart.hpp"

namespace knitsim::viewer {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string glfwErrorText;

void onGlfwError(int code, const char* description) {
  glfwErrorText = std::string(description) + " (GLFW error " + std::to_string(code) + ")";
}

// GLFW is process-wide: initialised by the first viewer and kept until the process exits, so a
// second window does not reconnect to the display.
bool glfwReady = false;

void ensureGlfw() {
  if (glfwReady) return;
  glfwSetErrorCallback(onGlfwError);
  if (!glfwInit())
    throw render::RenderError("cannot open a window: " +
                              (glfwErrorText.empty() ? std::string("no display") : glfwErrorText) +
                              "; `knitsim render` draws pictures without a display");
  glfwReady = true;
  std::atexit(glfwTerminate);
}

constexpr std::array<const char*, 4> kSectionNames = {"circle", "ellipse", "racetrack",
                                                      "lenticular"};
constexpr std::array<const char*, 3> kStyleNames = {"tube", "spheres", "central path"};
// In YarnDetail order: the combo's index is the enum's value.
constexpr std::array<const char*, 3> kDetailNames = {"tube", "ply", "fibre"};
static_assert(static_cast<int>(YarnDetail::Tube) == 0 && static_cast<int>(YarnDetail::Ply) == 1 &&
              static_cast<int>(YarnDetail::Fibre) == 2);

// Panel limits: what the sliders allow. The library's own limits are wider.
constexpr double kMinLength = 0.01;
constexpr double kMaxLength = 20.0;
constexpr int kPanelMaxLoops = 1000;
constexpr int kPanelWidth = 400;

// How far the level of detail the camera asks for may drift from the one drawn before the scene
// is swept again, and how far past its threshold an impostor stays one: without the margin,
// zooming across a step would switch meshes back and forth.
constexpr double kDetailHysteresis = 1.3;

// How the fabric is drawn: the loops at a sweep and a yarn detail, or the renderer's impostor
// (its tile's loops at the requested sweep and detail).
struct Detail {
  bool impostor = false;
  SweepOptions sweep;
  YarnDetail detail = YarnDetail::Tube;
  bool operator==(const Detail& o) const {
    return impostor == o.impostor && sweep.samplesPerLoop == o.sweep.samplesPerLoop &&
           sweep.sides == o.sweep.sides && detail == o.detail;
  }
};

double ratio(int a, int b) {
  return static_cast<double>(std::max(a, b)) / static_cast<double>(std::max(1, std::min(a, b)));
}

// About: the rings times the ring points, two triangles each, for every loop (every ply of it at
// ply and fibre detail: the plies' sides are fewer, their rings at least as many; the fibres are
// drawn as ribbons in their own pass).
double loopTriangles(const Fabric& fabric, const SweepOptions& sweep, YarnDetail detail) {
  const double plies =
      detail != YarnDetail::Tube ? resolveYarnStructure(fabric.spec()).plies : 1.0;
  return 2.0 * plies * sweep.samplesPerLoop * sweep.sides * static_cast<double>(fabric.loopCount());
}

// The choice `knitsim render` makes (render/src/offscreen.cpp), with the viewer's triangle budget
// and hysteresis on top. `current`: what is drawn now, if anything.
Detail chooseDetail(const Fabric& fabric, const render::SceneOptions& options,
                    const render::Camera& camera, int height, long triangleBudget,
                    const Detail* current) {
  if (options.view == render::View::Path) return {false, options.sweep, YarnDetail::Tube};
  if (!options.adaptiveDetail) return {false, options.sweep, options.detail};
  const double perPixel = camera.worldPerPixel(height);
  const SweepOptions lod = render::levelOfDetail(fabric, options.sweep, perPixel);
  // Plies where they are wide enough, as `knitsim render` draws them (render::detailForPixels).
  const YarnDetail detail = render::detailForPixels(fabric, options.detail, perPixel);
  if (options.impostor && options.view == render::View::Fabric) {
    const bool overBudget = loopTriangles(fabric, lod, detail) > static_cast<double>(triangleBudget);
    double cellPixels = overBudget ? kBusyImpostorCellPixels : render::kImpostorCellPixels;
    if (current && current->impostor) cellPixels *= kDetailHysteresis;
    // The tile at the detail asked: up to kBusyImpostorCellPixels a loop its plies show. Its
    // fibres would be hundredths of a pixel, so a tile keeps the plies (render::chooseDetailLevel).
    if (render::impostorApplies(fabric, camera, height, cellPixels))
      return {true, options.sweep,
              options.detail == YarnDetail::Fibre ? YarnDetail::Ply : options.detail};
  }
  if (current && !current->impostor && current->detail == detail &&
      ratio(current->sweep.samplesPerLoop, lod.samplesPerLoop) < kDetailHysteresis &&
      ratio(current->sweep.sides, lod.sides) < kDetailHysteresis)
    return *current;
  return {false, lod, detail};
}

// Spec keys whose edit is resolved again (resolveFabricSpec), and the derived keys that edit
// takes back from an earlier explicit value: the last edit wins.
const std::map<std::string_view, std::vector<std::string_view>>& machineSettingKeys() {
  static const std::map<std::string_view, std::vector<std::string_view>> keys = {
      {"stitch_length", {"loop_width", "course_spacing", "loop_height"}},
      {"relaxation_state", {"loop_width", "course_spacing", "loop_height"}},
      {"yarn_count", {"yarn_diameter", "yarn_count", "yarn_tex"}},
      {"yarn_tex", {"yarn_diameter", "yarn_count", "yarn_tex"}},
      {"fibre", {"yarn_diameter"}},
      {"fibre_density", {"yarn_diameter"}},
      {"yarn_preset", {"yarn_diameter"}},  // the preset's fibre density: d from the count
  };
  return keys;
}

// A number as the panel's text fields show it: short, and read back to the same value.
std::string numberText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

struct Viewer::Impl {
  ViewerOptions options;
  GLFWwindow* window = nullptr;
  bool imguiReady = false;
  std::unique_ptr<render::Renderer> renderer;
  std::optional<Fabric> fabric;
  FabricSpec edited;
  render::SceneOptions scene;
  render::CameraOptions camera;
  Vec3 pan = Vec3::Zero();
  Rgb background{0.118F, 0.133F, 0.157F};
  std::string error;
  std::string status;
  RebuildTiming timing;
  std::optional<FabricAnalysis> analysis;
  std::optional<EngineeringAnalysis> engineering;
  render::Bounds framed;  // what the camera frames: the fabric at the requested sweep
  Detail drawn;           // how the scene on the GPU draws it
  render::DrawStatistics drawStats;
  FrameTimes frameTimes;
  double frameMsSum = 0.0;  // of the frames after the first
  // The panel's text fields by spec key, refreshed from the fabric after each rebuild (a refused
  // edit stays in its field, beside the message).
  std::map<std::string, std::array<char, 512>, std::less<>> fields;
  bool refreshFields = true;
  bool showPanel = true;
  long framesDrawn = 0;
  long framesReadBack = 0;
  long lastFrameNumber = -1;  // the frame lastFrame holds; -1: none
  std::array<char, 512> exportPath{};
  std::array<char, 512> screenshotPath{};
  std::optional<std::filesystem::path> pendingScreenshot;
  render::Image lastFrame;
  double lastX = 0.0;
  double lastY = 0.0;
  bool dragging = false;

  // Whether a fabric whose figures cannot be computed (analyzeFabric throws, as a NumericalError
  // for loops that reach too far) is taken: not for an edit, which keeps the last good fabric;
  // at start-up, where there is none, it is drawn with the error in the panel.
  enum class Figures { Required, Optional };

  // Everything is built before anything is replaced: a throw leaves the last good fabric.
  void rebuild(const FabricSpec& spec, const render::SceneOptions& sceneOptions,
               Figures figures = Figures::Required) {
    auto t0 = Clock::now();
    Fabric next(spec);
    std::optional<FabricAnalysis> nextAnalysis;
    std::optional<EngineeringAnalysis> nextEngineering;
    std::string figuresError;
    try {
      nextAnalysis = analyzeFabric(next);
      // As `knitsim analyze`: only when the stitch length and the count are known.
      if (next.spec().stitchLength && next.spec().yarnCount)
        nextEngineering =
            analyzeEngineering(engineeringInputs(next.spec()), mundenDimensionalConstants());
    } catch (const Error& e) {
      if (figures == Figures::Required) throw;
      figuresError = std::string("figures: ") + e.what();
    }
    const double fabricMs = msSince(t0);
    t0 = Clock::now();
    // Framed from the tube, as `knitsim render` frames it: the plies fill the same envelope.
    render::SceneOptions framing = sceneOptions;
    framing.detail = YarnDetail::Tube;
    render::Scene built = render::buildScene(next, framing, background);
    // Framed as `knitsim render` frames it, then drawn at the detail that camera needs.
    const render::Bounds nextFramed = built.bounds;
    int width = 0;
    int height = 0;
    glfwGetFramebufferSize(window, &width, &height);
    // The panel as it will be drawn (at start-up its ImGui is not made yet).
    const Detail detail =
        chooseDetail(next, sceneOptions,
                     cameraFor(nextFramed, std::max(width, 64), std::max(height, 64), showPanel),
                     std::max(height, 64), options.triangleBudget, nullptr);
    if (!(detail == Detail{false, sceneOptions.sweep, YarnDetail::Tube}))
      built = buildDetailed(next, sceneOptions, detail);
    const double sceneMs = msSince(t0);
    t0 = Clock::now();
    glfwMakeContextCurrent(window);  // an offscreen renderer in this process may own the thread
    renderer->setScene(built);
    glFinish();  // count the upload, not just its queueing (once a rebuild, not a frame)
    timing = {fabricMs, sceneMs, msSince(t0)};
    fabric.emplace(std::move(next));
    scene = sceneOptions;
    edited = spec;
    analysis = std::move(nextAnalysis);
    engineering = std::move(nextEngineering);
    framed = nextFramed;
    drawn = detail;
    error = figuresError;
    refreshFields = true;
  }

  [[nodiscard]] render::Scene buildDetailed(const Fabric& f, const render::SceneOptions& o,
                                            const Detail& detail) const {
    return render::buildDetailScene(f, o, {detail.detail, detail.impostor, detail.sweep}, background);
  }

  // Before a frame: sweep again when the camera has moved far enough from the detail drawn.
  void updateDetail(int width, int height) {
    if (!fabric) return;
    const Detail want = chooseDetail(*fabric, scene, currentCamera(width, height), height,
                                     options.triangleBudget, &drawn);
    if (want == drawn) return;
    try {
      const render::Scene built = buildDetailed(*fabric, scene, want);
      renderer->setScene(built);
      drawn = want;
    } catch (const Error& e) {
      error = e.what();  // the scene drawn so far stays
    }
  }

  bool applyField(std::string_view key, const std::string& text);

  void drawFrame(bool readBack);

  [[nodiscard]] render::Camera currentCamera(int width, int height) const {
    return cameraFor(framed, width, height, showPanel && imguiReady);
  }

  [[nodiscard]] render::Camera cameraFor(const render::Bounds& bounds, int width, int height,
                                         bool panel) const {
    // With the panel open, frame the fabric in the part of the window the panel leaves free.
    const int panelPx = panel ? std::min(kPanelWidth + 10, width / 2) : 0;
    render::Camera cam = render::frameBounds(bounds, camera, width - panelPx, height);
    cam.aspect = static_cast<double>(width) / static_cast<double>(height);
    const Vec3 forward = (cam.target - cam.eye).normalized();
    const Vec3 right = forward.cross(cam.up).normalized();
    const Vec3 shift = pan - right * (0.5 * panelPx * cam.worldPerPixel(height));
    cam.eye += shift;
    cam.target += shift;
    return cam;
  }

  void resetCamera(render::CameraPreset preset) {
    camera = options.camera;
    camera.preset = preset;
    camera.azimuthDegrees = 0.0;
    camera.elevationDegrees = 0.0;
    pan.setZero();
  }

  void handleMouse() {
    double x = 0.0;
    double y = 0.0;
    glfwGetCursorPos(window, &x, &y);
    const bool overPanel = imguiReady && ImGui::GetIO().WantCaptureMouse;
    const bool left = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    const bool right = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
                       glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
    if (!left && !right) dragging = false;
    if ((left || right) && !dragging && !overPanel) dragging = true;
    if (dragging) {
      const double dx = x - lastX;
      const double dy = y - lastY;
      if (left) {  // orbit
        camera.azimuthDegrees -= 0.4 * dx;
        camera.elevationDegrees = std::clamp(camera.elevationDegrees + 0.4 * dy, -89.0, 89.0);
      } else {  // pan in the view plane
        int w = 0;
        int h = 0;
        glfwGetFramebufferSize(window, &w, &h);
        const render::Camera cam = currentCamera(std::max(w, 1), std::max(h, 1));
        const Vec3 forward = (cam.target - cam.eye).normalized();
        const Vec3 right3 = forward.cross(cam.up).normalized();
        const Vec3 up3 = right3.cross(forward);
        const double perPixel = cam.worldPerPixel(std::max(h, 1));
        pan += (-dx * right3 + dy * up3) * perPixel;
      }
    }
    lastX = x;
    lastY = y;
  }

  void drawPanel();
};

namespace {

void onScroll(GLFWwindow* window, double /*dx*/, double dy) {
  auto* impl = static_cast<Viewer::Impl*>(glfwGetWindowUserPointer(window));
  if (!impl || (impl->imguiReady && ImGui::GetIO().WantCaptureMouse)) return;
  impl->camera.zoom = std::clamp(impl->camera.zoom * std::pow(1.15, dy), 0.05, 200.0);
}

void onKey(GLFWwindow* window, int key, int /*scancode*/, int action, int /*mods*/) {
  auto* impl = static_cast<Viewer::Impl*>(glfwGetWindowUserPointer(window));
  if (!impl || action != GLFW_PRESS || (impl->imguiReady && ImGui::GetIO().WantCaptureKeyboard))
    return;
  switch (key) {
    case GLFW_KEY_R: impl->resetCamera(impl->options.camera.preset); break;
    case GLFW_KEY_F: impl->resetCamera(render::CameraPreset::Front); break;
    case GLFW_KEY_B: impl->resetCamera(render::CameraPreset::Back); break;
    case GLFW_KEY_O: impl->resetCamera(render::CameraPreset::Oblique); break;
    case GLFW_KEY_P: impl->showPanel = !impl->showPanel; break;
    case GLFW_KEY_ESCAPE: glfwSetWindowShouldClose(window, GLFW_TRUE); break;
    default: break;
  }
}

bool dragLength(const char* label, double& value) {
  const double speed = std::max(1e-4, value * 0.005);
  return ImGui::DragScalar(label, ImGuiDataType_Double, &value, static_cast<float>(speed),
                           &kMinLength, &kMaxLength, "%.3f mm", ImGuiSliderFlags_AlwaysClamp);
}

}  // namespace

bool Viewer::Impl::applyField(std::string_view key, const std::string& text) {
  FabricSpec next = edited;
  try {
    const std::string k(key);
    const bool yarnKey = key == "plies" || key == "twist" || key == "twist_direction" ||
                         key == "hairiness" || key == "hair_length";
    if (text.empty() && (key == "stitch_length" || key == "needles" || key == "colorwork" || yarnKey)) {
      // Nothing typed: back to none (W, C, H stay as they are; needles from π·D·G; the yarn's
      // structure from the count and the preset).
      if (key == "stitch_length") next.stitchLength.reset();
      if (key == "needles") next.machine.needles.reset();
      if (key == "plies") next.yarnStructure.plies.reset();
      if (key == "twist") next.yarnStructure.twist.reset();
      if (key == "twist_direction") next.yarnStructure.direction.reset();
      if (key == "hairiness") next.yarnStructure.hairiness.reset();
      if (key == "hair_length") next.yarnStructure.hairLength.reset();
      if (key == "colorwork") {
        next.colorwork.reset();
        next.colorworkFile.clear();
      }
      next.explicitKeys.erase(k);
    } else {
      const auto derived = machineSettingKeys().find(key);
      if (derived != machineSettingKeys().end())
        for (std::string_view d : derived->second) next.explicitKeys.erase(std::string(d));
      setSpecField(next, key, text);  // the command line's parser: its messages too
      if (derived != machineSettingKeys().end()) next = resolveFabricSpec(next);
    }
    rebuild(next, scene);
    return true;
  } catch (const Error& e) {
    // A value that parsed but does not build stays in the panel, so the next edit can complete
    // it; text that did not parse leaves the spec as it was. The fabric drawn is the last good one.
    error = e.what();
    edited = next;
    return false;
  }
}

namespace {

// The text a field shows for the spec's current value.
std::string fieldText(const FabricSpec& spec, std::string_view key) {
  if (key == "stitch_length") return spec.stitchLength ? numberText(*spec.stitchLength) : "";
  if (key == "yarn_count") return spec.yarnCount ? toString(*spec.yarnCount) : "";
  if (key == "gauge") return numberText(spec.machine.gauge);
  if (key == "machine_diameter") return numberText(spec.machine.diameter);
  if (key == "feeders") return numberText(spec.machine.feeders);
  if (key == "needles") return spec.machine.needles ? numberText(*spec.machine.needles) : "";
  if (key == "rpm") return numberText(spec.machine.rpm);
  if (key == "efficiency") return numberText(spec.machine.efficiency);
  if (key == "chart") return spec.chartFile;
  if (key == "colorwork") return spec.colorworkFile;
  const YarnStructure& y = spec.yarnStructure;
  if (key == "plies") return y.plies ? std::to_string(*y.plies) : "";
  if (key == "twist") return y.twist ? numberText(*y.twist) : "";
  if (key == "hairiness") return y.hairiness ? numberText(*y.hairiness) : "";
  if (key == "hair_length") return y.hairLength ? numberText(*y.hairLength) : "";
  return "";
}

// A combo over names; returns the one picked this frame, if any.
std::optional<std::string> pickName(const char* label, const std::string& current,
                                    const std::vector<std::string>& names) {
  std::optional<std::string> picked;
  if (ImGui::BeginCombo(label, current.c_str())) {
    for (const std::string& name : names) {
      const bool selected = name == current;
      if (ImGui::Selectable(name.c_str(), selected) && !selected) picked = name;
      if (selected) ImGui::SetItemDefaultFocus();
    }
    ImGui::EndCombo();
  }
  return picked;
}

void figure(const char* name, const char* format, double value, const char* unit) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  ImGui::Text("%-22s %10s %s", name, text, unit);
}

}  // namespace

void Viewer::Impl::drawPanel() {
  ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
  int windowHeight = 0;
  glfwGetFramebufferSize(window, nullptr, &windowHeight);
  const auto panelHeight = static_cast<float>(std::max(windowHeight - 20, 100));
  ImGui::SetNextWindowSize(ImVec2(kPanelWidth, panelHeight), ImGuiCond_FirstUseEver);
  ImGui::Begin("knitsim");
  ImGui::PushItemWidth(-150.0F);  // room for the labels
  FabricSpec spec = edited;
  render::SceneOptions sceneNext = scene;
  bool changed = false;
  // Text and choice fields are applied after the panel, one per frame (applyField).
  std::optional<std::pair<std::string, std::string>> field;

  if (refreshFields) {
    for (const char* key : {"stitch_length", "yarn_count", "gauge", "machine_diameter", "feeders",
                            "needles", "rpm", "efficiency", "chart", "colorwork", "plies", "twist",
                            "hairiness", "hair_length"}) {
      std::array<char, 512>& buffer = fields[key];
      std::snprintf(buffer.data(), buffer.size(), "%s", fieldText(edited, key).c_str());
    }
    refreshFields = false;
  }
  // A text field applied on Enter or when it loses focus after an edit.
  const auto textField = [&](const char* label, const char* key, const char* hint = "") {
    std::array<char, 512>& buffer = fields[key];
    const bool enter = ImGui::InputTextWithHint(label, hint, buffer.data(), buffer.size(),
                                                ImGuiInputTextFlags_EnterReturnsTrue);
    if (enter || ImGui::IsItemDeactivatedAfterEdit())
      field.emplace(key, std::string(buffer.data()));
  };
  // Values dragged by hand are explicit: a later stitch length or count does not overwrite them
  // unless it is itself the later edit (applyField).
  const auto drag = [&](const char* label, double& value, const char* key) {
    if (dragLength(label, value)) {
      spec.explicitKeys.insert(key);
      changed = true;
    }
  };

  // At the top, where it is seen however long the panel: why the last edit is not drawn.
  if (!error.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0F, 0.4F, 0.35F, 1.0F));
    ImGui::TextWrapped("%s", error.c_str());
    ImGui::PopStyleColor();
  }
  ImGui::TextUnformatted("Loop");
  drag("W loop width", spec.loop.loopWidth, "loop_width");
  drag("H loop height", spec.loop.loopHeight, "loop_height");
  drag("d yarn diameter", spec.loop.yarnDiameter, "yarn_diameter");
  drag("C course spacing", spec.loop.courseSpacing, "course_spacing");
  drag("T thickness", spec.loop.thickness, "thickness");
  ImGui::TextUnformatted("Fabric");
  if (ImGui::DragInt("m courses", &spec.courses, 0.2F, 1, kPanelMaxLoops, "%d",
                     ImGuiSliderFlags_AlwaysClamp)) {
    spec.explicitKeys.insert("courses");
    changed = true;
  }
  if (ImGui::DragInt("n wales", &spec.wales, 0.2F, 1, kPanelMaxLoops, "%d",
                     ImGuiSliderFlags_AlwaysClamp)) {
    spec.explicitKeys.insert("wales");
    changed = true;
  }

  changed |= ImGui::Checkbox("relax (move points until yarns clear)", &spec.relax);

  if (ImGui::CollapsingHeader("Stitches", ImGuiTreeNodeFlags_DefaultOpen)) {
    // The stitch stage's own list of built-ins; a chart read from a file shows as its name.
    const std::string current = !edited.patternName.empty() ? edited.patternName
                                : !edited.chartFile.empty()
                                    ? std::filesystem::path(edited.chartFile).filename().string()
                                    : std::string("(chart rows)");
    if (auto name = pickName("pattern", current, builtinPatternNames()))
      field.emplace("pattern", *name);
    ImGui::PushID("chart");
    ImGui::SetNextItemWidth(-150.0F);
    textField("##chart", "chart", "chart file");
    ImGui::SameLine();
    if (ImGui::Button("Load chart")) field.emplace("chart", std::string(fields["chart"].data()));
    ImGui::PopID();
    ImGui::PushID("colorwork");
    ImGui::SetNextItemWidth(edited.colorwork ? -200.0F : -150.0F);
    textField("##colorwork", "colorwork", "colourwork file");
    ImGui::SameLine();
    if (ImGui::Button("Load colours"))
      field.emplace("colorwork", std::string(fields["colorwork"].data()));
    if (edited.colorwork) {
      ImGui::SameLine();
      if (ImGui::Button("none")) field.emplace("colorwork", "");
    }
    ImGui::PopID();
    ImGui::TextDisabled("K P T M rows, the last is course 0");
  }

  ImGui::TextUnformatted("Yarn");
  int style = scene.view == render::View::Path ? 2 : (scene.sweep.style == YarnStyle::Spheres ? 1 : 0);
  if (ImGui::Combo("style", &style, kStyleNames.data(), static_cast<int>(kStyleNames.size()))) {
    sceneNext.view = style == 2 ? render::View::Path : render::View::Fabric;
    sceneNext.sweep.style = style == 1 ? YarnStyle::Spheres : YarnStyle::Tube;
    changed = true;
  }
  int section = static_cast<int>(scene.sweep.section.shape);
  if (ImGui::Combo("section", &section, kSectionNames.data(),
                   static_cast<int>(kSectionNames.size()))) {
    sceneNext.sweep.section.shape = static_cast<CrossSectionShape>(section);
    if (sceneNext.sweep.section.shape != CrossSectionShape::Circle &&
        sceneNext.sweep.section.aspect <= 1.0)
      sceneNext.sweep.section.aspect = 1.6;
    changed = true;
  }
  if (sceneNext.sweep.section.shape != CrossSectionShape::Circle) {
    const double lo = 1.0;
    const double hi = 4.0;
    changed |= ImGui::SliderScalar("aspect", ImGuiDataType_Double, &sceneNext.sweep.section.aspect,
                                   &lo, &hi, "%.2f", ImGuiSliderFlags_AlwaysClamp);
  }
  if (spec.courseColors.empty()) spec.courseColors = {kDefaultYarnColor};
  for (size_t k = 0; k < spec.courseColors.size(); ++k) {
    ImGui::PushID(static_cast<int>(k));
    Rgb& c = spec.courseColors[k];
    std::array<float, 3> rgb = {c.r, c.g, c.b};
    const std::string label = "course colour " + std::to_string(k + 1);
    if (ImGui::ColorEdit3(label.c_str(), rgb.data())) {
      c = {rgb[0], rgb[1], rgb[2]};
      changed = true;
    }
    ImGui::PopID();
  }
  if (ImGui::Button("+ stripe") && spec.courseColors.size() < 16) {
    spec.courseColors.push_back(spec.courseColors.size() % 2 ? Rgb{0.75F, 0.22F, 0.17F}
                                                             : kDefaultYarnColor);
    changed = true;
  }
  ImGui::SameLine();
  if (ImGui::Button("- stripe") && spec.courseColors.size() > 1) {
    spec.courseColors.pop_back();
    changed = true;
  }
  if (sceneNext.view == render::View::Path)
    changed |= ImGui::Checkbox("control polygon", &sceneNext.controlPolygon);

  if (ImGui::CollapsingHeader("Yarn structure and light", ImGuiTreeNodeFlags_DefaultOpen)) {
    // Detail and light are scene options; the yarn's keys go through applyField like the
    // machine's, so a value out of range is the library's message and the last good fabric stays.
    int detail = static_cast<int>(scene.detail);
    if (ImGui::Combo("detail", &detail, kDetailNames.data(), static_cast<int>(kDetailNames.size()))) {
      sceneNext.detail = static_cast<YarnDetail>(detail);
      changed = true;
    }
    changed |= ImGui::Checkbox("shadows", &sceneNext.shadows);
    ImGui::SameLine();
    changed |= ImGui::Checkbox("fibre grooves", &sceneNext.fibreGrooves);
    std::vector<std::string> presets;
    for (const YarnPreset& p : yarnPresets()) presets.emplace_back(p.name);
    const std::string preset =
        edited.yarnStructure.preset.empty() ? std::string("ring-cotton") : edited.yarnStructure.preset;
    if (auto name = pickName("yarn preset", preset, presets)) field.emplace("yarn_preset", *name);
    textField("plies", "plies", "1 to 6; empty: the count's");
    textField("twist turns/m", "twist", "empty: from the count");
    const std::vector<std::string> directions = {"S", "Z"};
    const std::string direction =
        edited.yarnStructure.direction ? std::string(toString(*edited.yarnStructure.direction))
                                       : std::string("(default)");
    if (auto name = pickName("twist direction", direction, directions))
      field.emplace("twist_direction", *name);
    textField("hairiness /mm", "hairiness", "the preset's");
    textField("hair length mm", "hair_length", "the preset's");
    if (fabric) {
      try {
        const ResolvedYarn y = resolveYarnStructure(fabric->spec());
        ImGui::TextDisabled("drawn: %d plies, %.0f turns/m %s, %d fibres a ply", y.plies,
                            y.twistPerMetre, std::string(toString(y.direction)).c_str(),
                            y.fibresPerPly);
      } catch (const Error&) {
      }
    }
  }

  if (ImGui::CollapsingHeader("Machine and yarn", ImGuiTreeNodeFlags_DefaultOpen)) {
    textField("L stitch length", "stitch_length", "mm, e.g. 2.8");
    textField("yarn count", "yarn_count", "30Ne, 20tex, 2/30Nm");
    std::vector<std::string> fibres;
    for (const Fibre& f : fibrePresets()) fibres.push_back(f.name);
    const std::string fibre = edited.fibre ? edited.fibre->name : std::string("cotton");
    if (auto name = pickName("fibre", fibre, fibres)) field.emplace("fibre", *name);
    std::vector<std::string> states;
    for (RelaxationState st : {RelaxationState::DryRelaxed, RelaxationState::WetRelaxed,
                               RelaxationState::FullyRelaxed})
      states.push_back(toString(st));
    if (auto name = pickName("state", toString(edited.relaxationState), states))
      field.emplace("relaxation_state", *name);
    const std::vector<std::string> machines = {toString(MachineType::Circular),
                                               toString(MachineType::Flat)};
    if (auto name = pickName("machine", toString(edited.machine.type), machines))
      field.emplace("machine", *name);
    textField("gauge per inch", "gauge");
    if (edited.machine.type == MachineType::Circular)
      textField("diameter inch", "machine_diameter");
    textField("feeders", "feeders");
    textField("needles", "needles",
              edited.machine.type == MachineType::Flat ? "required on a flat bed" : "pi D G");
    textField("rpm", "rpm");
    textField("efficiency", "efficiency", "0 to 1");
  }

  if (changed) {
    try {
      rebuild(spec, sceneNext);
    } catch (const Error& e) {
      // Bad values, or a fabric whose figures fail (NumericalError): the last good one stays.
      error = e.what();
      edited = spec;  // keep what the user typed, show why it is not drawn
    }
  }
  if (field) applyField(field->first, field->second);

  if (ImGui::CollapsingHeader("Engineering", ImGuiTreeNodeFlags_DefaultOpen) && fabric) {
    if (!engineering) {
      ImGui::TextDisabled("give a stitch length and a yarn count (as knitsim analyze)");
    } else {
      const EngineeringAnalysis& e = *engineering;
      const StateOutputs& o = e.analysed();
      ImGui::Text("%s, Munden's constants", toString(e.inputs.state).c_str());
      figure("needles", "%.0f", static_cast<double>(e.needles), "");
      figure("courses per revolution", "%.0f", static_cast<double>(e.coursesPerRevolution), "");
      figure("tightness factor", "%.3f", e.tightnessFactor, "sqrt(tex)/mm");
      if (o.tubularWidthCm) figure("tubular width", "%.1f", *o.tubularWidthCm, "cm");
      figure("open width", "%.1f", o.openWidthCm, "cm");
      figure("areal density", "%.1f", o.arealDensityGsm, "g/m2");
      figure("metres per kg", "%.2f", o.metresPerKg, "m");
      figure("production", "%.2f", e.productionKgPerHour, "kg/h");
      figure("production", "%.1f", o.productionMPerHour, "m/h");
      figure("shrinkage length", "%.2f", o.shrinkageLengthPct, "% from greige");
      figure("shrinkage width", "%.2f", o.shrinkageWidthPct, "% from greige");
      figure("yarn per course", "%.3f", e.yarnPerCourseM, "m");
    }
  }

  if (ImGui::CollapsingHeader("Figures", ImGuiTreeNodeFlags_DefaultOpen) && fabric && analysis) {
    const FabricAnalysis& a = *analysis;
    ImGui::Text("loop length      %.4f mm", a.loopLengthMm);
    ImGui::Text("wales / courses  %.2f / %.2f per cm", a.walesPerCm, a.coursesPerCm);
    ImGui::Text("stitch density   %.1f per cm2", a.stitchDensityPerCm2);
    ImGui::Text("Munden kc kw ks  %.2f %.2f %.2f", a.munden.kc, a.munden.kw, a.munden.ks);
    ImGui::Text("min clearance    %.4f mm", a.clearance.distance);
    if (const auto& r = fabric->relaxation())
      ImGui::Text("relaxed: points moved up to %.4f mm", r->maxDisplacement);
    if (a.interpenetrating)
      ImGui::TextColored(ImVec4(1.0F, 0.4F, 0.35F, 1.0F), "yarns interpenetrate by %.4f mm",
                         a.interpenetrationMm);
    else
      ImGui::TextColored(ImVec4(0.5F, 0.9F, 0.5F, 1.0F), "no interpenetration");
  }
  ImGui::Text("rebuild %.1f ms (fabric %.2f, scene %.1f, upload %.1f)", timing.totalMs(),
              timing.fabricMs, timing.sceneMs, timing.uploadMs);
  const std::string detailName(toString(drawn.detail));
  if (drawStats.impostor)
    ImGui::Text("drawn: impostor of %s, tile at %d x %d; frame %.0f ms", detailName.c_str(),
                drawn.sweep.samplesPerLoop, drawn.sweep.sides, frameTimes.lastMs);
  else
    ImGui::Text("drawn: %s loops at %d x %d, %.2f M triangles; frame %.0f ms", detailName.c_str(),
                drawn.sweep.samplesPerLoop, drawn.sweep.sides,
                static_cast<double>(drawStats.triangles) * 1e-6, frameTimes.lastMs);
  ImGui::Text("shadows: %s", drawStats.shadows ? "drawn" : scene.shadows ? "yarns too thin" : "off");

  ImGui::Separator();
  ImGui::InputText("##export", exportPath.data(), exportPath.size());
  ImGui::SameLine();
  if (ImGui::Button("Export") && fabric) {
    try {
      exportFabric(*fabric, scene.sweep, std::filesystem::path(exportPath.data()));
      status = std::string("exported ") + exportPath.data();
    } catch (const Error& e) {
      status = e.what();
    }
  }
  ImGui::InputText("##shot", screenshotPath.data(), screenshotPath.size());
  ImGui::SameLine();
  if (ImGui::Button("Screenshot")) pendingScreenshot = std::filesystem::path(screenshotPath.data());
  if (!status.empty()) ImGui::TextWrapped("%s", status.c_str());
  ImGui::TextDisabled("drag: orbit  right-drag: pan  wheel: zoom  F/B/O/R: views  P: panel");
  ImGui::PopItemWidth();
  ImGui::End();
}

Viewer::Viewer(const ViewerOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = options;
  s.camera = options.camera;
  s.background = options.background;
  s.showPanel = options.showPanel;
  options.camera.validate();
  if (options.width < 64 || options.height < 64 || options.width > 8192 || options.height > 8192)
    throw InvalidParameterError("width", "window sides must be 64 to 8192 pixels");
  std::snprintf(s.exportPath.data(), s.exportPath.size(), "jersey.glb");
  std::snprintf(s.screenshotPath.data(), s.screenshotPath.size(), "knitsim-view.png");

  ensureGlfw();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, 4);
  glfwWindowHint(GLFW_VISIBLE, options.visible ? GLFW_TRUE : GLFW_FALSE);
  s.window = glfwCreateWindow(options.width, options.height, "knitsim", nullptr, nullptr);
  if (!s.window) {
    throw render::RenderError("cannot open an OpenGL 3.3 core window: " + glfwErrorText);
  }
  glfwMakeContextCurrent(s.window);
  render::keepGlDriverLoaded();
  glfwSwapInterval(options.frames > 0 ? 0 : 1);
  glfwSetWindowUserPointer(s.window, &s);
  // Ours first: ImGui's backend chains to the callbacks it finds installed.
  glfwSetScrollCallback(s.window, onScroll);
  glfwSetKeyCallback(s.window, onKey);
  try {
    s.renderer = std::make_unique<render::Renderer>();
    s.rebuild(options.spec, options.scene, Impl::Figures::Optional);
  } catch (...) {
    s.renderer.reset();
    glfwDestroyWindow(s.window);
    throw;
  }
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left in the user's folder
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(s.window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  s.imguiReady = true;
}

Viewer::~Viewer() {
  Impl& s = *impl_;
  glfwMakeContextCurrent(s.window);
  if (s.imguiReady) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  s.renderer.reset();  // its GL objects go while the context is current
  glfwDestroyWindow(s.window);
}

void Viewer::renderFrame() { impl_->drawFrame(false); }

void Viewer::Impl::drawFrame(bool readBack) {
  Impl& s = *this;
  const auto frameStart = Clock::now();
  glfwMakeContextCurrent(s.window);  // an offscreen renderer in this process may own the thread
  glfwPollEvents();
  s.handleMouse();
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  if (s.showPanel) s.drawPanel();
  ImGui::Render();
  // Reading the frame back stalls the pipeline: only for a screenshot.
  readBack = readBack || s.pendingScreenshot.has_value();

  int width = 0;
  int height = 0;
  glfwGetFramebufferSize(s.window, &width, &height);
  if (width > 0 && height > 0) {
    s.updateDetail(width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    s.renderer->draw(s.currentCamera(width, height), width, height, s.background);
    s.drawStats = s.renderer->statistics();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  }
  if (readBack && width > 0 && height > 0) {
    // Read the finished frame before it is swapped away.
    s.lastFrame.width = width;
    s.lastFrame.height = height;
    s.lastFrame.rgba.resize(static_cast<size_t>(width) * static_cast<size_t>(height) * 4);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    std::vector<std::uint8_t> bottomUp(s.lastFrame.rgba.size());
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, bottomUp.data());
    const size_t row = static_cast<size_t>(width) * 4;
    for (int y = 0; y < height; ++y)
      std::memcpy(s.lastFrame.rgba.data() + static_cast<size_t>(y) * row,
                  bottomUp.data() + static_cast<size_t>(height - 1 - y) * row, row);
    for (size_t k = 3; k < s.lastFrame.rgba.size(); k += 4) s.lastFrame.rgba[k] = 255;
    ++s.framesReadBack;
    s.lastFrameNumber = s.framesDrawn + 1;
  }
  glfwSwapBuffers(s.window);
  ++s.framesDrawn;
  // The swap waits for a CPU renderer to finish the frame; a GPU driver lets a frame or two run
  // ahead, so over several frames this is the frame rate either way (no glFinish needed).
  const double ms = msSince(frameStart);
  FrameTimes& t = s.frameTimes;
  if (t.frames == 0) {
    t.firstMs = t.meanMs = t.maxMs = ms;
  } else {
    s.frameMsSum += ms;
    t.maxMs = t.frames == 1 ? ms : std::max(t.maxMs, ms);
    t.meanMs = s.frameMsSum / static_cast<double>(t.frames);
  }
  t.lastMs = ms;
  ++t.frames;
  if (s.pendingScreenshot) {
    try {
      render::writePng(*s.pendingScreenshot, s.lastFrame);
      s.status = "saved " + s.pendingScreenshot->string();
    } catch (const Error& e) {
      s.status = e.what();
    }
    s.pendingScreenshot.reset();
  }
}

int Viewer::run() {
  Impl& s = *impl_;
  const auto edits = static_cast<long>(s.options.edits.size());
  // Scripted edits: after frame 1, one a frame, and a frame after the last.
  const long frames = s.options.frames > 0 ? std::max<long>(s.options.frames, edits + 1) : 0;
  while (!glfwWindowShouldClose(s.window)) {
    if (s.framesDrawn >= 1 && s.framesDrawn <= edits) {
      const auto& [key, text] = s.options.edits[static_cast<size_t>(s.framesDrawn - 1)];
      s.applyField(key, text);
    }
    // A scripted run reads back its last frame only, for the screenshot.
    const bool last = frames > 0 && s.framesDrawn + 1 >= frames;
    s.drawFrame(last && s.options.screenshot.has_value());
    if (frames > 0 && s.framesDrawn >= frames) break;
  }
  if (s.options.screenshot) saveScreenshot(*s.options.screenshot);
  return 0;
}

bool Viewer::applySpec(const FabricSpec& spec) {
  try {
    impl_->rebuild(spec, impl_->scene);
    return true;
  } catch (const Error& e) {
    impl_->error = e.what();
    return false;
  }
}

bool Viewer::applySceneOptions(const render::SceneOptions& scene) {
  try {
    impl_->rebuild(impl_->edited, scene);
    return true;
  } catch (const Error& e) {
    impl_->error = e.what();
    return false;
  }
}

bool Viewer::applyField(std::string_view key, const std::string& text) {
  return impl_->applyField(key, text);
}

void Viewer::setCamera(const render::CameraOptions& camera) {
  camera.validate();
  impl_->camera = camera;
  impl_->pan.setZero();
}

render::Camera Viewer::camera() const {
  int width = 0;
  int height = 0;
  glfwGetFramebufferSize(impl_->window, &width, &height);
  return impl_->currentCamera(std::max(width, 1), std::max(height, 1));
}

const Fabric& Viewer::fabric() const { return *impl_->fabric; }
const std::optional<EngineeringAnalysis>& Viewer::engineering() const {
  return impl_->engineering;
}
const render::DrawStatistics& Viewer::drawStatistics() const { return impl_->drawStats; }
const SweepOptions& Viewer::drawnSweep() const { return impl_->drawn.sweep; }
const FrameTimes& Viewer::frameTimes() const { return impl_->frameTimes; }

std::string Viewer::reportJson() const {
  const Impl& s = *impl_;
  const FrameTimes& t = s.frameTimes;
  const FabricSpec& spec = s.fabric->spec();
  nlohmann::json j;
  j["frames"] = t.frames;
  j["frame_ms"] = {{"first", t.firstMs}, {"mean", t.meanMs}, {"max", t.maxMs}, {"last", t.lastMs}};
  j["drawn"] = s.drawStats.impostor ? "impostor" : "loops";
  j["samples_per_loop"] = s.drawn.sweep.samplesPerLoop;
  j["sides"] = s.drawn.sweep.sides;
  j["triangles"] = s.drawStats.triangles;
  j["detail"] = std::string(toString(s.drawn.detail));
  j["shadows"] = s.drawStats.shadows;
  j["shadow_triangles"] = s.drawStats.shadowTriangles;
  j["courses"] = spec.courses;
  j["wales"] = spec.wales;
  j["pattern"] = spec.patternName;
  j["chart"] = spec.chartFile;
  j["colorwork"] = spec.colorworkFile;
  j["error"] = s.error;
  j["engineering"] = s.engineering ? engineeringToJson(*s.engineering) : nlohmann::json(nullptr);
  return j.dump();
}
const std::string& Viewer::lastError() const { return impl_->error; }
const RebuildTiming& Viewer::lastRebuild() const { return impl_->timing; }

long Viewer::framesDrawn() const { return impl_->framesDrawn; }
long Viewer::framesReadBack() const { return impl_->framesReadBack; }

render::Image Viewer::screenshotToImage() {
  // Frames are not read back as they are drawn: draw the current view once more and read that.
  if (impl_->lastFrameNumber != impl_->framesDrawn) impl_->drawFrame(true);
  return impl_->lastFrame;
}

void Viewer::saveScreenshot(const std::filesystem::path& path) {
  render::writePng(path, screenshotToImage());
}

}  // namespace knitsim::viewer
