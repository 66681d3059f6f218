// What the model file's two schemas (model/model_file.hpp) share, written and read: the header
// ("format", "schema_version"), an ELM's keys from "activation" on and the "training" block.
// Internal to the model library (model/model_file_schema1.cpp, model/model_file_schema2.cpp).
// Same number style and key order as the rest of the file: the same model gives the same bytes.
#pragma once

#include <string>

#include <Eigen/Core>

#include "base/expected.hpp"
#include "model/elm.hpp"
#include "model/json_reader.hpp"
#include "model/model_file.hpp"

namespace gyrogate::model {

[[nodiscard]] Json vector_json(const Eigen::VectorXd& v);
// A document as the file holds it: two-space indents and a final newline.
[[nodiscard]] std::string document_text(const Json& document);

// Every key of an ELM from "activation" on, in the fixed order of the file, added to j.
void elm_body_json(Json& j, const ElmModel& m);
[[nodiscard]] Json training_json(const TrainingSummary& t);

// The format name and schema version of a document, checked against `expected`.
[[nodiscard]] Status read_header(JsonReader& r, int expected);
// The keys of `r` from "activation" on, for an ELM of `layout` (r's other keys are the caller's:
// no unknown-key check here).
[[nodiscard]] Expected<ElmModel> read_elm_body(JsonReader& r, const InputLayout& layout);
// The "training" object (every key checked).
[[nodiscard]] Expected<TrainingSummary> read_training(JsonReader& r);

}  // namespace gyrogate::model
