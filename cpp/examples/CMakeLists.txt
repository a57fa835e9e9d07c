# The example controller; also what tests/consumer builds against an installed/added strideplan.
# On bare metal (CMAKE_SYSTEM_NAME Generic) the firmware image instead.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  add_subdirectory(firmware)
  return()
endif()
add_executable(strideplan_plan_stride plan_stride.cpp)
target_link_libraries(strideplan_plan_stride PRIVATE strideplan::strideplan)
strideplan_target_warnings(strideplan_plan_stride)

# A model predictive controller's QP constraint rows from the planner, allocation-free.
add_executable(strideplan_mpc_constraints mpc_constraints.cpp)
target_link_libraries(strideplan_mpc_constraints PRIVATE strideplan::strideplan)
strideplan_target_warnings(strideplan_mpc_constraints)
# The same loop on a table compiled into the executable (as firmware does), read in place.
if(EXISTS ${PROJECT_SOURCE_DIR}/tables/front_leg.sptable)
  add_executable(strideplan_plan_embedded plan_embedded.cpp)
  target_link_libraries(strideplan_plan_embedded PRIVATE strideplan::strideplan)
  strideplan_embed_table(strideplan_plan_embedded ${PROJECT_SOURCE_DIR}/tables/front_leg.sptable
                         strideplan_table)
  strideplan_target_warnings(strideplan_plan_embedded)
endif()
# A 1 kHz controller loop: plan() once per stride, constraints() at 100 Hz, ticks timed, the loop's
# allocations counted.
add_executable(strideplan_control_loop control_loop.cpp)
target_link_libraries(strideplan_control_loop PRIVATE strideplan::strideplan)
strideplan_target_warnings(strideplan_control_loop)
