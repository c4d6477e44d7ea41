# Every dependency of the build with its minimum version, found the standard CMake way, so that
# a prefix or module install is found through CMAKE_PREFIX_PATH, <Package>_DIR or <Package>_ROOT
# (README: Building without root). With -DUAVSEC_CHECK_DEPENDENCIES=ON nothing is required:
# each one missing is printed as "uavsec-missing: NAME >= VERSION (HINT)", all found as
# "uavsec-dependencies: all found", and the configure stops there (scripts/build --check).

option(UAVSEC_CHECK_DEPENDENCIES "Only report the missing dependencies, configure nothing" OFF)
set(UAVSEC_MISSING_DEPENDENCIES "")

# uavsec_dependency(NAME VERSION HINT [find_package arguments...]); a macro, so that the
# package's variables reach the caller's scope.
macro(uavsec_dependency name version hint)
  if(UAVSEC_CHECK_DEPENDENCIES)
    find_package(${name} ${version} QUIET ${ARGN})
    if(NOT ${name}_FOUND)
      list(APPEND UAVSEC_MISSING_DEPENDENCIES "${name} >= ${version} (${hint})")
    endif()
  else()
    find_package(${name} ${version} REQUIRED ${ARGN})
  endif()
endmacro()

uavsec_dependency(Eigen3 3.3 "Debian libeigen3-dev, or Eigen3_DIR" NO_MODULE)
uavsec_dependency(Ceres 2.1 "Debian libceres-dev, or Ceres_DIR")
uavsec_dependency(HDF5 1.10 "Debian libhdf5-dev, or HDF5_ROOT" COMPONENTS C HL)
uavsec_dependency(Boost 1.74 "Debian libboost-program-options-dev, or Boost_ROOT"
                  COMPONENTS program_options)
uavsec_dependency(OpenMP 4.5 "the compiler's OpenMP runtime, Debian libgomp1" COMPONENTS CXX)
uavsec_dependency(nlohmann_json 3.9 "Debian nlohmann-json3-dev, or nlohmann_json_DIR")

# Random123 is headers only.
find_path(UAVSEC_RANDOM123_INCLUDE_DIR Random123/philox.h
          DOC "directory holding Random123/philox.h (Debian librandom123-dev)")
if(NOT UAVSEC_RANDOM123_INCLUDE_DIR)
  if(UAVSEC_CHECK_DEPENDENCIES)
    list(APPEND UAVSEC_MISSING_DEPENDENCIES
         "Random123 >= 1.09 (Debian librandom123-dev, or CMAKE_PREFIX_PATH, or UAVSEC_RANDOM123_INCLUDE_DIR)")
  else()
    message(FATAL_ERROR "Random123/philox.h not found: set UAVSEC_RANDOM123_INCLUDE_DIR or "
                        "CMAKE_PREFIX_PATH (Debian: librandom123-dev)")
  endif()
endif()

if(UAVSEC_BUILD_TESTS)
  uavsec_dependency(GTest 1.10 "Debian libgtest-dev libgmock-dev, or GTest_ROOT, or -DUAVSEC_BUILD_TESTS=OFF")
  # The tests' reference NLP solver, through its pkg-config file (PKG_CONFIG_PATH).
  uavsec_dependency(PkgConfig 0.29 "Debian pkg-config, or -DUAVSEC_BUILD_TESTS=OFF")
  if(PkgConfig_FOUND)
    if(UAVSEC_CHECK_DEPENDENCIES)
      pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt>=3.11)
      if(NOT IPOPT_FOUND)
        list(APPEND UAVSEC_MISSING_DEPENDENCIES
             "ipopt >= 3.11 (Debian coinor-libipopt-dev, or PKG_CONFIG_PATH, or -DUAVSEC_BUILD_TESTS=OFF)")
      endif()
    else()
      pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt>=3.11)
    endif()
  endif()
endif()
if(UAVSEC_BUILD_BENCH)
  uavsec_dependency(benchmark 1.5 "Debian libbenchmark-dev, or benchmark_DIR, or -DUAVSEC_BUILD_BENCH=OFF")
endif()

if(UAVSEC_CHECK_DEPENDENCIES)
  foreach(missing IN LISTS UAVSEC_MISSING_DEPENDENCIES)
    message(STATUS "uavsec-missing: ${missing}")
  endforeach()
  if(NOT UAVSEC_MISSING_DEPENDENCIES)
    message(STATUS "uavsec-dependencies: all found")
  endif()
  # The check configures nothing: it stops here with an error, so that no empty build system is
  # generated that a later `cmake --build` would silently build nothing with, and the next
  # configure of this directory is a real one (the compiler checks stay cached).
  set(UAVSEC_CHECK_DEPENDENCIES OFF CACHE BOOL "" FORCE)
  message(FATAL_ERROR "uavsec: dependency check only (UAVSEC_CHECK_DEPENDENCIES): nothing was "
                      "configured; configure again to build")
endif()
