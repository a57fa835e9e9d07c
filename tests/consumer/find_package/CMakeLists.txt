# Consumer check: the example controller built against an *installed* strideplan
# (cmake --install to a prefix, then -DCMAKE_PREFIX_PATH=<prefix>). Run by tests/consumer/run.sh.
cmake_minimum_required(VERSION 3.21)
project(strideplan_consumer_find_package LANGUAGES CXX)

find_package(strideplan 0.1 CONFIG REQUIRED)
if(NOT TARGET strideplan::strideplan)
  message(FATAL_ERROR "find_package(strideplan) did not define strideplan::strideplan")
endif()

add_executable(plan_stride ${CMAKE_CURRENT_SOURCE_DIR}/../../../cpp/examples/plan_stride.cpp)
target_link_libraries(plan_stride PRIVATE strideplan::strideplan)

# A table compiled in with strideplan_embed_table() (from the installed package), read in place.
if(NOT COMMAND strideplan_embed_table)
  message(FATAL_ERROR "strideplan_embed_table() is not defined")
endif()
add_executable(plan_embedded ${CMAKE_CURRENT_SOURCE_DIR}/../../../cpp/examples/plan_embedded.cpp)
target_link_libraries(plan_embedded PRIVATE strideplan::strideplan)
strideplan_embed_table(plan_embedded ${STRIDEPLAN_TABLE} strideplan_table)
