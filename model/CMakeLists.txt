# The model's runtime: activation, prediction, model file, compensator. What the daemon and the
# exported package gyrogate::model link: pure numerics, no Ceres, no file descriptors, no
# threads, nothing of the project's other folders but base/.
gyrogate_library(model DEPS gyrogate_base Eigen3::Eigen nlohmann_json::nlohmann_json)
# The headers of the runtime's implementation, included by its .cpp files only (no installed
# header includes them): not installed with the package (cmake/GyrogateInstall.cmake), and
# tests/install/consumer_test.cmake checks that none is and that every other one is.
set(GYROGATE_MODEL_INTERNAL_HEADERS elm_kernel.hpp exp_kernel.hpp json_reader.hpp
    model_file_common.hpp target_clones.hpp CACHE INTERNAL "model/ headers not installed")
# The hidden layer's activation and the ELM kernel must vectorise: GCC 12 does so at -O3 and only
# without trapping math (the clamp before the division is otherwise not if-converted). Nothing in
# the project reads floating-point exception flags.
set_source_files_properties(activation.cpp elm_kernel.cpp residual_kernel.cpp TARGET_DIRECTORY gyrogate_model
                            PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
# Training (PSO, Ceres refinement, search, trainer): what gyrocal adds.
add_subdirectory(training)
