find_package(GTest REQUIRED)
find_package(rapidcheck REQUIRED)
include(GoogleTest)

# Property tests are reproducible: every run uses this seed unless RC_PARAMS says otherwise.
set(DORSA_RAPIDCHECK_PARAMS "seed=20261212 max_success=200")

# dorsa_add_test(NAME SOURCES... LIBS ... [PROPERTIES ...]): one GoogleTest binary, each test
# registered with CTest; PROPERTIES (e.g. LABELS closed-loop TIMEOUT 120) go to every one of them.
function(dorsa_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main dorsa_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    DORSA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DORSA_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name}
    # One variable per property: the discovery splits a list value into separate arguments.
    PROPERTIES ENVIRONMENT "RC_PARAMS=${DORSA_RAPIDCHECK_PARAMS}"
               ENVIRONMENT_MODIFICATION "DORSA_MODELS=set:${DORSA_SOURCE_MODELS_DIR}"
               ${T_PROPERTIES}
    DISCOVERY_TIMEOUT 60)
endfunction()

foreach(part settings dsl trajectory control plant tools safety identification force loop device sessions app console docs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
