find_package(GTest REQUIRED)
include(GoogleTest)

# Torch-free layers.
hrssm_test(test_common common hrssm_common)
hrssm_test(test_io io hrssm_io)
hrssm_test(test_render render hrssm_render)
hrssm_test(test_env env hrssm_env)
hrssm_test(test_distract distract hrssm_distract)

# LibTorch layers share the library's precompiled header.
foreach(t nn world agent replay train)
  hrssm_test(test_${t} ${t} hrssm_ml)
  if(TARGET test_${t})
    target_precompile_headers(test_${t} REUSE_FROM hrssm_ml)
  endif()
endforeach()

# End-to-end tests of the program itself.
hrssm_test(test_cli cli hrssm_ml)
if(TARGET test_cli)
  target_precompile_headers(test_cli REUSE_FROM hrssm_ml)
  add_dependencies(test_cli hrssm)
  target_compile_definitions(test_cli PRIVATE HRSSM_BIN="$<TARGET_FILE:hrssm>")
endif()
