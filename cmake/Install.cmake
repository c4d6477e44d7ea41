# cmake --install: the CLI with its bash completion, the library with its public headers, the
# CMake package (find_package(uavsec CONFIG) gives uavsec::uavsec) and the Python reader, into
#   bin/uavsec, share/bash-completion/completions/uavsec, lib/libuavsec.a, include/uavsec/,
#   lib/cmake/uavsec/, share/uavsec/python/.
include(CMakePackageConfigHelpers)

set(UAVSEC_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/uavsec")
install(TARGETS uavsec EXPORT uavsecTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS uavsec_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Where bash-completion looks for a command's completion (named after the command).
install(FILES "${PROJECT_SOURCE_DIR}/data/completion/uavsec.bash"
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME uavsec)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/uavsec" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT uavsecTargets NAMESPACE uavsec:: DESTINATION ${UAVSEC_INSTALL_CMAKEDIR})

# A static libuavsec carries its private dependencies' link lines, so the package finds them too;
# a shared one (BUILD_SHARED_LIBS=ON) needs only the public Eigen.
get_target_property(uavsec_library_type uavsec TYPE)
if(uavsec_library_type STREQUAL "STATIC_LIBRARY")
  set(UAVSEC_STATIC_LIBRARY ON)
else()
  set(UAVSEC_STATIC_LIBRARY OFF)
endif()
configure_package_config_file("${CMAKE_CURRENT_LIST_DIR}/uavsecConfig.cmake.in"
                              "${PROJECT_BINARY_DIR}/uavsecConfig.cmake"
                              INSTALL_DESTINATION ${UAVSEC_INSTALL_CMAKEDIR})
# 0.x: a minor version may change the interface.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/uavsecConfigVersion.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/uavsecConfig.cmake" "${PROJECT_BINARY_DIR}/uavsecConfigVersion.cmake"
        DESTINATION ${UAVSEC_INSTALL_CMAKEDIR})

# The Python reader and figures: PYTHONPATH=PREFIX/share/uavsec/python, or pip install analysis/.
install(DIRECTORY "${PROJECT_SOURCE_DIR}/analysis/uavsec_analysis"
        DESTINATION ${CMAKE_INSTALL_DATADIR}/uavsec/python
        PATTERN "__pycache__" EXCLUDE)
