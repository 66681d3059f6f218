// Keeps docs/configuration.md true of the settings loader: every key the loader accepts has a row
// in the table of its section, and every key in those tables is accepted by the loader.
//
// The loader checks its keys inline (config/settings_read.cpp), so the list of keys is derived
// through the config library's public API: the TOML that to_toml() writes for the default settings
// and for settings with every optional part set (a declarative frame layout with a checksum and
// with status and counter fields), parsed with toml++. Every table of that output is a section
// ("serial", "frame.layout", "frame.layout.fields", ...); its keys are the values that are not
// tables themselves. The derived list is checked against the loader's own list too (the
// "known keys here" of its unknown-key error), so a key the writer forgot cannot escape.
//
// The document: a Markdown heading that contains `[section]` or `[[section]]` opens that
// section; the first cell of a table row under it, written `key`, is a documented key. Any other
// heading closes the section (its tables are not key tables).
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <toml++/toml.h>

#include "config/settings.hpp"
#include "protocol/frame_presets.hpp"

namespace {

using gyrogate::config::load_settings;
using gyrogate::config::Settings;
using gyrogate::config::to_toml;

using KeysBySection = std::map<std::string, std::set<std::string>>;

// A value's TOML text (strings quoted, arrays bracketed), as toml++ prints it.
std::string value_text(const toml::node& node) {
  std::ostringstream out;
  node.visit([&](const auto& v) {
    if constexpr (toml::is_table<decltype(v)>) {
      out << "{}";
    } else {
      out << v;
    }
  });
  return out.str();
}

bool is_array_of_tables(const toml::node& node) {
  return node.is_array() && node.as_array()->is_array_of_tables();
}

// Leaf keys (with a sample value) of every table under `table`, by section path; sub-table names
// of each section in `children`.
void collect(const toml::table& table, const std::string& path,
             std::map<std::string, std::map<std::string, std::string>>& keys,
             KeysBySection& children) {
  for (auto&& [key, node] : table) {
    const std::string name(key.str());
    const std::string child = path.empty() ? name : path + "." + name;
    if (node.is_table()) {
      children[path].insert(name);
      keys[child];  // a section even when empty
      collect(*node.as_table(), child, keys, children);
    } else if (is_array_of_tables(node)) {
      children[path].insert(name);
      keys[child];
      for (const toml::node& element : *node.as_array()) {
        collect(*element.as_table(), child, keys, children);
      }
    } else {
      keys[path].emplace(name, value_text(node));
    }
  }
}

// Settings with every optional part set: the STIM300 0xA7 preset as a declarative layout
// (checksum, six status fields with their OK rules, three temperature fields, counter field with
// a modulus, fields of role other with scales), an allow-list, an RTU port.
Settings full_settings() {
  Settings s;
  s.frame.preset.clear();
  s.frame.layout = gyrogate::protocol::find_frame_preset("stim300_rate_acc_incl_temp");
  s.modbus.allow = {"192.168.1.20", "10.10.0.0/16"};
  s.modbus.rtu.device = "/dev/ttyUSB1";
  s.model.path = "/var/lib/gyrogate/model.json";
  s.record.path = "/var/lib/gyrogate/run.csv";
  return s;
}

struct WriterKeys {
  // section -> key -> a value the writer wrote for it
  std::map<std::string, std::map<std::string, std::string>> keys;
  KeysBySection children;  // section -> names of its sub-tables
};

WriterKeys writer_keys() {
  WriterKeys w;
  for (const Settings& s : {Settings{}, full_settings()}) {
    const std::string text = to_toml(s);
    const toml::table root = toml::parse(std::string_view(text), std::string_view("to_toml"));
    collect(root, "", w.keys, w.children);
  }
  return w;
}

std::string read_doc() {
  const std::string path = std::string(GYROGATE_SOURCE_DIR) + "/docs/configuration.md";
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << "cannot open " << path;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The section a heading names: the text between "[" (or "[[") and "]" (or "]]"), or "".
std::string heading_section(std::string_view line) {
  const std::size_t open = line.find('[');
  if (open == std::string_view::npos) return "";
  std::size_t begin = open + 1;
  if (begin < line.size() && line[begin] == '[') ++begin;
  const std::size_t close = line.find(']', begin);
  if (close == std::string_view::npos) return "";
  return std::string(line.substr(begin, close - begin));
}

// section -> keys written `key` in the first cell of a table row of that section.
KeysBySection doc_keys(const std::string& doc) {
  KeysBySection out;
  std::istringstream lines(doc);
  std::string line;
  std::string section;
  bool in_code = false;
  while (std::getline(lines, line)) {
    if (line.rfind("```", 0) == 0) in_code = !in_code;
    if (in_code) continue;
    if (line.rfind('#', 0) == 0) {
      section = heading_section(line);
      if (!section.empty()) out[section];
      continue;
    }
    if (section.empty() || line.rfind('|', 0) != 0) continue;
    const std::size_t end = line.find('|', 1);
    if (end == std::string::npos) continue;
    std::string cell = line.substr(1, end - 1);
    const std::size_t a = cell.find_first_not_of(' ');
    const std::size_t b = cell.find_last_not_of(' ');
    if (a == std::string::npos) continue;
    cell = cell.substr(a, b - a + 1);
    if (cell.size() > 2 && cell.front() == '`' && cell.back() == '`') {
      out[section].insert(cell.substr(1, cell.size() - 2));
    }
  }
  return out;
}

// A TOML text that sets `key` = `value` in `section`, inside the least context the loader needs
// to reach that table's key check (the layout's required keys, except the one being set).
std::string snippet(const std::string& section, const std::string& key, const std::string& value) {
  const auto layout_base = [&](bool with_fields) {
    std::string t = "[frame.layout]\n";
    if (!(section == "frame.layout" && key == "sync")) t += "sync = [0x90]\n";
    if (!(section == "frame.layout" && key == "length")) t += "length = 18\n";
    if (with_fields && !(section == "frame.layout" && key == "fields")) t += "fields = []\n";
    return t;
  };
  const std::string line = key + " = " + value + "\n";
  if (section == "frame.layout") return layout_base(true) + line;
  if (section == "frame.layout.checksum") {
    return layout_base(true) + "[frame.layout.checksum]\n" + line;
  }
  if (section == "frame.layout.fields") {
    return layout_base(false) + "[[frame.layout.fields]]\n" + line;
  }
  return "[" + section + "]\n" + line;
}

// The loader's verdict on `key` in `section`: the error text when it says "unknown key", else "".
std::string unknown_key_error(const std::string& section, const std::string& key,
                              const std::string& value) {
  const std::string text = snippet(section, key, value);
  const auto loaded = load_settings(text, "probe.toml");
  if (loaded.ok()) return "";
  const std::string what = loaded.error().what;
  if (what.rfind("unknown key", 0) == 0) return loaded.error().message();
  return "";
}

// The loader's own list of the keys of `section`, from its unknown-key message.
std::set<std::string> loader_known_keys(const std::string& section) {
  const auto loaded = load_settings(snippet(section, "zz_not_a_key", "1"), "probe.toml");
  EXPECT_FALSE(loaded.ok()) << section;
  if (loaded.ok()) return {};
  const std::string what = loaded.error().what;
  const std::string_view prefix = "unknown key (known keys here: ";
  EXPECT_EQ(what.rfind(prefix, 0), 0U) << section << ": " << loaded.error().message();
  std::set<std::string> out;
  if (what.rfind(prefix, 0) != 0 || what.back() != ')') return out;
  std::istringstream list(what.substr(prefix.size(), what.size() - prefix.size() - 1));
  std::string name;
  while (std::getline(list, name, ',')) {
    const std::size_t a = name.find_first_not_of(' ');
    if (a != std::string::npos) out.insert(name.substr(a));
  }
  return out;
}

TEST(ConfigurationDoc, WriterOutputCoversEveryKeyTheLoaderKnows) {
  const WriterKeys w = writer_keys();
  ASSERT_FALSE(w.keys.empty());
  for (const auto& [section, keys] : w.keys) {
    std::set<std::string> written;
    for (const auto& [key, value] : keys) written.insert(key);
    if (const auto it = w.children.find(section); it != w.children.end()) {
      written.insert(it->second.begin(), it->second.end());
    }
    if (section.empty()) continue;  // the root: checked below
    EXPECT_EQ(written, loader_known_keys(section)) << "section [" << section << "]";
  }
  // The root holds only tables.
  const auto root = w.keys.find("");
  EXPECT_TRUE(root == w.keys.end() || root->second.empty());
  const auto load_root = load_settings("zz_not_a_key = 1\n", "probe.toml");
  ASSERT_FALSE(load_root.ok());
  EXPECT_NE(load_root.error().what.find("serial, frame, model, can, modbus, record, log, identity"),
            std::string::npos)
      << load_root.error().message();
  EXPECT_EQ(w.children.at(""), (std::set<std::string>{"serial", "frame", "model", "can", "modbus",
                                                      "record", "log", "identity"}));
}

TEST(ConfigurationDoc, EveryAcceptedKeyHasARowInItsSection) {
  const WriterKeys w = writer_keys();
  const KeysBySection doc = doc_keys(read_doc());
  std::size_t checked = 0;
  for (const auto& [section, keys] : w.keys) {
    if (section.empty()) continue;
    const auto it = doc.find(section);
    ASSERT_NE(it, doc.end()) << "docs/configuration.md has no heading with [" << section << "]";
    for (const auto& [key, value] : keys) {
      ++checked;
      EXPECT_TRUE(it->second.count(key) == 1) << "docs/configuration.md: section [" << section
                                              << "] has no table row for `" << key << "`";
    }
  }
  EXPECT_GE(checked, 50U);  // serial 5, frame 1, layout 5, checksum 6, fields 11, model 4, ...
}

TEST(ConfigurationDoc, EveryDocumentedKeyIsAcceptedByTheLoader) {
  const WriterKeys w = writer_keys();
  const KeysBySection doc = doc_keys(read_doc());
  std::size_t checked = 0;
  for (const auto& [section, keys] : doc) {
    for (const std::string& key : keys) {
      ++checked;
      std::string value = "1";
      if (const auto s = w.keys.find(section); s != w.keys.end()) {
        if (const auto k = s->second.find(key); k != s->second.end()) value = k->second;
      }
      EXPECT_EQ(unknown_key_error(section, key, value), "")
          << "docs/configuration.md documents `" << key << "` in [" << section
          << "], which the loader does not accept";
      EXPECT_TRUE(w.keys.count(section) == 1 && w.keys.at(section).count(key) == 1)
          << "docs/configuration.md documents `" << key << "` in [" << section
          << "], which to_toml() never writes";
    }
  }
  EXPECT_GE(checked, 50U);
}

// The probe itself: a key the loader does not know is reported as unknown in every section.
TEST(ConfigurationDoc, ProbeSeesUnknownKeysInEverySection) {
  for (const std::string section :
       {"serial", "frame", "frame.layout", "frame.layout.checksum", "frame.layout.fields", "model",
        "can", "modbus", "record", "log"}) {
    EXPECT_NE(unknown_key_error(section, "zz_not_a_key", "1"), "") << section;
  }
}

// Simple sections load with each documented key set to the value the writer wrote for it.
TEST(ConfigurationDoc, DocumentedKeysOfPlainSectionsLoadWithTheWrittenValue) {
  const WriterKeys w = writer_keys();
  const KeysBySection doc = doc_keys(read_doc());
  for (const std::string section : {"serial", "frame", "model", "can", "modbus", "record", "log"}) {
    ASSERT_TRUE(doc.count(section) == 1) << section;
    for (const std::string& key : doc.at(section)) {
      const auto& values = w.keys.at(section);
      const auto k = values.find(key);
      if (k == values.end()) continue;  // reported by EveryDocumentedKeyIsAcceptedByTheLoader
      const std::string text = snippet(section, key, k->second);
      const auto loaded = load_settings(text, "probe.toml");
      EXPECT_TRUE(loaded.ok()) << text << (loaded.ok() ? "" : loaded.error().message());
    }
  }
}

}  // namespace
