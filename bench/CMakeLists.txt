# Google Benchmark programs: one per file, bench/<name>_bench.cpp -> shadelab_<name>_bench.
file(GLOB bench_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp")
foreach(src IN LISTS bench_srcs)
  get_filename_component(stem "${src}" NAME_WE)
  add_executable(shadelab_${stem} "${src}")
  target_link_libraries(shadelab_${stem} PRIVATE shadelab_render shadelab_lab benchmark::benchmark shadelab_warnings)
  set_target_properties(shadelab_${stem} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endforeach()
