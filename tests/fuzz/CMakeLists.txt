# libFuzzer targets (configured only with -DDORSA_FUZZ=ON and clang: ASan + UBSan, see the top
# CMakeLists.txt). scripts/fuzz.sh builds and runs them; the ctest tests below run each for a
# bounded time, seeded with the examples and the golden inputs.
set(DORSA_FUZZ_TEST_SECONDS 20 CACHE STRING "How long each fuzz target runs under ctest")

foreach(target script_fuzz profile_fuzz)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE dorsa_dsl dorsa_warnings)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  # The working corpus and any crash artifacts stay in the build tree, never in the sources.
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus/${target} ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
endforeach()

add_test(NAME script_fuzz_bounded
  COMMAND script_fuzz -max_total_time=${DORSA_FUZZ_TEST_SECONDS} -max_len=16384
          -dict=${CMAKE_CURRENT_SOURCE_DIR}/dorsa.dict
          -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/script-
          ${CMAKE_CURRENT_BINARY_DIR}/corpus/script_fuzz
          ${PROJECT_SOURCE_DIR}/examples ${PROJECT_SOURCE_DIR}/tests/dsl/golden)
add_test(NAME profile_fuzz_bounded
  COMMAND profile_fuzz -max_total_time=${DORSA_FUZZ_TEST_SECONDS} -max_len=4096
          -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/profile-
          ${CMAKE_CURRENT_BINARY_DIR}/corpus/profile_fuzz
          ${PROJECT_SOURCE_DIR}/examples/patients ${PROJECT_SOURCE_DIR}/tests/dsl/golden/profiles)
# The link's frame decoder (device/codec), seeded with valid frames that frame_corpus writes.
set(DORSA_FRAME_FUZZ_TEST_SECONDS 10 CACHE STRING "How long the frame fuzzer runs under ctest")
add_executable(frame_fuzz frame_fuzz.cpp)
target_link_libraries(frame_fuzz PRIVATE dorsa_device_codec dorsa_warnings)
target_link_options(frame_fuzz PRIVATE -fsanitize=fuzzer)
add_executable(frame_corpus frame_corpus.cpp)
target_link_libraries(frame_corpus PRIVATE dorsa_device_codec dorsa_warnings)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus/frame_fuzz)
add_test(NAME frame_fuzz_seeds COMMAND frame_corpus ${CMAKE_CURRENT_BINARY_DIR}/frame-seeds)
set_tests_properties(frame_fuzz_seeds PROPERTIES FIXTURES_SETUP frame_seeds)
add_test(NAME frame_fuzz_bounded
  COMMAND frame_fuzz -max_total_time=${DORSA_FRAME_FUZZ_TEST_SECONDS} -max_len=2048
          -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/frame-
          ${CMAKE_CURRENT_BINARY_DIR}/corpus/frame_fuzz ${CMAKE_CURRENT_BINARY_DIR}/frame-seeds)
set_tests_properties(frame_fuzz_bounded PROPERTIES FIXTURES_REQUIRED frame_seeds)

set_tests_properties(script_fuzz_bounded profile_fuzz_bounded frame_fuzz_bounded PROPERTIES
  TIMEOUT 600 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1")
