# UAVSEC_SANITIZER picks the sanitizers of an instrumented build: "address,undefined" (ASan +
# UBSan, what UAVSEC_ENABLE_SANITIZERS=ON means) or "thread" (TSan); empty for none.
set(UAVSEC_SANITIZER "" CACHE STRING "Sanitizers to build with: address,undefined or thread; empty for none")
set_property(CACHE UAVSEC_SANITIZER PROPERTY STRINGS "" "address,undefined" "thread")
option(UAVSEC_ENABLE_SANITIZERS "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(UAVSEC_ENABLE_SANITIZERS AND NOT UAVSEC_SANITIZER)
  set(UAVSEC_SANITIZER "address,undefined")
endif()
if(NOT UAVSEC_SANITIZER MATCHES "^(|address,undefined|thread)$")
  message(FATAL_ERROR "UAVSEC_SANITIZER must be empty, address,undefined or thread, not '${UAVSEC_SANITIZER}'")
endif()
# A gcov line-coverage build (scripts/select-sanitizer-tests): instrumented like the sanitizer
# builds, so it has their test list.
option(UAVSEC_COVERAGE "Build with gcov line coverage, with the sanitizer builds' test list" OFF)
# Every instrumented build skips the tests that run in the Release build only (tests/).
if(UAVSEC_SANITIZER OR UAVSEC_COVERAGE)
  set(UAVSEC_ENABLE_SANITIZERS ON)
endif()

add_library(uavsec_sanitizers INTERFACE)
if(UAVSEC_COVERAGE)
  target_compile_options(uavsec_sanitizers INTERFACE --coverage)
  target_link_options(uavsec_sanitizers INTERFACE --coverage)
endif()
if(UAVSEC_SANITIZER)
  target_compile_options(uavsec_sanitizers INTERFACE -fsanitize=${UAVSEC_SANITIZER} -fno-omit-frame-pointer)
  if(UAVSEC_SANITIZER STREQUAL "address,undefined")
    target_compile_options(uavsec_sanitizers INTERFACE -fno-sanitize-recover=all)
  endif()
  target_link_options(uavsec_sanitizers INTERFACE -fsanitize=${UAVSEC_SANITIZER})
  # GCC's -Wmaybe-uninitialized reports false positives inside libstdc++'s std::regex (its
  # std::function states) once the sanitizers' instrumentation is in; GCC documents the warning
  # as unreliable under optimization. The Release build keeps it.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(uavsec_sanitizers INTERFACE -Wno-maybe-uninitialized)
  endif()
endif()
