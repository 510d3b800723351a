#include "phri/io/mat_reader.h"

#include <matio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <system_error>
#include <utility>
#include <vector>

#include "phri/io/column_mapping.h"
#include "phri/io/load_util.h"
#include "phri/io/mat_layout.h"

namespace phri {
namespace {

using internal::FirstBinaryByte;
using internal::Join;
using internal::MapFlag;
using internal::Mapped;
using internal::Num;
using internal::ReadPrefix;
using internal::SourceSpec;
using internal::SplitSource;

// ---------------------------------------------------------------------------------------------
// Format detection

bool HasMatExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".mat";
}

bool LooksLikeMat(const std::string& prefix) {
  // v5 and v7.3 start with a text header "MATLAB 5.0 MAT-file" / "MATLAB 7.3 MAT-file";
  // a bare HDF5 file (v7.3 without the user block) starts with the HDF5 signature.
  return prefix.rfind("MATLAB", 0) == 0 || prefix.rfind("\x89HDF\r\n\x1a\n", 0) == 0;
}

// A MAT v4 file has no text header: it starts with the header of its first variable, five
// int32 (type MOPT, mrows, ncols, imagf, namlen) in the file's byte order. libmatio's v4 probe
// (Mat_Open on a file without a v5/v7.3 header) trusts mrows × ncols and can allocate and clear
// gigabytes for a few bytes of garbage (fuzz/dataset_csv_fuzzer: a 272-byte file took 1.9 GB and
// 16 s). So matio only sees such a file when that first header is plausible and its data fits in
// the file.
bool PlausibleMat4Header(const std::string& prefix, std::uintmax_t file_size) {
  if (prefix.size() < 20) return false;
  static constexpr std::uint64_t kBytesPerElement[] = {8, 4, 4, 2, 2, 1};  // P = 0 … 5
  // The byte order matio will use, not any order that looks plausible (see Mat4BigEndian).
  const std::optional<bool> order = Mat4BigEndian(prefix);
  if (!order) return false;
  for (const bool big_endian : {*order}) {
    auto word = [&](int i) {
      std::uint32_t w = 0;
      for (int b = 0; b < 4; ++b) {
        const auto byte = static_cast<unsigned char>(prefix[4 * i + (big_endian ? b : 3 - b)]);
        w = (w << 8) | byte;
      }
      return static_cast<std::int32_t>(w);
    };
    const std::int32_t type = word(0), mrows = word(1), ncols = word(2), imagf = word(3),
                       namlen = word(4);
    if (type < 0 || type >= 5000) continue;  // M (machine) 0…4
    const int o = (type / 100) % 10, p = (type / 10) % 10, t = type % 10;
    if (o != 0 || p > 5 || t > 2) continue;
    if (mrows < 0 || ncols < 0 || (imagf != 0 && imagf != 1) || namlen < 1 || namlen > 4096) {
      continue;
    }
    const std::uint64_t data = static_cast<std::uint64_t>(mrows) *
                               static_cast<std::uint64_t>(ncols) * kBytesPerElement[p] *
                               static_cast<std::uint64_t>(1 + imagf);
    if (20 + static_cast<std::uint64_t>(namlen) + data <= file_size) return true;
  }
  return false;
}

// LooksLikeMat, or a plausible v4 file (see PlausibleMat4Header).
bool SafeForMatio(const std::string& path, const std::string& prefix) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  return LooksLikeMat(prefix) || (!ec && PlausibleMat4Header(prefix, size));
}

// ---------------------------------------------------------------------------------------------
// MAT (libmatio)

// matio reports problems (a truncated stream, a failed inflate) only through its logger, which
// is process-wide and has no user pointer: the handler forwards to the sink of the calling
// thread, so concurrent loads do not mix their messages.
thread_local std::vector<std::string>* mat_log_sink = nullptr;

void MatLogHandler(int level, char* message) {
  if (mat_log_sink != nullptr) {
    if (level <= MATIO_LOG_LEVEL_WARNING) mat_log_sink->push_back(message ? message : "");
    return;
  }
  std::fprintf(stderr, "matio: %s\n", message ? message : "");
}

class MatLogCapture {
 public:
  MatLogCapture() {
    static std::once_flag once;
    std::call_once(once, [] { Mat_LogInitFunc("phri", MatLogHandler); });
    previous_ = mat_log_sink;
    mat_log_sink = &messages_;
  }
  ~MatLogCapture() { mat_log_sink = previous_; }
  MatLogCapture(const MatLogCapture&) = delete;
  MatLogCapture& operator=(const MatLogCapture&) = delete;

