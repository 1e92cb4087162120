#pragma once
/// Measured curves to compare the model with (data/experiments/<source>/, README there).
/// A dataset is one figure of a paper, selected by name (e.g. "cao2008/pf_plain_normalized"), or a
/// CSV file in the same tidy layout (columns legend_label, value, unit, and shear_angle_deg or
/// displacement_mm; optional group, variant, point_type, point_index, test, specimen_width_mm,
/// specimen_length_mm). Rows with point_type = frame_clip are dropped (axis limit, not data).
#include <string>
#include <vector>

namespace wovenform::pipelines::compare {

/// What a dataset measures; fixes the x/y quantities and units.
enum class Quantity {
  normalized_shear_force,  ///< x shear angle [deg], y normalized shear force [N/mm] (Cao Eq. 10/18)
  force_displacement,      ///< x crosshead displacement [mm], y force [N] (bias extension)
};

/// One measured series (one legend entry), sorted by x.
struct Curve {
  std::string label;         ///< legend label, e.g. "KUL 1st."
  std::string group;         ///< laboratory, e.g. "KUL"
  std::string variant;       ///< run or specimen, e.g. "115 x 230 mm"
  double width_mm = 0;       ///< bias-extension specimen W (0: not given)
  double length_mm = 0;      ///< bias-extension specimen H (0: not given)
  std::vector<double> x, y;  ///< x non-decreasing; units of the dataset
};

struct Dataset {
  std::string name;      ///< registered name, or the file path for a user file
  std::string file;      ///< CSV path
  std::string title;     ///< e.g. "Cao et al. 2008, Fig. 28: picture frame, plain weave"
  std::string citation;  ///< full reference ("" for a user file)
  std::string test;      ///< picture_frame | bias_extension | "" (unknown)
  Quantity quantity = Quantity::normalized_shear_force;
  std::string x_column, x_unit;  ///< "shear_angle_deg","deg" or "displacement_mm","mm"
  std::string y_quantity, y_unit;  ///< "normalized shear force","N/mm" or "force","N"
  double max_gap = 3.0;            ///< no interpolation across larger gaps in x (x units)
  double x_uncertainty = 0, y_uncertainty = 0;  ///< digitization error, x/y units (0: unknown)
  std::vector<std::string> notes;  ///< caveats a reader must see (README "Doubts")
  int dropped_frame_clip = 0;      ///< rows dropped as frame clips
  std::vector<Curve> curves;
};

/// Registered dataset names, e.g. "cao2008/pf_plain_normalized".
std::vector<std::string> dataset_names();

/// `name_or_path`: a registered name (file found under experiments_dir, by default
/// common::data_dir() + "/experiments") or a path to a CSV file. InputError (file, line, column,
/// value, expected) on: unknown name, missing column, wrong unit, non-finite number, a series
/// whose x decreases by more than 0.05 (unsorted), fewer than 2 points in a series, no series.
Dataset load_dataset(const std::string& name_or_path, const std::string& experiments_dir = "");

/// Linear interpolation of a curve at x; false if x is outside [x.front(), x.back()] or inside a
/// gap between neighbouring points wider than max_gap.
bool interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double x,
                 double max_gap, double& y);

}  // namespace wovenform::pipelines::compare
