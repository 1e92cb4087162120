#include <gtest/gtest.h>

#include "test_support.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "common/errors.hpp"
#include "common/h5_file.hpp"
#include "common/table_file.hpp"
#include "common/tension_potential.hpp"

using namespace wovenform::common;
using wovenform::testing::TempDir;
using wovenform::testing::message_of;
namespace fs = std::filesystem;

namespace {

/// T11 = 100 e_w^2 + 10 e_w e_f-ish, increasing in own strain; 4 x 3 grid; C over 5 points.
MaterialTables sample() {
  MaterialTables t;
  const int nx = 4, ny = 3;
  std::vector<double> z11, z22;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const double ew = -0.01 + 0.01 * i, ef = -0.005 + 0.005 * j;
      z11.push_back(ew > 0 ? 1000 * ew * (1 + 10 * std::max(ef, 0.0)) + 0.1 * j : 0.1 * j);
      z22.push_back(ef > 0 ? 2000 * ef + 0.3 * i : 0.3 * i);
    }
  t.t11_N = Table2D(-0.01, 0.01, nx, -0.005, 0.005, ny, z11, Outside::clamp, Outside::linear);
  t.t22_N = Table2D(-0.01, 0.01, nx, -0.005, 0.005, ny, z22, Outside::clamp, Outside::linear);
  t.c_Nmm = Table1D(0.0, 0.1, {0.0, 0.01, 0.03, 0.1, 0.3}, Outside::linear, Outside::clamp);
  t.warp_spacing_mm = 2.5;
  t.weft_spacing_mm = 2.75;
  t.provenance = {{"source", "meso virtual tests"}, {"version", "0.1.0"}, {"input", "weave.json"}};
  return t;
}

void expect_same(const MaterialTables& a, const MaterialTables& b) {
  EXPECT_EQ(a.t11_N.values(), b.t11_N.values());
  EXPECT_EQ(a.t22_N.values(), b.t22_N.values());
  EXPECT_EQ(a.c_Nmm.values(), b.c_Nmm.values());
  EXPECT_EQ(a.t11_N.nx(), b.t11_N.nx());
  EXPECT_EQ(a.t11_N.ny(), b.t11_N.ny());
  EXPECT_NEAR(a.t11_N.x0(), b.t11_N.x0(), 1e-15);
  EXPECT_NEAR(a.t11_N.dx(), b.t11_N.dx(), 1e-15);
  EXPECT_NEAR(a.t22_N.y0(), b.t22_N.y0(), 1e-15);
  EXPECT_NEAR(a.t22_N.dy(), b.t22_N.dy(), 1e-15);
  EXPECT_NEAR(a.c_Nmm.dx(), b.c_Nmm.dx(), 1e-15);
  EXPECT_EQ(a.t11_N.below(), b.t11_N.below());
  EXPECT_EQ(a.t11_N.above(), b.t11_N.above());
  EXPECT_EQ(a.c_Nmm.below(), b.c_Nmm.below());
  EXPECT_EQ(a.c_Nmm.above(), b.c_Nmm.above());
  EXPECT_EQ(a.warp_spacing_mm, b.warp_spacing_mm);
  EXPECT_EQ(a.weft_spacing_mm, b.weft_spacing_mm);
  EXPECT_EQ(a.provenance, b.provenance);
  // Same interpolant, including outside the grid.
  for (double x : {-0.02, 0.004, 0.025, 0.05})
    for (double y : {-0.01, 0.002, 0.02}) {
      EXPECT_NEAR(a.t11_N(x, y), b.t11_N(x, y), 1e-12);
      EXPECT_NEAR(a.t22_N(x, y), b.t22_N(x, y), 1e-12);
    }
  EXPECT_NEAR(a.c_Nmm(0.55), b.c_Nmm(0.55), 1e-12);
}

