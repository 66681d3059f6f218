# One ctest entry of tests/fuzz: runs a libFuzzer target for a bounded time on a scratch copy of
# its seed corpus, so that the repository's corpus is never modified.
#   cmake -DFUZZER=<exe> -DSEEDS=<corpus dir> -DWORK=<scratch dir> -DSECONDS=<n> [-DDICT=<file>]
#         -P run_fuzzer.cmake
# WORK is emptied first; WORK/corpus gets the seeds (and what the run adds), WORK/artifacts a
# crashing, leaking or timing-out input. Fails when the target does.
foreach(var FUZZER SEEDS WORK SECONDS)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_fuzzer.cmake: -D${var}=... is required")
  endif()
endforeach()

file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/corpus" "${WORK}/artifacts")
file(COPY "${SEEDS}/" DESTINATION "${WORK}/corpus")

set(args "${FUZZER}" -max_total_time=${SECONDS} -rss_limit_mb=2048 -timeout=60
    -print_final_stats=1 "-artifact_prefix=${WORK}/artifacts/")
if(DICT)
  list(APPEND args "-dict=${DICT}")
endif()
list(APPEND args "${WORK}/corpus")

string(REPLACE ";" " " shown "${args}")
message(STATUS "${shown}")
execute_process(COMMAND ${args} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  file(GLOB found "${WORK}/artifacts/*")
  get_filename_component(name "${SEEDS}" NAME)
  message(FATAL_ERROR
          "${name}: the fuzz target failed (${rc}); input: ${found}\n"
          "Reproduce: ${FUZZER} <input>. Once fixed, keep the input as a regression test: copy it "
          "to tests/fuzz/corpus/${name}/crash-<what it was> (tests/protocol/fuzz_regressions_test "
          "runs it in the normal test build).")
endif()
