/// Loading the stored experiments: frame clips dropped, series sorted, the README's values at
/// selected angles reproduced; bad files refused with the place and the reason.
#include <gtest/gtest.h>

#include <cmath>

#include "common/csv.hpp"
#include "common/errors.hpp"
#include "compare_fixtures.hpp"
#include "pipelines/compare/dataset.hpp"

namespace wovenform::pipelines::compare {
namespace {

using testing::experiments_dir;
using testing::write_temp;

std::string error_of(const std::string& path) {
  try {
    load_dataset(path, experiments_dir());
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CompareDataset, EveryRegisteredDatasetLoads) {
  for (const auto& name : dataset_names()) {
    const auto d = load_dataset(name, experiments_dir());
    EXPECT_FALSE(d.curves.empty()) << name;
    for (const auto& c : d.curves) {
      ASSERT_GE(c.x.size(), 2u) << name << " " << c.label;
      for (std::size_t i = 1; i < c.x.size(); ++i) ASSERT_LE(c.x[i - 1], c.x[i]) << name << " " << c.label;
    }
  }
}

TEST(CompareDataset, Fig28HasSevenSeriesAndDropsFrameClips) {
  const auto d = load_dataset("cao2008/pf_plain_normalized", experiments_dir());
  ASSERT_EQ(d.curves.size(), 7u);
  EXPECT_EQ(d.y_unit, "N/mm");
  EXPECT_EQ(d.quantity, Quantity::normalized_shear_force);
  std::size_t points = 0;
  for (const auto& c : d.curves) points += c.x.size();
  // 1330 rows in the file; frame clips are not data.
  EXPECT_GT(d.dropped_frame_clip, 0);
  EXPECT_EQ(points + static_cast<std::size_t>(d.dropped_frame_clip), 1330u);
  for (const auto& c : d.curves)
    for (double y : c.y) EXPECT_LE(y, 0.30 + 1e-9) << c.label;  // no axis-limit values left
  EXPECT_EQ(d.curves[4].group, "KUL");
  EXPECT_EQ(d.curves[4].label, "KUL 1st.");
}

TEST(CompareDataset, Fig45SplitsPictureFrameAndBiasExtension) {
  EXPECT_EQ(load_dataset("cao2008/pf_plain_normalized_fig45", experiments_dir()).curves.size(), 7u);
  EXPECT_EQ(load_dataset("cao2008/be_plain_normalized_fig45", experiments_dir()).curves.size(), 9u);
  const auto f38 = load_dataset("cao2008/be_plain_force_displacement", experiments_dir());
  EXPECT_EQ(f38.quantity, Quantity::force_displacement);
  ASSERT_EQ(f38.curves.size(), 9u);
  EXPECT_DOUBLE_EQ(f38.curves[0].width_mm, 115);
  EXPECT_DOUBLE_EQ(f38.curves[0].length_mm, 230);
}

/// values_at_selected_angles.csv was made independently (README: linear interpolation in the
/// x-sorted plotted points, frame clips excluded, not across gaps > 3 deg).
TEST(CompareDataset, ReproducesTheValuesAtSelectedAngles) {
  const std::string file = experiments_dir() + "/cao2008/values_at_selected_angles.csv";
  const auto table = common::read_csv(file);
  auto col = [&](const std::string& n) {
    return static_cast<std::size_t>(std::find(table.columns.begin(), table.columns.end(), n) - table.columns.begin());
  };
  struct Pair {
    const char* figure;
    const char* test;
    const char* name;
  };
  int checked = 0;
  for (const Pair p : {Pair{"Fig. 28", "picture_frame", "cao2008/pf_plain_normalized"},
                       Pair{"Fig. 39", "bias_extension", "cao2008/be_plain_normalized"},
                       Pair{"Fig. 45", "picture_frame", "cao2008/pf_plain_normalized_fig45"},
                       Pair{"Fig. 45", "bias_extension", "cao2008/be_plain_normalized_fig45"}}) {
    const auto d = load_dataset(p.name, experiments_dir());
    for (const auto& row : table.rows) {
      if (row[col("figure")] != p.figure || row[col("test")] != p.test || row[col("status")] != "ok") continue;
      const double x = std::stod(row[col("shear_angle_deg")]);
      const double expected = std::stod(row[col("value_interp")]);
      const auto it = std::find_if(d.curves.begin(), d.curves.end(),
                                   [&](const Curve& c) { return c.label == row[col("legend_label")]; });
      ASSERT_NE(it, d.curves.end()) << row[col("legend_label")];
      double y = 0;
      ASSERT_TRUE(interpolate(it->x, it->y, x, d.max_gap, y)) << p.name << " " << it->label << " " << x;
      EXPECT_NEAR(y, expected, 2e-3 * std::abs(expected) + 2e-5) << p.name << " " << it->label << " " << x;
      ++checked;
    }
  }
  EXPECT_GT(checked, 80);
}

const std::string header =
    "figure,test,fabric,group,variant,legend_label,shear_angle_deg,value,unit,point_type,point_index\n";

TEST(CompareDataset, UserFileInTheSameLayoutLoads) {
  const auto path = write_temp("ok.csv", header +
                                             "x,picture_frame,plain_weave,A,,A,0,0.0,N/mm,vertex,0\n"
                                             "x,picture_frame,plain_weave,A,,A,10,0.01,N/mm,vertex,1\n"
                                             "x,picture_frame,plain_weave,A,,A,20,0.30,N/mm,frame_clip,2\n"
                                             "x,picture_frame,plain_weave,A,,A,19.99,0.05,N/mm,vertex,3\n");
  const auto d = load_dataset(path);
  ASSERT_EQ(d.curves.size(), 1u);
  EXPECT_EQ(d.curves[0].x.size(), 3u);
  EXPECT_EQ(d.dropped_frame_clip, 1);
}

TEST(CompareDataset, NaNIsRefusedWithLineAndColumn) {
  const auto e = error_of(write_temp("nan.csv", header +
                                                    "x,picture_frame,plain_weave,A,,A,0,0.0,N/mm,vertex,0\n"
                                                    "x,picture_frame,plain_weave,A,,A,10,nan,N/mm,vertex,1\n"));
  EXPECT_NE(e.find("line 3, column value"), std::string::npos) << e;
  EXPECT_NE(e.find("finite number"), std::string::npos) << e;
}

TEST(CompareDataset, UnsortedSeriesIsRefused) {
  const auto e = error_of(write_temp("unsorted.csv", header +
                                                         "x,picture_frame,plain_weave,A,,A,0,0.0,N/mm,vertex,0\n"
                                                         "x,picture_frame,plain_weave,A,,A,20,0.02,N/mm,vertex,1\n"
                                                         "x,picture_frame,plain_weave,A,,A,10,0.01,N/mm,vertex,2\n"));
  EXPECT_NE(e.find("line 4"), std::string::npos) << e;
  EXPECT_NE(e.find("sorted increasing"), std::string::npos) << e;
}

TEST(CompareDataset, WrongUnitIsRefused) {
  // Fs in N (Fig. 24 style) where a normalized force in N/mm is needed.
  const auto e = error_of(write_temp("unit.csv", header +
                                                     "x,picture_frame,plain_weave,A,,A,0,0.0,N,vertex,0\n"
                                                     "x,picture_frame,plain_weave,A,,A,10,2.0,N,vertex,1\n"));
  EXPECT_NE(e.find("column unit"), std::string::npos) << e;
  EXPECT_NE(e.find("'N/mm'"), std::string::npos) << e;
  // Angles in radians would not say deg: the x range is checked too.
  const auto e2 = error_of(write_temp("deg.csv", header +
                                                     "x,picture_frame,plain_weave,A,,A,0,0.0,N/mm,vertex,0\n"
                                                     "x,picture_frame,plain_weave,A,,A,120,2.0,N/mm,vertex,1\n"));
  EXPECT_NE(e2.find("(-90, 90)"), std::string::npos) << e2;
}

TEST(CompareDataset, MissingColumnUnknownNameAndTooFewPoints) {
  EXPECT_NE(error_of(write_temp("nocol.csv", "legend_label,shear_angle_deg,value\nA,0,0\nA,1,1\n")).find("'unit'"),
            std::string::npos);
  EXPECT_NE(error_of("cao2008/no_such_figure").find("one of cao2008/pf_plain_normalized"), std::string::npos);
  EXPECT_NE(error_of(write_temp("one.csv", header + "x,picture_frame,plain_weave,A,,A,0,0.0,N/mm,vertex,0\n"))
                .find("at least 2 points"),
            std::string::npos);
  EXPECT_NE(error_of(write_temp("empty.csv", header)).find("at least one series"), std::string::npos);
}

TEST(CompareDataset, InterpolationStopsAtGaps) {
  const std::vector<double> x{0, 1, 5}, y{0, 1, 5};
  double v = -1;
  EXPECT_TRUE(interpolate(x, y, 0.5, 3, v));
  EXPECT_DOUBLE_EQ(v, 0.5);
  EXPECT_FALSE(interpolate(x, y, 3, 3, v));  // inside the 4-wide gap
  EXPECT_TRUE(interpolate(x, y, 5, 3, v));
  EXPECT_DOUBLE_EQ(v, 5);
  EXPECT_FALSE(interpolate(x, y, 5.01, 10, v));
  EXPECT_FALSE(interpolate(x, y, -0.01, 10, v));
}

}  // namespace
}  // namespace wovenform::pipelines::compare
