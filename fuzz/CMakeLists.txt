# libFuzzer harnesses (HRSSM_FUZZ=ON; scripts/fuzz.sh builds and runs them, docs/fuzzing.md).
# The top-level file compiles every library with -fsanitize=fuzzer-no-link,address,undefined
# when HRSSM_FUZZ is on (coverage feedback plus the sanitizers); each harness links libFuzzer's
# main with -fsanitize=fuzzer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HRSSM_FUZZ needs clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
endif()

# hrssm_fuzz_target(NAME SOURCE... LIBS...): fuzz_<NAME> from fuzz/fuzz_<NAME>.cpp plus SOURCES.
function(hrssm_fuzz_target name)
  cmake_parse_arguments(arg "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(fuzz_${name} fuzz_${name}.cpp ${arg_SOURCES})
  target_link_libraries(fuzz_${name} PRIVATE ${arg_LIBS})
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(hrssm_fuzz fuzz_${name})
endfunction()

add_custom_target(hrssm_fuzz)
hrssm_fuzz_target(config_yaml LIBS hrssm_common)
hrssm_fuzz_target(config_set LIBS hrssm_common)
hrssm_fuzz_target(checkpoint LIBS hrssm_common)
hrssm_fuzz_target(npy LIBS hrssm_io)
find_package(ZLIB REQUIRED)  # fuzz_png recomputes chunk CRCs
hrssm_fuzz_target(png LIBS hrssm_io ZLIB::ZLIB)
hrssm_fuzz_target(media LIBS hrssm_io PkgConfig::FFMPEG)
hrssm_fuzz_target(metrics LIBS hrssm_report hrssm_sweep)
hrssm_fuzz_target(sweep_manifest LIBS hrssm_sweep)
hrssm_fuzz_target(sweep_spec LIBS hrssm_sweep)

# The seed corpora's generator (scripts/fuzz.sh --seeds): not a harness, an ordinary program.
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE hrssm_io hrssm_sweep)
# The replay layer needs LibTorch; its index checks are compiled on their own.
hrssm_fuzz_target(replay_index SOURCES ${PROJECT_SOURCE_DIR}/src/replay/replay_index.cpp LIBS hrssm_common)
