cmake_minimum_required(VERSION 3.21) # PROJECT_IS_TOP_LEVEL
project(strideplan VERSION 0.1.0 LANGUAGES CXX)

# Bare metal (CMAKE_SYSTEM_NAME Generic, e.g. cmake/toolchains/arm-none-eabi-cortex-m7.cmake):
# no operating system for the tests and the desktop example; the firmware example instead.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(_strideplan_hosted OFF)
else()
  set(_strideplan_hosted ${PROJECT_IS_TOP_LEVEL})
endif()
option(STRIDEPLAN_BUILD_TESTS "Build the C++ tests (needs doctest)" ${_strideplan_hosted})
option(STRIDEPLAN_BUILD_BENCH "Build the C++ benchmarks" OFF)
option(STRIDEPLAN_BUILD_EXAMPLES "Build cpp/examples" ${PROJECT_IS_TOP_LEVEL})
option(STRIDEPLAN_BUILD_PYTHON "Build the strideplan._core extension" OFF)
option(STRIDEPLAN_INSTALL "Generate install rules" ${PROJECT_IS_TOP_LEVEL})
set(STRIDEPLAN_SANITIZE "" CACHE STRING
                                 "Sanitizers for strideplan's own targets, e.g. address,undefined")
option(STRIDEPLAN_WERROR "Compiler warnings of strideplan's own targets are errors" OFF)
option(STRIDEPLAN_FUZZ "Build the libFuzzer targets of tests/fuzz (Clang)" OFF)

if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
# Where the install rules put things: GNUInstallDirs for a source install; pyproject.toml points
# them inside the Python package (strideplan/include, strideplan/lib, ...) for the wheel.
set(STRIDEPLAN_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR} CACHE STRING
                                                                    "Headers' install directory")
set(STRIDEPLAN_INSTALL_LIBDIR ${CMAKE_INSTALL_LIBDIR} CACHE STRING "Library's install directory")
set(STRIDEPLAN_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/strideplan
    CACHE STRING "CMake package configuration's install directory")
option(STRIDEPLAN_INSTALL_TABLES "Install tables/*.sptable to DATADIR/strideplan/tables" ON)

include(${PROJECT_SOURCE_DIR}/cmake/StrideplanEigen.cmake)
include(${PROJECT_SOURCE_DIR}/cmake/StrideplanWarnings.cmake)
include(${PROJECT_SOURCE_DIR}/cmake/StrideplanEmbed.cmake) # strideplan_embed_table()

# Fuzzing: every target of this build (core and offline library included) gets libFuzzer's
# coverage instrumentation and ASan/UBSan, so the fuzzer is guided by the library's branches and
# a memory error or undefined behaviour anywhere is a finding; the fuzz executables link
# libFuzzer itself (tests/fuzz/CMakeLists.txt).
if(STRIDEPLAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "STRIDEPLAN_FUZZ needs Clang (libFuzzer), e.g. CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

configure_file(${PROJECT_SOURCE_DIR}/cpp/include/strideplan/version.hpp.in
               ${PROJECT_BINARY_DIR}/include/strideplan/version.hpp @ONLY)

# The real-time core, what a controller links (strideplan::strideplan): table reading and
# validation (and the in-place view), the envelope test, capability matrix, planner, status and
# the online thermal estimator. One .cpp per concept.
add_library(
  strideplan
  ${PROJECT_SOURCE_DIR}/cpp/src/constraints.cpp
  ${PROJECT_SOURCE_DIR}/cpp/src/planner.cpp
  ${PROJECT_SOURCE_DIR}/cpp/src/planner_kernels_avx2.cpp
  ${PROJECT_SOURCE_DIR}/cpp/src/planner_kernels_base.cpp
  ${PROJECT_SOURCE_DIR}/cpp/src/status.cpp
  ${PROJECT_SOURCE_DIR}/cpp/src/supply.cpp
  ${PROJECT_SOURCE_DIR}/cpp/src/table_io.cpp
  ${PROJECT_SOURCE_DIR}/cpp/src/thermal.cpp)
# The planner's inner loops: errno is never read there, and without -fno-math-errno GCC keeps
# sqrt scalar (it must set EDOM for negative arguments); results are the same IEEE values.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(STRIDEPLAN_KERNEL_FLAGS "-fno-math-errno")
endif()
set_source_files_properties(${PROJECT_SOURCE_DIR}/cpp/src/planner_kernels_base.cpp
                            PROPERTIES COMPILE_OPTIONS "${STRIDEPLAN_KERNEL_FLAGS}")
# ... and again with AVX2, picked at run time by the CPU (planner_kernels.hpp).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64" AND CMAKE_CXX_COMPILER_ID MATCHES
                                                           "GNU|Clang")
  set_source_files_properties(${PROJECT_SOURCE_DIR}/cpp/src/planner_kernels_avx2.cpp
                              PROPERTIES COMPILE_OPTIONS "-mavx2;-fno-math-errno")
  target_compile_definitions(strideplan PRIVATE STRIDEPLAN_AVX2_KERNEL=1)
