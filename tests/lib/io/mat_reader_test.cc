#include "derrick/io/mat_reader.h"

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <set>
#include <iterator>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>
#include <matio.h>

#include "derrick/input_error.h"
#include "skip.h"

namespace derrick::io {
namespace {

using Catch::Matchers::Contains;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A fresh directory per test case, removed afterwards.
class TempDir final {
 public:
  TempDir() {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("derrick_mat_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// Writes variables with matio itself, so that the files are what MATLAB-compatible tools write.
class MatWriter final {
 public:
  explicit MatWriter(const std::filesystem::path& path, mat_ft version = MAT_FT_MAT5,
                     matio_compression compression = MAT_COMPRESSION_NONE)
      : mat_(Mat_CreateVer(path.c_str(), nullptr, version)), compression_(compression) {}
  ~MatWriter() {
    if (mat_) Mat_Close(mat_);
  }
  MatWriter(const MatWriter&) = delete;
  MatWriter& operator=(const MatWriter&) = delete;
  bool ok() const { return mat_ != nullptr; }

  // `values` column-major, as MATLAB stores them.
  template <typename T>
  void Write(const char* name, size_t rows, size_t cols, std::vector<T> values) {
    REQUIRE(values.size() == rows * cols);
    size_t dims[2] = {rows, cols};
    Put(Mat_VarCreate(name, ClassOf<T>(), TypeOf<T>(), 2, dims, values.data(), 0));
  }
  void WriteComplex(const char* name, std::vector<double> re, std::vector<double> im) {
    size_t dims[2] = {re.size(), 1};
    mat_complex_split_t z{re.data(), im.data()};
    Put(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &z, MAT_F_COMPLEX));
  }
  void WriteText(const char* name, const std::string& text) {
    size_t dims[2] = {1, text.size()};
    Put(Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UTF8, 2, dims, const_cast<char*>(text.data()), 0));
  }
  void WriteCell(const char* name, std::vector<double> inner) {
    size_t dims[2] = {1, 1};
    matvar_t* cell = Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
    size_t inner_dims[2] = {inner.size(), 1};
    Mat_VarSetCell(cell, 0,
                   Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, inner_dims, inner.data(), 0));
    Put(cell);
  }
  // A 1x1 struct with a numeric field `x` and a char field `label`.
  void WriteStruct(const char* name, std::vector<double> x) {
    size_t dims[2] = {1, 1};
    const char* fields[] = {"x", "label"};
    matvar_t* s = Mat_VarCreateStruct(name, 2, dims, fields, 2);
    size_t x_dims[2] = {x.size(), 1};
    Mat_VarSetStructFieldByName(
        s, "x", 0, Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, x_dims, x.data(), 0));
    char text[] = "abc";
    size_t t_dims[2] = {1, 3};
    Mat_VarSetStructFieldByName(
        s, "label", 0, Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UTF8, 2, t_dims, text, 0));
    Put(s);
  }
  // A 5x1 sparse column with two non-zeros.
  void WriteSparse(const char* name) {
    static mat_uint32_t ir[] = {1, 3};
    static mat_uint32_t jc[] = {0, 2};
    static double data[] = {7.0, 8.0};
    mat_sparse_t sparse{};
    sparse.nzmax = 2;
    sparse.ir = ir;
    sparse.nir = 2;
    sparse.jc = jc;
    sparse.njc = 2;
    sparse.ndata = 2;
    sparse.data = data;
    size_t dims[2] = {5, 1};
    Put(Mat_VarCreate(name, MAT_C_SPARSE, MAT_T_DOUBLE, 2, dims, &sparse, 0));
  }

 private:
  template <typename T>
  static matio_classes ClassOf() {
    if constexpr (std::is_same_v<T, double>) return MAT_C_DOUBLE;
    if constexpr (std::is_same_v<T, float>) return MAT_C_SINGLE;
    if constexpr (std::is_same_v<T, int32_t>) return MAT_C_INT32;
    if constexpr (std::is_same_v<T, uint16_t>) return MAT_C_UINT16;
  }
  template <typename T>
  static matio_types TypeOf() {
    if constexpr (std::is_same_v<T, double>) return MAT_T_DOUBLE;
    if constexpr (std::is_same_v<T, float>) return MAT_T_SINGLE;
    if constexpr (std::is_same_v<T, int32_t>) return MAT_T_INT32;
    if constexpr (std::is_same_v<T, uint16_t>) return MAT_T_UINT16;
  }
  void Put(matvar_t* var) {
    REQUIRE(var != nullptr);
    REQUIRE(Mat_VarWrite(mat_, var, compression_) == 0);
    Mat_VarFree(var);
  }

