# knitsim::core: curves, the loop model, the fabric, spec files. No OpenGL here, ever.
add_library(knitsim_core
  src/nurbs.cpp
  src/interpolation.cpp
  src/loop_model.cpp
  src/fabric.cpp
  src/spec.cpp
  src/io.cpp
  src/yarn_count.cpp
  src/machine_settings.cpp
  src/analysis.cpp
  src/relax.cpp
  src/sweep.cpp
  src/io/export.cpp
  src/io/write_ply.cpp
  src/io/write_stl.cpp
  src/io/write_obj.cpp
  src/io/write_gltf.cpp
)
add_library(knitsim::core ALIAS knitsim_core)
find_package(Threads REQUIRED)  # sweepFabric sweeps courses in parallel
target_include_directories(knitsim_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(knitsim_core PUBLIC cxx_std_20)
# Eigen types appear in public headers; nlohmann's forward declarations do too.
target_link_libraries(knitsim_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE knitsim::warnings Threads::Threads)
