# Training of the model: datasets, ELM training, particle swarm, Ceres refinement, search,
# trainer. Links the runtime (model/) and Ceres; used by calib/ (gyrocal), never by gateway/.
gyrogate_library(model_training DEPS gyrogate_model Ceres::ceres)
# The normal equations' loops must vectorise (see model/CMakeLists.txt).
set_source_files_properties(normal_equations.cpp TARGET_DIRECTORY gyrogate_model_training
                            PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
