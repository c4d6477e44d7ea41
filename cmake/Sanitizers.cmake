add_library(uavsec_sanitizers INTERFACE)
if(UAVSEC_ENABLE_SANITIZERS)
  target_compile_options(uavsec_sanitizers INTERFACE -fsanitize=address,undefined
                                                     -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(uavsec_sanitizers INTERFACE -fsanitize=address,undefined)
  # GCC's -Wmaybe-uninitialized reports false positives inside libstdc++'s std::regex (its
  # std::function states) once the sanitizers' instrumentation is in; GCC documents the warning
  # as unreliable under optimization. The Release build keeps it.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(uavsec_sanitizers INTERFACE -Wno-maybe-uninitialized)
  endif()
endif()
