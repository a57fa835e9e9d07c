# Fuzz targets (tests/fuzz/README.md). Each fuzz_<name>.cpp defines LLVMFuzzerTestOneInput and is
# built twice: with libFuzzer (STRIDEPLAN_FUZZ, Clang: the whole build is then instrumented, see
# CMakeLists.txt) and, in a test build with any compiler, with replay.cpp as a ctest that runs it
# over the committed seed corpus and regression inputs.
find_package(Threads REQUIRED)

# target name -> corpus folder (corpus/<folder>, regressions/<folder>)
set(_strideplan_fuzz_targets fuzz_table:table fuzz_table_resealed:table fuzz_forcemap:forcemap
                             fuzz_thermal:thermal)
foreach(entry ${_strideplan_fuzz_targets})
  string(REPLACE ":" ";" entry ${entry})
  list(GET entry 0 name)
  list(GET entry 1 folder)
  set(_inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${folder})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(APPEND _inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  if(folder STREQUAL "table")
    list(APPEND _inputs ${PROJECT_SOURCE_DIR}/tables/front_leg.sptable
         ${PROJECT_SOURCE_DIR}/tables/rear_leg.sptable)
  endif()
  set(_targets)
  if(STRIDEPLAN_FUZZ)
    add_executable(strideplan_${name} ${name}.cpp)
    target_link_options(strideplan_${name} PRIVATE -fsanitize=fuzzer)
    list(APPEND _targets strideplan_${name})
  endif()
  if(STRIDEPLAN_BUILD_TESTS)
    add_executable(strideplan_${name}_replay ${name}.cpp replay.cpp)
    add_test(NAME strideplan.${name}_replay COMMAND strideplan_${name}_replay ${_inputs})
    list(APPEND _targets strideplan_${name}_replay)
  endif()
  foreach(tgt ${_targets})
    target_link_libraries(${tgt} PRIVATE strideplan::strideplan Threads::Threads)
    if(name STREQUAL "fuzz_forcemap")
      target_link_libraries(${tgt} PRIVATE strideplan::offline)
    endif()
    target_compile_features(${tgt} PRIVATE cxx_std_17)
    if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
      target_compile_options(${tgt} PRIVATE -ffp-contract=off) # the core's arithmetic
    endif()
    strideplan_target_warnings(${tgt})
  endforeach()
endforeach()
