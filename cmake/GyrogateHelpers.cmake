# Project helpers: one line in CMake per test or benchmark.

# gyrogate_test(<folder>/<name> [LIBS extra...] [ONE_PROCESS suites...])
#   Adds tests/<folder>/<name>_test.cpp to the folder's one test program <folder>_tests (created
#   by the first call for that folder), links it to the folder's library gyrogate_<folder> (plus
#   LIBS: the program links the union of its files' LIBS) and GoogleTest, and registers every TEST
#   of the program with ctest (gtest_discover_tests, once the directory is processed), labelled
#   with the folder name: one ctest entry per TEST, named Suite.Test as before, so `ctest -R` by
#   test name, the presets' name filters, COST and RESOURCE_LOCK work as with one program per
#   file. A folder of two levels (model/training) names the library gyrogate_model_training and
#   the program model_training_tests. One program per folder instead of one per file: a folder's
#   test files compile in unity batches (GoogleTest's headers parsed once per batch, not once per
#   file) and link once (docs/testing.md, "What each phase costs").
#   The name of the file's former program, <folder>_<name>_test, stays a target (a utility target
#   the folder's program depends on), so `add_dependencies(<folder>_<name>_test gyrogate)` and
#   `if(TARGET <folder>_<name>_test)` keep working.
#   ONE_PROCESS suites...: the TESTs of these suites (whose SetUpTestSuite computes an expensive
#   fixture: a whole training, a whole report) run as one ctest entry per suite, named after the
#   suite, in one process, so that the fixture is computed once and not once per TEST.
#   NO_UNITY (or the file's <folder>/<name> in GYROGATE_NO_UNITY_TESTS): the file compiles on its
#   own, outside the folder's unity batches, for a file whose file-local names (an anonymous
#   namespace's constants and helpers) clash with another file's of its batch: the compiler then
#   says "redefinition of ..." or "... is ambiguous" with a path under Unity/.
#   With GYROGATE_TARGET_ONLY, a test of a folder or library this build does not have (calib/,
#   the Ceres part of model/training listed in GYROGATE_HOST_ONLY_TESTS) is left out: the
#   tests of what runs on the gateway are what remains (docs/testing.md, the arm64 phase).
#   GYROGATE_TESTS_ONLY (a list of <folder>/<name>, the tsan preset's): when set, only those files
#   are built, and a file that names NEEDS libs... links those instead of gyrogate_<folder> (the
#   rooms of calib/ it uses: the tsan tree's frame-streaming tests then build neither the
#   training library nor the other rooms).
#   In a cross build the tests run under CMAKE_CROSSCOMPILING_EMULATOR: one ctest entry per test
#   file, named <folder>_<name>_test as its program was, which runs the folder's program on the
#   file's suites (--gtest_filter, the suites read from the file's TEST lines), all of them in
#   that one process, plus one entry per folder, <folder>_tests_others, for any TEST no file's
#   filter matched; the programs get the emulator in the environment variable
#   GYROGATE_TEST_EMULATOR (its words joined by spaces) to run the programs of the build they
#   start (tests/gateway/daemon_process.hpp).
function(gyrogate_test path)
  cmake_parse_arguments(ARG "NO_UNITY" "" "LIBS;ONE_PROCESS;NEEDS" ${ARGN})
  get_filename_component(dir "${path}" DIRECTORY)
  get_filename_component(name "${path}" NAME)
  string(REPLACE "/" "_" folder "${dir}")
  set(file_target "${folder}_${name}_test")
  set(target "${folder}_tests")
  set(source "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${name}_test.cpp")
  if(GYROGATE_TESTS_ONLY AND NOT path IN_LIST GYROGATE_TESTS_ONLY)
    add_custom_target(${file_target})  # for the add_dependencies of tests/CMakeLists.txt
    return()
  endif()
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
  if(NOT TARGET ${target})
    add_executable(${target})
    target_link_libraries(${target} PRIVATE GTest::gtest_main GTest::gmock)
    if(GYROGATE_TEST_OPTIMIZATION)  # after the build type's flags: it wins
      target_compile_options(${target} PRIVATE ${GYROGATE_TEST_OPTIMIZATION})
    endif()
    target_compile_definitions(${target} PRIVATE
      GYROGATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GYROGATE_BINARY_DIR="${PROJECT_BINARY_DIR}")
    set_target_properties(${target} PROPERTIES UNITY_BUILD ${GYROGATE_UNITY_TESTS}
                          UNITY_BUILD_MODE GROUP)
    # (DEFER would expand variables when the call runs: EVAL puts the values in now.)
    cmake_language(EVAL CODE "cmake_language(DEFER CALL _gyrogate_register_tests ${target} ${folder})")
  endif()
  target_sources(${target} PRIVATE "${source}")
  get_target_property(links_folder ${target} GYROGATE_LINKS_FOLDER)
  if(GYROGATE_TESTS_ONLY AND ARG_NEEDS)
    target_link_libraries(${target} PRIVATE ${ARG_NEEDS})
  elseif(NOT links_folder)
    target_link_libraries(${target} PRIVATE gyrogate_${folder})
    set_target_properties(${target} PROPERTIES GYROGATE_LINKS_FOLDER ON)
  endif()
  if(NOT ARG_NO_UNITY AND NOT path IN_LIST GYROGATE_NO_UNITY_TESTS)
    # The file's batch follows from its name alone (a hash), not from the other files: a file
    # added to the folder joins one batch and leaves the others as they were.
    string(MD5 hash "${name}")
    string(SUBSTRING "${hash}" 0 4 hash)
    math(EXPR batch "0x${hash} % ${GYROGATE_UNITY_BATCHES}")
    set_source_files_properties("${source}" PROPERTIES UNITY_GROUP "${folder}_${batch}")
  endif()
  target_link_libraries(${target} PRIVATE ${ARG_LIBS})
  add_custom_target(${file_target})
  add_dependencies(${target} ${file_target})
  if(CMAKE_CROSSCOMPILING)
    # Under the emulator each process start costs (qemu-user loads and translates the program and
    # its libraries): one ctest entry per test file, all of its TESTs in that one process, and
    # no listing of the TESTs at build time (docs/testing.md, the arm64 phase).
    file(STRINGS "${source}" lines
         REGEX "^[ \t]*(TEST|TEST_F|TEST_P|TYPED_TEST|TYPED_TEST_P)\\([ \t]*[A-Za-z_][A-Za-z0-9_]*")
    set(suites "")
    foreach(line IN LISTS lines)
      string(REGEX REPLACE "^[ \t]*[A-Z_]+\\([ \t]*([A-Za-z_][A-Za-z0-9_]*).*" "\\1" suite "${line}")
      list(APPEND suites ${suite})
    endforeach()
    list(REMOVE_DUPLICATES suites)
    if(NOT suites)
      message(FATAL_ERROR "gyrogate_test(${path}): no TEST line found in ${source}")
    endif()
    set(filter "")
    foreach(suite IN LISTS suites)  # plain, parameterised (Prefix/Suite.Test/N), typed (Suite/N)
      string(APPEND filter ":${suite}.*:*/${suite}.*:${suite}/*")
    endforeach()
    string(SUBSTRING "${filter}" 1 -1 filter)
    set_property(TARGET ${target} APPEND PROPERTY GYROGATE_FILE_FILTERS "${filter}")
    add_test(NAME ${file_target} COMMAND ${target} --gtest_color=no "--gtest_filter=${filter}")
    list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " emulator)  # words without spaces
    set_tests_properties(${file_target} PROPERTIES LABELS "${folder}"
                         ENVIRONMENT "GYROGATE_TEST_EMULATOR=${emulator}")
    return()
  endif()
  foreach(suite IN LISTS ARG_ONE_PROCESS)
    add_test(NAME ${suite} COMMAND ${target} --gtest_filter=${suite}.*)
    set_tests_properties(${suite} PROPERTIES LABELS "${folder}" COST 100)
    set_property(TARGET ${target} APPEND PROPERTY GYROGATE_ONE_PROCESS_SUITES ${suite})
  endforeach()
