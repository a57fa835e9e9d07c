# The example controller; also what tests/consumer builds against an installed/added strideplan.
add_executable(strideplan_plan_stride plan_stride.cpp)
target_link_libraries(strideplan_plan_stride PRIVATE strideplan::strideplan)
strideplan_target_warnings(strideplan_plan_stride)
