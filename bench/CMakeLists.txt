# One line per benchmark program: gyrogate_benchmark(<name> LIBS ...) builds <name>_bench.cpp.
gyrogate_benchmark(filters LIBS gyrogate_calib)
gyrogate_benchmark(allan LIBS gyrogate_calib)
gyrogate_benchmark(model LIBS gyrogate_model_training)
gyrogate_benchmark(simulator LIBS gyrogate_calib)
gyrogate_benchmark(frame_decoder LIBS gyrogate_protocol)
# gateway_bench: end-to-end benchmarks of the real gyrogate binary (docs/performance.md),
# with minimal_relay, the reference relay of its latency scenario. Not a Google Benchmark program.
# The scenarios, the feeder and the report of gateway_bench, data_path_cold and nmt_sync_bench:
# compiled once, in one static library (each program links the objects it uses).
add_library(gyrogate_bench_scenarios STATIC gateway_scenarios.cpp bench_report.cpp can_arrivals.cpp
            distribution.cpp gyro_feeder.cpp modbus_load.cpp proc_usage.cpp)
target_link_libraries(gyrogate_bench_scenarios PUBLIC gyrogate_gateway gyrogate_model_training
                      nlohmann_json::nlohmann_json CLI11::CLI11 PkgConfig::MODBUS Threads::Threads)
gyrogate_unity_batches(gyrogate_bench_scenarios)
add_executable(minimal_relay minimal_relay.cpp)
add_executable(gateway_bench gateway_bench_main.cpp)
target_link_libraries(gateway_bench PRIVATE gyrogate_bench_scenarios)
target_compile_definitions(gateway_bench PRIVATE GYROGATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(gateway_bench gyrogate minimal_relay)  # it runs both
gyrogate_benchmark(can_encode LIBS gyrogate_config)
# gyrocal_allan_process: `gyrocal allan` of 10 M CSV samples as a process against the CSV read
# alone (docs/performance.md). Not a Google Benchmark program.
add_executable(gyrocal_allan_process gyrocal_allan_process.cpp)
target_link_libraries(gyrocal_allan_process PRIVATE gyrogate_calib)
target_compile_definitions(gyrocal_allan_process PRIVATE GYROGATE_BINARY_DIR="${PROJECT_BINARY_DIR}"
                           GYROCAL_PATH="$<TARGET_FILE:gyrocal>")
add_dependencies(gyrocal_allan_process gyrocal)
# data_path_cold: the data path's processing time with cold caches, two axes against three, in
# one process (docs/performance.md). Not a Google Benchmark program.
add_executable(data_path_cold data_path_cold.cpp)
target_link_libraries(data_path_cold PRIVATE gyrogate_bench_scenarios)
target_compile_definitions(data_path_cold PRIVATE GYROGATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# nmt_sync_bench: NMT and SYNC latency of gyrogate under load beside minimal_node, its reference
# (inside User-Mode Linux; docs/performance.md). Not a Google Benchmark program.
add_executable(minimal_node minimal_node.cpp)
add_executable(nmt_sync_bench nmt_sync_bench.cpp)
target_link_libraries(nmt_sync_bench PRIVATE gyrogate_bench_scenarios)
add_dependencies(nmt_sync_bench gyrogate minimal_node)  # it runs both
