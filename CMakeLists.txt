cmake_minimum_required(VERSION 3.21) # PROJECT_IS_TOP_LEVEL
project(strideplan VERSION 0.1.0 LANGUAGES CXX)

# Bare metal (CMAKE_SYSTEM_NAME Generic, e.g. cmake/toolchains/arm-none-eabi-cortex-m7.cmake):
# no operating system for the tests and the desktop example; the firmware example instead.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(_strideplan_hosted OFF)
else()
  set(_strideplan_hosted ${PROJECT_IS_TOP_LEVEL})
endif()
if(NOT EXISTS ${PROJECT_SOURCE_DIR}/tests/cpp) # the sdist holds no tests
  set(_strideplan_hosted OFF)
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
include(${PROJECT_SOURCE_DIR}/cmake/StrideplanStableHeaders.cmake)
strideplan_stable_headers(Eigen3::Eigen eigen3)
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

# The libraries (strideplan::strideplan, strideplan::offline), defined in cpp/: their objects then
# live in build/cpp/CMakeFiles, which scikit-build-core keeps when a new isolated pip environment
# makes it clear the top-level CMakeFiles (a second `pip install` reuses them).
add_subdirectory(cpp)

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
