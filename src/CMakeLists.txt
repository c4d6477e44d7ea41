add_library(uavsec
  uavsec/model/scenario.cc
  uavsec/model/expint.cc
  uavsec/model/fading.cc
  uavsec/model/fading_reference.cc
  uavsec/model/truth.cc
  uavsec/model/rates.cc
  uavsec/model/energy.cc
  uavsec/model/design.cc
  uavsec/model/feasibility.cc
  uavsec/model/eve_disc.cc
  uavsec/plan/power.cc
  uavsec/plan/trajectory.cc
  uavsec/plan/algorithm.cc
  uavsec/plan/planner.cc
  uavsec/plan/exact.cc
  uavsec/sample/isa.cc
  uavsec/sample/random.cc
  uavsec/sample/kernel.cc
  uavsec/sample/truth_kernel.cc
  uavsec/sample/statistics.cc
  uavsec/sample/eve_positions.cc
  uavsec/sample/evaluate.cc
  uavsec/campaign/campaign.cc
  uavsec/campaign/runner.cc
  uavsec/campaign/status.cc
  uavsec/options.cc
  uavsec/parallel.cc
  uavsec/printable.cc
  uavsec/sha256.cc
  uavsec/io/job_file.cc
  uavsec/campaign/merge.cc
  uavsec/campaign/compare.cc
  uavsec/campaign/report.cc
  uavsec/durable/temporary.cc
  uavsec/durable/files.cc
  uavsec/durable/fault_injection.cc
  uavsec/h5/internal.cc
  uavsec/h5/hdf5_interface.cc
  uavsec/h5/dataset.cc
  uavsec/h5/verify.cc
  uavsec/h5/atomic_file.cc
  uavsec/h5/contents.cc
  uavsec/h5/seal.cc
  uavsec/io/ini.cc
  uavsec/io/design_file.cc
  uavsec/io/evaluation_file.cc
  uavsec/io/formats.cc
  uavsec/io/design_import.cc
  ${UAVSEC_VERSION_SOURCE}
)
add_dependencies(uavsec uavsec_version)
# Public headers in include/uavsec/ (all of them install: the library's API), internal ones
# beside the sources (campaign/, durable/, h5/ but its hdf5_interface.h, io/job_file.h,
# io/comparison_file.h, sha256.h, sample/truth_kernel.h, plan/exact_rates.h,
# plan/trajectory_losses.h, parallel.h, text.h); the downstream test checks the installed list
# (tests/downstream/public_headers.txt).
target_include_directories(uavsec PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(uavsec PUBLIC cxx_std_20)
# Public headers use Eigen types only. Ceres (the trajectory solver; plan/exact_rates.h is the one
# header with Jets, and it is internal), HDF5 (src/uavsec/h5/ alone), OpenMP (parallel.h,
# internal), Boost.Program_options (io/ini.cc reads the INI files) and Boost.Math (the quadrature
# of model/fading_reference.cc) stay private.
target_link_libraries(uavsec
  PUBLIC Eigen3::Eigen
  PRIVATE Ceres::ceres OpenMP::OpenMP_CXX Boost::headers Boost::program_options $<BUILD_INTERFACE:uavsec_hdf5>
          $<BUILD_INTERFACE:PkgConfig::MATIO>
          $<BUILD_INTERFACE:uavsec_warnings> $<BUILD_INTERFACE:uavsec_sanitizers>)
# Instrumented objects need the sanitizer runtime in whatever links them.
if(UAVSEC_SANITIZER)
  target_link_options(uavsec INTERFACE $<BUILD_INTERFACE:-fsanitize=${UAVSEC_SANITIZER}>)
endif()
# The installed static library links the shared HDF5 of the package's find_dependency (a shared
# libuavsec has it inside).
get_target_property(uavsec_type uavsec TYPE)
if(uavsec_type STREQUAL "STATIC_LIBRARY")
  target_link_libraries(uavsec INTERFACE $<INSTALL_INTERFACE:$<LINK_ONLY:hdf5::hdf5>>
                                         $<INSTALL_INTERFACE:$<LINK_ONLY:hdf5::hdf5_hl>>
                                         $<INSTALL_INTERFACE:$<LINK_ONLY:matio>>)
endif()

# Random123 (headers only) serves the generator alone; a system directory is searched anyway (and
# -I/usr/include would break the C++ library's #include_next).
if(NOT UAVSEC_RANDOM123_INCLUDE_DIR IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
  set_source_files_properties(uavsec/sample/random.cc PROPERTIES INCLUDE_DIRECTORIES
                              "${UAVSEC_RANDOM123_INCLUDE_DIR}")
endif()

# The Monte Carlo kernels alone (Rayleigh and truth) use -ffast-math, so GCC vectorizes their
# logarithms (and the truth kernel's cosines) through libmvec.
set_source_files_properties(uavsec/sample/kernel.cc uavsec/sample/truth_kernel.cc PROPERTIES
                            COMPILE_OPTIONS "-ffast-math;-O3" SKIP_PRECOMPILE_HEADERS ON)
set_source_files_properties(uavsec/sample/random.cc PROPERTIES COMPILE_OPTIONS "-O3"
                            SKIP_PRECOMPILE_HEADERS ON)
uavsec_precompile_headers(uavsec)
target_link_libraries(uavsec PUBLIC m mvec)
