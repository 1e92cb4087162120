#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "common/h5_file.hpp"
#include "common/xdmf_writer.hpp"

using namespace wovenform::common;
namespace fs = std::filesystem;

namespace {
struct TempDir {
  fs::path dir = fs::temp_directory_path() / "wovenform_test_xdmf";
  TempDir() { fs::remove_all(dir); }
  ~TempDir() { fs::remove_all(dir); }
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

/// Every start tag is closed by its matching end tag, in order (a well-formedness check).
bool tags_balanced(const std::string& xml) {
  std::vector<std::string> stack;
  const std::regex tag(R"(<(/?)([A-Za-z_][\w:.-]*)[^>]*?(/?)>)");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), tag); it != std::sregex_iterator();
       ++it) {
    const auto& m = *it;
    if (m[3] == "/") continue;  // empty-element tag
    if (m[1] == "/") {
      if (stack.empty() || stack.back() != m[2]) return false;
      stack.pop_back();
    } else {
      stack.push_back(m[2]);
    }
  }
  return stack.empty();
}

// Two cells sharing an edge: a quad 0-1-2-3 and a triangle 1-4-2.
const std::vector<std::vector<int>> mixed_cells{{0, 1, 2, 3}, {1, 4, 2}};
std::vector<double> positions(double z) { return {0, 0, z, 1, 0, z, 1, 1, z, 0, 1, z, 2, 0.5, z}; }
}  // namespace

TEST(XdmfWriter, TwoStepsOfAMixedMeshReadBack) {
  TempDir t;
  XdmfWriter w(t.dir.string(), "result", mixed_cells, 5);
  w.add_step(0.0, positions(0.0), {{"temperature", {1, 2, 3, 4, 5}}},
             {{"shear_angle_deg", {0.5, 1.5}}});
  std::vector<double> disp(15);
  for (std::size_t i = 0; i < disp.size(); ++i) disp[i] = 0.1 * static_cast<double>(i);
  w.add_step(0.25, positions(-2.0), {{"temperature", {6, 7, 8, 9, 10}}, {"displacement_mm", disp}},
             {{"shear_angle_deg", {2.5, 3.5}}});
  EXPECT_FALSE(fs::exists(w.h5_path()));
  EXPECT_FALSE(fs::exists(w.xdmf_path()));
  w.finish();
  EXPECT_TRUE(fs::exists(w.h5_path()));
  EXPECT_FALSE(fs::exists(w.h5_path() + ".partial"));
  EXPECT_FALSE(fs::exists(w.xdmf_path() + ".partial"));

  H5File f(w.h5_path(), H5File::Mode::read);
  std::vector<std::size_t> dims;
  EXPECT_EQ(f.read_ints("/mesh/connectivity", &dims),
            (std::vector<int>{5, 0, 1, 2, 3, 4, 1, 4, 2}));
  EXPECT_EQ(dims, (std::vector<std::size_t>{9}));
  EXPECT_EQ(f.read_doubles("/step_000001/xyz", &dims), positions(-2.0));
  EXPECT_EQ(dims, (std::vector<std::size_t>{5, 3}));
  EXPECT_EQ(f.read_doubles("/step_000000/node/temperature"), (std::vector<double>{1, 2, 3, 4, 5}));
  EXPECT_EQ(f.read_doubles("/step_000001/cell/shear_angle_deg"), (std::vector<double>{2.5, 3.5}));
  EXPECT_EQ(f.read_doubles("/step_000001/node/displacement_mm", &dims), disp);
  EXPECT_EQ(dims, (std::vector<std::size_t>{5, 3}));

  const std::string xml = slurp(w.xdmf_path());
  EXPECT_TRUE(tags_balanced(xml)) << xml;
  EXPECT_EQ(count(xml, "<Grid Name=\"step_"), 2u);
  EXPECT_EQ(count(xml, "CollectionType=\"Temporal\""), 1u);
  EXPECT_NE(xml.find("<Time Value=\"0\"/>"), std::string::npos);
  EXPECT_NE(xml.find("<Time Value=\"0.25\"/>"), std::string::npos);
  EXPECT_EQ(count(xml, "TopologyType=\"Mixed\" NumberOfElements=\"2\""), 2u);
  EXPECT_NE(xml.find("Dimensions=\"9\" NumberType=\"Int\""), std::string::npos);
  EXPECT_EQ(count(xml, "Dimensions=\"5 3\" NumberType=\"Float\""), 3u);  // 2 geometries + 1 vector
  EXPECT_NE(xml.find("AttributeType=\"Vector\" Center=\"Node\""), std::string::npos);
  EXPECT_EQ(count(xml, "Name=\"shear_angle_deg\" AttributeType=\"Scalar\" Center=\"Cell\""), 2u);
  EXPECT_NE(xml.find("result.h5:/step_000001/cell/shear_angle_deg"), std::string::npos);
}

