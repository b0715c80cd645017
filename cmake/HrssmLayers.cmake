# The layer order of src/, lowest first (cmake/layers.txt; scripts/check-layers.sh reads it too).
file(STRINGS ${CMAKE_CURRENT_LIST_DIR}/layers.txt HRSSM_LAYERS REGEX "^[a-z]+$")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/layers.txt)

# hrssm_write_layer_links(FILE): one line "<layer>: <linked layer>..." per hrssm_<layer> library,
# the layers it links (LINK_LIBRARIES and INTERFACE_LINK_LIBRARIES, generator expressions too), for
# scripts/check-layers.sh --links. Call it once every target_link_libraries of the layers is done.
function(hrssm_write_layer_links file)
  set(text "")
  foreach(layer IN LISTS HRSSM_LAYERS)
    if(TARGET hrssm_${layer})
      hrssm_linked_layers(linked hrssm_${layer})
      list(REMOVE_ITEM linked ${layer})
      string(JOIN " " linked ${linked})
      string(APPEND text "${layer}: ${linked}\n")
    endif()
  endforeach()
  file(WRITE ${file} "${text}")
endfunction()

# hrssm_linked_layers(OUT TARGET): the layers whose hrssm_<layer> library TARGET links directly.
function(hrssm_linked_layers out target)
  get_target_property(type ${target} TYPE)
  set(props INTERFACE_LINK_LIBRARIES)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    list(APPEND props LINK_LIBRARIES)  # an INTERFACE library has no LINK_LIBRARIES before CMake 3.19
  endif()
  set(found)
  foreach(prop IN LISTS props)
    get_target_property(items ${target} ${prop})
    if(items)
      string(REGEX MATCHALL "hrssm_[a-z]+" names "${items}")
      foreach(name IN LISTS names)
        string(REGEX REPLACE "^hrssm_" "" layer ${name})
        if(layer IN_LIST HRSSM_LAYERS)
          list(APPEND found ${layer})
        endif()
      endforeach()
    endif()
  endforeach()
  list(REMOVE_DUPLICATES found)
  set(${out} ${found} PARENT_SCOPE)
endfunction()

# hrssm_layer(NAME DIR...): a static library made of every .cpp under the given folders.
# Globbing keeps one layer's files out of every other layer's build script.
function(hrssm_layer name)
  string(REGEX REPLACE "^hrssm_" "" layer ${name})
  if(NOT layer IN_LIST HRSSM_LAYERS)
    message(FATAL_ERROR "hrssm: ${name} is not hrssm_<layer> of a layer in cmake/layers.txt")
  endif()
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
  # Each test's intra-op threads: OMP_NUM_THREADS, which LibTorch and `threads: 0` read (so ctest
  # -j N on a many-core machine runs N tests of HRSSM_TEST_THREADS threads, not N of all cores).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600
                       ENVIRONMENT "OMP_NUM_THREADS=${HRSSM_TEST_THREADS}")
endfunction()
