cmake_minimum_required(VERSION 3.20)
project(uavsec VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(UAVSEC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(UAVSEC_BUILD_BENCH "Build the benchmarks in bench/" ON)

include(cmake/Warnings.cmake)
include(cmake/Sanitizers.cmake)
include(cmake/Version.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_subdirectory(src)
add_subdirectory(apps)

if(UAVSEC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(UAVSEC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
