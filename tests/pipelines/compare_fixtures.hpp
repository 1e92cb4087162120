#pragma once
/// Small inputs shared by the test_compare*.cpp files.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "common/material_tables.hpp"
#include "pipelines/compare/dataset.hpp"

namespace wovenform::pipelines::compare::testing {

inline std::string experiments_dir() { return std::string(WOVENFORM_SOURCE_DIR) + "/data/experiments"; }

/// A test-only normalized shear force [N/mm] at gamma [deg] (of plain-weave size, not data).
inline double test_fnorm(double g_deg) { return 0.0005 * g_deg + 8e-5 * g_deg * g_deg; }

/// Tables with C(gamma) = test_fnorm(gamma) p1 p2 cos(gamma) on 0..max_deg every 1 deg,
/// p1 = p2 = 5.2 mm, linear tensions 2000 N per unit strain.
inline common::MaterialTables test_tables(double max_deg = 50) {
  common::MaterialTables t;
  t.warp_spacing_mm = t.weft_spacing_mm = 5.2;
  const int n = static_cast<int>(max_deg) + 1;
  std::vector<double> c;
  for (int i = 0; i < n; ++i) {
    const double g = i * std::numbers::pi / 180;
    c.push_back(test_fnorm(i) * 5.2 * 5.2 * std::cos(g));
  }
  t.c_Nmm = common::Table1D(0.0, std::numbers::pi / 180, c, common::Outside::clamp,
                            common::Outside::linear, "test C");
  std::vector<double> z11, z22;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      z11.push_back(2000 * 0.005 * i);
      z22.push_back(2000 * 0.005 * j);
    }
  t.t11_N = common::Table2D(0, 0.005, 5, 0, 0.005, 5, z11, common::Outside::clamp,
                            common::Outside::linear, "test T11");
  t.t22_N = common::Table2D(0, 0.005, 5, 0, 0.005, 5, z22, common::Outside::clamp,
                            common::Outside::linear, "test T22");
  t.provenance["source"] = "tests/pipelines/compare_fixtures.hpp";
  return t;
}

/// A dataset built in code: one curve per (group, offset), y = test_fnorm(x) + offset, at
/// irregular angles from x0 to x1.
inline Dataset synthetic_dataset(const std::vector<std::pair<std::string, double>>& groups,
                                 double x0 = 1, double x1 = 45) {
  Dataset d;
  d.name = d.file = "synthetic";
  d.title = "synthetic: test curves";
  d.test = "picture_frame";
  d.x_column = "shear_angle_deg";
  d.x_unit = "deg";
  d.y_quantity = "normalized shear force";
  d.y_unit = "N/mm";
  for (const auto& [g, offset] : groups) {
    Curve c;
    c.label = c.group = g;
    for (int k = 0; k <= 40; ++k) {
      const double s = k / 40.0;
      const double x = x0 + (x1 - x0) * (s + 0.3 * s * (1 - s));  // uneven spacing
      c.x.push_back(x);
      c.y.push_back(test_fnorm(x) + offset);
    }
    d.curves.push_back(c);
  }
  return d;
}

/// Writes `text` to a fresh file in a temporary folder; returns its path.
inline std::string write_temp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "wovenform_test_compare";
  std::filesystem::create_directories(dir);
  const auto path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

}  // namespace wovenform::pipelines::compare::testing
