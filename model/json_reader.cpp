#include "model/json_reader.hpp"

#include <cmath>

namespace gyrogate::model {

Expected<Json> parse_json_object(std::string_view text) {
  Json j;
  try {
    j = Json::parse(text.begin(), text.end());
  } catch (const Json::exception& e) {  // syntax errors, and numbers beyond double's range
    return Error{"(file)", std::string("not valid JSON: ") + e.what()};
  }
  if (!j.is_object()) return Error{"(file)", "must be a JSON object"};
  return j;
}

Expected<Eigen::VectorXd> read_number_array(const Json& array, const std::string& path,
                                            Eigen::Index size) {
  if (!array.is_array()) return Error{path, "must be an array of numbers"};
  if (size >= 0 && static_cast<Eigen::Index>(array.size()) != size) {
    return Error{path, "must have " + std::to_string(size) + " entries, has " +
                           std::to_string(array.size())};
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(array.size()));
  for (std::size_t i = 0; i < array.size(); ++i) {
    const std::string item = path + "[" + std::to_string(i) + "]";
    if (!array[i].is_number()) return Error{item, "must be a number"};
    v(static_cast<Eigen::Index>(i)) = array[i].get<double>();
    if (!std::isfinite(v(static_cast<Eigen::Index>(i)))) return Error{item, "must be finite"};
  }
  return v;
}

bool JsonReader::fail(Error e) {
  if (!error_) error_ = std::move(e);
  return false;
}

bool JsonReader::field(std::string_view key, Json::value_t type, std::string_view type_name,
                       const Json*& out) {
  if (!ok()) return false;
  seen_.insert(std::string(key));
  const auto it = object_->find(key);
  if (it == object_->end()) return fail(Error{at(key), "missing"});
  const bool matches = type == Json::value_t::number_float
                           ? it->is_number()
                           : (type == Json::value_t::number_unsigned ? it->is_number_unsigned()
                                                                     : it->type() == type);
  if (!matches) return fail(Error{at(key), "must be " + std::string(type_name)});
  out = &*it;
  return true;
}

bool JsonReader::number(std::string_view key, double& out) {
  const Json* f = nullptr;
  if (!field(key, Json::value_t::number_float, "a number", f)) return false;
  const double v = f->get<double>();
  if (!std::isfinite(v)) return fail(Error{at(key), "must be finite"});
  out = v;
  return true;
}

bool JsonReader::string(std::string_view key, std::string& out) {
  const Json* f = nullptr;
  if (!field(key, Json::value_t::string, "a string", f)) return false;
  out = f->get<std::string>();
  return true;
}

bool JsonReader::boolean(std::string_view key, bool& out) {
  const Json* f = nullptr;
  if (!field(key, Json::value_t::boolean, "true or false", f)) return false;
  out = f->get<bool>();
  return true;
}

bool JsonReader::unsigned_integer(std::string_view key, std::uint64_t& out) {
  const Json* f = nullptr;
  if (!field(key, Json::value_t::number_unsigned, "a non-negative integer", f)) return false;
  out = f->get<std::uint64_t>();
  return true;
}

bool JsonReader::vector(std::string_view key, Eigen::Index size, Eigen::VectorXd& out) {
  const Json* f = nullptr;
  if (!field(key, Json::value_t::array, "an array of numbers", f)) return false;
  return take(read_number_array(*f, at(key), size), out);
}

bool JsonReader::rows(std::string_view key, std::size_t count, const Json*& out) {
  const Json* a = nullptr;
  if (!field(key, Json::value_t::array, "an array of arrays", a)) return false;
  if (a->size() != count) {
    return fail(Error{at(key), "must have " + std::to_string(count) +
                                   " entries (one per axis), has " + std::to_string(a->size())});
  }
  out = a;
  return true;
}

std::optional<JsonReader> JsonReader::object(std::string_view key) {
  const Json* f = nullptr;
  if (!field(key, Json::value_t::object, "an object", f)) return std::nullopt;
  return JsonReader(*f, at(key));
}

Status JsonReader::finish() const {
  if (error_) return *error_;
  for (const auto& [key, value] : object_->items()) {
    if (!seen_.count(key)) return Error{at(key), "unknown key"};
  }
  return Done{};
}

}  // namespace gyrogate::model
