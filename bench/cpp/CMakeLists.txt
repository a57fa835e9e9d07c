# strideplan benchmark (STRIDEPLAN_BUILD_BENCH=ON): bench_plan, the latency of Planner::plan with
# budgets and same-run baselines.
# Build it in Release: bench/run.sh does `cmake -S . -B build/bench -DSTRIDEPLAN_BUILD_BENCH=ON`.

# The Pinocchio baselines with its C++ RNEA (per position, pair-wise on cached states, brute force;
# the `pin` wheel ships headers and libraries under site-packages/cmeel.prefix, already on
# CMAKE_PREFIX_PATH via StrideplanEigen.cmake).
# The wheel's pinocchioConfig.cmake asks for urdfdom_headers, whose config the cmeel wheels do not
# ship (only the URDF parser needs it; the bench links pinocchio_default): a stub config stands in.
# Both fixes are scoped to this directory.
if(POLICY CMP0167)
  cmake_policy(SET CMP0167 NEW) # Boost's own BoostConfig.cmake (FindBoost is gone in CMake 4)
endif()
find_package(urdfdom_headers CONFIG QUIET)
if(NOT urdfdom_headers_FOUND)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/stub/urdfdom_headersConfig.cmake
       "set(urdfdom_headers_FOUND TRUE)\n")
  set(urdfdom_headers_DIR ${CMAKE_CURRENT_BINARY_DIR}/stub)
endif()
find_package(pinocchio CONFIG QUIET)
option(STRIDEPLAN_BENCH_PINOCCHIO "Build the Pinocchio baselines into bench_plan"
       ${pinocchio_FOUND})

add_executable(strideplan_bench_plan bench_plan.cpp)
target_link_libraries(strideplan_bench_plan PRIVATE strideplan::strideplan)
target_compile_features(strideplan_bench_plan PRIVATE cxx_std_17)
if(STRIDEPLAN_BENCH_PINOCCHIO)
  if(NOT pinocchio_FOUND)
    find_package(pinocchio CONFIG REQUIRED)
  endif()
  target_link_libraries(strideplan_bench_plan PRIVATE pinocchio::pinocchio_default)
  target_compile_definitions(strideplan_bench_plan PRIVATE STRIDEPLAN_BENCH_HAVE_PINOCCHIO=1)
  message(STATUS "strideplan bench: Pinocchio ${pinocchio_VERSION} baselines ON")
else()
  message(STATUS "strideplan bench: Pinocchio not found, Pinocchio baselines OFF")
endif()
