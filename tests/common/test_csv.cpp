#include <gtest/gtest.h>

#include "test_support.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/csv.hpp"
#include "common/errors.hpp"

using namespace wovenform::common;
using wovenform::testing::TempDir;
using wovenform::testing::message_of;
namespace fs = std::filesystem;

TEST(Csv, WritesHeaderAndTenDigitsAtomically) {
  TempDir t("wovenform_test_csv");
  const std::string p = t / "history.csv";
  {
    CsvWriter w(p, {"time_s", "force_N"});
    w.row({0.0, 1.0 / 3.0});
    w.row({1e-7, -12345678901.0});
    EXPECT_THROW(w.row({1.0}), std::invalid_argument);
    EXPECT_FALSE(fs::exists(p));
    w.commit();
  }
  std::ifstream in(p);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(all, "time_s,force_N\n0,0.3333333333\n1e-07,-1.23456789e+10\n");
  EXPECT_FALSE(fs::exists(p + ".partial"));
}

TEST(Csv, UncommittedWriterLeavesNothing) {
  TempDir t("wovenform_test_csv");
  const std::string p = t / "x.csv";
  {
    CsvWriter w(p, {"a"});
    w.row({1});
  }
  EXPECT_FALSE(fs::exists(p));
  EXPECT_FALSE(fs::exists(p + ".partial"));
}

TEST(Csv, ReadRoundTripWithQuotesAndCrlf) {
  TempDir t("wovenform_test_csv");
  const std::string p = t / "in.csv";
  std::ofstream(p) << "x, \"name, quoted\" ,z\r\n1,\"say \"\"hi\"\"\",3.5\r\n-2,b,4e3\r\n\r\n";
  const CsvTable tab = read_csv(p);
  ASSERT_EQ(tab.columns.size(), 3u);
  EXPECT_EQ(tab.columns[1], "name, quoted");
  ASSERT_EQ(tab.rows.size(), 2u);
  EXPECT_EQ(tab.rows[0][1], "say \"hi\"");
  const auto z = column_as_double(tab, "z", p);
  EXPECT_EQ(z, (std::vector<double>{3.5, 4000.0}));
  EXPECT_EQ(column_as_double(tab, "x", p), (std::vector<double>{1, -2}));
  // And what CsvWriter writes reads back exactly with 17 digits.
  const std::string q = t / "w.csv";
  CsvWriter w(q, {"v"}, 17);
  w.row({0.1});
  w.row({std::acos(-1.0)});
  w.commit();
  EXPECT_EQ(column_as_double(read_csv(q), "v", q), (std::vector<double>{0.1, std::acos(-1.0)}));
}

TEST(Csv, ErrorsNameFileAndLine) {
  TempDir t("wovenform_test_csv");
  const std::string p = t / "bad.csv";
  std::ofstream(p) << "a,b\n1,2\n3\n";
  EXPECT_EQ(message_of([&] { read_csv(p); }),
            p + ": at line 3: got 1 fields, expected 2 fields, one per header column");
  std::ofstream(p) << "a,b\n1,2\n3,x\n4,nan\n";
  const CsvTable tab = read_csv(p);
  EXPECT_EQ(message_of([&] { column_as_double(tab, "b", "bad.csv"); }),
            "bad.csv: at line 3, column b: got \"x\", expected a finite number");
  std::ofstream(p) << "a,b\n1,2\n3,4\n4,nan\n";
  const CsvTable tab2 = read_csv(p);
  EXPECT_NE(message_of([&] { column_as_double(tab2, "b", "bad.csv"); }).find("line 4"),
            std::string::npos);
  EXPECT_NE(message_of([&] { column_as_double(tab2, "c", "bad.csv"); }).find("no column \"c\""),
            std::string::npos);
  std::ofstream(p) << "";
  EXPECT_NE(message_of([&] { read_csv(p); }).find("empty file"), std::string::npos);
  EXPECT_NE(message_of([&] { read_csv(t / "missing.csv"); }).find("missing.csv"),
            std::string::npos);
  std::ofstream(p) << "a\n\"open\n";
  EXPECT_NE(message_of([&] { read_csv(p); }).find("unclosed quote"), std::string::npos);
}
