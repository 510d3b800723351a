// Configurations: presets, files, validation and fields by their declared keys
// (VisitConfigFields), so Python sees exactly the keys, bounds and messages of the files.
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <string>
#include <type_traits>
#include <vector>

#include "bindings.h"
#include "phri/config/config_io.h"
#include "phri/config/controller_config.h"
#include "phri/config/presets.h"

namespace phri::python {
namespace {

template <class T>
constexpr const char* TypeName() {
  if constexpr (std::is_same_v<T, bool>) return "bool";
  if constexpr (std::is_same_v<T, int>) return "int";
  if constexpr (std::is_same_v<T, double>) return "float";
  return "[float, float]";
}

[[noreturn]] void UnknownKey(const std::string& key) {
  throw py::key_error("unknown configuration key '" + key +
                      "' (Config.keys() lists them; docs/config.md describes them)");
}

py::object GetField(ControllerConfig& config, const std::string& key) {
  py::object value;
  VisitConfigFields(config, [&](const char* k, auto& field, auto&&...) {
    if (!value && key == k) value = py::cast(field);
  });
  if (!value) UnknownKey(key);
  return value;
}

// Strict as the files are: a bool only for a bool, an int only for an int (a float would be
// truncated), a number (not a bool) for a float, two numbers for a pair.
double Number(const py::handle& value, const std::string& key) {
  if (py::isinstance<py::bool_>(value) || py::isinstance<py::str>(value) ||
      !py::hasattr(value, "__float__")) {
    throw py::value_error(key + ": expected a number, got " +
                          py::cast<std::string>(py::repr(value)));
  }
  return value.cast<double>();
}

void SetField(ControllerConfig& config, const std::string& key, const py::handle& value) {
  bool found = false;
  VisitConfigFields(config, [&](const char* k, auto& field, auto&&...) {
    if (found || key != k) return;
    found = true;
    using T = std::decay_t<decltype(field)>;
    if constexpr (std::is_same_v<T, bool>) {
      if (!py::isinstance<py::bool_>(value)) throw py::value_error(key + ": expected True/False");
      field = value.cast<bool>();
    } else if constexpr (std::is_same_v<T, int>) {
      if (py::isinstance<py::bool_>(value) || !PyIndex_Check(value.ptr())) {
        throw py::value_error(key + ": expected an integer");
      }
      field = value.cast<int>();
    } else if constexpr (std::is_same_v<T, double>) {
      field = Number(value, key);
    } else {
      if (!py::isinstance<py::sequence>(value) || py::isinstance<py::str>(value) ||
          py::len(value) != 2) {
        throw py::value_error(key + ": expected two numbers [u, omega]");
      }
      const py::sequence pair = py::reinterpret_borrow<py::sequence>(value);
      field = {Number(pair[0], key), Number(pair[1], key)};
    }
  });
  if (!found) UnknownKey(key);
}

std::vector<std::string> Keys() {
  ControllerConfig config;
  std::vector<std::string> keys;
  VisitConfigFields(config, [&](const char* k, auto&&...) { keys.emplace_back(k); });
  return keys;
}

py::list Fields() {
  ControllerConfig config;
  py::list fields;
  VisitConfigFields(config, [&](const char* key, auto& field, const auto& fallback, auto lo,
                                auto hi, const char* unit, const char* description) {
    py::dict d;
    d["key"] = key;
    d["type"] = TypeName<std::decay_t<decltype(field)>>();
    d["default"] = py::cast(fallback);
    d["min"] = static_cast<double>(lo);
    d["max"] = static_cast<double>(hi);
    d["unit"] = unit;
    d["description"] = description;
    fields.append(std::move(d));
  });
  return fields;
}

std::vector<std::string> ProblemMessages(const ControllerConfig& config) {
  std::vector<std::string> messages;
  for (const ConfigProblem& p : FindConfigProblems(config)) messages.push_back(p.message);
  return messages;
}

ControllerConfig ParseText(const std::string& text, const std::string& format,
                           const std::string& source, const std::string& node) {
  if (format == "yaml") return ParseConfigYaml(text, source, node);
  if (format == "json") return ParseConfigJson(text, source, node);
  throw py::value_error("format: expected 'yaml' or 'json', got '" + format + "'");
}

}  // namespace

void RegisterConfig(py::module_& m) {
  py::class_<ControllerConfig> config(m, "Config", R"doc(
A controller configuration (the fields of docs/config.md), edited by the dotted keys of the
ROS 2 parameter file: ``c["human.mass"] = 0.2``. Values are checked for type when set, and for
bounds and the cross-field rules by ``validate()``, ``save()`` and ``Controller``.
Config() holds the defaults; ``phri.preset("paper")`` the paper's values.)doc");
  config.def(py::init<>())
      .def("copy", [](const ControllerConfig& c) { return c; })
      .def("__copy__", [](const ControllerConfig& c) { return c; })
      .def("__deepcopy__", [](const ControllerConfig& c, py::dict) { return c; })
      .def("__eq__", [](const ControllerConfig& a, const ControllerConfig& b) { return a == b; })
      .def_static("keys", &Keys, "Every key, in declaration order (the order of the files).")
      .def_static("fields", &Fields,
                  "Every field: key, type, default, min, max, unit and description.")
      .def("__getitem__", &GetField, py::arg("key"))
      .def("__setitem__", &SetField, py::arg("key"), py::arg("value"))
      .def("__contains__",
           [](const ControllerConfig&, const std::string& key) {
             const std::vector<std::string> keys = Keys();
             return std::find(keys.begin(), keys.end(), key) != keys.end();
           })
      .def("__iter__", [](const ControllerConfig&) { return py::iter(py::cast(Keys())); })
      .def("__len__", [](const ControllerConfig&) { return Keys().size(); })
      .def(
          "to_dict",
          [](ControllerConfig& c) {
            py::dict d;
            for (const std::string& key : Keys()) d[py::str(key)] = GetField(c, key);
            return d;
          },
          "{key: value} for every field (flat dotted keys).")
      .def(
          "update",
          [](ControllerConfig& c, const py::dict& values) {
            ControllerConfig edited = c;  // all or nothing
            for (const auto& [key, value] : values) {
              SetField(edited, py::cast<std::string>(key), value);
            }
            c = edited;
          },
          py::arg("values"), "Sets several keys at once; on an error none is changed.")
      .def_property(
          "phi",
          [](const ControllerConfig& c) {
            return py::array_t<double>(RobotParams::kSize, c.robot.phi.data());
          },
          [](ControllerConfig& c, const py::handle& values) {
            const std::vector<double> phi = ToVector(values, "phi");
            if (phi.size() != RobotParams::kSize) {
              throw py::value_error("phi: expected 6 values phi1..phi6, got " +
                                    std::to_string(phi.size()));
            }
            std::copy(phi.begin(), phi.end(), c.robot.phi.begin());
          },
          "robot.phi1..phi6 as an array (a copy).")
      .def("problems", &ProblemMessages,
           "Every violated rule (bounds, cross-field rules), one message each; [] when valid.")
      .def("is_valid", [](const ControllerConfig& c) { return ValidateConfig(c, nullptr); })
      .def(
          "validate",
          [](const ControllerConfig& c) {
            std::string errors;
            if (!ValidateConfig(c, &errors)) throw py::value_error(errors);
          },
          "Raises ValueError with every problem, one per line.")
      .def("to_yaml", &ConfigToYaml, py::arg("header") = "", py::arg("node") = kConfigNodeName,
           "The ROS 2 parameter file text (no validation); `header` becomes a # comment; "
           "`node` is the node key the values are written under (e.g. '/robot1/phri_controller').")
      .def("to_json", &ConfigToJson, py::arg("node") = kConfigNodeName)
      .def(
          "save",
          [](const ControllerConfig& c, const std::string& path, const std::string& header,
             const std::string& node) { SaveConfigFile(path, c, header, node); },
          py::arg("path"), py::arg("header") = "", py::arg("node") = kConfigNodeName,
          "Validates, then writes atomically: JSON for .json, else ROS 2 YAML.")
      .def(
          "apply_overlay",
          [](ControllerConfig& c, const std::string& path, const std::string& node) {
            std::vector<std::string> keys;
            ApplyConfigOverlay(c, path, &keys, node);
            return keys;
          },
          py::arg("path"), py::arg("node") = kConfigNodeName,
          "Applies a partial file over this configuration; returns the keys it set.")
      .def(
          "apply_overlay_text",
          [](ControllerConfig& c, const std::string& text, const std::string& format,
             const std::string& source, const std::string& node) {
            if (format == "yaml") {
              ApplyConfigOverlayYaml(c, text, source, node);
            } else if (format == "json") {
              ApplyConfigOverlayJson(c, text, source, node);
            } else {
              throw py::value_error("format: expected 'yaml' or 'json', got '" + format + "'");
            }
          },
          py::arg("text"), py::arg("format") = "yaml", py::arg("source") = "<string>",
          py::arg("node") = kConfigNodeName)
      .def("__repr__", [](const ControllerConfig& c) {
        std::string phi;
        for (double v : c.robot.phi) phi += (phi.empty() ? "" : ", ") + std::to_string(v);
        return "<phri.Config phi=[" + phi + "] M_h=" + std::to_string(c.human.mass) +
               " D_h=" + std::to_string(c.human.damping) + ">";
      });

  m.def("preset_names", &PresetNames);
  m.def("preset", &PresetByName, py::arg("name") = "paper",
        "A shipped configuration, e.g. 'paper' (ValueError listing the names otherwise).");
  m.def(
      "load_config",
      [](const std::string& path, const std::string& node) { return LoadConfigFile(path, node); },
      py::arg("path"), py::arg("node") = kConfigNodeName,
      "Loads a complete configuration file (.yaml/.yml/.json), strictly, for the node key `node` "
      "(matched as ROS 2 matches it: '/**', wildcards, namespaces).");
  m.def("parse_config", &ParseText, py::arg("text"), py::arg("format") = "yaml",
        py::arg("source") = "<string>", py::arg("node") = kConfigNodeName);
  m.def(
      "validate_config",
      [](const std::string& path, bool partial, const std::string& base, const std::string& node) {
        try {
          if (partial) {
            ControllerConfig overlaid = PresetByName(base);
            ApplyConfigOverlay(overlaid, path, nullptr, node);
          } else {
            LoadConfigFile(path, node);
          }
        } catch (const ConfigError& e) {
          return e.problems();
        }
        return std::vector<std::string>{};
      },
      py::arg("path"), py::arg("partial") = false, py::arg("base") = "paper",
      py::arg("node") = kConfigNodeName,
      "The problems of a file, one message each, as `phri config validate` prints them; [] "
      "when valid. partial: the file is an overlay over the preset `base`.");
  m.def("config_docs", &ConfigDocsMarkdown, "The markdown of docs/config.md.");
}

}  // namespace phri::python
