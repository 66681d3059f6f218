#include "calib/evaluation/heldout_baselines.hpp"

#include <memory>
#include <string>
#include <utility>

#include "calib/baselines/kalman_filter.hpp"
#include "calib/baselines/wavelet_denoise.hpp"

namespace gyrogate::calib {

namespace {

using Outputs = std::vector<std::vector<double>>;

// One axis of the calibration run, every decimation-th row.
struct DecimatedAxis {
  std::vector<double> raw, ref, temp;
};

DecimatedAxis decimate(const protocol::Recording& r, std::size_t axis, std::size_t step) {
  DecimatedAxis d;
  for (std::size_t i = 0; i < r.size(); i += step) {
    d.raw.push_back(r.raw_dps(axis)[i]);
    d.ref.push_back(r.ref_dps(axis)[i]);
    d.temp.push_back(r.temp_degC.empty() ? 0.0 : r.temp_degC[i]);
  }
  return d;
}

Expected<HeldOutMethod> trained_elm(Method method, const protocol::Recording& calibration,
                                    const BaselineOptions& o) {
  auto models = std::make_shared<std::vector<model::AxisModel>>();
  for (std::size_t a = 0; a < calibration.axis_count(); ++a) {
    const DecimatedAxis d = decimate(calibration, a, o.decimation);
    const model::training::AxisSeries series{d.raw, d.temp, d.ref};
    auto report = train_method(method, std::span(&series, 1), o.experiment);
    if (!report) {
      return Error{std::string(to_string(method)) + " axis " + std::string(axis_name(a)),
                   report.error().message()};
    }
    model::AxisModel m;
    m.axis = std::string(axis_name(a));
    m.elm = std::move(report).value().model;
    models->push_back(std::move(m));
  }
  return HeldOutMethod{
      std::string(to_string(method)), [models](const protocol::Recording& r) -> Expected<Outputs> {
        if (r.axis_count() != models->size()) {
          return Error{"recording", "has " + std::to_string(r.axis_count()) +
                                        " axes, the calibration run " +
                                        std::to_string(models->size())};
        }
        Outputs out;
        for (std::size_t a = 0; a < r.axis_count(); ++a) {
          out.push_back(compensate_series((*models)[a], r.raw_dps(a), r.temp_degC));
        }
        return out;
      }};
}

}  // namespace

Expected<std::vector<HeldOutMethod>> tuned_baselines(const protocol::Recording& calibration,
                                                     const BaselineOptions& options) {
  if (!calibration.has_reference) {
    return Error{"calibration run", "has no reference columns"};
  }
  if (options.decimation == 0) return Error{"decimation", "must be at least 1"};
  std::vector<HeldOutMethod> methods;
  for (const Method m : {Method::kImprovedElm, Method::kStandardElm}) {
    auto method = trained_elm(m, calibration, options);
    if (!method) return method.error();
    methods.push_back(std::move(method).value());
  }
  auto noise = std::make_shared<std::vector<KalmanNoise>>();
  for (std::size_t a = 0; a < calibration.axis_count(); ++a) {
    auto tuning = tune_kalman(calibration.raw_dps(a), calibration.ref_dps(a));
    if (!tuning) {
      return Error{"Kalman axis " + std::string(axis_name(a)), tuning.error().message()};
    }
    noise->push_back(tuning.value().noise);
  }
  methods.push_back({std::string(to_string(Method::kKalman)),
                     [noise](const protocol::Recording& r) -> Expected<Outputs> {
                       Outputs out;
                       for (std::size_t a = 0; a < r.axis_count(); ++a) {
                         auto f = kalman_filter_series(r.raw_dps(a),
                                                       (*noise)[std::min(a, noise->size() - 1)]);
                         if (!f) return f.error();
                         out.push_back(std::move(f).value());
                       }
                       return out;
                     }});
  methods.push_back({std::string(to_string(Method::kWavelet)),
                     [](const protocol::Recording& r) -> Expected<Outputs> {
                       Outputs out;
                       for (std::size_t a = 0; a < r.axis_count(); ++a) {
                         auto w = wavelet_denoise(r.raw_dps(a));
                         if (!w) return w.error();
                         out.push_back(std::move(w).value().signal_dps);
                       }
                       return out;
                     }});
  return methods;
}

}  // namespace gyrogate::calib
