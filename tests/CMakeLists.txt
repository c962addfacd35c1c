# Unit tests sit beside their code (src/shadelab/<layer>/*_test.cpp), one test binary per
# layer; tests/cli drives the `shadelab` binary; tests/integration crosses layers and
# backends; tests/golden holds the CPU backend to its golden images (tests/data/golden,
# scripts/update-goldens.sh). Labels: `cpu` (no OpenGL), `gl` (needs EGL, runs Mesa; llvmpipe
# is enough; the viewer's and the command line's tests carry it besides `viewer` and `cli`).
# A GL test without a context fails; set SHADELAB_SKIP_GL=1 to opt out explicitly.

# Support libraries by layer, so that layers below render test without linking it: helpers
# for all (test_support), scene builders (test_scenes, tests/support/scenes.h), rendering.
add_library(shadelab_test_support STATIC support/test_support.cpp)
target_include_directories(shadelab_test_support PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(shadelab_test_support PUBLIC shadelab_core GTest::gtest shadelab_options
  PRIVATE shadelab_warnings)
add_library(shadelab_test_render_support STATIC support/render_support.cpp)
# (render_support.h reads the CPU backend's BVH: surfaceSeenByEachPixel.)
target_link_libraries(shadelab_test_render_support PUBLIC shadelab_test_support shadelab_render shadelab_render_cpu
  PRIVATE shadelab_warnings)
target_compile_definitions(shadelab_test_support PUBLIC
  SHADELAB_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  SHADELAB_BINARY_PATH="$<TARGET_FILE:shadelab>"
  SHADELAB_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
# Scene builders shared by tests of several layers (tests/support/scenes.h): the scene layer.
add_library(shadelab_test_scenes STATIC support/scenes.cpp)
target_link_libraries(shadelab_test_scenes PUBLIC shadelab_test_support shadelab_scene
  PRIVATE shadelab_warnings)

# The suite never reads or writes the user's prefilter cache (~/.cache/shadelab): every test
# and the processes it starts share one cache in the build tree instead, which the fixture
# below empties at the start of every ctest run, so that what a test reads was computed in
# that run by that build's code, and each environment is prefiltered once per run rather
# than once per process (most of a sanitized CLI test's time otherwise). The cache's own
# tests (prefilter_cache_test.cpp, tests/cli) point it at a temporary folder; a test whose
# point is the computation calls prefilterEnvironment, which never reads it.
set(shadelab_test_cache "${PROJECT_BINARY_DIR}/test-prefilter-cache")
set(shadelab_test_environment "SHADELAB_CACHE_DIR=${shadelab_test_cache}")
add_test(NAME prefilter_cache.empty COMMAND ${CMAKE_COMMAND} -E rm -rf "${shadelab_test_cache}")
set_tests_properties(prefilter_cache.empty PROPERTIES FIXTURES_SETUP shared_prefilter_cache)

function(shadelab_test_binary name label)
  cmake_parse_arguments(ARG "" "" "GLOBS;LIBS" ${ARGN})
  set(srcs)
  foreach(g IN LISTS ARG_GLOBS)
    file(GLOB found CONFIGURE_DEPENDS "${g}")
    list(APPEND srcs ${found})
  endforeach()
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} shadelab_test_support GTest::gtest_main
    shadelab_warnings)
  # ENVIRONMENT before LABELS: a list of labels ("cli;gl") expands into several words there.
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES
    ENVIRONMENT "${shadelab_test_environment}" FIXTURES_REQUIRED shared_prefilter_cache LABELS "${label}"
    DISCOVERY_TIMEOUT 60)
endfunction()

