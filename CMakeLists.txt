cmake_minimum_required(VERSION 3.18)
# The version lives in include/hrssm/version.h (the library reports it too).
file(STRINGS include/hrssm/version.h _hrssm_version_lines REGEX "^#define HRSSM_VERSION_(MAJOR|MINOR|PATCH) ")
foreach(_part MAJOR MINOR PATCH)
  string(REGEX REPLACE ".*HRSSM_VERSION_${_part} ([0-9]+).*" "\\1" _v_${_part} "${_hrssm_version_lines}")
endforeach()
project(hrssm VERSION ${_v_MAJOR}.${_v_MINOR}.${_v_PATCH} LANGUAGES C CXX)
include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HRSSM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HRSSM_BUILD_BENCH "Build the benchmark programs under bench/" ON)
# OFF builds only the torch-free layers (common io report sweep render env distract) and their
# tests: what scripts/sanitize.sh checks under AddressSanitizer and UBSan.
option(HRSSM_WITH_TORCH "Build the LibTorch layers, the hrssm program and their tests" ON)
# OFF builds everything (learning core, program, benches, tests) without FFmpeg (video files),
# cairo (plots) and OSMesa (software GL): what scripts/gpu-check.sh builds on a GPU machine whose
# packages must be carried. Video and plot functions then throw UsageError ("this build has no
# video support ..."), EGL is the only GL backend (--gl auto = egl), and tests that need them skip.
option(HRSSM_MEDIA "Video (FFmpeg), plots (cairo) and the OSMesa GL backend" ON)
# e.g. "address,undefined": every target is compiled and linked with -fsanitize=<list>.
set(HRSSM_SANITIZE "" CACHE STRING "Sanitizers for every target (address, undefined, ...); empty = none")
# libFuzzer harnesses under fuzz/ (clang only; scripts/fuzz.sh): every library gets libFuzzer's
# coverage instrumentation plus AddressSanitizer and UBSan.
option(HRSSM_FUZZ "Build the libFuzzer harnesses under fuzz/ (needs clang)" OFF)
if(HRSSM_FUZZ)
  set(HRSSM_SANITIZE "fuzzer-no-link,address,undefined")
endif()
if(HRSSM_SANITIZE)
  add_compile_options(-fsanitize=${HRSSM_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${HRSSM_SANITIZE})
endif()

# ccache when present: rebuilds of unchanged TUs are free.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # Precompiled headers and ccache only cooperate with these sloppiness settings.
  set(_ccache ${CMAKE_COMMAND} -E env
      "CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime" ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${_ccache})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${_ccache})
endif()
# Note: no POSITION_INDEPENDENT_CODE anywhere. The precompiled header of hrssm_nn is reused by
# every executable, and GCC rejects a PCH built with other -fPIC/-fPIE flags than its user.

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(mujoco REQUIRED)
# Debian's mujoco config names /usr/include/libqhull_r/, which exists only with libqhull-dev;
# MuJoCo's public headers do not need it, so drop include paths that do not exist.
get_target_property(_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mj_inc_ok)
foreach(_d IN LISTS _mj_inc)
  if(EXISTS "${_d}")
    list(APPEND _mj_inc_ok "${_d}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mj_inc_ok}")
# A LibTorch of its own prefix (a PyTorch wheel's, an unpacked libtorch) ships headers the system
# may also have (fmt, which c10d includes) and its own OpenMP runtime; Debian's is /usr's.
set(HRSSM_BUNDLED_TORCH OFF)
if(HRSSM_WITH_TORCH)
  find_package(Torch REQUIRED)
  find_package(CLI11 REQUIRED)
  if(NOT TORCH_INSTALL_PREFIX STREQUAL "/usr")
    set(HRSSM_BUNDLED_TORCH ON)
    # Its headers before those of the other packages (imported targets add -isystem of their
    # prefix, where a copy of a header it ships can be found first), for every target here.
    include_directories(BEFORE SYSTEM ${TORCH_INCLUDE_DIRS})
  endif()
