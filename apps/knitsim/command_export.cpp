#include "command_export.hpp"

#include <memory>
#include <string>

#include "fabric_options.hpp"
#include "knitsim/export.hpp"
#include "sweep_options.hpp"

namespace knitsim::cli {

namespace {

struct ExportState {
  FabricOptions fabric;
  SweepCliOptions sweep;
  std::string output;
};

}  // namespace

void addExportCommand(CLI::App& app, Action& action) {
  auto state = std::make_shared<ExportState>();
  CLI::App& cmd = *app.add_subcommand(
      "export",
      "The swept yarn as a mesh file: .glb/.gltf (glTF 2.0, metres), .ply, .obj (+ .mtl) or .stl "
      "(millimetres); one mesh per course, one material per yarn colour");
  state->fabric.addTo(cmd);
  state->sweep.addTo(cmd);
  // Taken as text: the library checks the extension and names the field in its message.
  cmd.add_option("FILE", state->output,
                 "output file, written atomically; its extension picks the format")
      ->required();
  cmd.callback([state, &action] {
    action = [state] {
      // The extension first, so a typo fails before the fabric is built.
      static_cast<void>(meshFormatFromPath(state->output));
      const Fabric fabric(state->fabric.resolve());
      exportFabric(fabric, state->sweep.resolve(), state->output);
    };
  });
}

}  // namespace knitsim::cli
