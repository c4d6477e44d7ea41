# cmake -DSOURCE_DIR=... -DVERSION=... -DOUTPUT=... -P WriteVersion.cmake
# Writes OUTPUT from version.cc.in with the project version and the git commit of SOURCE_DIR.
# configure_file leaves OUTPUT untouched when its content is unchanged, so nothing recompiles or
# relinks until the commit (or the dirty flag) changes.
execute_process(
  COMMAND git -C "${SOURCE_DIR}" rev-parse --short=12 HEAD
  OUTPUT_VARIABLE UAVSEC_GIT_COMMIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT UAVSEC_GIT_COMMIT)
  set(UAVSEC_GIT_COMMIT "unknown")
endif()
execute_process(
  COMMAND git -C "${SOURCE_DIR}" status --porcelain --untracked-files=no
  OUTPUT_VARIABLE dirty
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(dirty)
  string(APPEND UAVSEC_GIT_COMMIT "-dirty")
endif()
set(UAVSEC_VERSION "${VERSION}")
configure_file("${CMAKE_CURRENT_LIST_DIR}/version.cc.in" "${OUTPUT}" @ONLY)
