# One static library per layer; each links only the layers above it, so the layering in
# docs/ARCHITECTURE.md is enforced by the build (nothing below render/ sees OpenGL).
# Sources are globbed per folder; *_test.cpp files are tests (see tests/CMakeLists.txt),
# *_fuzz.cpp files are fuzz targets, *_tool.cpp files programs that the build runs.

# shadelab_layer(name dir [extra sources...] [EXCLUDE files of dir compiled elsewhere...])
function(shadelab_layer name dir)
  cmake_parse_arguments(PARSE_ARGV 2 layer "" "" "EXCLUDE")
  file(GLOB srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp")
  list(FILTER srcs EXCLUDE REGEX "_(test|fuzz|tool)\\.cpp$")
  foreach(file IN LISTS layer_EXCLUDE)
    list(REMOVE_ITEM srcs "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${file}")
  endforeach()
  add_library(${name} STATIC ${srcs} ${layer_UNPARSED_ARGUMENTS})
  shadelab_layer_properties(${name})
endfunction()

function(shadelab_layer_properties name)
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE shadelab_warnings)
  target_link_libraries(${name} PUBLIC shadelab_options)
  # The layers also go into libshadelab (below), which exports only the public API: code
  # that can sit in a shared library, with every symbol hidden unless it says otherwise.
  # Hidden symbols bind directly, so the code is as fast as the executable's own.
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                           VISIBILITY_INLINES_HIDDEN ON)
endfunction()