  bool Empty() const { return messages_.empty(); }
  std::string First() const { return messages_.empty() ? "" : messages_.front(); }

 private:
  std::vector<std::string> messages_;
  std::vector<std::string>* previous_ = nullptr;
};

struct MatCloser {
  void operator()(mat_t* mat) const { Mat_Close(mat); }
};
struct MatVarFreer {
  void operator()(matvar_t* var) const { Mat_VarFree(var); }
};
using MatPtr = std::unique_ptr<mat_t, MatCloser>;
using MatVarPtr = std::unique_ptr<matvar_t, MatVarFreer>;

const char* ClassName(matio_classes c) {
  switch (c) {
    case MAT_C_EMPTY:
      return "empty";
    case MAT_C_CELL:
      return "cell";
    case MAT_C_STRUCT:
      return "struct";
    case MAT_C_OBJECT:
      return "object";
    case MAT_C_CHAR:
      return "char";
    case MAT_C_SPARSE:
      return "sparse";
    case MAT_C_DOUBLE:
      return "double";
    case MAT_C_SINGLE:
      return "single";
    case MAT_C_INT8:
      return "int8";
    case MAT_C_UINT8:
      return "uint8";
    case MAT_C_INT16:
      return "int16";
    case MAT_C_UINT16:
      return "uint16";
    case MAT_C_INT32:
      return "int32";
    case MAT_C_UINT32:
      return "uint32";
    case MAT_C_INT64:
      return "int64";
    case MAT_C_UINT64:
      return "uint64";
    case MAT_C_FUNCTION:
      return "function";
    case MAT_C_OPAQUE:
      return "opaque";
  }
  return "unknown";
}

bool IsNumericClass(matio_classes c) { return c >= MAT_C_DOUBLE && c <= MAT_C_UINT64; }

struct MatVarInfo {
  std::string name;
  matio_classes class_type = MAT_C_EMPTY;
  std::vector<size_t> dims;
  bool complex = false;
  bool logical = false;

  size_t rows() const { return dims.empty() ? 0 : dims[0]; }
  size_t cols() const {
    size_t c = 1;
    for (size_t i = 1; i < dims.size(); ++i) c *= dims[i];
    return dims.empty() ? 0 : c;
  }
  size_t numel() const { return rows() * cols(); }
  std::string Shape() const {
    std::vector<std::string> d;
    for (size_t v : dims) d.push_back(std::to_string(v));
    return Join(d, "x");
  }
  std::string Describe() const {
    return name + " (" + Shape() + " " + (complex ? "complex " : "") +
           (logical ? "logical" : ClassName(class_type)) + ")";
  }
};

// A matrix variable converted to double, column-major (element (r, c) at c·rows + r).
struct MatMatrix {
  MatVarInfo info;
  std::vector<double> data;
};

template <typename T>
void ConvertData(const void* data, size_t n, std::vector<double>* out) {
  const T* typed = static_cast<const T*>(data);
  out->resize(n);
  for (size_t i = 0; i < n; ++i) (*out)[i] = static_cast<double>(typed[i]);
}

class MatFile {
 public:
  explicit MatFile(std::string path) : path_(std::move(path)) {
    if (!SafeForMatio(path_, ReadPrefix(path_, 512))) {
      throw std::runtime_error(path_ +
                               ": not a readable MAT file (no MATLAB 5/7.3 header, and the first "
                               "bytes are not a MAT v4 variable header whose data fits in the "
                               "file: corrupt, truncated, or not a MAT file)");
    }
    // libmatio trusts the sizes a file claims (a 514-byte file claiming a 1.7 GB name cost
    // 12 s and 1.7 GB): check them against the file first.
    if (const std::string problem = FindMatLayoutProblem(path_); !problem.empty()) {
      throw std::runtime_error(path_ + ": corrupt or truncated MAT file: " + problem);
    }
    std::error_code size_error;
    const std::uintmax_t file_size = std::filesystem::file_size(path_, size_error);
    mat_.reset(Mat_Open(path_.c_str(), MAT_ACC_RDONLY));
    if (!mat_) {
      throw std::runtime_error(path_ +
                               ": not a readable MAT file (matio cannot open it: corrupt, "
                               "truncated, or not a MAT file" +
                               (log_.Empty() ? std::string() : "; matio: " + log_.First()) + ")");
    }
    while (true) {
      MatVarPtr var(Mat_VarReadNextInfo(mat_.get()));
      if (!var) break;
      // A corrupt header can claim millions of dimensions; copying them would cost gigabytes.
      if (var->rank < 0 || var->rank > kMaxMatRank) {
        throw std::runtime_error(path_ + ": corrupt MAT file (variable '" +
                                 std::string(var->name ? var->name : "") + "' claims " +
                                 std::to_string(var->rank) + " dimensions)");
      }
      // A compressed variable's dimensions are only seen here: cap them before Mat_VarRead.
      if (!size_error && !MatElementsPlausible(var->dims, var->rank, file_size)) {
        std::string shape;
        for (int i = 0; i < var->rank; ++i) {
          shape += (i ? "x" : "") + std::to_string(var->dims[i]);
        }
        throw std::runtime_error(path_ + ": corrupt MAT file (variable '" +
                                 std::string(var->name ? var->name : "") + "' claims " + shape +
                                 " elements, more than a " + std::to_string(file_size) +
                                 "-byte file can hold)");
      }
      MatVarInfo info;
      info.name = var->name ? var->name : "";
      info.class_type = var->class_type;
      info.dims.assign(var->dims, var->dims + var->rank);
      info.complex = var->isComplex != 0;
      info.logical = var->isLogical != 0;
      catalog_.push_back(std::move(info));
    }
    CheckLog("listing the variables");
  }

