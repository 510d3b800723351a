#include "phri/io/dataset.h"

#include <cmath>
#include <stdexcept>

namespace phri {

const std::vector<double>& Dataset::Get(const std::string& name) const {
  auto it = signals.find(name);
  if (it == signals.end()) {
    throw std::out_of_range(source + ": no signal '" + name + "' in the dataset");
  }
  return it->second;
}

bool Dataset::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = (source.empty() ? "dataset" : source) + ": " + what;
    return false;
  };
  if (t.size() < 2) return fail("needs at least 2 rows, has " + std::to_string(t.size()));
  for (size_t k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k])) return fail("t[" + std::to_string(k) + "] is not finite");
    if (k > 0 && !(t[k] > t[k - 1])) {
      return fail("t is not strictly increasing at row " + std::to_string(k));
    }
  }
  for (const auto& [name, values] : signals) {
    if (name.empty()) return fail("a signal has an empty name");
    if (values.size() != t.size()) {
      return fail("signal '" + name + "' has " + std::to_string(values.size()) + " values for " +
                  std::to_string(t.size()) + " rows");
    }
    for (size_t k = 0; k < values.size(); ++k) {
      if (!std::isfinite(values[k])) {
        return fail("signal '" + name + "' row " + std::to_string(k) + " is not finite");
      }
    }
  }
  if (num_commands != 0 && num_commands != t.size() && num_commands + 1 != t.size()) {
    return fail("num_commands is " + std::to_string(num_commands) + " for " +
                std::to_string(t.size()) + " rows (must be 0, size or size - 1)");
  }
  if (LastCommandPadded()) {
    for (const char* name : {"u_ref", "omega_ref"}) {
      auto it = signals.find(name);
      if (it == signals.end()) continue;
      const auto& c = it->second;
      if (c[c.size() - 1] != c[c.size() - 2]) {
        return fail(std::string("the padded last command of '") + name +
                    "' must repeat the one before");
      }
    }
  }
  return true;
}

}  // namespace phri
