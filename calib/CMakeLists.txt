# gyrocal: simulator, baselines, Allan variance, evaluation, report; one library gyrogate_calib
# from the rooms (docs/architecture.md, "calib/ and its rooms"), the program from cli/.
gyrogate_library(calib ROOMS io allan baselines sim recording stream evaluation report cli
                 DEPS gyrogate_model_training gyrogate_protocol gyrogate_posix PkgConfig::GSL
                      Threads::Threads tomlplusplus::tomlplusplus)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/cli/gyrocal_main.cpp")
  add_executable(gyrocal cli/gyrocal_main.cpp)
  target_link_libraries(gyrocal PRIVATE gyrogate_calib CLI11::CLI11 spdlog::spdlog)
endif()