# --- shaders, embedded ------------------------------------------------------------------
file(GLOB_RECURSE shader_files CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/shaders/*.glsl"
     "${PROJECT_SOURCE_DIR}/shaders/*.vert" "${PROJECT_SOURCE_DIR}/shaders/*.frag"
     "${PROJECT_SOURCE_DIR}/shaders/*.geom")
set(embedded_cpp "${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp")
shadelab_embed_files("${embedded_cpp}" BASE "${PROJECT_SOURCE_DIR}/shaders" FILES ${shader_files})

file(GLOB scene_files CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/scenes/*.json")
set(embedded_scenes_cpp "${CMAKE_CURRENT_BINARY_DIR}/embedded_scenes.cpp")
shadelab_embed_files("${embedded_scenes_cpp}" BASE "${PROJECT_SOURCE_DIR}/scenes" FUNCTION sceneFiles
                     FILES ${scene_files})

shadelab_layer(shadelab_core core "${embedded_cpp}" "${embedded_scenes_cpp}")
target_link_libraries(shadelab_core PUBLIC glm::glm PRIVATE PkgConfig::STB OpenEXR::OpenEXR)
# The display encoder's scalar and vector forms give the same bytes only without FMA contraction.
set_source_files_properties(core/srgb8.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
target_compile_definitions(shadelab_core PUBLIC GLM_FORCE_XYZW_ONLY
  SHADELAB_VERSION="${PROJECT_VERSION}" SHADELAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

shadelab_layer(shadelab_geometry geometry)
target_link_libraries(shadelab_geometry PUBLIC shadelab_core)

# The tables over (n.v, roughness) are integrated by the build, not at every process's start
# (shading/table_build.h): a tool built from the integrators' sources writes them for
# shading/tables.cpp.
# The integrators are compiled once, for the tool and the shading layer.
set(shading_integrators dfg.cpp energy.cpp sheen.cpp sampling.cpp shading.cpp)
list(TRANSFORM shading_integrators PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/shading/ OUTPUT_VARIABLE shading_integrator_srcs)
add_library(shadelab_shading_integrators OBJECT ${shading_integrator_srcs})
shadelab_layer_properties(shadelab_shading_integrators)
target_include_directories(shadelab_shading_integrators PUBLIC ${PROJECT_SOURCE_DIR}/shaders)
target_link_libraries(shadelab_shading_integrators PUBLIC shadelab_core)
add_executable(shadelab_make_tables ${CMAKE_CURRENT_SOURCE_DIR}/shading/make_tables_tool.cpp)
target_link_libraries(shadelab_make_tables PRIVATE shadelab_shading_integrators shadelab_core shadelab_warnings
  Threads::Threads)
set(shading_tables_inc "${CMAKE_CURRENT_BINARY_DIR}/shading_tables.inc")
add_custom_command(OUTPUT "${shading_tables_inc}"
  COMMAND shadelab_make_tables "${shading_tables_inc}"
  DEPENDS shadelab_make_tables
  COMMENT "Integrating the shading tables (DFG, GGX albedo, sheen albedo)" VERBATIM)

shadelab_layer(shadelab_shading shading "${shading_tables_inc}" $<TARGET_OBJECTS:shadelab_shading_integrators>
  EXCLUDE ${shading_integrators})
target_link_libraries(shadelab_shading PUBLIC shadelab_core)
target_include_directories(shadelab_shading PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
# The shared BRDF file is included from C++ as well as spliced into GLSL.
target_include_directories(shadelab_shading PUBLIC ${PROJECT_SOURCE_DIR}/shaders)

# Environment maps: reading .hdr/.exr, presets, SH irradiance, prefiltered radiance.
shadelab_layer(shadelab_environment environment)
target_link_libraries(shadelab_environment PUBLIC shadelab_shading PRIVATE PkgConfig::STB OpenEXR::OpenEXR TBB::tbb)

shadelab_layer(shadelab_scene scene)
target_link_libraries(shadelab_scene PUBLIC shadelab_geometry shadelab_shading shadelab_environment
  PRIVATE nlohmann_json::nlohmann_json)

shadelab_layer(shadelab_import import)
target_link_libraries(shadelab_import PUBLIC shadelab_geometry shadelab_scene
  PRIVATE PkgConfig::STB nlohmann_json::nlohmann_json)
# One libFuzzer binary per src/shadelab/{scene,import,environment}/*_fuzz.cpp (clang only);
# what they parse (the scene format, the loaders, texture decoding, environment maps, the
# geometry they build) is compiled with coverage instrumentation so the fuzzer sees inside it.
if(SHADELAB_FUZZ)
  foreach(instrumented shadelab_core shadelab_geometry shadelab_scene shadelab_import
          shadelab_environment)
    target_compile_options(${instrumented} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
  file(GLOB fuzz_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/scene/*_fuzz.cpp"
       "${CMAKE_CURRENT_SOURCE_DIR}/import/*_fuzz.cpp"
       "${CMAKE_CURRENT_SOURCE_DIR}/environment/*_fuzz.cpp")
  foreach(f IN LISTS fuzz_srcs)
    get_filename_component(fuzz_name "${f}" NAME_WE)
    add_executable(${fuzz_name} "${f}")
    target_compile_options(${fuzz_name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${fuzz_name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${fuzz_name} PRIVATE shadelab_import shadelab_warnings)
    set_target_properties(${fuzz_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  endforeach()
endif()

# The render contract (render/backend.h, draw_order.h, sample_pattern.h): the types both
# backends and the lab share. Header-only, so that each backend links it without the other.
add_library(shadelab_render_contract INTERFACE)
target_include_directories(shadelab_render_contract INTERFACE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(shadelab_render_contract INTERFACE shadelab_scene)

shadelab_layer(shadelab_render_cpu render/cpu)
target_link_libraries(shadelab_render_cpu PUBLIC shadelab_render_contract shadelab_scene PRIVATE TBB::tbb)
# The lighting kernel vectorizes only if sqrt/pow/exp may be assumed not to set errno (no
# pragma can say that); it is compiled per ISA, one file each, and dispatched at run time
# (shade_kernel.cpp). Its functions start on a cache line and its loops on 32 bytes, so that
# the kernels' speed does not depend on the size of unrelated code before them (GCC's
# default aligns to 16).
set_source_files_properties(render/cpu/shade_kernel_x86_64.cpp render/cpu/shade_kernel_avx2.cpp
                            render/cpu/shade_kernel_avx512.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-falign-functions=64;-falign-loops=32")
# The textured lanes' kernels must round as the one-fragment code (no FMA contraction).
set_source_files_properties(render/cpu/texture_lanes.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-fno-trapping-math;-ffp-contract=off;-falign-functions=64;-falign-loops=32")
# The prefilter's quadratures vectorize their square roots only without errno (no value changes);
# its AVX-512 clones must round as the others (no FMA contraction).
set_source_files_properties(environment/prefilter.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-ffp-contract=off")
set_source_files_properties(render/cpu/raster_tiled.cpp render/cpu/fragment_stage.cpp PROPERTIES COMPILE_OPTIONS
                            "-falign-functions=64;-falign-loops=32")
# What scripts/check-vectorization.sh reads, written by the build itself when asked (else the
# script compiles these files once more to get them).
if(SHADELAB_VECTORIZATION_DUMPS AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/vectorization)
  foreach(kernel shade_kernel_x86_64 shade_kernel_avx2 shade_kernel_avx512 texture_lanes vertex_stage)
    set_property(SOURCE render/cpu/${kernel}.cpp APPEND PROPERTY COMPILE_OPTIONS
                 "-fdump-tree-vect-optimized=${PROJECT_BINARY_DIR}/vectorization/${kernel}.vect")
  endforeach()
endif()

shadelab_layer(shadelab_render_gl render/gl)
target_link_libraries(shadelab_render_gl PUBLIC shadelab_render_contract shadelab_scene PkgConfig::EPOXY PkgConfig::EGL)

# The Renderer facade (render/renderer.h): both backends behind one entry point.
shadelab_layer(shadelab_render render)
target_link_libraries(shadelab_render PUBLIC shadelab_render_contract PRIVATE shadelab_render_cpu shadelab_render_gl)

shadelab_layer(shadelab_lab lab)
target_link_libraries(shadelab_lab PUBLIC shadelab_render shadelab_render_contract shadelab_scene
  PRIVATE shadelab_import nlohmann_json::nlohmann_json TBB::tbb)

# The interactive viewer: GLFW window + Dear ImGui. The ImGui GLFW and OpenGL3 backends are
# compiled from the sources Debian's libimgui-dev ships (its library has no backends).
if(SHADELAB_BUILD_VIEWER)
  find_package(glfw3 REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  set(imgui_backends /usr/share/doc/libimgui-dev/examples/backends)
  add_library(shadelab_imgui_backends STATIC ${imgui_backends}/imgui_impl_glfw.cpp
              ${imgui_backends}/imgui_impl_opengl3.cpp)
  target_include_directories(shadelab_imgui_backends PUBLIC /usr/include/imgui/backends)
  target_link_libraries(shadelab_imgui_backends PUBLIC PkgConfig::IMGUI glfw)
  if(SHADELAB_SANITIZE)
    # ASan only: Debian's imgui 1.86 OpenGL3 backend bundles a gl3w loader whose init loop
    # indexes one past its 53-entry table (imgui_impl_opengl3_loader.h:751), which UBSan
    # stops on. It is Debian's source, not ours.
    target_compile_options(shadelab_imgui_backends PRIVATE -fsanitize=address -fno-omit-frame-pointer)
  endif()
  shadelab_layer(shadelab_viewer viewer)
  target_link_libraries(shadelab_viewer PUBLIC shadelab_render shadelab_render_gl shadelab_render_contract
    shadelab_import shadelab_imgui_backends glfw PRIVATE CLI11::CLI11 TBB::tbb)
endif()

shadelab_layer(shadelab_app app)
target_link_libraries(shadelab_app PUBLIC shadelab_lab shadelab_render shadelab_render_gl shadelab_import CLI11::CLI11
  nlohmann_json::nlohmann_json)
if(SHADELAB_BUILD_VIEWER)
  target_link_libraries(shadelab_app PUBLIC shadelab_viewer)
  target_compile_definitions(shadelab_app PRIVATE SHADELAB_HAVE_VIEWER=1)
endif()

# libshadelab: the public API (include/shadelab/shadelab.h, docs/api.md), a facade over the
# layers, which it links in whole but exports nothing of (hidden symbols, and
# --exclude-libs for what the archives bring). Target shadelab::shadelab once installed.
add_library(shadelab_library SHARED api/api.cpp api/scene_path.cpp)
target_include_directories(shadelab_library PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(shadelab_library PRIVATE shadelab_lab shadelab_import shadelab_render shadelab_warnings
  nlohmann_json::nlohmann_json)
target_link_options(shadelab_library PRIVATE -Wl,--exclude-libs,ALL)
if(NOT SHADELAB_SANITIZE)  # sanitizer runtimes come with the executable that loads the library
  target_link_options(shadelab_library PRIVATE -Wl,--no-undefined)
endif()
target_compile_features(shadelab_library PUBLIC cxx_std_17)
set_target_properties(shadelab_library PROPERTIES OUTPUT_NAME shadelab EXPORT_NAME shadelab
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_library(shadelab::shadelab ALIAS shadelab_library)

add_executable(shadelab app_main/main.cpp)
target_link_libraries(shadelab PRIVATE shadelab_app shadelab_warnings)
set_target_properties(shadelab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
