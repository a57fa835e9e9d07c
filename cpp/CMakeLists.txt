# The real-time core and the offline kernels (the top-level CMakeLists.txt installs them).

# The real-time core, what a controller links (strideplan::strideplan): table reading and
# validation (and the in-place view), the envelope test, capability matrix, planner, status and
# the online thermal estimator. One .cpp per concept.
add_library(
  strideplan
  ${CMAKE_CURRENT_SOURCE_DIR}/src/constraints.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/envelope.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/planner.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/planner_kernels_avx2.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/planner_kernels_base.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/status.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/supply.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/table.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/table_io.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/thermal.cpp)
# The planner's loops (kernels, the constraint rows): errno is never read there, and without
# -fno-math-errno GCC keeps sqrt scalar and behind a branch to the libm call (it must set EDOM
# for negative arguments); results are the same IEEE values.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(STRIDEPLAN_KERNEL_FLAGS "-fno-math-errno")
endif()
set_source_files_properties(
  ${CMAKE_CURRENT_SOURCE_DIR}/src/planner_kernels_base.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/constraints.cpp PROPERTIES COMPILE_OPTIONS
                                                             "${STRIDEPLAN_KERNEL_FLAGS}")
# ... and again with AVX2, picked at run time by the CPU (planner_kernels.hpp).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64" AND CMAKE_CXX_COMPILER_ID MATCHES
                                                           "GNU|Clang")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/planner_kernels_avx2.cpp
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
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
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
    ${CMAKE_CURRENT_SOURCE_DIR}/offline/chain_dynamics.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/offline/stance.cpp ${CMAKE_CURRENT_SOURCE_DIR}/offline/forcemap.cpp)
  add_library(strideplan::offline ALIAS strideplan_offline)
  set_target_properties(strideplan_offline PROPERTIES CXX_EXTENSIONS OFF)
  target_include_directories(strideplan_offline
                             PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/offline/include>)
  target_link_libraries(strideplan_offline PUBLIC strideplan::strideplan)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(strideplan_offline PRIVATE -ffp-contract=off) # as the core, above
  endif()
  strideplan_target_warnings(strideplan_offline)
endif()