endif()
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
# One fmt per program: with a bundled LibTorch that ships fmt, its copy (header-only), the one
# c10d's headers were written for, else the system's library.
set(HRSSM_FMT fmt::fmt)
if(HRSSM_BUNDLED_TORCH)
  find_path(HRSSM_TORCH_FMT_INCLUDE fmt/format-inl.h PATHS ${TORCH_INCLUDE_DIRS} NO_DEFAULT_PATH)
  if(HRSSM_TORCH_FMT_INCLUDE)
    message(STATUS "hrssm: fmt from LibTorch's headers (${HRSSM_TORCH_FMT_INCLUDE}), header-only")
    add_library(hrssm_fmt INTERFACE)
    target_include_directories(hrssm_fmt SYSTEM INTERFACE ${HRSSM_TORCH_FMT_INCLUDE})
    target_compile_definitions(hrssm_fmt INTERFACE FMT_HEADER_ONLY=1)
    set(HRSSM_FMT $<BUILD_INTERFACE:hrssm_fmt> $<INSTALL_INTERFACE:fmt::fmt>)
  endif()
endif()
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(EGL IMPORTED_TARGET egl)
if(HRSSM_MEDIA)
  pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)
  pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
else()
  # The only files that include FFmpeg's, cairo's or OSMesa's headers; each has a #else without them.
  set(HRSSM_MEDIA_SOURCES src/io/ffmpeg_util.cpp src/io/video_reader.cpp src/io/video_writer.cpp
      src/report/canvas.cpp src/report/bar_chart.cpp src/report/line_plot.cpp
      src/render/osmesa_context.cpp src/render/gl_backend.cpp)
  set_property(SOURCE ${HRSSM_MEDIA_SOURCES} APPEND PROPERTY COMPILE_DEFINITIONS HRSSM_NO_MEDIA)
  if(NOT EGL_FOUND)
    message(FATAL_ERROR "hrssm: -DHRSSM_MEDIA=OFF leaves EGL as the only GL backend, and egl.pc (libegl-dev) was not found")
  endif()
  message(STATUS "hrssm: media-free build (HRSSM_MEDIA=OFF): no video files, no plots, no OSMesa")
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# BLAS threading. Debian's LibTorch reaches OpenBLAS through the libblas.so.3 alternative, which
# prefers the pthread build; its private thread pool fights LibTorch's OpenMP pool on small
# machines. The OpenMP build shares that pool and gives faster training steps than the pthread
# build pinned to one thread (docs/changelog.md's process settings). When it is installed, our
# programs load it ahead of the system's choice through an old-style DT_RPATH, which, unlike
# RUNPATH, also applies to LibTorch's own dependencies; nothing system-wide changes.
set(HRSSM_OPENMP_BLAS_DIR "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-openmp")
option(HRSSM_PREFER_OPENMP_BLAS "Load the OpenMP OpenBLAS when it is installed" ON)
if(HRSSM_PREFER_OPENMP_BLAS AND EXISTS "${HRSSM_OPENMP_BLAS_DIR}/libblas.so.3")
  message(STATUS "hrssm: preferring the OpenMP OpenBLAS in ${HRSSM_OPENMP_BLAS_DIR}")
  set(CMAKE_BUILD_RPATH "${HRSSM_OPENMP_BLAS_DIR}")
  set(CMAKE_INSTALL_RPATH "${HRSSM_OPENMP_BLAS_DIR}")
  add_link_options(-Wl,--disable-new-dtags)
endif()

# Allocator. The training step's large tensors come and go in a pattern that fragments glibc's
# heap (with src/common/process_tuning.h's settings, which hand nothing back, its arena grows to
# about twice the step's live peak); tcmalloc (gperftools) reuses its spans, so the peak RSS is
# lower at the same step time (docs/changelog.md, "Training step"). Linked into the hrssm program
# and the benches only (not the libraries, whose embedders choose their own malloc), and never
# into sanitizer builds, whose runtimes bring their own allocator.
option(HRSSM_TCMALLOC "Link the hrssm program and the benches with tcmalloc (libgoogle-perftools-dev) when found" ON)
set(HRSSM_MALLOC_LIBS)
set(HRSSM_MALLOC_NAME glibc)  # what the program's train header will say (tests/cli/run_settings_test.cpp)
if(HRSSM_TCMALLOC AND NOT HRSSM_SANITIZE)
  find_library(HRSSM_TCMALLOC_LIBRARY NAMES tcmalloc_minimal)
  find_path(HRSSM_GPERFTOOLS_INCLUDE gperftools/malloc_extension.h)
  if(HRSSM_TCMALLOC_LIBRARY AND HRSSM_GPERFTOOLS_INCLUDE)
    message(STATUS "hrssm: linking the program and benches with ${HRSSM_TCMALLOC_LIBRARY}")
    # --no-as-needed: nothing calls tcmalloc by name; it replaces malloc by being loaded first.
    set(HRSSM_MALLOC_LIBS "-Wl,--push-state,--no-as-needed" ${HRSSM_TCMALLOC_LIBRARY} "-Wl,--pop-state")
    set(HRSSM_MALLOC_NAME tcmalloc)
  else()
    message(STATUS "hrssm: tcmalloc not found (libgoogle-perftools-dev): glibc's malloc")
  endif()
