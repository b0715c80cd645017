find_package(GTest REQUIRED)
# Threads per test (cmake/HrssmLayers.cmake's hrssm_test): 2 is what the 2-core CI machine has;
# on a many-core machine pass about cores / (ctest -j).
set(HRSSM_TEST_THREADS 2 CACHE STRING "OMP_NUM_THREADS of each GoogleTest test")
include(GoogleTest)
# A media-free build (-DHRSSM_MEDIA=OFF): tests that write or read videos, draw plots or need
# OSMesa skip (GTEST_SKIP) when HRSSM_NO_MEDIA is defined.
if(NOT HRSSM_MEDIA)
  add_compile_definitions(HRSSM_NO_MEDIA)
endif()

# Torch-free layers.
hrssm_test(test_common common hrssm_common)
hrssm_test(test_io io hrssm_io)
hrssm_test(test_report report hrssm_report)
hrssm_test(test_sweep sweep hrssm_sweep)
hrssm_test(test_render render hrssm_render)
hrssm_test(test_env env hrssm_env)
hrssm_test(test_distract distract hrssm_distract)

# The layer order of cmake/layers.txt (also checked by every build): the include direction of
# src/, the link graph this configure wrote, and that an upward include or link is caught.
set(_check_layers ${BASH_PROGRAM} ${PROJECT_SOURCE_DIR}/scripts/check-layers.sh)
add_test(NAME layers.include_direction COMMAND ${_check_layers} ${PROJECT_SOURCE_DIR})
set_tests_properties(layers.include_direction PROPERTIES PASS_REGULAR_EXPRESSION "include direction ok")
add_test(NAME layers.detects_upward_include COMMAND ${_check_layers} --self-test)
set_tests_properties(layers.detects_upward_include PROPERTIES PASS_REGULAR_EXPRESSION "self-test ok")
add_test(NAME layers.link_direction COMMAND ${_check_layers} ${PROJECT_SOURCE_DIR} --links ${HRSSM_LAYER_LINKS})
set_tests_properties(layers.link_direction PROPERTIES PASS_REGULAR_EXPRESSION "link direction ok"
                     FAIL_REGULAR_EXPRESSION "links hrssm_")
add_test(NAME layers.detects_upward_link COMMAND ${_check_layers} --self-test-links ${CMAKE_COMMAND})
set_tests_properties(layers.detects_upward_link PROPERTIES PASS_REGULAR_EXPRESSION "link self-test ok")

# The GPU check's stage commands, looked up without building or running anything
# (scripts/gpu-check.sh --dry-run), and a missing one caught.
set(_gpu_check ${PROJECT_SOURCE_DIR}/scripts/gpu-check.sh)
add_test(NAME gpu_check.dry_run COMMAND ${BASH_PROGRAM} ${_gpu_check} --dry-run)
set_tests_properties(gpu_check.dry_run PROPERTIES
  PASS_REGULAR_EXPRESSION "stage build \\(limit [0-9]+s\\): [^\n]*--target hrssm -- -k 0.*stage bench .*stage train .*stage precision-16 .*stage precision-bf16-resume .*dry-run: ok \\(10 stages"
  FAIL_REGULAR_EXPRESSION "MISSING")
add_test(NAME gpu_check.dry_run_catches_a_missing_command
         COMMAND ${CMAKE_COMMAND} -E env GPU_CHECK_CMAKE=/nonexistent/cmake ${BASH_PROGRAM} ${_gpu_check} --dry-run)
set_tests_properties(gpu_check.dry_run_catches_a_missing_command PROPERTIES
  PASS_REGULAR_EXPRESSION "MISSING configure: /nonexistent/cmake.*dry-run: FAILED: 1 stage command"
  FAIL_REGULAR_EXPRESSION "dry-run: ok")

if(NOT HRSSM_WITH_TORCH)
  return()  # below: the LibTorch layers' tests and the program's
endif()

# LibTorch layers share one precompiled header. A test may use the layers above its own (the
# world tests train a whole agent); the layer rule applies to src/.
set(_torch_tests "nn:hrssm_nn" "world:hrssm_train" "agent:hrssm_agent" "replay:hrssm_replay" "train:hrssm_train"
    "cli:hrssm_cli")
foreach(_entry IN LISTS _torch_tests)
  string(REPLACE ":" ";" _pair "${_entry}")
  list(GET _pair 0 t)
  list(GET _pair 1 lib)
  hrssm_test(test_${t} ${t} ${lib})
  if(TARGET test_${t})
    target_precompile_headers(test_${t} REUSE_FROM hrssm_nn)
  endif()
endforeach()

# End-to-end tests of the program itself.
if(TARGET test_cli)
  add_dependencies(test_cli hrssm)
  # HRSSM_BUILD_DIR: the library test installs this build (cmake --install) into a scratch prefix.
  target_compile_definitions(test_cli PRIVATE HRSSM_BIN="$<TARGET_FILE:hrssm>" HRSSM_BUILD_DIR="${PROJECT_BINARY_DIR}"
                             HRSSM_EXPECT_MALLOC="${HRSSM_MALLOC_NAME}")
endif()

# Crash-anywhere resume, short: 3 SIGKILLs of a debug run, each resumed (scripts/chaos.sh; the
# README's figure comes from its default of 20 kills).
add_test(NAME chaos.sigkill_resume
         COMMAND ${BASH_PROGRAM} ${PROJECT_SOURCE_DIR}/scripts/chaos.sh --kills 3 --steps 400 --bin $<TARGET_FILE:hrssm>)
set_tests_properties(chaos.sigkill_resume PROPERTIES PASS_REGULAR_EXPRESSION "chaos: [1-9][0-9]*/[0-9]+ resumes, nothing lost"
                     TIMEOUT 600 ENVIRONMENT "OMP_NUM_THREADS=${HRSSM_TEST_THREADS}")

