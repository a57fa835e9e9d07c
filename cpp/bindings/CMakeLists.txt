find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
# module.cpp plus one bind_<concept>.cpp per C++ concept.
file(GLOB STRIDEPLAN_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(_core MODULE ${STRIDEPLAN_BINDING_SOURCES})
target_link_libraries(_core PRIVATE strideplan::strideplan)
target_compile_definitions(_core PRIVATE STRIDEPLAN_VERSION_INFO="${PROJECT_VERSION}")
strideplan_target_warnings(_core)
install(TARGETS _core LIBRARY DESTINATION strideplan)
# Ship the tables with the wheel so `strideplan plan` works right after `pip install`.
file(GLOB STRIDEPLAN_SHIPPED_TABLES ${PROJECT_SOURCE_DIR}/tables/*.sptable)
install(FILES ${STRIDEPLAN_SHIPPED_TABLES} ${PROJECT_SOURCE_DIR}/tables/MANIFEST.json
        DESTINATION strideplan/tables)