  mat_t* mat_;
  matio_compression compression_;
};

// Signals of five rows, plus what a real log file also holds: a scalar parameter, a complex
// vector, a cell, a char array, a sparse column and a struct.
void WriteSignals(MatWriter& w) {
  w.Write<double>("t", 1, 5, {0, 10, 20, 30, 40});  // a row vector
  w.Write<double>("wob", 5, 1, {10, 20, kNaN, 40, 50});
  w.Write<float>("rpm", 5, 1, {60, 120, 0, 30, 90});
  w.Write<int32_t>("count", 5, 1, {-2, -1, 0, 1, 2});
  w.Write<double>("m", 5, 2, {1, 2, 3, 4, 5, 0.1, 0.2, 0.3, 0.4, 0.5});  // columns m_1, m_2
  w.Write<double>("Ts", 1, 1, {0.01});
  w.WriteComplex("z", {1, 2, 3, 4, 5}, {1, 1, 1, 1, 1});
  w.WriteCell("c", {1, 2, 3, 4, 5});
  w.WriteText("label", "step test");
  w.WriteSparse("sp");
  w.WriteStruct("s", {5, 4, 3, 2, 1});
}

std::string ReadError(const std::filesystem::path& path, const MatOptions& options = {}) {
  try {
    ReadMatDataset(path, options);
  } catch (const InputError& e) {
    return e.what();
  }
  FAIL("expected an InputError");
  return {};
}

std::vector<std::string> Names(const Dataset& ds) {
  std::vector<std::string> out;
  for (const Channel& c : ds.channels) out.push_back(c.name);
  return out;
}

TEST_CASE("MAT v5: every real numeric vector and matrix column becomes a channel", "[io][mat]") {
  TempDir dir;
  const auto path = dir / "log.mat";
  {
    MatWriter w(path);
    REQUIRE(w.ok());
    WriteSignals(w);
  }
  const Dataset ds = ReadMatDataset(path);
  CHECK(ds.name == "log");
  CHECK(ds.source == path.string());
  // Scalars, complex, cell, char and sparse arrays are skipped; struct fields are "s.x".
  CHECK(Names(ds) == std::vector<std::string>{"t", "wob", "rpm", "count", "m_1", "m_2", "s.x"});
  CHECK(ds.index_kind == IndexKind::kSample);
  CHECK(ds.index == std::vector<double>{0, 1, 2, 3, 4});
  CHECK(ds.sample_time == 0.0);
  CHECK(ds.Find("t").values == std::vector<double>{0, 10, 20, 30, 40});
  const Channel& wob = ds.Find("wob");
  CHECK(wob.unit.empty());  // no unit given: unknown, values as stored
  CHECK(wob.values[1] == 20.0);
  CHECK(std::isnan(wob.values[2]));
  CHECK(ds.Find("rpm").values == std::vector<double>{60, 120, 0, 30, 90});
  CHECK(ds.Find("count").values == std::vector<double>{-2, -1, 0, 1, 2});
  CHECK(ds.Find("m_2").values == std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.5});
  CHECK(ds.Find("s.x").values == std::vector<double>{5, 4, 3, 2, 1});
}