endif()

include(cmake/HrssmLayers.cmake)

# ---- layers without LibTorch: fast to compile, usable by robotics code on their own ----
hrssm_layer(hrssm_common src/common)
target_link_libraries(hrssm_common PUBLIC Threads::Threads ${HRSSM_FMT} nlohmann_json::nlohmann_json PRIVATE yaml-cpp ${CMAKE_DL_LIBS})

hrssm_layer(hrssm_io src/io)
set(_hrssm_ffmpeg)
if(HRSSM_MEDIA)
  set(_hrssm_ffmpeg PkgConfig::FFMPEG)
endif()
target_link_libraries(hrssm_io PUBLIC hrssm_common PRIVATE ${_hrssm_ffmpeg} PkgConfig::PNG)

hrssm_layer(hrssm_report src/report)
target_link_libraries(hrssm_report PUBLIC hrssm_common)
if(HRSSM_MEDIA)
  target_link_libraries(hrssm_report PRIVATE PkgConfig::CAIRO)
endif()

hrssm_layer(hrssm_sweep src/sweep)
target_link_libraries(hrssm_sweep PUBLIC hrssm_common PRIVATE yaml-cpp)

hrssm_layer(hrssm_render src/render)
# OSMesa and EGL are dlopen'ed at run time, never linked (headers only): a linked libEGL puts
# eglGetProcAddress in the global scope, where MuJoCo's GL loader picks it before OSMesa's.
# (--as-needed hides this in normal builds; sanitizer builds turn --as-needed off.)
target_link_libraries(hrssm_render PUBLIC hrssm_common mujoco::mujoco PRIVATE ${CMAKE_DL_LIBS})
if(HRSSM_MEDIA)
  target_include_directories(hrssm_render PRIVATE ${OSMESA_INCLUDE_DIRS})
endif()
if(EGL_FOUND)
  target_include_directories(hrssm_render PRIVATE ${EGL_INCLUDE_DIRS})
  target_compile_definitions(hrssm_render PRIVATE HRSSM_HAVE_EGL=1)
endif()

