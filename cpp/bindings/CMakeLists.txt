find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
strideplan_stable_headers(pybind11::pybind11_headers pybind11)
# module.cpp plus one bind_<concept>.cpp per C++ concept.
pybind11_add_module(
  _core
  MODULE
  module.cpp
  bind_constraints.cpp
  bind_envelope.cpp
  bind_forcemap.cpp
  bind_offline.cpp
  bind_planner.cpp
  bind_status.cpp
  bind_supply.cpp
  bind_table.cpp
  bind_thermal.cpp)
target_link_libraries(_core PRIVATE strideplan::strideplan strideplan::offline)
# The binding computes a few blends itself and compiles the core's inline header code: the same
# rounding as the core's own sources (no fused multiply-adds, cpp/CMakeLists.txt).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(_core PRIVATE -ffp-contract=off)
endif()
target_compile_definitions(_core PRIVATE STRIDEPLAN_VERSION_INFO="${PROJECT_VERSION}")
strideplan_target_warnings(_core)
install(TARGETS _core LIBRARY DESTINATION strideplan)
# Ship the tables with the wheel so `strideplan plan` works right after `pip install`.
install(FILES ${PROJECT_SOURCE_DIR}/tables/front_leg.sptable
              ${PROJECT_SOURCE_DIR}/tables/rear_leg.sptable
              ${PROJECT_SOURCE_DIR}/tables/MANIFEST.json DESTINATION strideplan/tables)
