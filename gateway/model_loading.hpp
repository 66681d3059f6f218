// Model loading, the part the control thread does between ModelStore::load() and the hand-over
// to the serial thread (gateway/path_handover.hpp): the models the data path gets from a loaded
// store, and what the gateway says about the file against the gyro's frame layout. Pure (no
// I/O, no log line: the caller logs the lines); control thread (path_models() allocates: never
// on the serial thread).
#pragma once

#include <string>
#include <vector>

#include "gateway/data_path.hpp"
#include "gateway/model_store.hpp"
#include "protocol/frame_layout.hpp"

namespace gyrogate::gateway {

// The data path's models of `store`: the per-axis compensators x, y, z (bypass where the file has
// none), or the per-gyro model of a schema-2 file; fresh delay lines.
[[nodiscard]] PathModels path_models(const ModelStore& store);

struct ModelLogLine {
  bool warning = false;  // false: info
  std::string text;
  friend bool operator==(const ModelLogLine&, const ModelLogLine&) = default;
};

// What the gateway logs once `store` loaded `file`, in order: the identity and generation (with
// "compensation is off" unless `compensation`), then warnings for a model trained on constant
// rates only, temperature terms without a temperature in `frame`, residual networks that take
// accelerations `frame` lacks, a z axis in `frame` without a model; the residual inputs of each
// axis of a schema-2 model.
[[nodiscard]] std::vector<ModelLogLine> model_load_report(const ModelStore& store,
                                                          const protocol::FrameLayout& frame,
                                                          bool compensation,
                                                          const std::string& file);

}  // namespace gyrogate::gateway
