# knitsim::core: the pipeline from a spec to an immutable Fabric, and what reads a Fabric. No OpenGL
# here, ever. The folders are the pipeline's stages; each depends only on those above it:
#   spec/      what the user asks for: FabricSpec, spec files and option text, yarn counts
#   machine/   machine settings to loop parameters (Munden's constants)
#   stitch/    charts, colour charts and the stitch pattern they combine into
#   geometry/  NURBS, interpolation, the loop model: per-yarn centrelines, their length and clearance
#   mechanics/ relaxation of the centrelines
#   fabric.cpp the pipeline's result, Fabric
#   surface/   yarn surfaces swept along the centrelines
#   analysis/  properties measured on a Fabric
#   io/        files: atomic writes and the mesh formats
add_library(knitsim_core
  src/spec/spec.cpp
  src/spec/yarn_count.cpp
  src/spec/stitch_keys.cpp
  src/spec/yarn_keys.cpp
  src/machine/machine_settings.cpp
  src/machine/knitting_machine.cpp
  src/geometry/nurbs.cpp
  src/geometry/interpolation.cpp
  src/stitch/chart.cpp
  src/stitch/colorwork.cpp
  src/stitch/stitch_pattern.cpp
  src/geometry/loop_model.cpp
  src/geometry/stitch_geometry.cpp
  src/geometry/two_layer.cpp
  src/geometry/loop_length.cpp
  src/geometry/clearance.cpp
  src/mechanics/relax.cpp
  src/mechanics/free_boundary.cpp
  src/mechanics/physical.cpp
  src/mechanics/relax_progress.cpp
  src/mechanics/two_layer_relax.cpp
  src/fabric.cpp
  src/surface/sweep.cpp
  src/surface/ply.cpp
  src/surface/fibre.cpp
  src/analysis/analysis.cpp
  src/analysis/structure.cpp
  src/analysis/engineering.cpp
  src/io/io.cpp
  src/io/export.cpp
  src/io/write_ply.cpp
  src/io/write_stl.cpp
  src/io/write_obj.cpp
  src/io/write_gltf.cpp
  src/io/write_bcc.cpp
)
add_library(knitsim::core ALIAS knitsim_core)
# stitch/knitout: knitting-machine programs (reader, V-bed machine, stitch graph, chart, writer).
target_sources(knitsim_core PRIVATE
  src/stitch/knitout/reader.cpp
  src/stitch/knitout/machine.cpp
  src/stitch/knitout/fabric_chart.cpp
  src/stitch/knitout/stitch_chart.cpp
  src/stitch/knitout/layers.cpp
  src/stitch/knitout/moves.cpp
  src/stitch/knitout/writer.cpp)
find_package(Threads REQUIRED)  # sweepFabric sweeps courses in parallel
# LBFGS++ (header only, Debian liblbfgspp-dev) minimises the physical relaxation's energy; it is
# used in one source file, so consumers of the installed library do not need it.
find_package(lbfgspp CONFIG QUIET)
if(NOT TARGET lbfgspp)
  find_path(LBFGSPP_INCLUDE_DIR LBFGS.h PATH_SUFFIXES LBFGSpp/..)
  if(NOT LBFGSPP_INCLUDE_DIR)
    message(FATAL_ERROR "LBFGS++ (LBFGS.h) not found: install liblbfgspp-dev (scripts/install-deps.sh core)")
  endif()
  add_library(lbfgspp INTERFACE IMPORTED)
  target_include_directories(lbfgspp INTERFACE ${LBFGSPP_INCLUDE_DIR})
endif()
# libpng reads colour charts: the reference PNG decoder, fuzzed for decades, and its simplified
# API reports errors without longjmp through our frames.
find_package(PNG REQUIRED)
target_include_directories(knitsim_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(knitsim_core PUBLIC cxx_std_20)
# Eigen types appear in public headers; nlohmann's forward declarations do too.
target_link_libraries(knitsim_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE $<BUILD_INTERFACE:knitsim::warnings> $<BUILD_INTERFACE:lbfgspp> Threads::Threads PNG::PNG)

# Installed as knitsim::core (cmake/Install.cmake writes the package files).
set_target_properties(knitsim_core PROPERTIES EXPORT_NAME core OUTPUT_NAME knitsim_core)
install(TARGETS knitsim_core EXPORT knitsimCoreTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
