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
option(GYROGATE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; CMake preset \"fuzz\")" OFF)

# ccache, when installed, makes a rebuild after a checkout or a branch switch cheap (./run installs
# it; GYROGATE_CCACHE=OFF or an explicit CMAKE_CXX_COMPILER_LAUNCHER turns it off).
option(GYROGATE_CCACHE "Compile through ccache when it is installed" ON)
find_program(GYROGATE_CCACHE_PROGRAM ccache)
if(GYROGATE_CCACHE AND GYROGATE_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER "${GYROGATE_CCACHE_PROGRAM}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${GYROGATE_CCACHE_PROGRAM}")
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(GYROGATE_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(GYROGATE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every dependency is a Debian 12 package (see ./run for the package names).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(spdlog REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)

include(cmake/GyrogateHelpers.cmake)

# Folders in dependency order: a folder may only use the ones above it (docs/architecture.md).
add_subdirectory(base)
add_subdirectory(posix)
add_subdirectory(model)
add_subdirectory(protocol)
add_subdirectory(config)
add_subdirectory(calib)
add_subdirectory(gateway)

if(GYROGATE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GYROGATE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(GYROGATE_FUZZ)
  enable_testing()  # in the top directory, so that ctest finds the fuzz entries
  add_subdirectory(tests/fuzz)
endif()
include(cmake/GyrogateInstall.cmake)
