# Project helpers: one line in CMake per test or benchmark.

# gyrogate_test(<folder>/<name> [LIBS extra...])
#   Builds tests/<folder>/<name>_test.cpp into the executable <folder>_<name>_test, links it to
#   the folder's library gyrogate_<folder> (plus LIBS) and GoogleTest, and registers every TEST
#   with ctest (gtest_discover_tests), labelled with the folder name. A folder of two levels
#   (model/training) names the library gyrogate_model_training and the target
#   model_training_<name>_test.
#   ONE_PROCESS suites...: the TESTs of these suites (whose SetUpTestSuite computes an expensive
#   fixture: a whole training, a whole report) run as one ctest entry per suite, named after the
#   suite, in one process, so that the fixture is computed once and not once per TEST.
#   With GYROGATE_TARGET_ONLY, a test of a folder or library this build does not have (calib/,
#   the Ceres part of model/training listed in GYROGATE_HOST_ONLY_TESTS) is left out: the
#   tests of what runs on the gateway are what remains (docs/testing.md, the arm64 phase).
#   In a cross build the tests run under CMAKE_CROSSCOMPILING_EMULATOR (one ctest entry per
#   program, named after its target), which they get in the environment variable
#   GYROGATE_TEST_EMULATOR (its words joined by spaces) to run the programs of the build they
#   start (tests/gateway/daemon_process.hpp).
function(gyrogate_test path)
  cmake_parse_arguments(ARG "" "" "LIBS;ONE_PROCESS" ${ARGN})
  get_filename_component(dir "${path}" DIRECTORY)
  get_filename_component(name "${path}" NAME)
  string(REPLACE "/" "_" folder "${dir}")
  set(target "${folder}_${name}_test")
  if(GYROGATE_TARGET_ONLY)
    if(NOT TARGET gyrogate_${folder} OR path IN_LIST GYROGATE_HOST_ONLY_TESTS)
      return()
    endif()
    foreach(lib IN LISTS ARG_LIBS)
      if(lib MATCHES "^gyrogate_" AND NOT TARGET ${lib})
        return()
      endif()
    endforeach()
  endif()
  add_executable(${target} "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${name}_test.cpp")
  target_link_libraries(${target} PRIVATE gyrogate_${folder} ${ARG_LIBS} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${target} PRIVATE
    GYROGATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GYROGATE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(CMAKE_CROSSCOMPILING)
    # Under the emulator each process start costs (qemu-user loads and translates the program and
    # its libraries): one ctest entry per test program, all of its TESTs in that one process, and
    # no listing of the TESTs at build time (docs/testing.md, the arm64 phase).
    add_test(NAME ${target} COMMAND ${target} --gtest_color=no)
    list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " emulator)  # words without spaces
    set_tests_properties(${target} PROPERTIES LABELS "${folder}"
                         ENVIRONMENT "GYROGATE_TEST_EMULATOR=${emulator}")
    return()
  endif()
  set(filter "")
  foreach(suite IN LISTS ARG_ONE_PROCESS)
    add_test(NAME ${suite} COMMAND ${target} --gtest_filter=${suite}.*)
    set_tests_properties(${suite} PROPERTIES LABELS "${folder}" COST 100)
    string(APPEND filter ":${suite}.*")
  endforeach()
  if(filter)
    string(SUBSTRING "${filter}" 1 -1 filter)
    gtest_discover_tests(${target} TEST_FILTER "-${filter}" PROPERTIES LABELS "${folder}"
                         DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${target} PROPERTIES LABELS "${folder}" DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# gyrogate_benchmark(<name> LIBS libs...)
#   Builds bench/<name>_bench.cpp into <name>_bench against Google Benchmark.
function(gyrogate_benchmark name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name}_bench "${CMAKE_CURRENT_SOURCE_DIR}/${name}_bench.cpp")
  target_link_libraries(${name}_bench PRIVATE ${ARG_LIBS} benchmark::benchmark)
endfunction()

# gyrogate_library(<name> [DEPS libs...])
#   The current folder's one library, gyrogate_<name>, from every *.cpp of the folder (not of
#   its subfolders) except *_main.cpp
#   (those are programs). Includes are spelled from the project root: #include "model/elm.hpp".
function(gyrogate_library folder)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
  list(FILTER sources EXCLUDE REGEX "_main\\.cpp$")
  if(sources)
    add_library(gyrogate_${folder} STATIC ${sources})
    target_include_directories(gyrogate_${folder} PUBLIC "${PROJECT_SOURCE_DIR}")
    target_link_libraries(gyrogate_${folder} PUBLIC ${ARG_DEPS})
  else()
    add_library(gyrogate_${folder} INTERFACE)
    target_include_directories(gyrogate_${folder} INTERFACE "${PROJECT_SOURCE_DIR}")
    target_link_libraries(gyrogate_${folder} INTERFACE ${ARG_DEPS})
  endif()
endfunction()

# gyrogate_vcan_test(<folder>/<name> [LIBS libs...] [TIMEOUT seconds])
#   Builds tests/<folder>/<name>_test.cpp into <folder>_<name>_test, linked to LIBS (default:
#   gyrogate_gateway, the folder with the devices) and GoogleTest, and registers ONE ctest entry,
#   <folder>_<name>_vcan, that runs the whole binary inside a User-Mode Linux guest with vcan0 and
#   vcan1 up (tests/integration/uml/run-in-uml.sh; boot + run + power-off within TIMEOUT, default
#   90 s). Labelled "vcan" and the folder name. Nothing is skipped: without the Debian package
#   user-mode-linux (or when the guest cannot run) the entry fails, and says what to install.
#   On a host whose own kernel has vcan, the binary can also be run directly (as root, with
#   vcan0 and vcan1 up, mtu 72, and the sch_tbf qdisc available).
#   Not with GYROGATE_TARGET_ONLY (the arm64 build): User-Mode Linux is an amd64 program.
function(gyrogate_vcan_test path)
  cmake_parse_arguments(ARG "" "TIMEOUT" "LIBS" ${ARGN})
  if(GYROGATE_TARGET_ONLY)
    return()
  endif()
  if(NOT ARG_LIBS)
    set(ARG_LIBS gyrogate_gateway)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 90)
  endif()
  get_filename_component(folder "${path}" DIRECTORY)
  get_filename_component(name "${path}" NAME)
  set(target "${folder}_${name}_test")
  add_executable(${target} "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/${name}_test.cpp")
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${target} PRIVATE
    GYROGATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GYROGATE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  find_program(GYROGATE_LINUX_UML linux.uml)
  if(NOT GYROGATE_LINUX_UML)
    message(WARNING "linux.uml not found: the vcan test ${folder}_${name}_vcan will fail. "
                    "Install the Debian packages user-mode-linux kmod iproute2 can-utils.")
  endif()
  add_test(NAME ${folder}_${name}_vcan
           COMMAND "${PROJECT_SOURCE_DIR}/tests/integration/uml/run-in-uml.sh"
                   --timeout ${ARG_TIMEOUT} -- $<TARGET_FILE:${target}> --gtest_color=no
           WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  math(EXPR ctest_timeout "${ARG_TIMEOUT} + 30")
  # COST: ctest starts the longest tests first, so that they overlap with the many short ones.
  # RESOURCE_LOCK: one guest at a time (each guest is one busy CPU; two at once on two cores
  # starve the host side of the test).
  set_tests_properties(${folder}_${name}_vcan PROPERTIES
    LABELS "vcan;${folder}" TIMEOUT ${ctest_timeout} COST 1000 RESOURCE_LOCK uml_guest)
endfunction()