TEST_CASE("MAT v5: index variable, units to SI, explicit variables", "[io][mat]") {
  TempDir dir;
  const auto path = dir / "log.mat";
  {
    MatWriter w(path);
    REQUIRE(w.ok());
    WriteSignals(w);
  }
  MatOptions options;
  options.index_variable = "t";
  options.units = {{"t", "ms"}, {"wob", "klb"}, {"rpm", "rpm"}, {"m_2", "kN"}};
  const Dataset ds = ReadMatDataset(path, options);
  CHECK(ds.index_kind == IndexKind::kTime);
  CHECK(ds.index_name == "t");
  CHECK(ds.index_unit == "s");
  CHECK(ds.index[4] == Approx(0.040).epsilon(1e-15));
  CHECK(ds.sample_time == Approx(0.010).epsilon(1e-12));  // inferred: the index is uniform
  CHECK(ds.IndexOf("t") == -1);
  // 1 klb = 1000 * 0.45359237 kg * 9.80665 m/s^2; 60 rpm = 1 rev/s = 2*pi rad/s.
  const Channel& wob = ds.Find("wob");
  CHECK(wob.unit == "N");
  CHECK(wob.source_unit == "klb");
  CHECK(wob.values[0] == Approx(10.0 * 1000.0 * 0.45359237 * 9.80665).epsilon(1e-12));
  CHECK(ds.Find("rpm").values[0] == Approx(2.0 * std::numbers::pi).epsilon(1e-12));
  CHECK(ds.Find("m_2").values[0] == Approx(100.0).epsilon(1e-12));  // 0.1 kN, this column only
  CHECK(ds.Find("m_1").unit.empty());

  MatOptions some;
  some.variables = {"rpm", "s.x"};
  some.sample_time = 0.5;
  const Dataset two = ReadMatDataset(path, some);
  CHECK(Names(two) == std::vector<std::string>{"rpm", "s.x"});
  CHECK(two.sample_time == 0.5);
  CHECK(two.index_kind == IndexKind::kSample);
}

TEST_CASE("MAT v7.3 (HDF5) files read the same", "[io][mat]") {
  TempDir dir;
  const auto path = dir / "log73.mat";
  {
    MatWriter w(path, MAT_FT_MAT73);
    if (!w.ok()) {
      DERRICK_SKIP("this matio is built without HDF5, so it cannot write v7.3 files");
    }
    w.Write<double>("t", 3, 1, {0, 0.5, 1.0});
    w.Write<uint16_t>("n", 3, 1, {1, 2, 65535});
  }
  MatOptions options;
  options.index_variable = "t";
  const Dataset ds = ReadMatDataset(path, options);
  CHECK(ds.Find("n").values == std::vector<double>{1, 2, 65535});
  CHECK(ds.sample_time == 0.5);
}

TEST_CASE("MAT errors name the file and the variable", "[io][mat]") {
  TempDir dir;
  const auto path = dir / "log.mat";
  {
    MatWriter w(path);
    REQUIRE(w.ok());
    WriteSignals(w);
  }
  SECTION("mismatched lengths") {
    const auto bad = dir / "bad.mat";
    {
      MatWriter w(bad);
      w.Write<double>("a", 5, 1, {1, 2, 3, 4, 5});
      w.Write<double>("b", 4, 1, {1, 2, 3, 4});
    }
    CHECK_THAT(ReadError(bad), Contains(bad.string()) && Contains("'b' has 4 rows") &&
                                   Contains("expected 5 like 'a'"));
    MatOptions options;
    options.index_variable = "b";
    CHECK_THAT(ReadError(bad, options), Contains("'a' has 5 rows") && Contains("like 'b'"));
  }
  SECTION("a missing variable") {
    MatOptions options;
    options.variables = {"wob", "hookload"};
    CHECK_THAT(ReadError(path, options), Contains("no variable 'hookload'") &&
                                             Contains("wob, rpm"));
    MatOptions index;
    index.index_variable = "time";
    CHECK_THAT(ReadError(path, index), Contains("no variable 'time'"));
    MatOptions field;
    field.variables = {"s.y"};
    CHECK_THAT(ReadError(path, field), Contains("no variable 's.y'"));
  }
  SECTION("complex, cell, sparse and char variables requested explicitly") {
    for (const auto& [name, why] : std::vector<std::pair<std::string, std::string>>{
             {"z", "complex"}, {"c", "a cell array"}, {"sp", "a sparse matrix"},
             {"label", "a char array"}, {"s", "a struct"}}) {
      MatOptions options;
      options.variables = {name};
      CHECK_THAT(ReadError(path, options), Contains("'" + name + "'") && Contains(why) &&
                                               Contains("expected a real"));
    }
  }
  SECTION("a matrix as the index") {
    MatOptions options;
    options.index_variable = "m";
    CHECK_THAT(ReadError(path, options), Contains("'m' is 5x2") && Contains("expected a vector"));
  }
  SECTION("units: unknown spelling, a variable not read, an index that is not a time or depth") {
    MatOptions unknown;
    unknown.units = {{"wob", "furlong"}};
    CHECK_THAT(ReadError(path, unknown), Contains("'furlong'") && Contains("'wob'"));
    MatOptions unread;
    unread.variables = {"rpm"};
    unread.units = {{"wob", "klb"}};
    CHECK_THAT(ReadError(path, unread), Contains("'wob'") && Contains("not read"));
    MatOptions index;
    index.index_variable = "t";
    index.units = {{"t", "kN"}};
    CHECK_THAT(ReadError(path, index), Contains("'t'") && Contains("expected a time"));
  }
  SECTION("an index that is not increasing") {
    MatOptions options;
    options.index_variable = "count";
    options.variables = {"rpm"};
    CHECK_NOTHROW(ReadMatDataset(path, options));
    options.index_variable = "s.x";
    CHECK_THAT(ReadError(path, options), Contains("not strictly increasing"));
  }
  SECTION("a negative sample time") {
    MatOptions options;
    options.sample_time = -1.0;
    CHECK_THAT(ReadError(path, options), Contains("sample_time"));
  }
  SECTION("not a MAT file, an empty file, a missing file") {
    const auto text = dir / "notes.mat";
    std::ofstream(text) << "hello world, this is not a MAT file\n";
    CHECK_THAT(ReadError(text), Contains(text.string()) && Contains("not a MATLAB .mat file"));
    const auto empty = dir / "empty.mat";
    std::ofstream{empty};
    CHECK_THAT(ReadError(empty), Contains(empty.string()) && Contains("the file is empty"));
    CHECK_THAT(ReadError(dir / "missing.mat"), Contains("missing.mat") && Contains("no such file"));
  }
  SECTION("nothing that can be a channel") {
    const auto only = dir / "only.mat";
    {
      MatWriter w(only);
      w.WriteText("label", "x");
      w.Write<double>("Ts", 1, 1, {0.1});
    }
    CHECK_THAT(ReadError(only), Contains("no real numeric vector"));
  }
}

