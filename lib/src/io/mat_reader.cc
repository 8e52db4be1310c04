#include "derrick/io/mat_reader.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <set>
#include <system_error>

#include <matio.h>

#include "derrick/input_error.h"
#include "derrick/io/uniform_step.h"
#include "derrick/units/units.h"

namespace derrick::io {
namespace {

struct MatCloser {
  void operator()(mat_t* mat) const { Mat_Close(mat); }
};
struct VarFreer {
  void operator()(matvar_t* var) const { Mat_VarFree(var); }
};
using MatPtr = std::unique_ptr<mat_t, MatCloser>;
using VarPtr = std::unique_ptr<matvar_t, VarFreer>;

bool IsNumericClass(matio_classes c) {
  switch (c) {
    case MAT_C_DOUBLE:
    case MAT_C_SINGLE:
    case MAT_C_INT8:
    case MAT_C_UINT8:
    case MAT_C_INT16:
    case MAT_C_UINT16:
    case MAT_C_INT32:
    case MAT_C_UINT32:
    case MAT_C_INT64:
    case MAT_C_UINT64:
      return true;
    default:
      return false;
  }
}

size_t Numel(const matvar_t* var) {
  size_t n = 1;
  for (int i = 0; i < var->rank; ++i) n *= var->dims[i];
  return n;
}

std::string Shape(const matvar_t* var) {
  std::string out;
  for (int i = 0; i < var->rank; ++i) {
    if (i) out += 'x';
    out += std::to_string(var->dims[i]);  // appended, not concatenated: GCC 12 warns falsely (-Wrestrict)
  }
  return out;
}

// Why `var` cannot be a channel, or "" if it can (a real, non-sparse, non-empty numeric array of
// two dimensions).
std::string WhyNotSignal(const matvar_t* var) {
  switch (var->class_type) {
    case MAT_C_SPARSE:
      return "a sparse matrix";
    case MAT_C_CELL:
      return "a cell array";
    case MAT_C_STRUCT:
      return "a struct";
    case MAT_C_CHAR:
      return "a char array";
    default:
      break;
  }
  if (!IsNumericClass(var->class_type)) return "not a numeric array (an object or function handle)";
  if (var->isComplex) return "complex (" + Shape(var) + ")";
  if (var->rank != 2) return "a " + Shape(var) + " array of " + std::to_string(var->rank) + " dimensions";
  if (Numel(var) == 0) return "empty (" + Shape(var) + ")";
  return "";
}

bool IsVector(const matvar_t* var) { return var->rank == 2 && (var->dims[0] == 1 || var->dims[1] == 1); }

// Rows of a signal: the length of a vector, the row count of a matrix (its columns are channels).
size_t Rows(const matvar_t* var) { return IsVector(var) ? Numel(var) : var->dims[0]; }
size_t Columns(const matvar_t* var) { return IsVector(var) ? 1 : var->dims[1]; }

template <typename T>
void CopyColumn(const void* data, size_t first, size_t count, std::vector<double>& out) {
  const T* p = static_cast<const T*>(data) + first;
  out.reserve(count);
  for (size_t i = 0; i < count; ++i) out.push_back(static_cast<double>(p[i]));
}

// Column `column` of a numeric array read with Mat_VarRead, which stores the elements column-major
// in the C type of the array's class (matio converts whatever type the file used on disk).
std::vector<double> ReadColumn(const matvar_t* var, size_t column) {
  const size_t rows = Rows(var);
  const size_t first = column * rows;
  std::vector<double> out;
  switch (var->class_type) {
    case MAT_C_DOUBLE: CopyColumn<double>(var->data, first, rows, out); break;
    case MAT_C_SINGLE: CopyColumn<float>(var->data, first, rows, out); break;
    case MAT_C_INT8: CopyColumn<int8_t>(var->data, first, rows, out); break;
    case MAT_C_UINT8: CopyColumn<uint8_t>(var->data, first, rows, out); break;
    case MAT_C_INT16: CopyColumn<int16_t>(var->data, first, rows, out); break;
    case MAT_C_UINT16: CopyColumn<uint16_t>(var->data, first, rows, out); break;
    case MAT_C_INT32: CopyColumn<int32_t>(var->data, first, rows, out); break;
    case MAT_C_UINT32: CopyColumn<uint32_t>(var->data, first, rows, out); break;
    case MAT_C_INT64: CopyColumn<int64_t>(var->data, first, rows, out); break;
    case MAT_C_UINT64: CopyColumn<uint64_t>(var->data, first, rows, out); break;
    default: break;  // excluded by WhyNotSignal
  }
  return out;
}

// matio reads a truncated file without a word: the variable that was cut comes back with its
// missing bytes never read (or not at all), and the variables after it are silently absent. Both
// containers that matio reads element by element give every top-level element's size in its
// header, so walking those headers finds a cut (or a corrupt size) before any value is used.
// v7.3 files are HDF5: matio opens a cut one and then finds no variables (HDF5 refuses it), so its
// superblock's end-of-file address is compared with the file's size, as HDF5 itself does.
class ContainerCheck final {
 public:
  explicit ContainerCheck(const std::filesystem::path& path) : in_(path, std::ios::binary) {
    std::error_code ec;
    size_ = std::filesystem::file_size(path, ec);
    if (ec) size_ = 0;
  }

