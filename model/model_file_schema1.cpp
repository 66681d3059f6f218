// Schema 1 of the model file (model/model_file.hpp): one model per axis.
#include <set>
#include <string>

#include "model/json_reader.hpp"
#include "model/model_file.hpp"
#include "model/model_file_common.hpp"

namespace gyrogate::model {

const AxisModel* AxisModelFile::find(std::string_view axis) const {
  for (const AxisModel& a : axes) {
    if (a.axis == axis) return &a;
  }
  return nullptr;
}

namespace {

Json axis_json(const AxisModel& axis) {
  Json j;
  j["axis"] = axis.axis;
  if (!axis.elm) {
    j["kind"] = "bypass";
    return j;
  }
  const ElmModel& m = *axis.elm;
  j["kind"] = "elm";
  j["input"] = {{"delay_taps", m.layout.delay_taps}, {"temperature", m.layout.temperature}};
  elm_body_json(j, m);
  j["training"] = training_json(axis.training);
  return j;
}

// An axis' ELM: "input" then the body.
Expected<ElmModel> read_elm(JsonReader& r) {
  InputLayout layout;
  std::optional<JsonReader> input = r.object("input");
  if (!input) return r.error();
  std::uint64_t taps = 0;
  if (!input->unsigned_integer("delay_taps", taps)) return input->error();
  if (taps < 1 || taps > static_cast<std::uint64_t>(InputLayout::kMaxDelayTaps)) {
    return Error{input->at("delay_taps"), "must be in [1, " +
                                              std::to_string(InputLayout::kMaxDelayTaps) +
                                              "], got " + std::to_string(taps)};
  }
  layout.delay_taps = static_cast<int>(taps);
  input->boolean("temperature", layout.temperature);
  if (auto s = input->finish(); !s) return s.error();
  if (auto s = layout.validate(); !s) return Error{input->at(s.error().where), s.error().what};
  return read_elm_body(r, layout);
}

Expected<AxisModel> read_axis(const Json& j, const std::string& path) {
  if (!j.is_object()) return Error{path, "must be an object"};
  JsonReader r(j, path);
  AxisModel axis;
  if (!r.string("axis", axis.axis)) return r.error();
  if (axis.axis.empty()) return Error{r.at("axis"), "must not be empty"};
  std::string kind;
  if (!r.string("kind", kind)) return r.error();
  if (kind == "elm") {
    ElmModel m;
    if (!r.take(read_elm(r), m)) return r.error();
    axis.elm = std::move(m);
    std::optional<JsonReader> training = r.object("training");
    if (!training) return r.error();
    if (!r.take(read_training(*training), axis.training)) return r.error();
  } else if (kind != "bypass") {
    return Error{r.at("kind"), "unknown model kind '" + kind + "' (known: elm, bypass)"};
  }
  if (auto s = r.finish(); !s) return s.error();
  return axis;
}

}  // namespace

std::string to_json(const AxisModelFile& file) {
  Json j;
  j["format"] = kModelFormat;
  j["schema_version"] = kAxisModelSchemaVersion;
  Json axes = Json::array();
  for (const AxisModel& a : file.axes) axes.push_back(axis_json(a));
  j["axes"] = std::move(axes);
  return document_text(j);
}

Expected<AxisModelFile> parse_axis_model_file(std::string_view text) {
  Expected<Json> document = parse_json_object(text);
  if (!document) return document.error();
  JsonReader r(document.value(), "");
  if (auto s = read_header(r, kAxisModelSchemaVersion); !s) return s.error();
  const Json* axes = nullptr;
  if (!r.field("axes", Json::value_t::array, "an array of axis models", axes)) return r.error();
  if (axes->empty()) return Error{"axes", "must hold at least one axis"};
  if (auto s = r.finish(); !s) return s.error();

  AxisModelFile file;
  std::set<std::string> names;
  for (std::size_t i = 0; i < axes->size(); ++i) {
    const std::string path = "axes[" + std::to_string(i) + "]";
    Expected<AxisModel> axis = read_axis((*axes)[i], path);
    if (!axis) return axis.error();
    if (!names.insert(axis.value().axis).second) {
      return Error{path + ".axis", "axis '" + axis.value().axis + "' appears twice"};
    }
    file.axes.push_back(std::move(axis).value());
  }
  return file;
}

}  // namespace gyrogate::model