hrssm_layer(hrssm_env src/env)
# Each src/env/tasks/<domain>.cpp defines link_task_<domain>(); the registry calls them all so
# the static library's task objects (and their self-registrations) are always linked in.
file(GLOB HRSSM_TASK_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/env/tasks/*.cpp)
set(HRSSM_TASK_LIST "")
foreach(f IN LISTS HRSSM_TASK_FILES)
  get_filename_component(stem ${f} NAME_WE)
  string(APPEND HRSSM_TASK_LIST "X(${stem})")
endforeach()
set_source_files_properties(src/env/task_registry.cpp PROPERTIES
  COMPILE_DEFINITIONS "HRSSM_TASK_LIST=${HRSSM_TASK_LIST}")
target_link_libraries(hrssm_env PUBLIC hrssm_common hrssm_render mujoco::mujoco)

hrssm_layer(hrssm_distract src/distract)
target_link_libraries(hrssm_distract PUBLIC hrssm_env hrssm_io)

# The public env API (include/hrssm/env.h), installed as hrssm::env.
hrssm_layer(hrssm_envapi src/envapi)
target_link_libraries(hrssm_envapi PUBLIC hrssm_distract)
# include/hrssm/ (the public headers) reaches the layers above through this one.
target_include_directories(hrssm_envapi PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)

if(HRSSM_WITH_TORCH)
# ---- learning layers on LibTorch: one library per layer, one shared precompiled header ----
# Each layer links only the layers below it in cmake/layers.txt (the one list of the order);
# scripts/check-layers.sh, run by every build (target check_layers) and by ctest, fails on an
# #include or a target_link_libraries that points up the list.
hrssm_layer(hrssm_nn src/nn)
target_link_libraries(hrssm_nn PUBLIC hrssm_common "${TORCH_LIBRARIES}")
target_precompile_headers(hrssm_nn PRIVATE <torch/torch.h>)
# oneDNN's sgemm for the linear layers on the CPU (src/nn/matmul.h; config key cpu_matmul).
# Optional: without libdnnl-dev every product is LibTorch's own.
find_path(HRSSM_DNNL_INCLUDE dnnl.h)
find_library(HRSSM_DNNL_LIBRARY dnnl)
if(HRSSM_DNNL_INCLUDE AND HRSSM_DNNL_LIBRARY)
  message(STATUS "hrssm: oneDNN sgemm for CPU matrix products (${HRSSM_DNNL_LIBRARY})")
  set_property(SOURCE src/nn/matmul.cpp APPEND PROPERTY COMPILE_DEFINITIONS HRSSM_HAVE_DNNL)
  target_include_directories(hrssm_nn PRIVATE ${HRSSM_DNNL_INCLUDE})
  target_link_libraries(hrssm_nn PRIVATE ${HRSSM_DNNL_LIBRARY})
else()
  message(STATUS "hrssm: no oneDNN (libdnnl-dev): CPU matrix products through LibTorch only")
endif()
# The LayerNorm(+SiLU) kernels (src/nn/cpu/norm_kernel.cpp; config key cpu_norm) split rows with
# at::parallel_for, which in LibTorch's OpenMP build is inline `#pragma omp parallel` code: one
# thread unless this file is compiled with OpenMP (so without the shared precompiled header,
# built without it). -fno-trapping-math lets the branch-free exp's clamps vectorise.
set_property(SOURCE src/nn/cpu/norm_kernel.cpp APPEND PROPERTY COMPILE_OPTIONS -fno-trapping-math)
# A bundled LibTorch brings its own, renamed OpenMP runtime (a wheel's libgomp-<hash>.so): the
# kernels' parallel regions run on that one, never beside a second (the system's) copy.
find_package(OpenMP COMPONENTS CXX)
set(_hrssm_omp_libs ${OpenMP_CXX_LIBRARIES})
if(HRSSM_BUNDLED_TORCH)
  file(GLOB _hrssm_torch_omp "${TORCH_INSTALL_PREFIX}/lib/libgomp*.so*")
  if(_hrssm_torch_omp)
    list(GET _hrssm_torch_omp 0 _hrssm_omp_libs)
    message(STATUS "hrssm: the CPU kernels' OpenMP is LibTorch's own runtime (${_hrssm_omp_libs})")
  endif()
endif()
if(OpenMP_CXX_FOUND)
  set_property(SOURCE src/nn/cpu/norm_kernel.cpp APPEND PROPERTY COMPILE_OPTIONS ${OpenMP_CXX_FLAGS})
  set_property(SOURCE src/nn/cpu/norm_kernel.cpp PROPERTY SKIP_PRECOMPILE_HEADERS ON)
  target_link_libraries(hrssm_nn PRIVATE ${_hrssm_omp_libs})
endif()

# Data-parallel communication on torch's c10d (src/dist/group.h): Gloo on CPU, NCCL in CUDA
# builds. TORCH_CXX_FLAGS define USE_C10D_GLOO (and USE_C10D_NCCL in CUDA builds), which select
# c10d's backend headers; Gloo's own headers come with libgloo-dev (scripts/install-deps.sh) or
# inside a LibTorch distribution.
hrssm_layer(hrssm_dist src/dist)
target_link_libraries(hrssm_dist PUBLIC hrssm_nn)
# OFF: no NCCL branch even where the LibTorch has one (Gloo carries CUDA tensors too): the GPU
# check's fallback when src/dist/group.cpp does not compile against that LibTorch's NCCL headers.
option(HRSSM_NCCL "Use c10d's NCCL backend when the LibTorch has one" ON)
if(NOT HRSSM_NCCL)
  set_property(SOURCE src/dist/group.cpp APPEND PROPERTY COMPILE_DEFINITIONS HRSSM_NO_NCCL)
endif()
find_path(HRSSM_GLOO_INCLUDE gloo/algorithm.h HINTS ${TORCH_INCLUDE_DIRS})
if(NOT HRSSM_GLOO_INCLUDE)
  message(FATAL_ERROR "hrssm: Gloo's headers (gloo/algorithm.h) are missing: install libgloo-dev (scripts/install-deps.sh)")
endif()
target_include_directories(hrssm_dist PRIVATE ${HRSSM_GLOO_INCLUDE})

# The replay depends on nothing of the model; its Batch is what the world models train on.
hrssm_layer(hrssm_replay src/replay)
target_link_libraries(hrssm_replay PUBLIC hrssm_common "${TORCH_LIBRARIES}")

hrssm_layer(hrssm_world src/world)
target_link_libraries(hrssm_world PUBLIC hrssm_replay hrssm_dist hrssm_nn hrssm_common)

hrssm_layer(hrssm_agent src/agent)
target_link_libraries(hrssm_agent PUBLIC hrssm_world)

hrssm_layer(hrssm_train src/train)
target_link_libraries(hrssm_train PUBLIC hrssm_agent hrssm_replay hrssm_distract hrssm_io)
# The CUDA caching allocator's counters per log row (src/train/machine_stats.cpp), only where the
# LibTorch has CUDA; outside the shared precompiled header, which is built without the define.
if(TARGET c10_cuda)
  set_property(SOURCE src/train/machine_stats.cpp APPEND PROPERTY COMPILE_DEFINITIONS HRSSM_TORCH_CUDA)
  set_property(SOURCE src/train/machine_stats.cpp PROPERTY SKIP_PRECOMPILE_HEADERS ON)
  target_link_libraries(hrssm_train PRIVATE c10_cuda)
endif()

# The public policy API (include/hrssm/policy.h) and `hrssm export`'s file, installed as hrssm::agent.
hrssm_layer(hrssm_api src/api)
target_link_libraries(hrssm_api PUBLIC hrssm_train hrssm_envapi)

foreach(_layer hrssm_dist hrssm_replay hrssm_world hrssm_agent hrssm_train hrssm_api)
  target_precompile_headers(${_layer} REUSE_FROM hrssm_nn)
endforeach()

# ---- the one program: the commands register themselves from static initialisers, so the cli
# layer is an object library (a static archive would drop the unreferenced command objects) ----
file(GLOB HRSSM_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
list(FILTER HRSSM_CLI_SOURCES EXCLUDE REGEX "/main\\.cpp$")
add_library(hrssm_cli OBJECT ${HRSSM_CLI_SOURCES})
target_include_directories(hrssm_cli PUBLIC src)
target_link_libraries(hrssm_cli PUBLIC hrssm_api hrssm_sweep hrssm_report CLI11::CLI11)
target_precompile_headers(hrssm_cli REUSE_FROM hrssm_nn)
add_executable(hrssm src/cli/main.cpp)
target_link_libraries(hrssm PRIVATE hrssm_cli ${HRSSM_MALLOC_LIBS})
target_precompile_headers(hrssm REUSE_FROM hrssm_nn)

endif()  # HRSSM_WITH_TORCH

# cmake --install: the program, the libraries, include/hrssm/ and hrssmConfig.cmake.
include(cmake/HrssmInstall.cmake)

# The layer order (cmake/layers.txt), checked on every build: the includes of src/, and the link
# graph of the hrssm_<layer> libraries as configured here (every target_link_libraries is above).
set(HRSSM_LAYER_LINKS ${PROJECT_BINARY_DIR}/hrssm-layer-links.txt)
hrssm_write_layer_links(${HRSSM_LAYER_LINKS})
find_program(BASH_PROGRAM bash REQUIRED)
add_custom_target(check_layers ALL
  COMMAND ${BASH_PROGRAM} ${PROJECT_SOURCE_DIR}/scripts/check-layers.sh ${PROJECT_SOURCE_DIR} --links ${HRSSM_LAYER_LINKS}
  COMMENT "Checking that includes and links only point down the layers"
  VERBATIM)

if(HRSSM_FUZZ)
  if(NOT HRSSM_MEDIA)
    message(FATAL_ERROR "hrssm: the fuzz harnesses (HRSSM_FUZZ) need HRSSM_MEDIA=ON (media decode, seed videos)")
  endif()
  add_subdirectory(fuzz)
endif()
if(HRSSM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HRSSM_BUILD_BENCH AND HRSSM_WITH_TORCH)
  add_subdirectory(bench)
endif()
