# Test suite: unit tests mirror the source folders (tests/ipc for ipc/, ...); stress and multi-process tests are
# labelled so that `ctest -L stress` or `-LE stress` can pick them. No test asserts a timing: benchmarks do that.
if(NOT LOCOMANIP_BUILD_TESTS)
  return()
endif()

# locomanip_add_gtest(<name> SOURCES a.cpp ... LIBS lib ... [LABELS l ...] [TIMEOUT s])
function(locomanip_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main locomanip_test_support)
  locomanip_target_defaults(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set(props TIMEOUT ${ARG_TIMEOUT})
  if(ARG_LABELS)
    list(APPEND props LABELS "${ARG_LABELS}")
  endif()
  gtest_discover_tests(${name} PROPERTIES ${props} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(support)
file(GLOB children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT children)
foreach(child ${children})
  if(NOT child STREQUAL "support" AND child IN_LIST LOCOMANIP_COMPONENTS
     AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
    add_subdirectory(${child})
  endif()
endforeach()

# ARCHITECTURE.md, "Conventions": no hand-written function over about 150 lines (generated/ code aside), with the
# check's own proof that it catches one.
add_test(NAME Style.FunctionLengthCheckCatchesALongFunction
         COMMAND python3 tests/style/function_length.py --self-test
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME Style.NoHandWrittenFunctionOver150Lines
         COMMAND python3 tests/style/function_length.py --max 150 ipc record config daemon model
                 drivers mpc wbc tools tests
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# ARCHITECTURE.md, "Conventions": dependencies point from tools to the stack, never back.
add_test(NAME Architecture.CoreFoldersIncludeNothingUnderTools
         COMMAND sh -c "! grep -rnE '#[[:space:]]*include[[:space:]]+\"tools/' ipc record config daemon model drivers mpc wbc"
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