std::string Bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteBytes(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

using VariableWriter = std::function<void(MatWriter&)>;

// Every prefix of a good file, as an interrupted copy or download leaves it, must be refused: matio
// itself reads the variables before the cut, returns the cut one with bytes it never read, and
// drops the rest, so without the reader's own check a cut file yields wrong data or a "missing
// variable" far from the cause. The one exception is a cut right after a variable: that prefix is
// a complete file with fewer variables, byte for byte what writing only those gives; the sizes of
// such files, written here with matio, are those boundaries.
void CheckEveryCut(const TempDir& dir, mat_ft version, matio_compression compression,
                   const std::vector<VariableWriter>& variables) {
  std::set<size_t> boundaries;
  size_t header_only = 0;  // the size of a file without variables (v5: its 128-byte header)
  std::string bytes;
  for (size_t k = 0; k <= variables.size(); ++k) {
    const auto path = dir / ("first_" + std::to_string(k) + ".mat");
    {
      MatWriter w(path, version, compression);
      REQUIRE(w.ok());
      for (size_t i = 0; i < k; ++i) variables[i](w);
    }
    bytes = Bytes(path);
    boundaries.insert(bytes.size());
    if (k == 0) header_only = bytes.size();
  }
  REQUIRE(bytes.size() > 128);
  REQUIRE_NOTHROW(ReadMatDataset(dir / ("first_" + std::to_string(variables.size()) + ".mat")));
  const auto cut = dir / "cut.mat";
  // A v7.3 file is HDF5, not a sequence of variables: no prefix of it is a complete file.
  const bool hdf5 = version == MAT_FT_MAT73;
  if (hdf5) boundaries.clear(), header_only = 0;
  // Each cut costs a file write and open, so the cuts are every 3rd byte (every 31st for the
  // kilobytes of a v7.3 file; both prime to the 8-byte alignment of MAT elements, so every offset
  // within a tag or a padded value is hit somewhere), every byte next to a variable boundary, the
  // first 200 bytes, and the last byte.
  const auto near_boundary = [&](size_t n) { return boundaries.count(n) || boundaries.count(n - 1) || boundaries.count(n + 1); };
  for (size_t n = 1; n < bytes.size(); ++n) {
    if (n % (hdf5 ? 31 : 3) != 1 && n > 200 && !near_boundary(n) && n + 1 != bytes.size()) continue;
    WriteBytes(cut, std::string_view(bytes).substr(0, n));
    INFO("cut after " << n << " of " << bytes.size() << " bytes");
    if (n == header_only) {
      // No variable at all: a header saved alone cannot be told from a cut one, and the message says both.
      CHECK_THAT(ReadError(cut), Contains("no variables") && Contains("truncated, or saved empty"));
      continue;
    }
    if (boundaries.count(n)) {
      // A complete shorter file: it may still be refused for what it holds (no channel), but it is not cut.
      try {
        ReadMatDataset(cut);
      } catch (const InputError& e) {
        CHECK_THAT(e.what(), !Contains("truncated"));
      }
      continue;
    }
    const std::string error = ReadError(cut);
    INFO(error);
    CHECK_THAT(error, Contains(cut.string()));
    // v5 and v7.3 files start with the text "MATLAB": from there on the message says what happened. Shorter
    // cuts, and cuts of a v4 file (which has no file header), are at least refused.
    if (version != MAT_FT_MAT4 && n >= 6) CHECK_THAT(error, Contains("truncated"));
  }
}

const std::vector<VariableWriter> kThreeSignals = {
    [](MatWriter& w) { w.Write<double>("t", 5, 1, {0, 10, 20, 30, 40}); },
    [](MatWriter& w) { w.Write<double>("wob", 5, 1, {10, 20, kNaN, 40, 50}); },
    [](MatWriter& w) { w.Write<double>("m", 5, 2, {1, 2, 3, 4, 5, 0.1, 0.2, 0.3, 0.4, 0.5}); },
};

TEST_CASE("MAT truncated files are refused at every cut, naming the file", "[io][mat]") {
  TempDir dir;
  SECTION("v5, uncompressed, with every kind of variable") {
    CheckEveryCut(dir, MAT_FT_MAT5, MAT_COMPRESSION_NONE,
                  {[](MatWriter& w) { w.Write<double>("t", 1, 5, {0, 10, 20, 30, 40}); },
                   [](MatWriter& w) { w.Write<float>("rpm", 5, 1, {60, 120, 0, 30, 90}); },
                   [](MatWriter& w) { w.Write<int32_t>("count", 5, 1, {-2, -1, 0, 1, 2}); },
                   [](MatWriter& w) { w.Write<double>("Ts", 1, 1, {0.01}); },
                   [](MatWriter& w) { w.WriteComplex("z", {1, 2, 3, 4, 5}, {1, 1, 1, 1, 1}); },
                   [](MatWriter& w) { w.WriteCell("c", {1, 2, 3, 4, 5}); },
                   [](MatWriter& w) { w.WriteText("label", "step test"); },
                   [](MatWriter& w) { w.WriteSparse("sp"); },
                   [](MatWriter& w) { w.WriteStruct("s", {5, 4, 3, 2, 1}); }});
  }
  SECTION("v5, compressed") { CheckEveryCut(dir, MAT_FT_MAT5, MAT_COMPRESSION_ZLIB, kThreeSignals); }
  SECTION("v4") { CheckEveryCut(dir, MAT_FT_MAT4, MAT_COMPRESSION_NONE, kThreeSignals); }
  SECTION("v7.3 (HDF5)") {
    if (!MatWriter(dir / "probe.mat", MAT_FT_MAT73).ok()) {
      DERRICK_SKIP("this matio is built without HDF5, so it cannot write v7.3 files");
    }
    CheckEveryCut(dir, MAT_FT_MAT73, MAT_COMPRESSION_NONE, kThreeSignals);
  }
  SECTION("a v5 element whose size runs past the end is corrupt; the message says where") {
    const auto path = dir / "log.mat";
    {
      MatWriter w(path);
      WriteSignals(w);
    }
    std::string bytes = Bytes(path);
    // The first element's tag is at byte 128 (after the header): type, then its byte count, both
    // little-endian 32-bit; make the count claim a gigabyte.
    bytes[132] = 0, bytes[133] = 0, bytes[134] = 0, bytes[135] = 0x40;
    const auto bad = dir / "corrupt.mat";
    WriteBytes(bad, bytes);
    CHECK_THAT(ReadError(bad), Contains(bad.string()) && Contains("truncated or corrupt") &&
                                   Contains("variable 1 starts at byte 128"));
  }
}

}  // namespace
}  // namespace derrick::io
