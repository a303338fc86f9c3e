# Tests mirror the source tree: tests/<module>/ holds the tests of <module>/ and links only
# that module (and what it builds on), so a change in study/ or service/ does not relink the
# core tests and the unit tests build and run without the quadtune executable. Only tests/cli
# drives the executable through subprocesses and waits for it.
#
#   ninja -C build tests-core && ctest --test-dir build -L core   # one folder
#   ctest --test-dir build -LE cli                                # every unit test
find_package(GTest REQUIRED)
include(GoogleTest)
# What nearly every test file reads; parsing these once per folder instead of once per file.
set(QUADTUNE_TEST_PCH <gtest/gtest.h> <gmock/gmock.h> <Eigen/Core> <nlohmann/json.hpp>
  <filesystem> <functional> <map> <string> <vector>)

# quadtune_add_tests(<folder> LIBS <libraries...> [NEEDS_APP] [LABEL l]): one executable per
# <folder>/*_test.cpp (a broken file breaks only its own tests), linked with LIBS, its tests
# labelled <folder> (or l), all of them built by the target tests-<folder> (or tests-l).
function(quadtune_add_tests folder)
  cmake_parse_arguments(ARG "NEEDS_APP" "LABEL" "LIBS" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL ${folder})
  endif()
  # A folder's sub-folders (tests/tuner/optimizers/, ...) belong to it; the unsorted "." does not.
  if(folder STREQUAL ".")
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  else()
    file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  endif()
  add_custom_target(tests-${ARG_LABEL})
  set(pch_owner "")
  foreach(test_src ${sources})
    get_filename_component(test_name ${test_src} NAME_WE)
    add_executable(${test_name} ${test_src})
    target_include_directories(${test_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
    target_link_libraries(${test_name} PRIVATE ${ARG_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json
      GTest::gtest_main GTest::gmock)
    # QUADTUNE_BINARY is only a path here; the tests that run it (NEEDS_APP) wait for it.
    target_compile_definitions(${test_name} PRIVATE
      QUADTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      QUADTUNE_BINARY="$<TARGET_FILE:quadtune>"
      QUADTUNE_MPI=$<BOOL:${QUADTUNE_WITH_MPI}>)
    # One precompiled GoogleTest (and the libraries every test reads) per folder: the folder's
    # tests share their flags, so the first one's header serves them all.
    if(pch_owner STREQUAL "")
      set(pch_owner ${test_name})
      target_precompile_headers(${test_name} PRIVATE ${QUADTUNE_TEST_PCH})
    else()
      target_precompile_headers(${test_name} REUSE_FROM ${pch_owner})
    endif()
    if(ARG_NEEDS_APP)
      add_dependencies(${test_name} quadtune)
    endif()
    add_dependencies(tests-${ARG_LABEL} ${test_name})
    gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${ARG_LABEL})
  endforeach()
endfunction()

quadtune_add_tests(trajgen LIBS quadtune_trajgen)
quadtune_add_tests(core    LIBS quadtune_core hwy::hwy)
# The per-target lane kernels share no symbol with the rest of the program (the script says why).
if(TARGET quadtune_lane_kernels)
  add_test(NAME LaneKernels.ShareNoSymbolCompiledForTheirInstructionSet
    COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-lane-symbols $<TARGET_OBJECTS:quadtune_lane_kernels>
    COMMAND_EXPAND_LISTS)
  set_tests_properties(LaneKernels.ShareNoSymbolCompiledForTheirInstructionSet PROPERTIES LABELS core)
endif()
quadtune_add_tests(report  LIBS quadtune_report)
quadtune_add_tests(tuner   LIBS quadtune_tuner)
quadtune_add_tests(service LIBS quadtune_service)
quadtune_add_tests(study   LIBS quadtune_study)
quadtune_add_tests(cli     LIBS quadtune_service quadtune_study quadtune_report quadtune_tuner NEEDS_APP)
# The test helpers themselves (testing::shared_run).
quadtune_add_tests(support LIBS nlohmann_json::nlohmann_json)

# A test still added flat in tests/ (e.g. by a branch older than this layout) builds with every
# library and the executable, labelled unsorted, until it is moved into its module's folder.
file(GLOB QUADTUNE_UNSORTED_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(QUADTUNE_UNSORTED_TESTS)
  message(WARNING "tests/: move ${QUADTUNE_UNSORTED_TESTS} into the folder of its module")
endif()
quadtune_add_tests(. LABEL unsorted
  LIBS quadtune_service quadtune_study quadtune_report quadtune_tuner NEEDS_APP)

# The test command builds on the first command's objects (scripts/check-incremental-build says
# how it checks that without compiling anything).
add_test(NAME Build.TheTestCommandRebuildsNoLibraryObjectOfTheFirstBuild
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-incremental-build ${PROJECT_SOURCE_DIR})
set_tests_properties(Build.TheTestCommandRebuildsNoLibraryObjectOfTheFirstBuild PROPERTIES LABELS build)
