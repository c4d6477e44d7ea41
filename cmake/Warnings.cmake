# Every uavsec target links this privately, so warnings apply to our code only.
add_library(uavsec_warnings INTERFACE)
target_compile_options(uavsec_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                 -Wno-sign-conversion)
