# The example controller; also what tests/consumer builds against an installed/added strideplan.
# On bare metal (CMAKE_SYSTEM_NAME Generic) the firmware image instead.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  add_subdirectory(firmware)
  return()
endif()
add_executable(strideplan_plan_stride plan_stride.cpp)
target_link_libraries(strideplan_plan_stride PRIVATE strideplan::strideplan)
strideplan_target_warnings(strideplan_plan_stride)

# The same loop on a table compiled into the executable (as firmware does), read in place.
if(EXISTS ${PROJECT_SOURCE_DIR}/tables/front_leg.sptable)
  add_executable(strideplan_plan_embedded plan_embedded.cpp)
  target_link_libraries(strideplan_plan_embedded PRIVATE strideplan::strideplan)
  strideplan_embed_table(strideplan_plan_embedded ${PROJECT_SOURCE_DIR}/tables/front_leg.sptable
                         strideplan_table)
  strideplan_target_warnings(strideplan_plan_embedded)
endif()
