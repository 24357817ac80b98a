#include "command_export.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <memory>
#include <string>

#include "fabric_options.hpp"
#include "knitsim/errors.hpp"
#include "knitsim/io/curves.hpp"
#include "knitsim/io/export.hpp"
#include "knitsim/surface/fibre.hpp"
#include "knitsim/surface/ply.hpp"
#include "progress.hpp"
#include "sweep_options.hpp"

namespace knitsim::cli {

namespace {

struct ExportState {
  FabricOptions fabric;
  SweepCliOptions sweep;
  std::string output;
  bool instancing = false;
  std::string detail = "tube";
};

// Ply detail: every course's yarn as one mesh per ply, named course_I[_yarn_K]_ply_P.
MeshScene plyMeshScene(const Fabric& fabric, const SweepOptions& options) {
  std::vector<CourseMesh> pieces = sweepFabricPlies(fabric, options);
  std::vector<int> plyOf(pieces.size(), 0);
  for (size_t k = 1; k < pieces.size(); ++k)
    if (pieces[k].course == pieces[k - 1].course && pieces[k].slot == pieces[k - 1].slot)
      plyOf[k] = plyOf[k - 1] + 1;
  MeshScene scene = fabricScene(fabric, std::move(pieces));
  for (size_t k = 0; k < scene.meshes.size(); ++k)
    scene.meshes[k].name += "_ply_" + std::to_string(plyOf[k] + 1);
  return scene;
}

// Fibre detail: the plies, then per yarn piece one mesh of fibre and hair ribbons
// (course_I[_yarn_K]_fibres) in the piece's material; glTF gets tangents and the sheen.
MeshScene fibreMeshScene(const Fabric& fabric, const SweepOptions& options) {
  MeshScene scene = plyMeshScene(fabric, options);
  const std::vector<CourseFibres> fibres = fabricFibres(fabric, options);
  std::vector<CourseMesh> ribbons;
  for (const CourseFibres& f : fibres) {
    FibreCurves curves = f.fibres.fibres;
    curves.append(f.fibres.hairs);
    ribbons.push_back({f.course, f.yarn, fibreRibbons(curves), f.slot});
  }
  MeshScene pieces = fabricScene(fabric, std::move(ribbons));
  for (SceneMesh& m : pieces.meshes) {
    m.name += "_fibres";
    // The same colours give the same materials, in the same order of first use.
    m.material = static_cast<std::uint32_t>(
        std::find_if(scene.materials.begin(), scene.materials.end(),
                     [&](const MeshMaterial& k) { return k.name == pieces.materials[m.material].name; }) -
        scene.materials.begin());
    scene.meshes.push_back(std::move(m));
  }
  scene.yarnShading = true;
  return scene;
}

// Every yarn piece's fibres and hairs as curves.
std::vector<FibreCurves> fibreCurveSets(const Fabric& fabric, const SweepOptions& options) {
  std::vector<FibreCurves> sets;
  for (const CourseFibres& f : fabricFibres(fabric, options)) {
    sets.push_back(f.fibres.fibres);
    sets.push_back(f.fibres.hairs);
  }
  return sets;
}

bool isBccPath(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".bcc";
}

}  // namespace

void addExportCommand(CLI::App& app, Action& action) {
  auto state = std::make_shared<ExportState>();
  CLI::App& cmd = *app.add_subcommand(
      "export",
      "The swept yarn as a mesh file: .glb/.gltf (glTF 2.0, metres), .ply, .obj (+ .mtl) or .stl "
      "(millimetres); one mesh per course, one material per yarn colour; or, with --detail fibre, "
      ".bcc: the fibres and hairs as curves (Cem Yuksel's BCC hair format, mm)");
  state->fabric.addTo(cmd);
  state->sweep.addTo(cmd);
  // Taken as text: the library checks the extension and names the field in its message.
  cmd.add_option("FILE", state->output,
                 "output file, written atomically; its extension picks the format")
      ->required();
  cmd.add_flag("--instancing", state->instancing,
               ".glb only: one loop mesh per yarn and one instance per loop "
               "(EXT_mesh_gpu_instancing; about 12 bytes a loop); viewers without the extension "
               "show one loop per yarn colour, and the fabric edges are open (no end caps)");
  cmd.add_option("--detail", state->detail,
                 "tube: one tube of the yarn diameter per course; ply: one tube per ply "
                 "(--plies, --twist), one mesh per ply; fibre: the plies and one mesh of fibre "
                 "and hair ribbons per course (--fibres, --hairiness, --hair-length), glTF with "
                 "TANGENT and KHR_materials_sheen")
      ->capture_default_str();
  cmd.callback([state, &action] {
    action = [state] {
      const YarnDetail detail = parseYarnDetail(state->detail);
      if (isBccPath(state->output)) {
        if (detail != YarnDetail::Fibre)
          throw InvalidParameterError("detail", "a .bcc file holds fibre curves: give --detail fibre");
        const Fabric fabric = state->fabric.build();
        writeBccFile(state->output, fibreCurveSets(fabric, state->sweep.resolve()));
        return;
      }
      // The extension first, so a typo fails before the fabric is built.
      static_cast<void>(meshFormatFromPath(state->output));
      if (detail != YarnDetail::Tube && state->instancing)
        throw InvalidParameterError("detail", std::string(toString(detail)) +
                                                  " is not written with --instancing (the plies' "
                                                  "phase differs from loop to loop); drop one of them");
      const Fabric fabric = state->fabric.build();
      if (detail == YarnDetail::Ply) {
        writeMeshFile(state->output, plyMeshScene(fabric, state->sweep.resolve()));
        return;
      }
      if (detail == YarnDetail::Fibre) {
        writeMeshFile(state->output, fibreMeshScene(fabric, state->sweep.resolve()));
        return;
      }
      TerminalProgress progress("exporting");
      ExportOptions how;
      how.instancing = state->instancing;
      how.progress = progress.callback();
      exportFabric(fabric, state->sweep.resolve(), state->output, how);
    };
  });
}

}  // namespace knitsim::cli