  const std::string& path() const { return path_; }

  const MatVarInfo* Find(const std::string& name) const {
    for (const auto& info : catalog_) {
      if (info.name == name) return &info;
    }
    return nullptr;
  }

  std::string Available() const {
    std::vector<std::string> items;
    for (const auto& info : catalog_) items.push_back(info.Describe());
    return items.empty() ? "(the file has no variables)"
                         : "(variables in the file: " + Join(items) + ")";
  }

  // Reads a real numeric variable, cached. Throws naming the variable otherwise.
  const MatMatrix& Read(const std::string& name) {
    if (auto it = cache_.find(name); it != cache_.end()) return it->second;
    const MatVarInfo* info = Find(name);
    if (info == nullptr) {
      throw std::runtime_error(path_ + ": no variable '" + name + "' " + Available());
    }
    const std::string where = path_ + ": variable '" + name + "'";
    if (info->complex) throw std::runtime_error(where + " is complex; phri reads real data");
    if (!IsNumericClass(info->class_type)) {
      throw std::runtime_error(where + " is of class " + ClassName(info->class_type) +
                               "; phri reads numeric vectors and matrices");
    }
    if (info->dims.size() != 2) {
      throw std::runtime_error(where + " has " + std::to_string(info->dims.size()) +
                               " dimensions (" + info->Shape() +
                               "); phri reads vectors and 2-D matrices");
    }
    if (info->numel() == 0) throw std::runtime_error(where + " is empty (" + info->Shape() + ")");
    MatVarPtr var(Mat_VarRead(mat_.get(), name.c_str()));
    CheckLog("reading variable '" + name + "'");
    if (!var || var->data == nullptr) {
      throw std::runtime_error(where + " cannot be read (corrupt or truncated MAT file)");
    }
    MatMatrix matrix;
    matrix.info = *info;
    const size_t n = info->numel();
    const size_t element = Mat_SizeOf(var->data_type);
    if (element == 0 || var->nbytes < n * element) {
      throw std::runtime_error(where + " holds fewer bytes than its size " + info->Shape() +
                               " needs (corrupt MAT file)");
    }
    switch (var->data_type) {
      case MAT_T_DOUBLE:
        ConvertData<double>(var->data, n, &matrix.data);
        break;
      case MAT_T_SINGLE:
        ConvertData<float>(var->data, n, &matrix.data);
        break;
      case MAT_T_INT8:
        ConvertData<mat_int8_t>(var->data, n, &matrix.data);
        break;
      case MAT_T_UINT8:
        ConvertData<mat_uint8_t>(var->data, n, &matrix.data);
        break;
      case MAT_T_INT16:
        ConvertData<mat_int16_t>(var->data, n, &matrix.data);
        break;
      case MAT_T_UINT16:
        ConvertData<mat_uint16_t>(var->data, n, &matrix.data);
        break;
      case MAT_T_INT32:
        ConvertData<mat_int32_t>(var->data, n, &matrix.data);
        break;
      case MAT_T_UINT32:
        ConvertData<mat_uint32_t>(var->data, n, &matrix.data);
        break;
      case MAT_T_INT64:
        ConvertData<mat_int64_t>(var->data, n, &matrix.data);
        break;
      case MAT_T_UINT64:
        ConvertData<mat_uint64_t>(var->data, n, &matrix.data);
        break;
      default:
        throw std::runtime_error(where + " has an unsupported storage type " +
                                 std::to_string(static_cast<int>(var->data_type)));
    }
    return cache_.emplace(name, std::move(matrix)).first->second;
  }

