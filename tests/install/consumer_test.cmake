# ctest entry install_consumer: installs the build tree into a scratch prefix, builds the example
# consumer (tests/install/consumer) against that prefix with find_package(gyrogate), and checks
# that it applies a model file exactly as the project's own code does (the same program built in
# the build tree against the library target), text for text.
#   cmake -DBUILD_DIR=<build tree> -DWORK=<scratch dir> -DCONSUMER_SOURCE=<dir>
#         -DMODEL_SOURCE=<source>/model -DSOURCE_DIR=<source> -DLIBDIR=<CMAKE_INSTALL_LIBDIR>
#         -DGYROCAL=<gyrocal> -DREFERENCE=<build-tree apply_model> -DGENERATOR=<generator>
#         -DCXX_COMPILER=<c++> -DBUILD_TYPE=<config> -P consumer_test.cmake
foreach(var BUILD_DIR WORK CONSUMER_SOURCE MODEL_SOURCE SOURCE_DIR LIBDIR GYROCAL REFERENCE
            GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "consumer_test.cmake: -D${var}=... is required")
  endif()
endforeach()

# run(<what> <command>...): runs the command in WORK; fails with its output unless it exits 0.
# The standard output is left in run_out.
function(run what)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY "${WORK}" RESULT_VARIABLE rc
                  OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " shown "${ARGN}")
    message(FATAL_ERROR "install_consumer: ${what} failed (${rc}):\n  ${shown}\n${out}${err}")
  endif()
  set(run_out "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
set(prefix "${WORK}/prefix")

# 1. Install the build tree (it must be built: ctest runs after the build).
run("cmake --install of the build tree ${BUILD_DIR}" "${CMAKE_COMMAND}" --install "${BUILD_DIR}"
    --prefix "${prefix}")
set(missing)
foreach(f bin/gyrogate bin/gyrocal bin/gyrogate-view etc/gyrogate/gyrogate.toml
          share/gyrogate/gyrogate.dbc share/gyrogate/gyrogate.eds lib/systemd/system/gyrogate.service
          share/doc/gyrogate/README.md ${LIBDIR}/libgyrogate_model.a
          ${LIBDIR}/cmake/gyrogate/gyrogateConfig.cmake
          ${LIBDIR}/cmake/gyrogate/gyrogateConfigVersion.cmake
          ${LIBDIR}/cmake/gyrogate/gyrogateTargets.cmake)
  if(NOT EXISTS "${prefix}/${f}")
    list(APPEND missing "${f}")
  endif()
endforeach()
# Every model header but the implementation's own (MODEL_INTERNAL, model/CMakeLists.txt), and
# everything an installed header includes with "...", is installed; the internal ones are not.
file(GLOB headers RELATIVE "${MODEL_SOURCE}" "${MODEL_SOURCE}/*.hpp")
set(leaked)
foreach(h IN LISTS headers)
  list(FIND MODEL_INTERNAL "${h}" internal_at)
  if(NOT internal_at EQUAL -1)
    if(EXISTS "${prefix}/include/gyrogate/model/${h}")
      list(APPEND leaked "include/gyrogate/model/${h}")
    endif()
  elseif(NOT EXISTS "${prefix}/include/gyrogate/model/${h}")
    list(APPEND missing "include/gyrogate/model/${h}")
  endif()
endforeach()
if(leaked)
  list(JOIN leaked "\n  " shown)
  message(FATAL_ERROR "install_consumer: internal headers were installed:\n  ${shown}")
endif()
file(GLOB installed_headers "${prefix}/include/gyrogate/model/*.hpp")
foreach(h IN LISTS installed_headers)
  file(STRINGS "${h}" includes REGEX "^#include \"")
  foreach(line IN LISTS includes)
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" included "${line}")
    if(NOT EXISTS "${prefix}/include/gyrogate/${included}")
      get_filename_component(name "${h}" NAME)
      list(APPEND missing "include/gyrogate/${included} (included by model/${name})")
    endif()
  endforeach()
endforeach()
if(missing)
  list(JOIN missing "\n  " shown)
  message(FATAL_ERROR "install_consumer: cmake --install did not install:\n  ${shown}")
endif()
# The package applies models: no installed header includes Ceres, and the training headers stay
# out of it.
set(needs_ceres)
file(GLOB_RECURSE all_installed_headers "${prefix}/include/gyrogate/*.hpp")
foreach(h IN LISTS all_installed_headers)
  file(STRINGS "${h}" ceres_includes REGEX "^#include [<\"](ceres|glog)/")
  if(ceres_includes)
    list(APPEND needs_ceres "${h}: ${ceres_includes}")
  endif()
endforeach()
if(EXISTS "${prefix}/include/gyrogate/model/training")
  list(APPEND needs_ceres "${prefix}/include/gyrogate/model/training (the training headers)")
endif()
if(needs_ceres)
  list(JOIN needs_ceres "\n  " shown)
  message(FATAL_ERROR "install_consumer: the installed package needs Ceres:\n  ${shown}")
endif()
foreach(f etc/gyrogate/gyrogate.toml share/gyrogate/gyrogate.dbc
          lib/systemd/system/gyrogate.service)
  get_filename_component(name "${f}" NAME)
  file(SHA256 "${SOURCE_DIR}/config/${name}" want)
  file(SHA256 "${prefix}/${f}" got)
  if(NOT want STREQUAL got)
    message(FATAL_ERROR "install_consumer: ${prefix}/${f} differs from config/${name}")
  endif()
endforeach()
# The exported targets must not point back into the source or build tree.
file(GLOB target_files "${prefix}/${LIBDIR}/cmake/gyrogate/gyrogateTargets*.cmake")
foreach(f IN LISTS target_files)
  file(READ "${f}" text)
  foreach(tree "${SOURCE_DIR}" "${BUILD_DIR}")
    string(FIND "${text}" "${tree}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "install_consumer: ${f} names ${tree}: the package is not relocatable")
    endif()
  endforeach()
endforeach()

# 2. A model file from the real gyrocal: three constant-rate runs, our variant (3 delay taps,
#    so the compensator's delay line matters), a short particle swarm.
set(recordings)
foreach(rate -20 0 20)
  run("gyrocal simulate" "${GYROCAL}" simulate --scenario constant --rate ${rate} --samples 400
      --seed 3 --out "rate_${rate}.csv")
  list(APPEND recordings -r "rate_${rate}.csv")
endforeach()
run("gyrocal train" "${GYROCAL}" train ${recordings} --method ours_v1 --delay-taps 3
    --iterations 3 --swarm 6 --threads 1 --train-first 200 --out model.json)

# 3. The consumer, configured and built against the installed prefix only.
#    Ceres is made unfindable: the package applies models and must not need it (neither its
#    CMake package nor its headers).
set(configure "${CMAKE_COMMAND}" -S "${CONSUMER_SOURCE}" -B "${WORK}/consumer" -G "${GENERATOR}"
    "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" "-DCMAKE_PREFIX_PATH=${prefix}"
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON)
if(BUILD_TYPE)
  list(APPEND configure "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}")  # the build tree's flags
endif()
run("configuring the consumer (find_package(gyrogate) in ${prefix})" ${configure})
file(STRINGS "${WORK}/consumer/CMakeCache.txt" found_dir REGEX "^gyrogate_DIR:")
string(REGEX REPLACE "^[^=]*=" "" found_dir "${found_dir}")
if(NOT found_dir STREQUAL "${prefix}/${LIBDIR}/cmake/gyrogate")
  message(FATAL_ERROR "install_consumer: the consumer found gyrogate in '${found_dir}', "
                      "not in the installed ${prefix}/${LIBDIR}/cmake/gyrogate")
endif()
run("building the consumer" "${CMAKE_COMMAND}" --build "${WORK}/consumer")

# 4. Same model, same inputs: the installed library's output equals the build tree's, and the
#    model does change the rates.
# Near the trained rates, in runs (the delay line sees mostly steady rates, as in training).
set(inputs -20.02 -19.98 -20.0 -20.01 0.01 -0.02 0.0 0.005 19.98 20.02 20.0 20.01)
foreach(axis x y)
  run("the consumer on axis ${axis}" "${WORK}/consumer/apply_model" model.json ${axis} 25
      ${inputs})
  set(installed "${run_out}")
  run("the build tree's apply_model on axis ${axis}" "${REFERENCE}" model.json ${axis} 25
      ${inputs})
  set(reference "${run_out}")
  if(NOT installed STREQUAL reference)
    message(FATAL_ERROR "install_consumer: axis ${axis}: the installed library gives\n"
                        "${installed}but the build tree gives\n${reference}")
  endif()
  string(REGEX REPLACE "\n$" "" lines "${installed}")
  string(REPLACE "\n" ";" lines "${lines}")
  list(LENGTH lines n_out)
  list(LENGTH inputs n_in)
  if(NOT n_out EQUAL n_in)
    message(FATAL_ERROR "install_consumer: axis ${axis}: ${n_out} outputs for ${n_in} inputs:\n"
                        "${installed}")
  endif()
  set(changed 0)
  math(EXPR last "${n_in} - 1")
  foreach(i RANGE 0 ${last})
    list(GET inputs ${i} raw)
    list(GET lines ${i} corrected)
    if(NOT raw EQUAL corrected)
      math(EXPR changed "${changed} + 1")
    endif()
  endforeach()
  if(changed EQUAL 0)
    message(FATAL_ERROR "install_consumer: axis ${axis}: the model left every rate unchanged")
  endif()
  string(REPLACE "\n" " " shown "${installed}")
  message(STATUS "axis ${axis}: ${shown}")
endforeach()
message(STATUS "install_consumer: installed library == build tree for ${prefix}")
