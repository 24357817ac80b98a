# knitsim::render: OpenGL 3.3 core drawing of the model, on top of knitsim::core. GL entry points
# come through libepoxy; the headless context is EGL (surfaceless Mesa, or a GPU's EGL device).
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET GLOBAL epoxy)  # GLOBAL: the viewer uses it too
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
# stb_image_write is header-only; Debian ships it under /usr/include/stb with a pkg-config file.
pkg_check_modules(STB IMPORTED_TARGET stb)
if(STB_FOUND)
  set(KNITSIM_STB_TARGET PkgConfig::STB)
else()
  find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
endif()

add_library(knitsim_render
  src/camera.cpp
  src/ambient_occlusion.cpp
  src/image.cpp
  src/headless_context.cpp
  src/shaders.cpp
  src/scene.cpp
  src/renderer.cpp
  src/fibre_pass.cpp
  src/offscreen.cpp
)
add_library(knitsim::render ALIAS knitsim_render)
target_include_directories(knitsim_render PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(knitsim_render PUBLIC cxx_std_20)
# GL and EGL stay out of the public headers: callers need only the core's types.
target_link_libraries(knitsim_render
  PUBLIC knitsim::core
  PRIVATE PkgConfig::EPOXY PkgConfig::EGL $<BUILD_INTERFACE:knitsim::warnings>)
if(KNITSIM_STB_TARGET)
  # Only the include path: the implementation is compiled into image.cpp.
  target_include_directories(knitsim_render SYSTEM PRIVATE ${STB_INCLUDE_DIRS})
else()
  target_include_directories(knitsim_render SYSTEM PRIVATE ${STB_INCLUDE_DIR})
endif()

set_target_properties(knitsim_render PROPERTIES EXPORT_NAME render)
install(TARGETS knitsim_render EXPORT knitsimRenderTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