endif()
# The same arithmetic on every target: GCC contracts a * b + c into one fused multiply-add
# wherever the ISA has one (aarch64, Cortex-M7's FPv5, x86 with -mfma) even in ISO C++ mode, and
# Clang within an expression; a fused result is rounded once instead of twice, so the planner's
# decisions and torques would differ in their last bits between machines. Off for the core's own
# sources (private: a parent project's flags are its own).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(strideplan PRIVATE -ffp-contract=off)
endif()
add_library(strideplan::strideplan ALIAS strideplan)
target_compile_features(strideplan PUBLIC cxx_std_17)
set_target_properties(strideplan PROPERTIES CXX_EXTENSIONS OFF)
target_include_directories(
  strideplan
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/cpp/include>
         $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
         $<INSTALL_INTERFACE:${STRIDEPLAN_INSTALL_INCLUDEDIR}>)
target_link_libraries(strideplan PUBLIC Eigen3::Eigen)
strideplan_target_warnings(strideplan)

# The offline kernels (strideplan::offline): chain and stance dynamics, the tabulation
# coefficients and the force-map counter, for the Python extension and whoever asks for them;
# never in a controller. Their headers (cpp/offline/include) are not installed. Desktop code
# (allocation failures are exceptions), so bare-metal builds have none.
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  add_library(
    strideplan_offline
    ${PROJECT_SOURCE_DIR}/cpp/offline/chain_dynamics.cpp
    ${PROJECT_SOURCE_DIR}/cpp/offline/stance.cpp ${PROJECT_SOURCE_DIR}/cpp/offline/forcemap.cpp)
  add_library(strideplan::offline ALIAS strideplan_offline)
  set_target_properties(strideplan_offline PROPERTIES CXX_EXTENSIONS OFF)
  target_include_directories(strideplan_offline
                             PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/cpp/offline/include>)
  target_link_libraries(strideplan_offline PUBLIC strideplan::strideplan)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(strideplan_offline PRIVATE -ffp-contract=off) # as the core, above
  endif()
  strideplan_target_warnings(strideplan_offline)
endif()

if(STRIDEPLAN_BUILD_PYTHON)
  add_subdirectory(cpp/bindings)
endif()

if(PROJECT_IS_TOP_LEVEL)
  enable_testing() # the tests and the examples' runs (the firmware's on bare metal)
endif()

if(STRIDEPLAN_BUILD_EXAMPLES)
  add_subdirectory(cpp/examples)
endif()

if(STRIDEPLAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
if(STRIDEPLAN_BUILD_TESTS OR STRIDEPLAN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(STRIDEPLAN_BUILD_BENCH)
  add_subdirectory(bench/cpp)
endif()

if(STRIDEPLAN_INSTALL)
  include(CMakePackageConfigHelpers)
  install(
    TARGETS strideplan
    EXPORT strideplanTargets
    ARCHIVE DESTINATION ${STRIDEPLAN_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${STRIDEPLAN_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES
    DESTINATION ${STRIDEPLAN_INSTALL_INCLUDEDIR})
  install(
    DIRECTORY cpp/include/strideplan
    DESTINATION ${STRIDEPLAN_INSTALL_INCLUDEDIR}
    FILES_MATCHING
    PATTERN "*.hpp")
  install(FILES ${PROJECT_BINARY_DIR}/include/strideplan/version.hpp
          DESTINATION ${STRIDEPLAN_INSTALL_INCLUDEDIR}/strideplan)
  install(EXPORT strideplanTargets NAMESPACE strideplan::
          DESTINATION ${STRIDEPLAN_INSTALL_CMAKEDIR})
  configure_package_config_file(
    cmake/strideplanConfig.cmake.in ${PROJECT_BINARY_DIR}/strideplanConfig.cmake
    INSTALL_DESTINATION ${STRIDEPLAN_INSTALL_CMAKEDIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/strideplanConfigVersion.cmake
                                   COMPATIBILITY SameMajorVersion)
  install(
    FILES ${PROJECT_BINARY_DIR}/strideplanConfig.cmake
          ${PROJECT_BINARY_DIR}/strideplanConfigVersion.cmake
          ${PROJECT_SOURCE_DIR}/cmake/StrideplanEmbed.cmake
    DESTINATION ${STRIDEPLAN_INSTALL_CMAKEDIR})
  if(STRIDEPLAN_INSTALL_TABLES)
    install(
      DIRECTORY tables/
      DESTINATION ${CMAKE_INSTALL_DATADIR}/strideplan/tables
      FILES_MATCHING
      PATTERN "*.sptable")
  endif()
endif()
