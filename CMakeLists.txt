cmake_minimum_required(VERSION 3.25)
project(gyrogate VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

set(GYROGATE_SANITIZE "" CACHE STRING
    "Sanitizers of every target: \"address,undefined\" (ON means that too), \"thread\", or empty")
option(GYROGATE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GYROGATE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(GYROGATE_VCAN_TESTS "Build the vcan tests (run inside User-Mode Linux; label vcan)" ON)
# The optimisation of the test programs' own code (the libraries they test keep the build
# type's): -O1 compiles the test files about a fifth faster than -O2, -O0 another sixth
# (docs/testing.md): -O0 in the release preset, whose suite waits on its User-Mode Linux tests
# anyway; -O1 where the test bodies' own speed shows (sanitizers, qemu-user). Empty: the build
# type's. All give the same IEEE results, -ffp-contract=off below being everywhere.
set(GYROGATE_TEST_OPTIMIZATION "" CACHE STRING "Optimisation flag of the test programs' own code")
set(GYROGATE_TESTS_ONLY "" CACHE STRING
    "When set, only these test files (<folder>/<name> as gyrogate_test names them) are built")
option(GYROGATE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; CMake preset \"fuzz\")" OFF)
# What a gateway board needs and nothing more (the arm64 preset, docs/deployment.md): the daemon,
# gyrogate-view, the model's runtime library and the tests of those. No Ceres, no GSL, no gyrocal
# (calib/), no benchmarks; of model/training only its Ceres-free part (datasets, the ELM's least
# squares, the particle swarm), which the tests use to train their small models.
option(GYROGATE_TARGET_ONLY "Build only what runs on the gateway (no Ceres, no gyrocal)" OFF)

# ccache, when installed, makes a rebuild after a checkout or a branch switch cheap (./run installs
# it; GYROGATE_CCACHE=OFF or an explicit CMAKE_CXX_COMPILER_LAUNCHER turns it off).
option(GYROGATE_CCACHE "Compile through ccache when it is installed" ON)
find_program(GYROGATE_CCACHE_PROGRAM ccache)
if(GYROGATE_CCACHE AND GYROGATE_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER "${GYROGATE_CCACHE_PROGRAM}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${GYROGATE_CCACHE_PROGRAM}")
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
# No contraction of a*b+c into a fused multiply-add anywhere: GCC fuses in ISO C++ mode too
# (-ffp-contract=fast is its default for C++), the AVX-512 clone of a kernel would then fuse
# where the SSE2 one cannot, and aarch64 fuses whenever it may. Without it every clone and every
# architecture does the same IEEE operations in the same order: a model file gives the same bits
# on x86-64 and on arm64 (tests/model/cross_arch_test.cpp).
add_compile_options(-ffp-contract=off)
if(GYROGATE_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(GYROGATE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # clang: the third-party headers of cmake/sanitize-ignorelist.txt are not instrumented (it says
  # why and what still checks them). GCC has no ignore lists.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    add_compile_options(-fsanitize-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/cmake/sanitize-ignorelist.txt)
  endif()
endif()

# Every dependency is a Debian 12 package (see ./run for the package names).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
if(NOT GYROGATE_TARGET_ONLY)
  find_package(Ceres 2.1 REQUIRED)
endif()
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(spdlog REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
if(NOT GYROGATE_TARGET_ONLY)
  pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
endif()
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)

include(cmake/GyrogateHelpers.cmake)

# Folders in dependency order: a folder may only use the ones above it (docs/architecture.md).
add_subdirectory(base)
add_subdirectory(posix)
add_subdirectory(model)
add_subdirectory(protocol)
add_subdirectory(config)
if(NOT GYROGATE_TARGET_ONLY)
  add_subdirectory(calib)
endif()
add_subdirectory(gateway)

# The instruction-count driver of docs/performance.md (no Google Benchmark, so it builds for arm64
# too); only when asked for: cmake --build --preset <p> --target inference_count.
add_executable(inference_count EXCLUDE_FROM_ALL bench/inference_count.cpp)
target_link_libraries(inference_count PRIVATE gyrogate_model gyrogate_protocol)

if(GYROGATE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GYROGATE_BUILD_BENCH AND NOT GYROGATE_TARGET_ONLY)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(GYROGATE_FUZZ)
  enable_testing()  # in the top directory, so that ctest finds the fuzz entries
  add_subdirectory(tests/fuzz)
endif()
include(cmake/GyrogateInstall.cmake)
