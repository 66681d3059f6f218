# A program outside the project that applies a model file through the installed library:
#   cmake -S tests/install/consumer -B /tmp/consumer -DCMAKE_PREFIX_PATH=<gyrogate's prefix>
#   cmake --build /tmp/consumer && /tmp/consumer/apply_model model.json x 25 0.5 1.0
cmake_minimum_required(VERSION 3.25)
project(gyrogate_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(gyrogate 0.1 CONFIG REQUIRED)

add_executable(apply_model apply_model.cpp)
target_compile_options(apply_model PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(apply_model PRIVATE gyrogate::model)