/// The HDF5 layout written by hand, so single pieces can be broken.
struct RawTables {
  std::vector<double> warp{0, 0.01, 0.02}, weft{0, 0.02}, t11{0, 0, 1, 1, 2, 2},
      t22{0, 1, 0, 1, 0, 1}, gamma{0, 0.2, 0.4}, c{0, 1, 2};
  std::vector<std::size_t> t11_shape;  ///< empty: warp x weft
  bool with_c = true;
  void write(const std::string& path) const {
    H5File f(path, H5File::Mode::truncate);
    f.create_group("/tension");
    f.create_group("/shear");
    f.write("/tension/strain_warp", warp, {warp.size()});
    f.write("/tension/strain_weft", weft, {weft.size()});
    f.write("/tension/T11_N", t11,
            t11_shape.empty() ? std::vector<std::size_t>{warp.size(), weft.size()} : t11_shape);
    f.write("/tension/T22_N", t22, {warp.size(), weft.size()});
    f.write("/shear/gamma_rad", gamma, {gamma.size()});
    if (with_c) f.write("/shear/C_Nmm", c, {c.size()});
    f.set_attribute("/", "warp_spacing_mm", 2.0);
    f.set_attribute("/", "weft_spacing_mm", 2.0);
  }
};
}  // namespace

TEST(TableFile, H5RoundTripIsExact) {
  TempDir d("wovenform_test_table_file");
  const std::string p = d / "tables.h5";
  const MaterialTables t = sample();
  write_tables_h5(p, t);
  EXPECT_FALSE(fs::exists(p + ".partial"));
  expect_same(t, read_tables_h5(p));
  // The file is what the contract says, read independently of read_tables_h5.
  H5File f(p, H5File::Mode::read);
  std::vector<std::size_t> dims;
  const auto t11 = f.read_doubles("/tension/T11_N", &dims);
  EXPECT_EQ(dims, (std::vector<std::size_t>{4, 3}));
  EXPECT_EQ(t11[1 * 3 + 2], t.t11_N.at(1, 2));  // row-major, i = warp index
  EXPECT_EQ(f.attribute_string("/shear", "below"), "linear");
  EXPECT_EQ(f.attribute_string("/", "provenance_source"), "meso virtual tests");
  EXPECT_NE(f.attribute_string("/", "units").find("mm"), std::string::npos);
}

TEST(TableFile, RawLayoutReadsAndPolicyDefaults) {
  TempDir d("wovenform_test_table_file");
  const std::string p = d / "raw.h5";
  RawTables().write(p);
  const MaterialTables t = read_tables_h5(p);
  EXPECT_DOUBLE_EQ(t.t11_N(0.015, 0.01), 1.5);
  EXPECT_DOUBLE_EQ(t.c_Nmm(0.3), 1.5);
  EXPECT_EQ(t.t11_N.below(), Outside::clamp);
  EXPECT_EQ(t.t11_N.above(), Outside::linear);
  EXPECT_TRUE(t.provenance.empty());
}

TEST(TableFile, MissingCorruptAndBrokenFilesAreInputErrors) {
  TempDir d("wovenform_test_table_file");
  EXPECT_NE(message_of([&] { read_tables_h5(d / "none.h5"); }).find("none.h5"), std::string::npos);
  const std::string junk = d / "junk.h5";
  std::ofstream(junk) << "this is not HDF5";
  EXPECT_NE(message_of([&] { read_tables_h5(junk); }).find("not an HDF5 file"), std::string::npos);
  // A truncated real file.
  const std::string good = d / "good.h5", cut = d / "cut.h5";
  write_tables_h5(good, sample());
  fs::copy_file(good, cut);
  fs::resize_file(cut, fs::file_size(good) / 2);
  EXPECT_NE(message_of([&] { read_tables_h5(cut); }).find("cut.h5"), std::string::npos);

  const std::string p = d / "raw.h5";
  RawTables r;
  r.with_c = false;
  r.write(p);
  EXPECT_EQ(message_of([&] { read_tables_h5(p); }),
            p + ": at /shear/C_Nmm: got no dataset, expected a dataset there");
  r = RawTables();
  r.t11 = {0, 0, 1, 1, 2};
  r.t11_shape = {5, 1};
  r.write(p);
  EXPECT_NE(message_of([&] { read_tables_h5(p); }).find("at /tension/T11_N: got shape 5 x 1"),
            std::string::npos);
}

