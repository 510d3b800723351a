// The body shared by the YAML and the JSON config fuzz targets. Contract (config_io.h): a parse
// either throws ConfigError or returns a configuration that passes ValidateConfig, builds a
// Controller, and survives a save → load round trip in both formats unchanged; an overlay that
// fails leaves its base unchanged.
#pragma once

#include <exception>
#include <string>

#include "fuzz_common.h"
#include "phri/config/config_io.h"
#include "phri/config/controller_config.h"
#include "phri/control/controller.h"

namespace phri::fuzz {

// The node key is part of the readers' signatures; the fuzz targets read for the default node.
using ParseFn = ControllerConfig (*)(const std::string&, const std::string&, const std::string&);
using OverlayFn = void (*)(ControllerConfig&, const std::string&, const std::string&,
                           const std::string&);

inline void CheckAccepted(const ControllerConfig& config) {
  std::string errors;
  if (!ValidateConfig(config, &errors)) Fail("an accepted configuration fails validation:", errors);
  try {
    const Controller controller(config);
  } catch (const std::exception& e) {
    Fail("an accepted configuration cannot build a controller:", e.what());
  }
  try {
    if (!(ParseConfigYaml(ConfigToYaml(config), "round-trip.yaml") == config)) {
      Fail("YAML round trip changed the configuration");
    }
    if (!(ParseConfigJson(ConfigToJson(config), "round-trip.json") == config)) {
      Fail("JSON round trip changed the configuration");
    }
  } catch (const std::exception& e) {
    Fail("an accepted configuration does not read back:", e.what());
  }
}

inline void FuzzConfigText(const std::string& text, const char* source, ParseFn parse,
                           OverlayFn overlay) {
  try {
    CheckAccepted(parse(text, source, kConfigNodeName));
  } catch (const ConfigError&) {
  } catch (const std::exception& e) {
    Fail("parse threw something other than ConfigError:", e.what());
  }
  ControllerConfig base = PaperPreset();
  const ControllerConfig before = base;
  try {
    overlay(base, text, source, kConfigNodeName);
    CheckAccepted(base);
  } catch (const ConfigError&) {
    if (!(base == before)) Fail("a failed overlay changed its base");
  } catch (const std::exception& e) {
    Fail("overlay threw something other than ConfigError:", e.what());
  }
}

}  // namespace phri::fuzz