endfunction()

# Unity batches of the test programs (gyrogate_test): ON by default; OFF compiles every test file
# on its own (to find which file a clash of file-local names comes from).
option(GYROGATE_UNITY_TESTS "Compile each folder's test files in unity batches" ON)
# Two batches per folder: 20 % less compile time of the test programs than four (GCC, the seven
# folders, measured 2026-12-25: 92 s against 115 s of wall time on two cores), and still enough
# translation units to keep two cores busy.
set(GYROGATE_UNITY_BATCHES 2 CACHE STRING "Unity batches per folder's test program (gyrogate_test)")

# Called at the end of the directory that created the folder's test program <target>, once all of
# its files are known: registers its TESTs (natively: one ctest entry per TEST, the ONE_PROCESS
# suites left to their own entries; cross: the entry of the TESTs no file's filter matched).
function(_gyrogate_register_tests target folder)
  if(CMAKE_CROSSCOMPILING)
    get_property(filters TARGET ${target} PROPERTY GYROGATE_FILE_FILTERS)
    list(JOIN filters ":" filter)
    add_test(NAME ${target}_others COMMAND ${target} --gtest_color=no "--gtest_filter=-${filter}")
    list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " emulator)
    set_tests_properties(${target}_others PROPERTIES LABELS "${folder}"
                         ENVIRONMENT "GYROGATE_TEST_EMULATOR=${emulator}")
    return()
  endif()
  get_property(suites TARGET ${target} PROPERTY GYROGATE_ONE_PROCESS_SUITES)
  if(suites)
    list(TRANSFORM suites APPEND ".*")
    list(JOIN suites ":" filter)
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

# Unity batches of the libraries (gyrogate_library, gyrogate_room, gyrogate_unity_batches): ON by
# default; OFF compiles every source on its own (to find which file a clash of file-local names
# comes from, or a missing #include another file of the batch provided).
option(GYROGATE_UNITY_LIBRARIES "Compile each library's sources in unity batches" ON)
set(GYROGATE_UNITY_LIBRARY_FILES 8 CACHE STRING "Sources per unity batch of a library, about")