TEST(TableFile, NonUniformDecreasingAndNanTablesAreRejected) {
  TempDir d("wovenform_test_table_file");
  const std::string p = d / "raw.h5";
  RawTables r;
  r.warp = {0, 0.01, 0.025};
  r.write(p);
  const std::string msg = message_of([&] { read_tables_h5(p); });
  EXPECT_NE(msg.find("at /tension/strain_warp [1]: got 0.01, expected a uniform grid"),
            std::string::npos)
      << msg;
  r = RawTables();
  r.warp = {0, 0.01 * (1 + 1e-12), 0.02};  // within tolerance
  r.write(p);
  EXPECT_NO_THROW(read_tables_h5(p));
  r = RawTables();
  r.t11 = {0, 0, 2, 2, 1, 1};  // decreasing in warp strain
  r.write(p);
  EXPECT_NE(message_of([&] { read_tables_h5(p); }).find("non-decreasing in warp strain"),
            std::string::npos);
  r = RawTables();
  r.c = {0, 2, 1};
  r.write(p);
  EXPECT_NE(message_of([&] { read_tables_h5(p); }).find("C non-decreasing"), std::string::npos);
  r = RawTables();
  r.t22[3] = std::nan("");
  r.write(p);
  const std::string nan_msg = message_of([&] { read_tables_h5(p); });
  EXPECT_NE(nan_msg.find("/tension/T22_N"), std::string::npos) << nan_msg;
  EXPECT_NE(nan_msg.find("finite"), std::string::npos) << nan_msg;
  r = RawTables();
  r.gamma = {0.4, 0.2, 0};
  r.write(p);
  EXPECT_NE(message_of([&] { read_tables_h5(p); }).find("increasing grid"), std::string::npos);
}

TEST(TableFile, CsvRoundTrip) {
  TempDir d("wovenform_test_table_file");
  const MaterialTables t = sample();
  write_tables_csv(d.dir.string(), t);
  EXPECT_TRUE(fs::exists(d / "tension.csv"));
  EXPECT_TRUE(fs::exists(d / "shear.csv"));
  std::ifstream in(d / "tension.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "eps_warp,eps_weft,T11_N,T22_N");
  std::ifstream sin(d / "shear.csv");
  std::getline(sin, header);
  EXPECT_EQ(header, "gamma_rad,shear_angle_deg,C_Nmm");
  const MaterialTables back = read_tables_csv(d.dir.string());
  expect_same(t, back);
}

TEST(TableFile, CsvNonUniformGridIsReported) {
  TempDir d("wovenform_test_table_file");
  write_tables_csv(d.dir.string(), sample());
  std::ofstream(d / "shear.csv") << "gamma_rad,shear_angle_deg,C_Nmm\n0,0,0\n0.1,5.7,1\n0.3,17,2\n";
  const std::string msg = message_of([&] { read_tables_csv(d.dir.string()); });
  EXPECT_NE(msg.find("shear.csv: at column gamma_rad [1]: got 0.1, expected a uniform grid"),
            std::string::npos)
      << msg;
  std::ofstream(d / "tension.csv")
      << "eps_warp,eps_weft,T11_N,T22_N\n0,0,0,0\n0,0.1,0,1\n0.1,0,1,0\n";
  EXPECT_NE(message_of([&] { read_tables_csv(d.dir.string()); }).find("full grid"),
            std::string::npos);
}

/// Every table set shipped in data/tables reads, starts at zero tension at rest, has a shear
/// couple that does not decrease (what the forming solver needs), and its tensions are usable
/// through their potential (stable at rest: the constructor throws otherwise).
TEST(TableFile, ShippedTableSetsReadAndAreUsableAsPotentials) {
  const std::string root = std::string(WOVENFORM_SOURCE_DIR) + "/data/tables";
  int sets = 0;
  for (const auto& entry : std::filesystem::directory_iterator(root)) {
    if (!entry.is_directory()) continue;
    SCOPED_TRACE(entry.path().string());
    const MaterialTables t = read_tables_csv(entry.path().string());
    EXPECT_NEAR(t.t11_N(0.0, 0.0), 0.0, 1e-9);
    EXPECT_NEAR(t.t22_N(0.0, 0.0), 0.0, 1e-9);
    for (double g = 0.05; g < 1.05; g += 0.05) EXPECT_GE(t.c_Nmm(g) + 1e-12, t.c_Nmm(g - 0.05));
    EXPECT_NO_THROW(TensionPotential(t.t11_N, t.t22_N, t.warp_spacing_mm, t.weft_spacing_mm,
                                     entry.path().string()));
    ++sets;
  }
  EXPECT_GE(sets, 2);
}
