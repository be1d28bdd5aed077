cmake_minimum_required(VERSION 3.25)
project(dorsa VERSION 0.1.0 DESCRIPTION "Therapy software for an active back orthosis" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # The closed-loop tests simulate minutes of therapy: an unoptimised build would be too slow.
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(DORSA_BUILD_TESTS "Build the tests" ON)
option(DORSA_BUILD_BENCH "Build the benchmarks" ON)
option(DORSA_FUZZ "Build only the libFuzzer targets, with ASan and UBSan (needs clang)" OFF)
# Off for users: a newer compiler's new warning must not break someone's build. CI and
# scripts/build.sh turn it on, so that no warning lands on main.
option(DORSA_WERROR "Treat compiler warnings as errors (CI)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.81 REQUIRED CONFIG COMPONENTS headers)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(fmt REQUIRED)

# Every target of the project compiles with these.
add_library(dorsa_warnings INTERFACE)
target_compile_options(dorsa_warnings INTERFACE -Wall -Wextra $<$<BOOL:${DORSA_WERROR}>:-Werror>)
# GCC 12's -Wrestrict misfires inside libstdc++'s std::string operator+ at -O3 (GCC bug 105329):
# it stays a warning there, never an error, until the compiler is fixed (GCC 13).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(dorsa_warnings INTERFACE -Wno-error=restrict)
endif()

if(DORSA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DORSA_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Instrument everything for ASan+UBSan and libFuzzer's coverage; the fuzz driver adds the main.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fsanitize=fuzzer-no-link -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  set(DORSA_BUILD_TESTS OFF)
  set(DORSA_BUILD_BENCH OFF)
endif()

# Where the binaries find models/ when neither --models nor $DORSA_MODELS says.
set(DORSA_SOURCE_MODELS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/models")

# Dependencies point one way: app → {dsl, engine, device, sessions}; engine and device know the
# plan types (dsl/plan); nothing depends on app.
add_subdirectory(dsl)
add_subdirectory(engine)
add_subdirectory(device)  # only its codec when fuzzing
if(NOT DORSA_FUZZ)
  foreach(lib sessions)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
      add_subdirectory(${lib})
    endif()
  endforeach()
  add_subdirectory(app)
endif()

if(DORSA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DORSA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DORSA_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
