# The gateway daemon: devices (serial port, CAN socket, Modbus server), threads, main.
gyrogate_library(gateway DEPS gyrogate_config gyrogate_protocol gyrogate_model gyrogate_posix spdlog::spdlog
                 PkgConfig::MODBUS Threads::Threads)
# The kernel's <asm/termbits.h> and glibc's <termios.h> define the same names: termios2.cpp
# compiles on its own, outside the library's unity batches.
set_source_files_properties(termios2.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# gyrogate: the daemon.
add_executable(gyrogate gyrogate_main.cpp)
target_link_libraries(gyrogate PRIVATE gyrogate_gateway CLI11::CLI11 nlohmann_json::nlohmann_json)
# gyrogate-view: a live view of what the gateway publishes on CAN (and Modbus).
add_executable(gyrogate-view gyrogate_view_main.cpp)
target_link_libraries(gyrogate-view PRIVATE gyrogate_gateway CLI11::CLI11)
