# gyrocal: simulator, baselines, Allan variance, evaluation, report. One static library per room
# (docs/architecture.md, "calib/ and its rooms"), each linking the rooms and folders its include
# rule allows (so the link, as the include-rule test, refuses a room that reaches above itself),
# gyrogate_calib every room (what gyrocal, the benchmarks and most tests link), and the program
# from cli/.
gyrogate_room(calib io DEPS gyrogate_base tomlplusplus::tomlplusplus)
gyrogate_room(calib allan DEPS gyrogate_base Eigen3::Eigen nlohmann_json::nlohmann_json
              PkgConfig::GSL Threads::Threads)
gyrogate_room(calib baselines DEPS gyrogate_base PkgConfig::GSL)
gyrogate_room(calib sim DEPS gyrogate_calib_io gyrogate_model gyrogate_protocol
              tomlplusplus::tomlplusplus)
gyrogate_room(calib recording DEPS gyrogate_calib_io gyrogate_protocol)
gyrogate_room(calib stream DEPS gyrogate_posix gyrogate_protocol)
gyrogate_room(calib evaluation DEPS gyrogate_calib_io gyrogate_calib_baselines gyrogate_calib_sim
              gyrogate_calib_recording gyrogate_model_training gyrogate_protocol
              nlohmann_json::nlohmann_json Threads::Threads)
gyrogate_room(calib report DEPS gyrogate_calib_allan gyrogate_calib_evaluation gyrogate_posix
              gyrogate_model_training gyrogate_protocol)
gyrogate_room(calib cli DEPS gyrogate_calib_io gyrogate_calib_allan gyrogate_calib_sim
              gyrogate_calib_recording gyrogate_calib_stream gyrogate_calib_evaluation
              gyrogate_calib_report gyrogate_posix gyrogate_model gyrogate_protocol)
add_library(gyrogate_calib INTERFACE)
target_link_libraries(gyrogate_calib INTERFACE gyrogate_calib_cli)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/cli/gyrocal_main.cpp")
  add_executable(gyrocal cli/gyrocal_main.cpp)
  target_link_libraries(gyrocal PRIVATE gyrogate_calib CLI11::CLI11 spdlog::spdlog)
endif()