  uintmax_t size() const { return size_; }

  // The first bytes of the file (fewer if it is shorter).
  std::string Head(size_t n) {
    std::string out(n, '\0');
    in_.clear();
    in_.seekg(0);
    in_.read(out.data(), static_cast<std::streamsize>(n));
    out.resize(static_cast<size_t>(in_.gcount()));
    return out;
  }

  // v5: a 128-byte header (text, subsystem offset, version, endian indicator "IM" or "MI"), then
  // elements, each an 8-byte tag (type, byte count) and its data, padded to 8 bytes unless
  // compressed. "" when every element ends within the file.
  std::string V5Problem() {
    const std::string header = Head(128);
    if (header.size() < 128) return "its 128-byte MAT v5 header is cut short";
    const bool swap = header[126] == 'M' && header[127] == 'I';
    uintmax_t at = 128;
    for (int element = 1; at < size_; ++element) {
      if (size_ - at < 8) return Cut(element, at, 8, size_ - at);
      const std::optional<std::array<uint32_t, 2>> tag = Words<2>(at, swap);
      if (!tag) return "it cannot be read at byte " + std::to_string(at);
      uint32_t type = (*tag)[0];
      uint64_t bytes = (*tag)[1];
      if ((type >> 16) != 0) {  // small data element: the byte count is in the tag's upper half
        bytes = 0;
        type &= 0xffff;
      }
      uintmax_t end = at + 8 + bytes;
      if (end > size_) return Cut(element, at, 8 + bytes, size_ - at);
      constexpr uint32_t kMiCompressed = 15, kMiMatrix = 14;
      if (type == kMiMatrix) {
        if (const std::string problem = MatrixProblem(element, at + 8, end, swap); !problem.empty()) return problem;
      }
      if (type != kMiCompressed) end = std::min<uintmax_t>((end + 7) / 8 * 8, size_);
      at = end;
    }
    return "";
  }

