# Consumer check: the example controller built with strideplan as a subproject. The parent finds
# Eigen first, so this also checks that strideplan reuses a parent's Eigen3::Eigen target and
# that nothing of strideplan's (tests, install rules, warnings) leaks into the parent.
cmake_minimum_required(VERSION 3.21)
project(strideplan_consumer_add_subdirectory LANGUAGES CXX)

find_package(Eigen3 3.3 CONFIG REQUIRED)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../../.. strideplan EXCLUDE_FROM_ALL)
if(NOT TARGET strideplan::strideplan)
  message(FATAL_ERROR "add_subdirectory(strideplan) did not define strideplan::strideplan")
endif()
if(TARGET strideplan_test_planner OR TARGET strideplan_plan_stride)
  message(FATAL_ERROR "strideplan built its tests/examples as a subproject")
endif()

add_executable(plan_stride ${CMAKE_CURRENT_SOURCE_DIR}/../../../cpp/examples/plan_stride.cpp)
target_link_libraries(plan_stride PRIVATE strideplan::strideplan)

# A table compiled in with strideplan_embed_table() (from the subproject), read in place.
if(NOT COMMAND strideplan_embed_table)
  message(FATAL_ERROR "strideplan_embed_table() is not defined")
endif()
add_executable(plan_embedded ${CMAKE_CURRENT_SOURCE_DIR}/../../../cpp/examples/plan_embedded.cpp)
target_link_libraries(plan_embedded PRIVATE strideplan::strideplan)
strideplan_embed_table(plan_embedded ${STRIDEPLAN_TABLE} strideplan_table)
