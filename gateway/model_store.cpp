#include "gateway/model_store.hpp"

#include "base/axes.hpp"

#include <array>
#include <fstream>
#include <sstream>

namespace gyrogate::gateway {

namespace {

// The schema-2 model's axes are the frame's first ones, in order.
Status check_gyro_axes(const model::GyroModelFile& file, std::size_t frame_axes) {
  const std::size_t n = file.axis_names.size();
  if (n > frame_axes) {
    return Error{"gyro.axes", "the model has " + std::to_string(n) +
                                  " axes, the gyro's frame only " + std::to_string(frame_axes)};
  }
  for (std::size_t a = 0; a < n; ++a) {
    if (file.axis_names[a] != axis_name(a)) {
      return Error{"gyro.axes[" + std::to_string(a) + "]",
                   "must be '" + std::string(axis_name(a)) +
                       "' (the gateway applies a gyro model to the frame's axes x, y, z in this "
                       "order), got '" +
                       file.axis_names[a] + "'"};
    }
  }
  return Done{};
}

}  // namespace

Status ModelStore::load(const std::filesystem::path& path, std::size_t frame_axes) {
  const auto refuse = [&](const Error& e) -> Status {
    Error located{path.string() + ": " + e.where, e.what};
    last_error_ = located;
    return located;
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    last_error_ = Error{path.string(), "cannot be opened for reading"};
    return *last_error_;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    last_error_ = Error{path.string(), "read failed"};
    return *last_error_;
  }
  auto parsed = model::parse_any_model_file(text.str());
  if (!parsed) return refuse(parsed.error());
  if (parsed.value().per_axis) {
    file_ = std::make_shared<const model::AxisModelFile>(std::move(*parsed.value().per_axis));
    gyro_file_.reset();
    const model::AxisModel* x = file_->find("x");
    identity_ = path.filename().string() + " (" +
                (x && x->elm ? x->training.method : std::string("bypass")) + ")";
  } else {
    model::GyroModelFile& gyro = *parsed.value().gyro;
    if (Status s = check_gyro_axes(gyro, frame_axes); !s) return refuse(s.error());
    gyro_file_ = std::make_shared<const model::GyroModelFile>(std::move(gyro));
    file_.reset();
    identity_ = path.filename().string() + " (" +
                (gyro_file_->training.method.empty() ? std::string("gyro model")
                                                     : gyro_file_->training.method) +
                ")";
  }
  last_error_.reset();
  ++generation_;
  return Done{};
}

bool ModelStore::has_axis(std::string_view axis) const {
  if (gyro_file_) {
    for (const std::string& name : gyro_file_->axis_names) {
      if (name == axis) return true;
    }
    return false;
  }
  const model::AxisModel* a = file_ ? file_->find(axis) : nullptr;
  return a != nullptr && a->elm.has_value();
}

bool ModelStore::trained_only_on_constant_rates() const {
  return gyro_file_ != nullptr && gyro_file_->trained_only_on_constant_rates;
}

std::size_t ModelStore::gyro_axes() const { return gyro_file_ ? gyro_file_->axis_names.size() : 0; }

model::AxisCompensator ModelStore::compensator(std::string_view axis) const {
  if (!file_) return model::AxisCompensator{};
  const model::AxisModel* a = file_->find(axis);
  if (a == nullptr || !a->elm) return model::AxisCompensator{};
  // Aliasing constructor: the compensator shares ownership of the whole file.
  return model::AxisCompensator(std::shared_ptr<const model::ElmModel>(file_, &*a->elm));
}

model::GyroCompensator ModelStore::gyro_compensator() const {
  if (!gyro_file_) return model::GyroCompensator{};
  return model::GyroCompensator(
      std::shared_ptr<const model::GyroModel>(gyro_file_, &gyro_file_->model));
}

}  // namespace gyrogate::gateway
