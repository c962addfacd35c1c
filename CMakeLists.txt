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

# Warnings live on an INTERFACE target every shadelab target links.
option(SHADELAB_WERROR "Treat compiler warnings as errors (CI builds with it on)" OFF)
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

include(cmake/EmbedFiles.cmake)

add_subdirectory(src/shadelab)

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
