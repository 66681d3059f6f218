// Reading the model file's JSON (model/model_file.hpp): the one reader both schemas use
// (model/model_file_schema1.cpp, model/model_file_schema2.cpp). Internal to the model library.
//
// A JsonReader reads the keys of one JSON object, each checked for its type, and names what is
// wrong by its JSON path ("gyro.linear.bias_dps[1]"). It keeps the first error: every read
// stores its value and returns true, or records the error and returns false; once a read has
// failed, every later read returns false and leaves its output as it was. So a run of reads
// needs one check, `if (!r.ok()) return r.error();`, before anything uses their values, and
// finish() gives the first error, or the first key that no read asked for. Pure; the parsed
// document must outlive its readers.
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "base/expected.hpp"

namespace gyrogate::model {

using Json = nlohmann::ordered_json;

// The document of `text`: a JSON object, or the error at "(file)".
[[nodiscard]] Expected<Json> parse_json_object(std::string_view text);

// An array of `size` finite numbers at `path` (any size when size < 0).
[[nodiscard]] Expected<Eigen::VectorXd> read_number_array(const Json& array,
                                                          const std::string& path,
                                                          Eigen::Index size);

class JsonReader {
 public:
  JsonReader(const Json& object, std::string path) : object_(&object), path_(std::move(path)) {}

  // The path of `key` in this object.
  [[nodiscard]] std::string at(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }
  // Whether the object has `key` (an optional key; reading it marks it read).
  [[nodiscard]] bool has(std::string_view key) const { return object_->contains(key); }

  [[nodiscard]] bool ok() const { return !error_; }
  // The first error; only after a read returned false.
  [[nodiscard]] const Error& error() const { return *error_; }
  // Records `e` as the error (unless there is one already) and returns false.
  bool fail(Error e);
  // out = the value of `result`, or its error recorded (as fail()).
  template <typename T>
  bool take(Expected<T> result, T& out) {
    if (!ok()) return false;
    if (!result) return fail(result.error());
    out = std::move(result).value();
    return true;
  }

  // The value of `key`, of the JSON type `type` (number_float: any number; number_unsigned: a
  // non-negative integer); type_name says what it must be in the error.
  bool field(std::string_view key, Json::value_t type, std::string_view type_name,
             const Json*& out);
  bool number(std::string_view key, double& out);  // finite
  bool string(std::string_view key, std::string& out);
  bool boolean(std::string_view key, bool& out);
  bool unsigned_integer(std::string_view key, std::uint64_t& out);
  bool vector(std::string_view key, Eigen::Index size, Eigen::VectorXd& out);  // read_number_array
  // A JSON array of `rows` entries (one per axis).
  bool rows(std::string_view key, std::size_t count, const Json*& out);
  // The reader of the object at `key`; nullopt with the error recorded here.
  std::optional<JsonReader> object(std::string_view key);

  // The first error, else the first key no read asked for ("unknown key"), else Done.
  [[nodiscard]] Status finish() const;

 private:
  const Json* object_;  // not owned
  std::string path_;
  std::set<std::string> seen_;
  std::optional<Error> error_;
};

}  // namespace gyrogate::model