  // An uncompressed v5 numeric array (miMATRIX) whose real part holds as many values as its
  // dimensions declare: matio reads the declared count, so a header of 2e9 x 1 over 300 values
  // took all the memory there was, and 600 x 1 over 300 read the next variable's bytes as the
  // missing rows (or zeros at the end of the file). Subelements: array flags, dimensions, name,
  // real part; each an 8-byte tag and its data padded to 8, or a 4-byte-data small element.
  // "" when it holds what it declares (or is not a numeric array: cells, structs, sparse, text).
  std::string MatrixProblem(int element, uintmax_t at, uintmax_t end, bool swap) {
    struct Sub {
      uint32_t type = 0;
      uint64_t bytes = 0;
      uintmax_t data = 0;
    };
    const auto next = [&](Sub& sub) {
      if (end - at < 8 || at > end) return false;
      const std::optional<std::array<uint32_t, 2>> tag = Words<2>(at, swap);
      if (!tag) return false;
      sub.type = (*tag)[0], sub.bytes = (*tag)[1];
      if ((sub.type >> 16) != 0) {  // small element: the byte count in the tag's upper half, data in its second word
        sub.bytes = sub.type >> 16, sub.type &= 0xffff, sub.data = at + 4;
        at += 8;
      } else {
        sub.data = at + 8;
        at = sub.data + (sub.bytes + 7) / 8 * 8;
      }
      return sub.data + sub.bytes <= end;
    };
    Sub flags, dims, name, real;
    if (!next(flags) || flags.bytes < 8 || !next(dims) || !next(name)) return "";
    const std::optional<std::array<uint32_t, 1>> flag_word = Words<1>(flags.data, swap);
    if (!flag_word) return "";
    const uint32_t array_class = (*flag_word)[0] & 0xff;
    constexpr uint32_t kFirstNumericClass = 6, kLastNumericClass = 15;  // mxDOUBLE_CLASS ... mxUINT64_CLASS
    if (array_class < kFirstNumericClass || array_class > kLastNumericClass) return "";
    uint64_t count = 1;
    std::string shape;
    for (uint64_t k = 0; k < dims.bytes / 4; ++k) {
      const std::optional<std::array<uint32_t, 1>> d = Words<1>(dims.data + 4 * k, swap);
      if (!d) return "";
      count *= (*d)[0];
      shape += (k ? "x" : "") + std::to_string((*d)[0]);
    }
    if (!next(real)) {
      return "variable " + std::to_string(element) + " declares " + shape + " values but its data do not fit in it";
    }
    // miINT8 ... miUINT64: the size of one value as stored (MATLAB stores doubles in smaller types).
    static constexpr std::array<uint64_t, 14> kSize = {0, 1, 1, 2, 2, 4, 4, 4, 0, 8, 0, 0, 8, 8};
    if (real.type >= kSize.size() || kSize[real.type] == 0) return "";
    if (real.bytes == count * kSize[real.type]) return "";
    return "variable " + std::to_string(element) + " declares " + shape + " (" + std::to_string(count) +
           " values) but holds " + std::to_string(real.bytes / kSize[real.type]) +
           ": its header does not match its data";
  }

  // v7.3: a 512-byte MAT header (the HDF5 user block), then the HDF5 superblock: its signature,
  // its version, the size of an address (O), and, after the base address, the end-of-file
  // address: at byte 24 + 2·O of the superblock in versions 0, 28 + 2·O in 1, 12 + 2·O in 2 and 3.
  std::string V73Problem() {
    const std::string head = Head(512 + 64);
    if (head.size() < 512 + 64) return "the file ends before its HDF5 (v7.3) superblock";
    if (head.compare(512, 8, "\x89HDF\r\n\x1a\n") != 0) return "";  // not where matio and MATLAB put it: HDF5's to judge
    const auto byte = [&](size_t i) { return static_cast<unsigned char>(head[512 + i]); };
    const unsigned version = byte(8);
    const unsigned size_of_offsets = version <= 1 ? byte(13) : byte(9);
    if (size_of_offsets != 4 && size_of_offsets != 8) return "";
    const size_t at = (version == 0 ? 24 : version == 1 ? 28 : 12) + 2 * size_of_offsets;
    uint64_t end = 0;
    for (unsigned i = 0; i < size_of_offsets; ++i) end |= uint64_t{byte(at + i)} << (8 * i);
    if (end <= size_) return "";
    return "its HDF5 (v7.3) structure ends at byte " + std::to_string(end) + ", but the file ends at byte " +
           std::to_string(size_);
  }