 private:
  void CheckLog(const std::string& doing) const {
    if (!log_.Empty()) {
      throw std::runtime_error(path_ + ": corrupt or truncated MAT file (matio, " + doing + ": " +
                               log_.First() + ")");
    }
  }

  std::string path_;
  MatLogCapture log_;  // before mat_: messages from Mat_Open are captured too
  MatPtr mat_;
  std::vector<MatVarInfo> catalog_;
  std::map<std::string, MatMatrix> cache_;
};

// For binary files without a MAT header or extension (a v4 file renamed): can matio open it?
bool MatioCanOpen(const std::string& path) {
  if (!SafeForMatio(path, ReadPrefix(path, 512))) return false;
  MatLogCapture quiet;
  MatPtr mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  return mat != nullptr;
}

RawColumn ExtractSignal(MatFile& reader, const std::string& name, const std::string& source) {
  SourceSpec spec;
  if (const std::string error = SplitSource(source, &spec); !error.empty()) {
    throw std::runtime_error(reader.path() + ": " + MapFlag(name, source) + ": " + error);
  }
  if (reader.Find(spec.variable) == nullptr) {
    throw std::runtime_error(reader.path() + ": " + MapFlag(name, source) + ": no variable '" +
                             spec.variable + "' " + reader.Available());
  }
  const MatMatrix& m = reader.Read(spec.variable);
  const size_t rows = m.info.rows();
  const size_t cols = m.info.cols();
  const std::string where = reader.path() + ": variable '" + spec.variable + "'";
  RawColumn signal{name, source, {}};
  if (spec.column == 0) {
    if (rows != 1 && cols != 1) {
      throw std::runtime_error(where + " (for '" + name + "') is a " + m.info.Shape() +
                               " matrix; pick a column with " +
                               MapFlag(name, spec.variable + ":COL"));
    }
    signal.values = m.data;  // a vector: column-major order is its natural order
  } else {
    if (rows == 1 && cols > 1) {
      throw std::runtime_error(where + " (for '" + name + "') is a 1x" + std::to_string(cols) +
                               " row vector, it has no column " + std::to_string(spec.column) +
                               " of data; map it without ':" + std::to_string(spec.column) + "'");
    }
    if (spec.column > cols) {
      throw std::runtime_error(where + " (for '" + name + "') is " + m.info.Shape() +
                               ": it has no column " + std::to_string(spec.column));
    }
    const auto begin = m.data.begin() + static_cast<std::ptrdiff_t>((spec.column - 1) * rows);
    signal.values.assign(begin, begin + static_cast<std::ptrdiff_t>(rows));
  }
  for (size_t k = 0; k < signal.values.size(); ++k) {
    if (!std::isfinite(signal.values[k])) {
      throw std::runtime_error(where + " (for '" + name + "') element " + std::to_string(k + 1) +
                               " is " + Num(signal.values[k]) +
                               "; NaN/Inf are refused (element numbers are 1-based)");
    }
  }
  return signal;
}

class MatLogReader final : public LogReader {
 public:
  MatLogReader(const std::string& path, const DatasetLoadOptions& options)
      : path_(path), options_(options), file_(std::make_unique<MatFile>(path)) {
    // Which source gives each signal: the mapping, else a variable of the same canonical name.
    for (const auto& [name, source] : options.mapping) {
      if (name != "t" && name != "ts") sources_[name] = source;
    }
    for (const auto name : kCanonicalSignals) {
      const std::string n(name);
      if (!sources_.count(n) && file_->Find(n) != nullptr) sources_[n] = n;
    }
  }

  std::set<std::string> Signals() const override {
    std::set<std::string> have;
    for (const auto& [name, source] : sources_) have.insert(name);
    return have;
  }
  std::string MissingSignalsError(const std::vector<std::string>& missing) const override {
    return path_ + ": no variable for " + Join(missing) + " " + file_->Available() +
           "; map them with --map NAME=VARIABLE or " + "--map NAME=VARIABLE:COLUMN";
  }
  RawLog Read() override;

