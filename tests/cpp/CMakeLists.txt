# C++ tests: one executable per concept, each registered with add_test (doctest from Debian's
# doctest-dev, never vendored).
find_package(doctest CONFIG REQUIRED)
find_package(Threads REQUIRED)

# The tests write the core's expressions out (e.g. tau = A F + c) and compare bits with its
# results, so they compile with the core's arithmetic: no fused multiply-adds (CMakeLists.txt).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-ffp-contract=off)
endif()

# Each tests/cpp/test_<concept>.cpp is one test executable (a new concept adds its name here).
set(_strideplan_tests
    test_constraints
    test_envelope
    test_kernels
    test_load
    test_no_alloc
    test_no_except
    test_planner
    test_stance
    test_supply
    test_table_io
    test_table_view
    test_thermal
    test_threads)
foreach(name ${_strideplan_tests})
  add_executable(strideplan_${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
  target_link_libraries(strideplan_${name} PRIVATE strideplan::strideplan doctest::doctest
                                                   Threads::Threads)
  strideplan_target_warnings(strideplan_${name})
  add_test(NAME strideplan.${name} COMMAND strideplan_${name})
endforeach()
# test_envelope also calls the core from a file compiled with a consumer's floating-point flags:
# -O2 (GCC forms fused multiply-adds from -O2) and contraction allowed (FMA on x86-64: the file's
# target attribute).
target_sources(strideplan_test_envelope
               PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/envelope_consumer_tu.cpp)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(envelope_consumer_tu.cpp PROPERTIES COMPILE_OPTIONS
                                                                  "-O2;-ffp-contract=fast")
endif()
# The offline kernels' test links them (strideplan::offline); the others the core alone.
target_link_libraries(strideplan_test_stance PRIVATE strideplan::offline)
foreach(name test_table_view test_load)
  target_compile_definitions(strideplan_${name}
                             PRIVATE STRIDEPLAN_TABLES_DIR="${PROJECT_SOURCE_DIR}/tables")
endforeach()

# A throw in any public header fails this build.
add_executable(strideplan_test_no_exceptions_tu test_no_exceptions_tu.cpp)
target_link_libraries(strideplan_test_no_exceptions_tu PRIVATE strideplan::strideplan)
target_compile_options(strideplan_test_no_exceptions_tu PRIVATE -fno-exceptions)
strideplan_target_warnings(strideplan_test_no_exceptions_tu)
add_test(NAME strideplan.test_no_exceptions_tu COMMAND strideplan_test_no_exceptions_tu)

# The example controller, run on a synthetic table written by the test writer.
add_executable(strideplan_make_synthetic_table make_synthetic_table.cpp)
strideplan_target_warnings(strideplan_make_synthetic_table)
target_compile_features(strideplan_make_synthetic_table PRIVATE cxx_std_17)
target_include_directories(strideplan_make_synthetic_table
                           PRIVATE ${PROJECT_SOURCE_DIR}/cpp/include)
add_test(NAME strideplan.make_synthetic_table COMMAND strideplan_make_synthetic_table
                                                      ${CMAKE_CURRENT_BINARY_DIR}/synthetic.sptable)
set_tests_properties(strideplan.make_synthetic_table PROPERTIES FIXTURES_SETUP synthetic_table)
if(TARGET strideplan_plan_stride)
  add_test(NAME strideplan.example_plan_stride
           COMMAND strideplan_plan_stride ${CMAKE_CURRENT_BINARY_DIR}/synthetic.sptable)
  set_tests_properties(
    strideplan.example_plan_stride PROPERTIES FIXTURES_REQUIRED synthetic_table
                                              PASS_REGULAR_EXPRESSION "1000 cycles")
endif()

if(TARGET strideplan_mpc_constraints)
  add_test(NAME strideplan.example_mpc_constraints
           COMMAND strideplan_mpc_constraints ${CMAKE_CURRENT_BINARY_DIR}/synthetic.sptable)
  set_tests_properties(
    strideplan.example_mpc_constraints
    PROPERTIES FIXTURES_REQUIRED synthetic_table PASS_REGULAR_EXPRESSION
               "1000 cycles: [1-9][0-9]* feasible.*allocations in the loop: 0")
endif()

# The planner with the portable (non-vector-extension) lanes of detail/lanes.hpp, so the
# fallback other compilers get is tested too: the core sources compiled into the test itself.
add_executable(
  strideplan_test_planner_portable_lanes
  test_planner.cpp
  ${PROJECT_SOURCE_DIR}/cpp/src/envelope.cpp
  ${PROJECT_SOURCE_DIR}/cpp/src/planner.cpp
  ${PROJECT_SOURCE_DIR}/cpp/src/planner_kernels_base.cpp
  ${PROJECT_SOURCE_DIR}/cpp/src/planner_kernels_avx2.cpp
  ${PROJECT_SOURCE_DIR}/cpp/src/table.cpp
  ${PROJECT_SOURCE_DIR}/cpp/src/table_io.cpp
  ${PROJECT_SOURCE_DIR}/cpp/src/status.cpp
  ${PROJECT_SOURCE_DIR}/cpp/src/supply.cpp)
target_include_directories(strideplan_test_planner_portable_lanes
                           PRIVATE ${PROJECT_SOURCE_DIR}/cpp/include ${PROJECT_BINARY_DIR}/include)
target_compile_definitions(strideplan_test_planner_portable_lanes PRIVATE STRIDEPLAN_PORTABLE_LANES)
target_compile_features(strideplan_test_planner_portable_lanes PRIVATE cxx_std_17)
target_link_libraries(strideplan_test_planner_portable_lanes PRIVATE Eigen3::Eigen doctest::doctest
                                                                     Threads::Threads)
strideplan_target_warnings(strideplan_test_planner_portable_lanes)
add_test(NAME strideplan.test_planner_portable_lanes COMMAND strideplan_test_planner_portable_lanes)

# ... and on the shipped front-leg table, when it is there.
if(TARGET strideplan_plan_stride AND EXISTS ${PROJECT_SOURCE_DIR}/tables/front_leg.sptable)
  add_test(NAME strideplan.example_plan_stride_front_leg
           COMMAND strideplan_plan_stride ${PROJECT_SOURCE_DIR}/tables/front_leg.sptable)
  set_tests_properties(strideplan.example_plan_stride_front_leg
                       PROPERTIES PASS_REGULAR_EXPRESSION "1000 cycles: [1-9][0-9]* feasible")
endif()

# The embedded table (strideplan_embed_table): its bytes are the file's, it validates in place and
# every plan on it equals the plan on the loaded file.
if(TARGET strideplan_plan_embedded)
  add_test(NAME strideplan.example_plan_embedded
           COMMAND strideplan_plan_embedded ${PROJECT_SOURCE_DIR}/tables/front_leg.sptable)
  set_tests_properties(strideplan.example_plan_embedded
                       PROPERTIES PASS_REGULAR_EXPRESSION "1000 plans identical to the file's")
endif()

# The 1 kHz controller loop on the shipped table: every stride planned feasibly, every call Ok and
# no allocation in the loop, in one expression (ctest passes a test on any one of a list).
if(TARGET strideplan_control_loop AND EXISTS ${PROJECT_SOURCE_DIR}/tables/front_leg.sptable)
  add_test(NAME strideplan.example_control_loop
           COMMAND strideplan_control_loop ${PROJECT_SOURCE_DIR}/tables/front_leg.sptable)
  string(CONCAT _control_loop_pass "plan\\(\\): 250 calls, 250 feasible.*\n"
                "statuses: plan\\(\\) 250 ok\nstatuses: constraints\\(\\) [1-9][0-9]* ok\n"
                ".*allocations in the loop: 0\n")
  set_tests_properties(strideplan.example_control_loop PROPERTIES PASS_REGULAR_EXPRESSION
                                                                  "${_control_loop_pass}")
endif()

# Every bit of the planner's results on the benchmark demands (plan_digest.hpp): CI diffs this
# program's output on x86-64 with the aarch64 build's under qemu and with the firmware's
# (tests/cross/run.sh).
add_executable(strideplan_plan_digest plan_digest.cpp)
target_link_libraries(strideplan_plan_digest PRIVATE strideplan::strideplan)
# Its envelope lines are evaluated in plan_digest.cpp with a consumer's flags: GCC's and Clang's
# contraction of a * b + c into fused multiply-adds (not this directory's -ffp-contract=off).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(plan_digest.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=fast")
endif()
strideplan_target_warnings(strideplan_plan_digest)
add_test(NAME strideplan.plan_digest
         COMMAND strideplan_plan_digest ${CMAKE_CURRENT_SOURCE_DIR}/bench_demands.txt
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(strideplan.plan_digest PROPERTIES PASS_REGULAR_EXPRESSION
                                                       "thesis 0 status=0 feasible=1")
