add_library(uavsec_sanitizers INTERFACE)
if(UAVSEC_ENABLE_SANITIZERS)
  target_compile_options(uavsec_sanitizers INTERFACE -fsanitize=address,undefined
                                                     -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(uavsec_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