  // v4: no file header; each variable is a 20-byte header (type MOPT, rows, columns, imaginary
  // flag, name length), its name, then rows x columns values (twice for complex ones).
  std::string V4Problem() {
    uintmax_t at = 0;
    for (int element = 1; at < size_; ++element) {
      if (size_ - at < 20) return Cut(element, at, 20, size_ - at);
      std::optional<std::array<uint32_t, 5>> h = Words<5>(at, false);
      if (!h) return "it cannot be read at byte " + std::to_string(at);
      if ((*h)[0] / 1000 == 1 || (*h)[0] > 9999) h = Words<5>(at, true);  // M = 1: big-endian
      static constexpr std::array<uint64_t, 6> kSize = {8, 4, 4, 2, 2, 1};  // P: precision
      const uint32_t precision = ((*h)[0] / 10) % 10;
      if ((*h)[0] > 9999 || precision >= kSize.size() || (*h)[3] > 1) {
        return "variable " + std::to_string(element) + " (at byte " + std::to_string(at) +
               ") has a header that is not MAT v4";
      }
      const uint64_t bytes = 20 + uint64_t{(*h)[4]} +
                             uint64_t{(*h)[1]} * uint64_t{(*h)[2]} * kSize[precision] * ((*h)[3] ? 2 : 1);
      if (at + bytes > size_) return Cut(element, at, bytes, size_ - at);
      at += bytes;
    }
    return "";
  }

 private:
  template <size_t N>
  std::optional<std::array<uint32_t, N>> Words(uintmax_t at, bool swap) {
    std::array<unsigned char, 4 * N> raw;
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(at));
    if (!in_.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size()))) return std::nullopt;
    std::array<uint32_t, N> out;
    for (size_t i = 0; i < N; ++i) {
      const unsigned char* b = raw.data() + 4 * i;
      out[i] = swap ? (uint32_t{b[0]} << 24 | uint32_t{b[1]} << 16 | uint32_t{b[2]} << 8 | b[3])
                    : (uint32_t{b[3]} << 24 | uint32_t{b[2]} << 16 | uint32_t{b[1]} << 8 | b[0]);
    }
    return out;
  }

  static std::string Cut(int element, uintmax_t at, uint64_t needs, uintmax_t has) {
    return "variable " + std::to_string(element) + " starts at byte " + std::to_string(at) + " and needs " +
           std::to_string(needs) + " bytes, but the file ends " + std::to_string(has) + " bytes into it";
  }

  std::ifstream in_;
  uintmax_t size_ = 0;
};

// One variable to read: a top-level one, or a field of a 1x1 struct ("name.field").
struct Signal {
  std::string name;  // as the user sees it: "wob" or "s.x"
  const matvar_t* var = nullptr;
};

