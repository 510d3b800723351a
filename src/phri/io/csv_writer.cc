#include "phri/io/csv_writer.h"

#include <algorithm>
#include <charconv>
#include <stdexcept>
#include <vector>

#include "phri/io/dataset_loader.h"
#include "phri/io/load_util.h"
#include "phri/util/atomic_file.h"

namespace phri {

using internal::IsCanonical;
using internal::Trim;

void WriteDatasetCsv(const std::string& path, const Dataset& dataset) {
  WriteFileAtomically(path, DatasetToCsv(path, dataset));
}

std::string DatasetToCsv(const std::string& path, const Dataset& dataset) {
  if (std::string error; !dataset.IsValid(&error)) {
    throw std::invalid_argument("cannot write " + path + ": " + error);
  }
  std::vector<const std::string*> names;
  for (const auto name : kCanonicalSignals) {
    if (auto it = dataset.signals.find(std::string(name)); it != dataset.signals.end()) {
      names.push_back(&it->first);
    }
  }
  for (const auto& [name, values] : dataset.signals) {
    if (!IsCanonical(name)) names.push_back(&name);
  }
  for (const auto* name : names) {
    if (*name == "t" || name->find_first_of(",\"\r\n") != std::string::npos ||
        Trim(*name) != *name || name->front() == '#') {
      throw std::invalid_argument("cannot write " + path + ": signal name '" + *name +
                                  "' cannot be a CSV header");
    }
  }
  std::string out;
  std::string source = dataset.source;
  std::replace_if(
      source.begin(), source.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  out += "# phri dataset" + (source.empty() ? std::string() : "; source: " + source) + "\n";
  if (dataset.LastCommandPadded()) {
    out += "# phri: num_commands=" + std::to_string(dataset.CommandCount()) + "\n";
  }
  out += "t";
  for (const auto* name : names) out += "," + *name;
  out += "\n";
  char buffer[64];
  auto append = [&](double value) {
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    out.append(buffer, result.ptr);
  };
  for (size_t k = 0; k < dataset.size(); ++k) {
    append(dataset.t[k]);
    for (const auto* name : names) {
      out += ',';
      append(dataset.signals.at(*name)[k]);
    }
    out += '\n';
  }
  return out;
}

}  // namespace phri
