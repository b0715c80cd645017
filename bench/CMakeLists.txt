# Benchmark programs: each bench/<name>.cpp becomes bench_<name>. Not tests: run them by hand.
# Benchmarks of the torch-free layers link only those (no LibTorch build needed for them).
set(HRSSM_TORCH_FREE_BENCHES env render distract)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS bench_sources)
  get_filename_component(stem ${src} NAME_WE)
  add_executable(bench_${stem} ${src})
  if(stem IN_LIST HRSSM_TORCH_FREE_BENCHES)
    target_link_libraries(bench_${stem} PRIVATE hrssm_distract)
  else()
    target_link_libraries(bench_${stem} PRIVATE hrssm_api)
    target_precompile_headers(bench_${stem} REUSE_FROM hrssm_nn)
  endif()
endforeach()
