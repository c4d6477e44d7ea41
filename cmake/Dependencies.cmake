# Every dependency of the build with its minimum version, found the standard CMake way, so that
# a prefix or module install is found through CMAKE_PREFIX_PATH, <Package>_DIR or <Package>_ROOT
# (docs/install.md: Building without root). With -DUAVSEC_CHECK_DEPENDENCIES=ON nothing is
# required: each one missing is printed as "uavsec-missing: NAME >= VERSION (HINT)", all found as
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
# HDF5 links statically into uavsec's programs where its static archives exist
# (UAVSEC_STATIC_HDF5, for a static libuavsec: Debian's archives are not position-independent):
# Debian's shared libhdf5 loads libcurl and some 30 libraries behind it, for a network file driver
# uavsec never uses, and that halves the start-up speed of every CLI run (28.9 vs 14.2 ms a start,
# measured side by side). The test suite starts the CLI thousands of times. The installed package
# links the shared HDF5 that its find_dependency finds.
option(UAVSEC_STATIC_HDF5 "Link HDF5 statically into uavsec's programs if its static archives exist" ON)
set(uavsec_want_static_hdf5 OFF)
if(UAVSEC_STATIC_HDF5 AND NOT BUILD_SHARED_LIBS AND NOT UAVSEC_CHECK_DEPENDENCIES)
  set(uavsec_want_static_hdf5 ON)
endif()
# FindHDF5 caches the archive or shared library it found: one of the other kind is searched again.
foreach(lib hdf5 hdf5_hl)
  if(DEFINED CACHE{HDF5_C_LIBRARY_${lib}})
    string(REGEX MATCH "\\.a$" cached_archive "${HDF5_C_LIBRARY_${lib}}")
    if((cached_archive AND NOT uavsec_want_static_hdf5) OR (NOT cached_archive AND uavsec_want_static_hdf5))
      unset(HDF5_C_LIBRARY_${lib} CACHE)
    endif()
  endif()
endforeach()
if(uavsec_want_static_hdf5)
  set(HDF5_USE_STATIC_LIBRARIES ON)
  find_package(HDF5 1.10 QUIET COMPONENTS C HL)
  if(NOT HDF5_FOUND)
    message(STATUS "uavsec: no static HDF5 archives; linking the shared HDF5")
    unset(HDF5_USE_STATIC_LIBRARIES)
  endif()
endif()
if(NOT HDF5_FOUND)
  uavsec_dependency(HDF5 1.10 "Debian libhdf5-dev, or HDF5_ROOT" COMPONENTS C HL)
endif()
# What uavsec links for HDF5: the static archives with the libraries they need (--as-needed drops
# those of the parts not linked, libcurl among them), else FindHDF5's shared targets.
add_library(uavsec_hdf5 INTERFACE)
if(HDF5_USE_STATIC_LIBRARIES)
  target_include_directories(uavsec_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(uavsec_hdf5 INTERFACE ${HDF5_HL_LIBRARIES} ${HDF5_LIBRARIES})
  target_link_options(uavsec_hdf5 INTERFACE LINKER:--as-needed)
elseif(HDF5_FOUND)
  target_link_libraries(uavsec_hdf5 INTERFACE hdf5::hdf5 hdf5::hdf5_hl)
endif()
uavsec_dependency(Boost 1.74 "Debian libboost-program-options-dev, or Boost_ROOT"
                  COMPONENTS program_options)
uavsec_dependency(OpenMP 4.5 "the compiler's OpenMP runtime, Debian libgomp1" COMPONENTS CXX)
uavsec_dependency(nlohmann_json 3.9 "Debian nlohmann-json3-dev, or nlohmann_json_DIR")
# libmatio reads the MAT files of imported designs (io/design_import.cc alone), through its
# pkg-config file.
uavsec_dependency(PkgConfig 0.29 "Debian pkg-config")
if(PkgConfig_FOUND)
  if(UAVSEC_CHECK_DEPENDENCIES)
    pkg_check_modules(MATIO QUIET IMPORTED_TARGET matio>=1.5.17)
    if(NOT MATIO_FOUND)
      list(APPEND UAVSEC_MISSING_DEPENDENCIES "matio >= 1.5.17 (Debian libmatio-dev, or PKG_CONFIG_PATH)")
    endif()
  else()
    pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET GLOBAL matio>=1.5.17)
  endif()
endif()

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
