#include "phri/io/dataset.h"

#include <stdexcept>

namespace phri {

const std::vector<double>& Dataset::Get(const std::string& name) const {
  auto it = signals.find(name);
  if (it == signals.end()) {
    throw std::out_of_range(source + ": no signal '" + name + "' in the dataset");
  }
  return it->second;
}

}  // namespace phri
