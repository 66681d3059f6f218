// Writes the seed corpora of the fuzz targets into <dir>/<target>/seed-*: frames of the three
// presets made with protocol::FrameEncoder, TOML settings and layouts written by config::to_toml,
// a tiny model trained with model::training::train_elm, and Modbus TCP and RTU requests.
// Deterministic: run it again and the files come out the same.
//
//   gyrogate_fuzz_seeds tests/fuzz/corpus
//
// The annotated config/gyrogate.toml is copied as a settings seed as well. Files named crash-*
// or regression-* are left alone.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "config/settings.hpp"
#include "model/elm.hpp"
#include "model/model_file.hpp"
#include "model/training/dataset.hpp"
#include "model/training/elm_training.hpp"
#include "protocol/frame_encoder.hpp"
#include "protocol/frame_presets.hpp"
#include "protocol/modbus_adu.hpp"
#include "protocol/modbus_unlock.hpp"

namespace {

using namespace gyrogate;
using Bytes = std::vector<std::uint8_t>;

std::filesystem::path g_root;

void write(const std::string& target, const std::string& name, std::string_view bytes) {
  const std::filesystem::path dir = g_root / target;
  std::filesystem::create_directories(dir);
  std::ofstream out(dir / ("seed-" + name), std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    std::cerr << "cannot write " << (dir / name) << "\n";
    std::exit(1);
  }
}

void write(const std::string& target, const std::string& name, const Bytes& bytes) {
  write(target, name, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

protocol::GyroSample sample(int i) {
  protocol::GyroSample s;
  s.rate_x_dps = 0.5 * i - 1.25;
  s.rate_y_dps = -0.75 * i;
  s.rate_z_dps = 10.0 + i;
  s.temp_degC = 25 + i;
  s.counter = static_cast<std::uint32_t>(i);
  s.status = 0;
  s.latency_us = 100;
  return s;
}

// Control bytes of frame_decoder_check.hpp (split seed, piece size), then the stream.
Bytes decoder_input(std::uint8_t seed, std::uint8_t piece, const Bytes& stream) {
  Bytes out = {seed, static_cast<std::uint8_t>(seed ^ 0x5A), piece};
  out.insert(out.end(), stream.begin(), stream.end());
  return out;
}

void frame_decoder_seeds() {
  const protocol::FrameEncoder stim(protocol::stim300_rate_layout());
  const protocol::FrameEncoder stim_crlf(protocol::stim300_rate_layout(), true);
  const protocol::FrameEncoder kvh(protocol::kvh_dsp1760_layout());
  const protocol::FrameEncoder epson(protocol::epson_g370pdf1_burst_layout());

  Bytes s;
  for (int i = 0; i < 3; ++i) stim.append(sample(i), s);
  write("frame_decoder", "stim300", decoder_input(1, 3, s));

  s.clear();
  for (int i = 0; i < 3; ++i) stim_crlf.append(sample(i), s);
  s.insert(s.end(), {0x0D, 0x90, 0x00});  // half a suffix, then a false start
  stim.append(sample(3), s);
  write("frame_decoder", "stim300_suffix", decoder_input(2, 1, s));

  s.clear();
  for (int i = 0; i < 2; ++i) kvh.append(sample(i), s);
  write("frame_decoder", "kvh_dsp1760", decoder_input(3, 4, s));

  s.clear();
  for (int i = 0; i < 3; ++i) epson.append(sample(i), s);
  s[22 + 6] ^= 0x10;  // the second frame damaged
  write("frame_decoder", "epson_g370_damaged", decoder_input(4, 2, s));

  s = {0x00, 0xFE, 0x81, 0x80, 0x13};  // garbage with sync-like bytes
  stim.append(sample(5), s);
  s.push_back(0x55);
  kvh.append(sample(6), s);
  epson.append(sample(7), s);
  write("frame_decoder", "mixed", decoder_input(5, 5, s));
}

std::string layout_body(const protocol::FrameLayout& layout) {
  config::Settings settings;
  settings.frame.preset.clear();
  settings.frame.layout = layout;
  const std::string text = config::to_toml(settings);
  const std::string begin = "[frame.layout]\n";
  const std::size_t from = text.find(begin) + begin.size();
  const std::size_t to = text.find("\n[model]");
  return text.substr(from, to - from);
}

void frame_layout_seeds() {
  write("frame_layout", "stim300_rate", layout_body(protocol::stim300_rate_layout()));
  write("frame_layout", "kvh_dsp1760", layout_body(protocol::kvh_dsp1760_layout()));
  write("frame_layout", "epson_g370pdf1_burst",
        layout_body(protocol::epson_g370pdf1_burst_layout()));
  // Hand-written, with defaults left out: little-endian float32, a counter with a step.
  write("frame_layout", "minimal",
        "sync = [0xAA, 0x55]\nlength = 12\ntrailer = [0x0A]\n\n"
        "[frame.layout.checksum]\nkind = \"crc16_modbus\"\nbegin = 2\nend = 8\nposition = 9\n"
        "order = \"little\"\n\n"
        "[[frame.layout.fields]]\nname = \"x\"\nrole = \"rate_x\"\noffset = 2\n"
        "type = \"float32\"\norder = \"little\"\nscale = 0.5\nphysical_offset = -1.0\n\n"
        "[[frame.layout.fields]]\nname = \"n\"\nrole = \"counter\"\noffset = 6\n"
        "type = \"uint16\"\ncounter_modulus = 1000\ncounter_step = 2\n");
}

void settings_seeds() {
  std::ifstream annotated(std::filesystem::path(GYROGATE_SOURCE_DIR) / "config/gyrogate.toml",
                          std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(annotated)),
                         std::istreambuf_iterator<char>());
  write("settings", "gyrogate.toml", text);
  write("settings", "defaults.toml", config::to_toml(config::Settings{}));

  config::Settings s;
  s.serial.device = "/dev/ttyS1";
  s.serial.parity = config::Parity::kOdd;
  s.frame.preset = "kvh_dsp1760";
  s.model.path = "/var/lib/gyrogate/model.json";
  s.model.bias_trim_x_dps = -0.0125;
  s.can.interface = "vcan0";
  s.can.extended_ids = true;
  s.can.rate_id = 0x18FF0001;
  s.can.mode = config::CanTxMode::kSync;
  s.modbus.tcp_bind = "0.0.0.0";
  s.modbus.allow = {"192.168.1.20", "10.10.0.0/16"};
  s.modbus.rtu.device = "/dev/ttyUSB1";
  s.modbus.word_order = protocol::ModbusWordOrder::kCDAB;
  s.log.level = config::LogLevel::kDebug;
  write("settings", "kvh_rtu.toml", config::to_toml(s));

  config::Settings l;
  l.frame.preset.clear();
  l.frame.layout = protocol::epson_g370pdf1_burst_layout();
  write("settings", "epson_layout.toml", config::to_toml(l));
}

model::AxisModel tiny_axis(const std::string& name, const model::InputLayout& layout,
                           const model::training::ElmSpec& spec) {
  std::vector<double> raw, temp, reference;
  for (int i = 0; i < 40; ++i) {
    raw.push_back(-10.0 + 0.5 * i);
    temp.push_back(20.0 + 0.25 * i);
    reference.push_back(1.01 * raw.back() + 0.02 * (temp.back() - 25.0) + 0.1);
  }
  model::training::AxisSeries series;
  series.raw_dps = raw;
  series.temp_degC = temp;
  series.reference_dps = reference;
  const auto data = model::training::make_dataset(std::span(&series, 1), layout);
  const auto elm = model::training::train_elm(data.value(), layout, spec);
  if (!elm.ok()) {
    std::cerr << "training failed: " << elm.error().message() << "\n";
    std::exit(1);
  }
  model::AxisModel axis;
  axis.axis = name;
  axis.elm = elm.value();
  axis.training.method = "fuzz seed";
  axis.training.samples = raw.size();
  axis.training.convergence_mse_dps2 = {0.5, 0.25};
  axis.training.notes = "tiny model for tests/fuzz";
  return axis;
}

void model_file_seeds() {
  model::training::ElmSpec improved;
  improved.hidden_neurons = 3;
  improved.activation = model::Activation::improved(2.0, 0.5, 1.5);
  improved.seed = 7;
  model::AxisModelFile two;
  two.axes.push_back(tiny_axis("x", model::InputLayout{2, true}, improved));
  two.axes.push_back(model::AxisModel{"y", std::nullopt, {}});
  write("model_file", "improved_and_bypass.json", model::to_json(two));

  model::training::ElmSpec sigmoid;
  sigmoid.hidden_neurons = 2;
  sigmoid.residual = true;
  sigmoid.ridge = 1e-3;
  sigmoid.output_bias = false;
  model::AxisModelFile one;
  one.axes.push_back(tiny_axis("x", model::InputLayout{1, false}, sigmoid));
  write("model_file", "sigmoid_residual.json", model::to_json(one));

  // Schema 2: a three-axis gyro model whose x residual takes y's rate, an acceleration and the
  // temperature rate.
  model::GyroModelFile gyro;
  gyro.axis_names = {"x", "y", "z"};
  gyro.model.linear = model::LinearStage::identity(3);
  // With the linear stage's acceleration sensitivity (H and f0, optional keys).
  gyro.model.linear.acc_sensitivity_dps_per_g = {
      {{-0.1, 0.04, 0.0}, {0.0, -0.09, 0.0}, {0.0, 0.0, -0.08}}};
  gyro.model.linear.acc_reference_g = {0.0, 0.0, 1.0};
  model::ResidualElm r;
  r.inputs.rate_taps = {0, 1, 0};
  r.inputs.temperature_rate = true;
  r.inputs.acceleration = {false, false, true};
  model::training::Dataset d;
  d.inputs.resize(40, r.inputs.dimension());
  d.targets.resize(40);
  for (int i = 0; i < 40; ++i) {
    d.inputs.row(i) << i - 20.0, 0.1 * (i % 7) - 0.3, 1.0 + 0.01 * i;
    d.targets(i) = 0.01 * d.inputs(i, 2);
  }
  model::training::ElmSpec spec;
  spec.hidden_neurons = 3;
  spec.activation = model::Activation::improved(1.0, 0.0, 1.0);
  r.elm = model::training::train_elm(d, r.inputs.flat_layout(), spec).value();
  gyro.model.residual[0] = r;
  gyro.model.envelope.axes = 3;
  gyro.model.envelope.rate_range_dps = {model::SeenRange{-20, 20}, model::SeenRange{-20, 19},
                                        model::SeenRange{-1, 1}};
  gyro.model.envelope.has_temp_rate = true;
  gyro.model.envelope.temp_rate_range_degC_per_min = {-0.3, 0.3};
  gyro.model.envelope.has_acceleration = true;
  gyro.model.envelope.acc_range_g = {model::SeenRange{0, 0}, model::SeenRange{0, 0},
                                     model::SeenRange{1.0, 1.39}};
  gyro.training.method = "ours-v2";
  gyro.training.samples = 40;
  gyro.training.notes = "tiny schema-2 model for tests/fuzz";
  write("model_file", "gyro_acceleration_inputs.json", model::to_json(gyro));
}

// Modbus seeds: flags (modbus_request_check.hpp), seconds per request, then the bytes.
Bytes modbus_input(std::uint8_t flags, std::uint8_t seconds, const std::vector<Bytes>& adus) {
  Bytes out = {flags, seconds};
  for (const Bytes& a : adus) out.insert(out.end(), a.begin(), a.end());
  return out;
}

Bytes tcp(std::uint16_t transaction, const Bytes& pdu) {
  const auto length = static_cast<std::uint16_t>(pdu.size() + 1);
  Bytes adu = {
      static_cast<std::uint8_t>(transaction >> 8), static_cast<std::uint8_t>(transaction), 0, 0,
      static_cast<std::uint8_t>(length >> 8),      static_cast<std::uint8_t>(length),      1};
  adu.insert(adu.end(), pdu.begin(), pdu.end());
  return adu;
}

Bytes rtu(std::uint8_t address, const Bytes& pdu) {
  Bytes adu = {address};
  adu.insert(adu.end(), pdu.begin(), pdu.end());
  const auto crc = protocol::modbus_rtu_crc_bytes(adu);
  adu.insert(adu.end(), crc.begin(), crc.end());
  return adu;
}

void modbus_request_seeds() {
  const Bytes read_input = {0x04, 0x00, 0x00, 0x00, 0x38};    // all 56 input registers
  const Bytes read_holding = {0x03, 0x00, 0x00, 0x00, 0x16};  // all 22 holding registers
  const Bytes unlock = {0x06, 0x00, 0x00, 0xC0, 0xDE};
  const Bytes decimation = {0x06, 0x00, 0x04, 0x00, 0x05};
  // compensation 0, can_mode 1, decimation 20 (registers 2..4)
  const Bytes block = {0x10, 0x00, 0x02, 0x00, 0x03, 0x06, 0x00, 0x00, 0x00, 0x01, 0x00, 0x14};
  // rate_id = 0x182 (registers 12..13, ABCD)
  const Bytes rate_id = {0x10, 0x00, 0x0C, 0x00, 0x02, 0x04, 0x00, 0x00, 0x01, 0x82};
  const Bytes locked_write = {0x06, 0x00, 0x05, 0x00, 0x00};
  const Bytes unknown = {0x2B, 0x0E, 0x01, 0x00};  // read device identification

  write("modbus_request", "tcp_reads",
        modbus_input(0x00, 1, {tcp(1, read_input), tcp(2, read_holding)}));
  write("modbus_request", "tcp_unlock_writes",
        modbus_input(0x10, 5,
                     {tcp(1, unlock), tcp(2, decimation), tcp(3, block), tcp(4, rate_id),
                      tcp(5, read_holding)}));
  write("modbus_request", "tcp_locked_unknown",
        modbus_input(0x20, 30, {tcp(7, locked_write), tcp(8, unknown)}));
  write("modbus_request", "rtu_reads",
        modbus_input(0x01, 1, {rtu(1, read_input), rtu(1, read_holding)}));
  write(
      "modbus_request", "rtu_unlock_writes",
      modbus_input(0x31, 2, {rtu(1, unlock), rtu(1, block), rtu(0, decimation), rtu(1, rate_id)}));
  Bytes noisy = {0x00, 0x7F};  // noise before the frames
  const Bytes w = rtu(1, locked_write);
  noisy.insert(noisy.end(), w.begin(), w.end());
  const Bytes u = rtu(1, unknown);
  noisy.insert(noisy.end(), u.begin(), u.end());
  const Bytes other = rtu(2, read_input);  // another unit's
  noisy.insert(noisy.end(), other.begin(), other.end());
  write("modbus_request", "rtu_noise_unknown_other_unit", modbus_input(0x47, 61, {noisy}));
}

// CANopen NMT seeds (canopen_nmt_check.hpp): node id, then frames (id byte, length byte, data).
void canopen_nmt_seeds() {
  // node 5: start, stop, enter pre-operational, start for all, reset communication, reset node
  write("canopen_nmt", "commands",
        {0x04, 0x00, 0x02, 0x01, 0x05, 0x00, 0x02, 0x02, 0x05, 0x00, 0x02, 0x80, 0x05,
         0x00, 0x02, 0x01, 0x00, 0x00, 0x02, 0x82, 0x05, 0x00, 0x02, 0x81, 0x00});
  // another node's, a 3-byte frame, an extended id 0, a heartbeat id
  write("canopen_nmt", "ignored",
        {0x04, 0x00, 0x02, 0x01, 0x06, 0x00, 0x03, 0x01, 0x05, 0x00, 0x01, 0x02, 0x01, 0x05, 0x0A,
         0x81, 0x7F});
}

// CANopen SDO seeds (canopen_sdo_check.hpp): requests, each a length byte and the bytes.
void canopen_sdo_seeds() {
  const Bytes read_1000 = {0x08, 0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0};
  const Bytes read_1018_1 = {0x08, 0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0};
  const Bytes read_1008 = {0x08, 0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0};
  const Bytes seg0 = {0x08, 0x60, 0, 0, 0, 0, 0, 0, 0};
  const Bytes seg1 = {0x08, 0x70, 0, 0, 0, 0, 0, 0, 0};
  const Bytes write_1017 = {0x08, 0x2B, 0x17, 0x10, 0x00, 0xF4, 0x01, 0, 0};
  const Bytes write_ro = {0x08, 0x23, 0x18, 0x10, 0x01, 1, 2, 3, 4};
  const Bytes write_tt = {0x08, 0x2F, 0x00, 0x18, 0x02, 0x01, 0, 0, 0};
  const Bytes abort = {0x08, 0x80, 0x08, 0x10, 0x00, 0, 0, 0, 0x08};
  const Bytes block = {0x08, 0xC0, 0x17, 0x10, 0x00, 0, 0, 0, 0};
  Bytes all;
  for (const Bytes* b : {&read_1000, &read_1018_1, &read_1008, &seg0, &seg1, &write_1017, &write_ro,
                         &write_tt, &read_1008, &seg0, &abort, &block, &seg1}) {
    all.insert(all.end(), b->begin(), b->end());
  }
  write("canopen_sdo", "requests", all);
  write("canopen_sdo", "short", {0x04, 0x40, 0x00, 0x10, 0x00});
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: gyrogate_fuzz_seeds CORPUS_DIR (tests/fuzz/corpus)\n";
    return 2;
  }
  g_root = argv[1];
  frame_decoder_seeds();
  frame_layout_seeds();
  settings_seeds();
  model_file_seeds();
  modbus_request_seeds();
  canopen_nmt_seeds();
  canopen_sdo_seeds();
  return 0;
}