set(src ${PROJECT_SOURCE_DIR}/src/shadelab)
# Binaries of the render layer and above also get the rendering helpers.
set(render_support shadelab_test_render_support)
set(scenes shadelab_test_scenes)
shadelab_test_binary(core_tests cpu GLOBS ${src}/core/*_test.cpp LIBS shadelab_core OpenEXR::OpenEXR PkgConfig::STB)
shadelab_test_binary(geometry_tests cpu GLOBS ${src}/geometry/*_test.cpp LIBS shadelab_geometry)
shadelab_test_binary(shading_tests cpu GLOBS ${src}/shading/*_test.cpp LIBS shadelab_shading)
shadelab_test_binary(environment_tests cpu GLOBS ${src}/environment/*_test.cpp LIBS shadelab_environment OpenEXR::OpenEXR PkgConfig::STB)
shadelab_test_binary(scene_tests cpu GLOBS ${src}/scene/*_test.cpp LIBS shadelab_scene)
shadelab_test_binary(import_tests cpu GLOBS ${src}/import/*_test.cpp LIBS shadelab_import shadelab_render_cpu)
shadelab_test_binary(render_cpu_tests cpu GLOBS ${src}/render/cpu/*_test.cpp LIBS shadelab_render_cpu ${render_support} ${scenes})
shadelab_test_binary(render_gl_tests gl GLOBS ${src}/render/gl/*_test.cpp LIBS shadelab_render_gl ${render_support} ${scenes})
shadelab_test_binary(render_tests gl GLOBS ${src}/render/*_test.cpp LIBS shadelab_render ${render_support} ${scenes})
shadelab_test_binary(lab_tests cpu GLOBS ${src}/lab/*_test.cpp LIBS shadelab_lab ${render_support} ${scenes})
if(SHADELAB_BUILD_VIEWER)
  shadelab_test_binary(viewer_tests "viewer;gl" GLOBS ${src}/viewer/*_test.cpp LIBS shadelab_viewer ${render_support})
  if(TARGET viewer_tests)
    add_dependencies(viewer_tests shadelab)
  endif()
endif()
shadelab_test_binary(app_tests cpu GLOBS ${src}/app/*_test.cpp LIBS shadelab_app ${render_support})
shadelab_test_binary(integration_tests gl GLOBS ${CMAKE_CURRENT_SOURCE_DIR}/integration/*_test.cpp
  LIBS shadelab_lab shadelab_import ${render_support} ${scenes})
shadelab_test_binary(golden_tests cpu GLOBS ${CMAKE_CURRENT_SOURCE_DIR}/golden/*_test.cpp
  LIBS shadelab_import shadelab_render_cpu)
shadelab_test_binary(cli_tests "cli;gl" GLOBS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cpp
  LIBS shadelab_core OpenEXR::OpenEXR PkgConfig::STB nlohmann_json::nlohmann_json)
if(TARGET cli_tests)
  add_dependencies(cli_tests shadelab)
endif()
shadelab_test_binary(report_tests "cli;gl" GLOBS ${CMAKE_CURRENT_SOURCE_DIR}/report/*_test.cpp LIBS shadelab_lab)
if(TARGET report_tests)
  add_dependencies(report_tests shadelab)
endif()
if(TARGET render_gl_tests)
  add_dependencies(render_gl_tests shadelab)  # the glTF texture tests run the binary
endif()

# The public API through libshadelab, as a program built against the installed package uses it.
shadelab_test_binary(api_tests cpu GLOBS ${CMAKE_CURRENT_SOURCE_DIR}/api/*_test.cpp
  LIBS shadelab::shadelab OpenEXR::OpenEXR)
if(TARGET api_tests)
  add_dependencies(api_tests shadelab)
endif()

# The Python module, with Debian's python3, importing the package from the build tree.
if(SHADELAB_BUILD_PYTHON)
  foreach(suite IN ITEMS test_module.Render test_module.Errors test_module.Compare test_example.Example)
    add_test(NAME python.${suite} COMMAND ${Python_EXECUTABLE} -m unittest -v ${suite}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python.${suite} PROPERTIES LABELS python FIXTURES_REQUIRED shared_prefilter_cache
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SHADELAB_BINARY=$<TARGET_FILE:shadelab>;MPLBACKEND=Agg;${shadelab_test_environment}")
  endforeach()
endif()

# The install and the example consumer built against it (not in sanitized builds: the
# installed library would need the sanitizer runtime in the consumer too).
if(NOT SHADELAB_SANITIZE)
  add_test(NAME package.consumer COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
           -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${PROJECT_BINARY_DIR}/package-test
           -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER} -DPYTHON=${Python_EXECUTABLE}
           -P ${CMAKE_CURRENT_SOURCE_DIR}/package/consumer_test.cmake)
  set_tests_properties(package.consumer PROPERTIES LABELS package FIXTURES_REQUIRED shared_prefilter_cache
    ENVIRONMENT "${shadelab_test_environment}")
endif()
