# Generates version.h with the project version and the git commit it was built from.
execute_process(
  COMMAND git -C "${PROJECT_SOURCE_DIR}" rev-parse --short=12 HEAD
  OUTPUT_VARIABLE UAVSEC_GIT_COMMIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT UAVSEC_GIT_COMMIT)
  set(UAVSEC_GIT_COMMIT "unknown")
endif()
execute_process(
  COMMAND git -C "${PROJECT_SOURCE_DIR}" status --porcelain --untracked-files=no
  OUTPUT_VARIABLE UAVSEC_GIT_DIRTY
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(UAVSEC_GIT_DIRTY)
  string(APPEND UAVSEC_GIT_COMMIT "-dirty")
endif()
configure_file("${PROJECT_SOURCE_DIR}/cmake/version.h.in" "${PROJECT_BINARY_DIR}/generated/uavsec/version.h" @ONLY)