  std::string Element(const RawColumn& column, size_t k,
                      const std::vector<double>& /*t*/) const override {
    SourceSpec spec;
    SplitSource(column.source, &spec);
    return path_ + ": variable '" + spec.variable + "' (for '" + column.name + "') element " +
           std::to_string(k + 1);
  }
  std::string TimeNotIncreasing(const RawColumn& time, size_t k) const override {
    return path_ + ": time variable '" + time.source + "' is not strictly increasing at element " +
           std::to_string(k + 1) + " (" + Num(time.values[k]) + " after " +
           Num(time.values[k - 1]) + ")";
  }

 private:
  std::string path_;
  const DatasetLoadOptions& options_;
  std::unique_ptr<MatFile> file_;               // closed (with its cache) once read
  std::map<std::string, std::string> sources_;  // our name -> "VAR" or "VAR:COL"
};

RawLog MatLogReader::Read() {
  const std::string& path = path_;
  const DatasetLoadOptions& options = options_;
  MatFile& reader = *file_;
  RawLog raw;
  raw.path = path;
  std::vector<std::string>& notes = raw.notes;

  // Time source, in this order: --map t=VAR (vector), --map ts=VAR (scalar), --sample-time,
  // else the default time variable if the file has it.
  std::optional<RawColumn> time_vector;
  std::optional<double> sample_time = options.sample_time;
  std::string time_origin;
  if (const std::string* t = Mapped(options, "t")) {
    if (const MatVarInfo* info = reader.Find(*t); info != nullptr && info->numel() == 1) {
      throw std::runtime_error(path + ": " + MapFlag("t", *t) + ": variable '" + *t +
                               "' is a scalar, not a time vector; if it is the sample time, use " +
                               MapFlag("ts", *t));
    }
    time_vector = ExtractSignal(reader, "t", *t);
  } else if (const std::string* ts = Mapped(options, "ts")) {
    if (reader.Find(*ts) == nullptr) {
      throw std::runtime_error(path + ": " + MapFlag("ts", *ts) + ": no variable '" + *ts + "' " +
                               reader.Available());
    }
    const MatMatrix& m = reader.Read(*ts);
    if (m.info.numel() != 1) {
      throw std::runtime_error(path + ": variable '" + *ts + "' (for the sample time ts) is " +
                               m.info.Shape() + ", expected a scalar; for a time vector use " +
                               MapFlag("t", *ts));
    }
    if (!(std::isfinite(m.data[0]) && m.data[0] > 0)) {
      throw std::runtime_error(path + ": variable '" + *ts + "' (the sample time ts) is " +
                               Num(m.data[0]) + ", expected a positive number of seconds");
    }
    sample_time = m.data[0];
    time_origin = "variable '" + *ts + "'";
  } else if (sample_time) {
    time_origin = "--sample-time";
  } else if (const MatVarInfo* info = reader.Find(options.time_variable)) {
    if (info->numel() == 1) {
      throw std::runtime_error(path + ": variable '" + options.time_variable + "' is a scalar; " +
                               "if it is the sample time, use " +
                               MapFlag("ts", options.time_variable));
    }
    time_vector = ExtractSignal(reader, "t", options.time_variable);
  } else {
    std::vector<std::string> scalars;
    for (const auto& name : {std::string("ts"), std::string("Ts"), std::string("dt")}) {
      const MatVarInfo* candidate = reader.Find(name);
      if (candidate != nullptr && candidate->numel() == 1) scalars.push_back(name);
    }
    throw std::runtime_error(
        path + ": no time variable '" + options.time_variable + "' " + reader.Available() +
        "; give a time vector with --map t=VARIABLE, a scalar sample-time variable with " +
        (scalars.empty() ? std::string("--map ts=VARIABLE") : MapFlag("ts", scalars.front())) +
        ", or --sample-time S");
  }
  if (sample_time && reader.Find(options.time_variable) != nullptr && !Mapped(options, "t")) {
    notes.push_back("variable '" + options.time_variable + "' ignored: time from " + time_origin);
  }

  for (const auto& [name, source] : sources_) {
    raw.columns.push_back(ExtractSignal(reader, name, source));
  }
  raw.time = std::move(time_vector);
  if (!raw.time) {
    raw.sample_time = sample_time;
    raw.sample_time_note = "t_k = k * " + Num(*sample_time) + " s from " + time_origin;
  }
  file_.reset();
  return raw;
}

}  // namespace

bool IsMatFile(const std::string& path, const std::string& prefix) {
  return LooksLikeMat(prefix) || HasMatExtension(path) ||
         (FirstBinaryByte(prefix).has_value() && MatioCanOpen(path));
}

std::unique_ptr<LogReader> OpenMatLog(const std::string& path, const DatasetLoadOptions& options) {
  return std::make_unique<MatLogReader>(path, options);
}

}  // namespace phri
