# Every uavsec target links this privately, so warnings apply to our code only; third-party headers
# come in through imported targets, whose include directories are SYSTEM.
# The set follows cpp-best-practices/cmake_template (cmake/CompilerWarnings.cmake) but for two:
# -Wsign-conversion (138 reports, size_t/Eigen::Index mixes of known sign) and -Wnull-dereference
# (GCC 12's reports are all false, inside libstdc++ code inlined from Boost.Program_options'
# any_cast and from std::vector).
option(UAVSEC_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (CI turns this on)" OFF)
add_library(uavsec_warnings INTERFACE)
target_compile_options(uavsec_warnings INTERFACE
  -Wall -Wextra -Wpedantic
  -Wshadow                 # a local hides an outer name
  -Wnon-virtual-dtor       # a class with virtual functions and a non-virtual destructor
  -Wold-style-cast
  -Wcast-align             # casts to a type with stricter alignment
  -Wunused
  -Woverloaded-virtual     # an overload hides a virtual function
  -Wconversion             # implicit conversions that may change a value
  -Wdouble-promotion       # float silently promoted to double
  -Wformat=2
  -Wimplicit-fallthrough)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(uavsec_warnings INTERFACE
    -Wmisleading-indentation -Wduplicated-cond -Wduplicated-branches -Wlogical-op -Wuseless-cast)
endif()
# Clang's -Wconversion includes -Wsign-conversion, and its -Wdouble-promotion also reports the
# model tests' deliberate double -> long double references; GCC (CI's compiler) keeps the latter.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  target_compile_options(uavsec_warnings INTERFACE -Wno-sign-conversion -Wno-double-promotion)
endif()
if(UAVSEC_WARNINGS_AS_ERRORS)
  target_compile_options(uavsec_warnings INTERFACE -Werror)
endif()
