cmake_minimum_required(VERSION 3.25)
project(shadelab VERSION 0.1.0 LANGUAGES C CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "shadelab: in-source builds are refused; use `cmake --preset release`.")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SHADELAB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SHADELAB_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SHADELAB_BUILD_VIEWER "Build the GLFW + Dear ImGui viewer" ON)
option(SHADELAB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SHADELAB_FUZZ "Build libFuzzer targets (clang only)" OFF)
# The Python module loads libshadelab into the interpreter, which an ASan build cannot do
# (its runtime must come first), so sanitized builds leave it out.
if(SHADELAB_SANITIZE)
  set(python_default OFF)
else()
  set(python_default ON)
endif()
option(SHADELAB_BUILD_PYTHON "Build the Python module (pybind11, Debian's python3)" ${python_default})

# Warnings live on an INTERFACE target every shadelab target links.
option(SHADELAB_WERROR "Treat compiler warnings as errors (CI builds with it on)" OFF)
option(SHADELAB_VECTORIZATION_DUMPS
  "GCC: write the CPU backend kernels' vectorization dumps into <build>/vectorization, for
  scripts/check-vectorization.sh (ccache does not cache those compiles; CI builds with it on)" OFF)
add_library(shadelab_warnings INTERFACE)
target_compile_options(shadelab_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(SHADELAB_WERROR)
  target_compile_options(shadelab_warnings INTERFACE -Werror)
endif()
# GCC 12 reports -Wrestrict inside libstdc++'s std::string at -O2/-O3 for ordinary string
# assignments and concatenations (GCC bug 105329, fixed in GCC 13): a false positive.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(shadelab_warnings INTERFACE -Wno-restrict)
endif()

add_library(shadelab_options INTERFACE)
if(SHADELAB_SANITIZE)
  target_compile_options(shadelab_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(shadelab_options INTERFACE -fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenEXR 3.1 REQUIRED CONFIG)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
# OpenEXR 3.1 as Debian 12 ships it (libopenexr-dev): writing .exr here, reading environment
# maps elsewhere; docs/scene-format.md ("Output images") says why the library, not tinyexr.
find_package(OpenEXR 3.1 CONFIG REQUIRED)
include(GNUInstallDirs)
if(SHADELAB_BUILD_PYTHON)
  # Debian's interpreter (python3-dev, python3-numpy), not whichever python3 comes first on
  # PATH (a pyenv or virtualenv one would need its own numpy and headers).
  if(EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
  endif()
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG REQUIRED)
endif()

include(cmake/EmbedFiles.cmake)

add_subdirectory(src/shadelab)
if(SHADELAB_BUILD_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/Install.cmake)

if(SHADELAB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(SHADELAB_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
