# The version and git commit are stamped at build time: the target uavsec_version runs at every
# build and rewrites UAVSEC_VERSION_SOURCE only when its content changes, so a rebuild after a new
# commit reports that commit. The library compiles the source and depends on the target.
set(UAVSEC_VERSION_SOURCE "${PROJECT_BINARY_DIR}/generated/uavsec/version.cc")
set(uavsec_write_version
    "${CMAKE_COMMAND}" "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}" "-DVERSION=${PROJECT_VERSION}"
    "-DOUTPUT=${UAVSEC_VERSION_SOURCE}" -P "${CMAKE_CURRENT_LIST_DIR}/WriteVersion.cmake")
# Written once now as well, so the source exists before the first build.
execute_process(COMMAND ${uavsec_write_version})
add_custom_target(uavsec_version COMMAND ${uavsec_write_version} BYPRODUCTS "${UAVSEC_VERSION_SOURCE}"
                  VERBATIM)
