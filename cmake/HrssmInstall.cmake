# cmake --install BUILD --prefix P: bin/hrssm, the layer libraries, include/hrssm/ (the public
# API only; the layers' own headers stay private) and lib/cmake/hrssm/ so that another project
# does find_package(hrssm) and links hrssm::env (torch-free) or hrssm::agent (LibTorch).
# The layers are static libraries, so their link dependencies are exported with them
# (hrssm::hrssm_<layer>); hrssmConfig.cmake finds the third-party ones again.
include(CMakePackageConfigHelpers)

set(HRSSM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/hrssm)
set(_env_layers hrssm_common hrssm_io hrssm_render hrssm_env hrssm_distract hrssm_envapi)
set_target_properties(hrssm_envapi PROPERTIES EXPORT_NAME env)
install(TARGETS ${_env_layers} EXPORT hrssmEnvTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT hrssmEnvTargets NAMESPACE hrssm:: DESTINATION ${HRSSM_CMAKE_DIR})

if(HRSSM_WITH_TORCH)
  set(_agent_layers hrssm_nn hrssm_dist hrssm_world hrssm_agent hrssm_replay hrssm_train hrssm_api)
  set_target_properties(hrssm_api PROPERTIES EXPORT_NAME agent)
  install(TARGETS ${_agent_layers} EXPORT hrssmAgentTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT hrssmAgentTargets NAMESPACE hrssm:: DESTINATION ${HRSSM_CMAKE_DIR})
  install(TARGETS hrssm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/hrssm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/hrssmConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/hrssmConfig.cmake INSTALL_DESTINATION ${HRSSM_CMAKE_DIR})
# 0.x: a minor version may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hrssmConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hrssmConfig.cmake ${PROJECT_BINARY_DIR}/hrssmConfigVersion.cmake
        DESTINATION ${HRSSM_CMAKE_DIR})