class MatFile final {
 public:
  explicit MatFile(const std::filesystem::path& path) : path_(path.string()) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) Fail("no such file; expected a MATLAB .mat file");
    if (std::filesystem::is_directory(path, ec)) Fail("is a directory; expected a MATLAB .mat file");
    ContainerCheck check(path);
    if (check.size() == 0) Fail("the file is empty (0 bytes); expected a MATLAB .mat file");
    const std::string header = check.Head(128);
    const bool v5_header = header.compare(0, 6, "MATLAB") == 0;  // v5 and v7.3 files start with their text header
    if (v5_header && header.size() == 128) {
      // A v7.3 file is checked before matio opens it: on a cut one HDF5 prints pages of diagnostics.
      const auto b = [&](size_t i) { return static_cast<unsigned>(static_cast<unsigned char>(header[i])); };
      const bool swapped = header[126] == 'M' && header[127] == 'I';
      const unsigned header_version = swapped ? (b(124) << 8 | b(125)) : (b(125) << 8 | b(124));
      if (header_version == MAT_FT_MAT73) FailIfCut(check.V73Problem(), check.size());
    }
    mat_.reset(Mat_Open(path_.c_str(), MAT_ACC_RDONLY));
    if (!mat_) {
      if (v5_header) {
        Fail("the file is truncated or corrupt: it starts like a MAT file, but matio cannot open it (" +
             std::to_string(check.size()) + " bytes); expected a complete MATLAB .mat file");
      }
      Fail("not a MATLAB .mat file (v4, v5 or v7.3), or it cannot be read");
    }
    const enum mat_ft version = Mat_GetVersion(mat_.get());
    if (version == MAT_FT_MAT5) FailIfCut(check.V5Problem(), check.size());
    if (version == MAT_FT_MAT4) FailIfCut(check.V4Problem(), check.size());
    while (matvar_t* info = Mat_VarReadNextInfo(mat_.get())) {
      infos_.emplace_back(info);
      names_ += (names_.empty() ? "" : ", ") + std::string(info->name ? info->name : "");
    }
    if (infos_.empty()) {
      Fail(version == MAT_FT_MAT5 && check.size() <= 128
               ? "holds only a MAT v5 header and no variables: the file is truncated, or saved empty; "
                 "expected at least one numeric vector"
               : "holds no variables (or is not a MAT file); expected at least one numeric vector");
    }
  }

  [[noreturn]] void Fail(const std::string& what) const { throw InputError(path_ + ": " + what); }
  void FailIfCut(const std::string& problem, uintmax_t size) const {
    if (problem.empty()) return;
    Fail("the file is truncated or corrupt: " + problem + " (" + std::to_string(size) +
         " bytes in all); expected a complete MATLAB .mat file");
  }

  const std::vector<VarPtr>& infos() const { return infos_; }
  const std::string& names() const { return names_; }

  // The variable with its data, read once.
  const matvar_t* Read(const std::string& name) {
    auto it = read_.find(name);
    if (it != read_.end()) return it->second.get();
    matvar_t* var = Mat_VarRead(mat_.get(), name.c_str());
    if (!var) Fail("cannot read the variable '" + name + "'; the file may be damaged");
    return read_.emplace(name, VarPtr(var)).first->second.get();
  }

  const matvar_t* Info(const std::string& name) const {
    for (const VarPtr& v : infos_) {
      if (v->name && name == v->name) return v.get();
    }
    return nullptr;
  }

  // "name" or "struct.field", with data; nullptr if there is no such variable or field.
  Signal Resolve(const std::string& name) {
    if (Info(name)) return {name, Read(name)};
    const size_t dot = name.find('.');
    if (dot == std::string::npos) return {name, nullptr};
    const std::string parent = name.substr(0, dot);
    const matvar_t* info = Info(parent);
    if (!info || info->class_type != MAT_C_STRUCT) return {name, nullptr};
    const matvar_t* s = Read(parent);
    if (Numel(s) != 1) {
      Fail("'" + parent + "' is a " + Shape(s) + " struct array; expected a 1x1 struct to read '" +
           name + "' from");
    }
    matvar_t* field = Mat_VarGetStructFieldByName(const_cast<matvar_t*>(s), name.c_str() + dot + 1, 0);
    return {name, field};
  }

  // Every field of the 1x1 struct `name` that can be a channel.
  std::vector<Signal> SignalFields(const std::string& name) {
    const matvar_t* s = Read(name);
    std::vector<Signal> out;
    if (Numel(s) != 1) return out;
    const unsigned count = Mat_VarGetNumberOfFields(const_cast<matvar_t*>(s));
    char* const* fields = Mat_VarGetStructFieldnames(s);
    for (unsigned i = 0; i < count && fields; ++i) {
      if (!fields[i]) continue;
      const matvar_t* f = Mat_VarGetStructFieldByName(const_cast<matvar_t*>(s), fields[i], 0);
      if (f && WhyNotSignal(f).empty() && Numel(f) > 1) out.push_back({name + "." + fields[i], f});
    }
    return out;
  }

 private:
  std::string path_;
  MatPtr mat_;
  std::vector<VarPtr> infos_;
  std::string names_;
  std::map<std::string, VarPtr> read_;
};

std::string ReadNames(const Dataset& ds) {
  std::string out = ds.index_kind == IndexKind::kSample ? std::string() : ds.index_name;
  for (const Channel& c : ds.channels) out += (out.empty() ? "" : ", ") + c.name;
  return out;
}

}  // namespace

