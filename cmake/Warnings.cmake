# Warnings live in one INTERFACE target that every knitsim target links privately.
add_library(knitsim_warnings INTERFACE)
add_library(knitsim::warnings ALIAS knitsim_warnings)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(knitsim_warnings INTERFACE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual -Wnull-dereference
    -Wimplicit-fallthrough)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    # GCC 12 reports false -Wrestrict positives inside std::string's operator+ (GCC bug 105329).
    target_compile_options(knitsim_warnings INTERFACE -Wno-restrict)
  endif()
  if(KNITSIM_WARNINGS_AS_ERRORS)
    target_compile_options(knitsim_warnings INTERFACE -Werror)
  endif()
endif()
