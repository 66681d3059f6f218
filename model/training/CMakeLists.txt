# Training of the model: datasets, ELM training, particle swarm, Ceres refinement, search,
# trainer. Links the runtime (model/) and Ceres; used by calib/ (gyrocal), never by gateway/.
# With GYROGATE_TARGET_ONLY (a gateway board's build) only the part without Ceres: datasets, the
# ELM's least squares, the particle swarm, the lead filter's identification, design and response
# (with its barrier solver and the stage's inverse) and the search over L (what the tests train
# their small models with).
# gyrogate_model_training_core: the part without Ceres (datasets, the ELM's least squares, the
# particle swarm, the lead filter's identification, design and response with its barrier solver
# and the stage's inverse, the search over L): what the gateway's tests train their small models
# with, and with GYROGATE_TARGET_ONLY (a gateway board's build) all of the training there is.
# gyrogate_model_training: all of it (the core, plus the Ceres fits and the trainers).
add_library(gyrogate_model_training_core STATIC
            barrier_solver.cpp dataset.cpp elm_search.cpp elm_training.cpp lead_filter_fit.cpp
            lead_response.cpp normal_equations.cpp pso.cpp sensor_identification.cpp
            stage_inverse.cpp)
target_include_directories(gyrogate_model_training_core PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(gyrogate_model_training_core PUBLIC gyrogate_model)
gyrogate_unity_batches(gyrogate_model_training_core)
if(GYROGATE_TARGET_ONLY)
  add_library(gyrogate_model_training INTERFACE)
  target_link_libraries(gyrogate_model_training INTERFACE gyrogate_model_training_core)
else()
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
  get_target_property(core_sources gyrogate_model_training_core SOURCES)
  foreach(core IN LISTS core_sources)
    list(REMOVE_ITEM sources "${CMAKE_CURRENT_SOURCE_DIR}/${core}")
  endforeach()
  add_library(gyrogate_model_training STATIC ${sources})
  target_include_directories(gyrogate_model_training PUBLIC "${PROJECT_SOURCE_DIR}")
  target_link_libraries(gyrogate_model_training PUBLIC gyrogate_model_training_core Ceres::ceres)
  gyrogate_unity_batches(gyrogate_model_training)
endif()
# The normal equations' loops must vectorise (see model/CMakeLists.txt).
set_source_files_properties(normal_equations.cpp TARGET_DIRECTORY gyrogate_model_training_core
                            PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
