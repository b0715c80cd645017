# hrssm_layer(NAME DIR...): a static library made of every .cpp under the given folders.
# Globbing keeps one layer's files out of every other layer's build script.
function(hrssm_layer name)
  set(sources)
  foreach(dir IN LISTS ARGN)
    file(GLOB_RECURSE found CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${dir}/*.cpp)
    list(APPEND sources ${found})
  endforeach()
  if(NOT sources)
    # A layer that has no code yet still exists as a (empty) library.
    set(stub ${CMAKE_CURRENT_BINARY_DIR}/${name}_empty.cpp)
    file(WRITE ${stub} "// empty layer\n")
    set(sources ${stub})
  endif()
  add_library(${name} STATIC ${sources})
  # src/ for the layers' own headers; installed libraries carry only the installed include/
  # (the public API, cmake/HrssmInstall.cmake), never a path of this tree.
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endfunction()

# hrssm_test(NAME DIR LIBS...): one GoogleTest executable per test folder.
function(hrssm_test name dir)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  # The repository root, for tests that read committed files (not __FILE__: ccache's base_dir
  # makes it relative).
  target_compile_definitions(${name} PRIVATE HRSSM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