TEST(XdmfWriter, PureQuadMeshUsesQuadrilateral) {
  TempDir t;
  XdmfWriter w(t.dir.string(), "q", {{0, 1, 2, 3}, {1, 4, 5, 2}}, 6);
  w.add_step(1.0, std::vector<double>(18, 0.0), {}, {});
  w.finish();
  const std::string xml = slurp(w.xdmf_path());
  EXPECT_NE(xml.find("TopologyType=\"Quadrilateral\" NumberOfElements=\"2\" NodesPerElement=\"4\""),
            std::string::npos);
  EXPECT_NE(xml.find("Dimensions=\"2 4\""), std::string::npos);
  H5File f(w.h5_path(), H5File::Mode::read);
  EXPECT_EQ(f.read_ints("/mesh/connectivity"), (std::vector<int>{0, 1, 2, 3, 1, 4, 5, 2}));
}

TEST(XdmfWriter, RejectsBadInputAndLeavesNothingWithoutFinish) {
  TempDir t;
  EXPECT_THROW(XdmfWriter(t.dir.string(), "bad", {{0, 1}}, 2), std::invalid_argument);
  EXPECT_THROW(XdmfWriter(t.dir.string(), "bad", {{0, 1, 7}}, 3), std::invalid_argument);
  {
    XdmfWriter w(t.dir.string(), "r", mixed_cells, 5);
    EXPECT_THROW(w.add_step(0, std::vector<double>(14), {}, {}), std::invalid_argument);
    EXPECT_THROW(w.add_step(0, positions(0), {{"x", {1, 2}}}, {}), std::invalid_argument);
    w.add_step(1.0, positions(0), {}, {});
    EXPECT_THROW(w.add_step(0.5, positions(0), {}, {}), std::invalid_argument);  // time went back
    EXPECT_TRUE(fs::exists(w.h5_path() + ".partial"));
  }
  EXPECT_FALSE(fs::exists(t.dir / "r.h5.partial"));
  EXPECT_FALSE(fs::exists(t.dir / "r.h5"));
  EXPECT_FALSE(fs::exists(t.dir / "r.xdmf"));
}

TEST(XdmfWriter, RigidSurfacesTranslatedAtEachStepBesideTheMesh) {
  TempDir t;
  XdmfWriter w(t.dir.string(), "result", mixed_cells, 5);
  const std::vector<double> tri_nodes{0, 0, 0, 1, 0, 0, 0, 1, 0};
  w.add_rigid_surface("punch", tri_nodes, {0, 1, 2});
  EXPECT_THROW(w.add_rigid_surface("punch", tri_nodes, {0, 1, 2}), std::invalid_argument);
  EXPECT_THROW(w.add_rigid_surface("mesh", tri_nodes, {0, 1, 2}), std::invalid_argument);
  EXPECT_THROW(w.add_rigid_surface("die", tri_nodes, {0, 1, 3}), std::invalid_argument);
  EXPECT_THROW(w.add_rigid_surface("die", tri_nodes, {0, 1}), std::invalid_argument);
  EXPECT_THROW(w.add_step(0.0, positions(0.0), {}, {}), std::invalid_argument);  // no offset
  w.add_step(0.0, positions(0.0), {}, {{"shear_angle_deg", {0, 0}}}, {0, 0, 0});
  w.add_step(0.5, positions(0.0), {}, {{"shear_angle_deg", {1, 2}}}, {0, 0, -2.5});
  EXPECT_THROW(w.add_rigid_surface("late", tri_nodes, {0, 1, 2}), std::logic_error);
  w.finish();

  H5File f(w.h5_path(), H5File::Mode::read);
  std::vector<std::size_t> dims;
  EXPECT_EQ(f.read_ints("/surfaces/punch", &dims), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(dims, (std::vector<std::size_t>{1, 3}));
  EXPECT_EQ(f.read_doubles("/step_000000/surfaces/punch"), tri_nodes);
  EXPECT_EQ(f.read_doubles("/step_000001/surfaces/punch"),
            (std::vector<double>{0, 0, -2.5, 1, 0, -2.5, 0, 1, -2.5}));

  const std::string xml = slurp(w.xdmf_path());
  EXPECT_TRUE(tags_balanced(xml)) << xml;
  EXPECT_EQ(count(xml, "CollectionType=\"Spatial\""), 2u);  // one per step
  EXPECT_EQ(count(xml, "<Time "), 2u);                      // on the step, not on its parts
  EXPECT_EQ(count(xml, "<Grid Name=\"mesh\""), 2u);
  EXPECT_EQ(count(xml, "<Grid Name=\"punch\""), 2u);
  EXPECT_EQ(count(xml, "TopologyType=\"Triangle\" NumberOfElements=\"1\""), 2u);
  EXPECT_NE(xml.find("result.h5:/step_000001/surfaces/punch"), std::string::npos);
  // the step's fields stay on the mesh
  EXPECT_NE(xml.find("result.h5:/step_000001/cell/shear_angle_deg"), std::string::npos);
}