Dataset ReadMatDataset(const std::filesystem::path& path, const MatOptions& options) {
  MatFile file(path);
  if (!(options.sample_time >= 0.0) || !std::isfinite(options.sample_time)) {
    file.Fail("MatOptions::sample_time is " + std::to_string(options.sample_time) +
              "; expected >= 0 (0 = unknown)");
  }
  auto require = [&](const std::string& name, const char* role) {
    const Signal s = file.Resolve(name);
    if (!s.var) {
      file.Fail(std::string("no variable '") + name + "' (" + role + "); the file holds: " + file.names());
    }
    const std::string why = WhyNotSignal(s.var);
    if (!why.empty()) {
      file.Fail("the variable '" + name + "' (" + role + ") is " + why +
                "; expected a real, non-sparse numeric vector or matrix");
    }
    return s;
  };

  std::vector<Signal> signals;
  if (!options.variables.empty()) {
    for (const std::string& name : options.variables) {
      if (name == options.index_variable) continue;
      signals.push_back(require(name, "a channel the job names"));
    }
  } else {
    for (const VarPtr& info : file.infos()) {
      const std::string name = info->name ? info->name : "";
      if (name.empty() || name == options.index_variable) continue;
      if (info->class_type == MAT_C_STRUCT) {
        for (const Signal& s : file.SignalFields(name)) {
          if (s.name != options.index_variable) signals.push_back(s);
        }
      } else if (WhyNotSignal(info.get()).empty() && Numel(info.get()) > 1) {
        signals.push_back({name, file.Read(name)});
      }
    }
  }

  Dataset ds;
  ds.name = path.stem().string();
  ds.source = path.string();
  std::set<std::string> used_units;
  // The unit entry for `channel` (or, failing that, its variable), converted to a units::Unit.
  auto unit_of = [&](const std::string& channel, const std::string& variable) -> const units::Unit* {
    auto it = options.units.find(channel);
    if (it == options.units.end()) it = options.units.find(variable);
    if (it == options.units.end()) return nullptr;
    used_units.insert(it->first);
    try {
      return &units::LookupUnit(it->second);
    } catch (const InputError&) {
      file.Fail("the unit '" + it->second + "' given for '" + it->first +
                "' in the units map (MatOptions::units; a job's units = {...}) is unknown; expected a "
                "spelling of derrick/units/units.h");
    }
  };

  std::string reference;  // the variable whose row count every other must match
  size_t rows = 0;
  if (!options.index_variable.empty()) {
    const Signal index = require(options.index_variable, "the index: a job's index_column");
    if (!IsVector(index.var)) {
      file.Fail("the index variable '" + index.name + "' is " + Shape(index.var) +
                "; expected a vector");
    }
    reference = index.name;
    rows = Rows(index.var);
    ds.index = ReadColumn(index.var, 0);
    ds.index_name = index.name;
    ds.index_kind = IndexKind::kTime;
    ds.index_unit = "s";
    if (const units::Unit* unit = unit_of(index.name, index.name)) {
      if (unit->si != "s" && unit->si != "m") {
        file.Fail("the index variable '" + index.name + "' has the unit '" +
                  options.units.at(index.name) + "'; expected a time (s) or a length (m)");
      }
      ds.index_kind = unit->si == "s" ? IndexKind::kTime : IndexKind::kDepth;
      ds.index_unit = std::string(unit->si);
      ds.index_source_unit = options.units.at(index.name);
      for (double& v : ds.index) v = v * unit->scale + unit->offset;
    }
  }

  for (const Signal& s : signals) {
    if (reference.empty()) {
      reference = s.name;
      rows = Rows(s.var);
    } else if (Rows(s.var) != rows) {
      file.Fail("the variable '" + s.name + "' has " + std::to_string(Rows(s.var)) + " rows (" +
                Shape(s.var) + "); expected " + std::to_string(rows) + " like '" + reference +
                "', one value per row of the dataset");
    }
    const size_t columns = Columns(s.var);
    for (size_t c = 0; c < columns; ++c) {
      Channel channel;
      channel.name = columns == 1 ? s.name : s.name + "_" + std::to_string(c + 1);
      channel.values = ReadColumn(s.var, c);
      if (const units::Unit* unit = unit_of(channel.name, s.name)) {
        channel.unit = std::string(unit->si);
        channel.source_unit = options.units.count(channel.name) ? options.units.at(channel.name)
                                                                : options.units.at(s.name);
        for (double& v : channel.values) v = v * unit->scale + unit->offset;
      }
      // NaN is a missing sample (the nulls policy handles it); ±Inf is no measurement at all, refused
      // here with the variable and row, as the CSV reader refuses it.
      for (size_t k = 0; k < channel.values.size(); ++k) {
        if (std::isinf(channel.values[k])) {
          file.Fail("variable '" + channel.name + "', row " + std::to_string(k + 1) +
                    ": the value is infinite (expected a finite number, or NaN for a missing sample)");
        }
      }
      ds.channels.push_back(std::move(channel));
    }
  }
  if (ds.channels.empty()) {
    file.Fail("holds no real numeric vector or matrix to read as a channel; the file holds: " +
              file.names());
  }
  for (const auto& [key, unit] : options.units) {
    if (!used_units.count(key)) {
      // A variable of that name that derrick cannot read says why (complex, a struct, ...).
      const matvar_t* info = file.Info(key);
      const std::string not_signal = info ? WhyNotSignal(info) : "";
      const std::string why = !not_signal.empty() ? "'" + key + "' is " + not_signal + ", which derrick does not read as a channel"
                              : info              ? "the variable '" + key + "' is not read (not among the variables asked for)"
                                                  : "'" + key + "' is not read: no variable or channel has that name";
      file.Fail("units = {...} gives a unit for '" + key + "': " + why + " (read: " + ReadNames(ds) + ")");
    }
  }

  // A sample time saved in the file as a scalar (Ts, or a rate fs).
  double sample_time = options.sample_time;
  const std::string& scalar = options.sample_time_variable.empty() ? options.sample_rate_variable : options.sample_time_variable;
  if (!scalar.empty()) {
    if (!options.sample_time_variable.empty() && !options.sample_rate_variable.empty()) {
      file.Fail("give the sample time or the sample rate variable, not both");
    }
    if (options.sample_time > 0.0) file.Fail("give a sample time or a variable that holds it, not both");
    const Signal v = file.Resolve(scalar);
    if (!v.var) file.Fail("no variable '" + scalar + "' (the sample " + (options.sample_time_variable.empty() ? "rate" : "time") +
                          "); the file holds: " + file.names());
    if (!IsNumericClass(v.var->class_type) || v.var->isComplex || Numel(v.var) != 1 || !v.var->data) {
      file.Fail("the variable '" + scalar + "' is a " + Shape(v.var) + "; expected a real 1x1 number (the sample " +
                (options.sample_time_variable.empty() ? "rate, Hz)" : "time, s)"));
    }
    const double x = ReadColumn(v.var, 0).front();
    if (!(x > 0.0) || !std::isfinite(x)) {
      file.Fail("the variable '" + scalar + "' is " + std::to_string(x) + "; a sample " +
                (options.sample_time_variable.empty() ? "rate" : "time") + " must be > 0");
    }
    sample_time = options.sample_time_variable.empty() ? 1.0 / x : x;
  }
  if (options.index_variable.empty()) {
    ds.index_kind = IndexKind::kSample;
    ds.index_name = "sample";
    ds.index_unit = "1";
    ds.index.resize(rows);
    for (size_t i = 0; i < rows; ++i) ds.index[i] = static_cast<double>(i);
    ds.sample_time = sample_time;
  } else if (sample_time > 0.0) {
    ds.sample_time = sample_time;
  } else if (ds.index_kind == IndexKind::kTime) {
    ds.sample_time = UniformStep(ds.index);
  }
  ds.Validate();
  return ds;
}

}  // namespace derrick::io