# gyrogate_unity_batches(<target>)
#   Compiles the static library <target>'s sources in unity batches of about
#   GYROGATE_UNITY_LIBRARY_FILES files: a library's files share most of their headers (spdlog, Eigen,
#   the folder's own), and parsing them once per batch instead of once per file halves the
#   libraries' compile time (docs/testing.md, "What each phase costs"). A file's batch follows from
#   its name (a hash) and the library's number of batches, ceil(files / GYROGATE_UNITY_LIBRARY_FILES):
#   a file added moves the others only when that number changes. A source with its own compile
#   options, or SKIP_UNITY_BUILD_INCLUSION (a file whose system headers clash with another's:
#   gateway/termios2.cpp), compiles on its own. Two files of one library must not define the same
#   file-local name (an anonymous namespace's type or function): the compiler then says
#   "redefinition of ..." or "... is ambiguous" with a path under Unity/; rename one.
function(gyrogate_unity_batches target)
  if(NOT GYROGATE_UNITY_LIBRARIES)
    return()
  endif()
  get_target_property(sources ${target} SOURCES)
  list(FILTER sources INCLUDE REGEX "\\.cpp$")
  list(LENGTH sources count)
  if(count LESS 2)
    return()
  endif()
  math(EXPR batches "(${count} + ${GYROGATE_UNITY_LIBRARY_FILES} - 1) / ${GYROGATE_UNITY_LIBRARY_FILES}")
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  # GCC takes a source the unity file includes for a header, and warns of a class whose member's
  # type is in that file's anonymous namespace (-Wsubobject-linkage): in a .cpp that is no defect.
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-subobject-linkage>)
  foreach(source IN LISTS sources)
    get_filename_component(name "${source}" NAME_WE)
    string(MD5 hash "${name}")
    string(SUBSTRING "${hash}" 0 4 hash)
    math(EXPR batch "0x${hash} % ${batches}")
    set_source_files_properties("${source}" TARGET_DIRECTORY ${target}
                                PROPERTIES UNITY_GROUP "${target}_${batch}")
  endforeach()
endfunction()

# gyrogate_library(<name> [DEPS libs...])
#   The current folder's one library, gyrogate_<name>, from every *.cpp of the folder (not of its
#   subfolders: model/training has its own library, calib/'s rooms theirs, gyrogate_room) except
#   *_main.cpp (those are programs). Includes are spelled from the project root:
#   #include "model/elm.hpp". A folder without sources gets an INTERFACE library.
function(gyrogate_library folder)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
  list(FILTER sources EXCLUDE REGEX "_main\\.cpp$")
  if(sources)
    add_library(gyrogate_${folder} STATIC ${sources})
    target_include_directories(gyrogate_${folder} PUBLIC "${PROJECT_SOURCE_DIR}")
    target_link_libraries(gyrogate_${folder} PUBLIC ${ARG_DEPS})
    gyrogate_unity_batches(gyrogate_${folder})
  else()
    add_library(gyrogate_${folder} INTERFACE)
    target_include_directories(gyrogate_${folder} INTERFACE "${PROJECT_SOURCE_DIR}")
    target_link_libraries(gyrogate_${folder} INTERFACE ${ARG_DEPS})
  endif()
endfunction()

# gyrogate_room(<folder> <room> [DEPS libs...])
#   A room of a folder (calib/'s, docs/architecture.md "calib/ and its rooms"): the static
#   library gyrogate_<folder>_<room> from every *.cpp of <folder>/<room>/ except *_main.cpp,
#   linking DEPS: the rooms and folders its include rule allows and nothing more, so that what
#   needs one room builds only the rooms below it (the TSan tree's frame-streaming tests build
#   neither the training library nor the evaluation rooms).
function(gyrogate_room folder room)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${room}/*.cpp")
  list(FILTER sources EXCLUDE REGEX "_main\\.cpp$")
  if(NOT sources)
    message(FATAL_ERROR "gyrogate_room(${folder} ${room}): no source in ${room}/")
  endif()
  add_library(gyrogate_${folder}_${room} STATIC ${sources})
  target_include_directories(gyrogate_${folder}_${room} PUBLIC "${PROJECT_SOURCE_DIR}")
  target_link_libraries(gyrogate_${folder}_${room} PUBLIC ${ARG_DEPS})
  gyrogate_unity_batches(gyrogate_${folder}_${room})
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
#   Not with GYROGATE_TARGET_ONLY (the arm64 build): User-Mode Linux is an amd64 program; not with
#   GYROGATE_VCAN_TESTS=OFF (the sanitize preset, whose suite leaves them out: ASan cannot map its
#   shadow memory inside User-Mode Linux) nor with GYROGATE_TESTS_ONLY (the tsan preset).
function(gyrogate_vcan_test path)
  cmake_parse_arguments(ARG "" "TIMEOUT" "LIBS" ${ARGN})
  if(GYROGATE_TARGET_ONLY OR NOT GYROGATE_VCAN_TESTS OR GYROGATE_TESTS_ONLY)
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
