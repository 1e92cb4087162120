#include <gtest/gtest.h>

#include <filesystem>

#include "common/errors.hpp"
#include "common/h5_file.hpp"

using namespace wovenform::common;
namespace fs = std::filesystem;

TEST(H5File, DatasetsAndAttributesRoundTrip) {
  const std::string p = (fs::temp_directory_path() / "wovenform_test_h5file.h5").string();
  {
    H5File f(p, H5File::Mode::truncate);
    f.create_group("/g");
    f.write("/g/d", std::vector<double>{1.5, -2, 3, 4, 5, 6}, {2, 3});
    f.write("/i", std::vector<int>{7, -8}, {2});
    f.write("/s", std::vector<double>{42.0}, {});  // scalar
    f.set_attribute("/", "x_mm", 2.5);
    f.set_attribute("/g", "note", std::string("µm are not mm"));
    f.set_attribute("/g/d", "units", std::string(""));
    f.set_attribute("/g", "note", std::string("replaced"));
    EXPECT_THROW(f.write("/g/e", std::vector<double>{1, 2, 3}, {2, 2}), std::invalid_argument);
    f.close();
  }
  H5File f(p, H5File::Mode::read);
  EXPECT_TRUE(f.has("/g/d"));
  EXPECT_FALSE(f.has("/g/e"));
  EXPECT_FALSE(f.has("/nothing/deeper"));
  std::vector<std::size_t> dims;
  EXPECT_EQ(f.read_doubles("/g/d", &dims), (std::vector<double>{1.5, -2, 3, 4, 5, 6}));
  EXPECT_EQ(dims, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(f.read_ints("/g/d"), (std::vector<int>{1, -2, 3, 4, 5, 6}));  // converted (1.5 -> 1)
  EXPECT_EQ(f.read_doubles("/i"), (std::vector<double>{7, -8}));
  EXPECT_EQ(f.read_doubles("/s", &dims), (std::vector<double>{42.0}));
  EXPECT_TRUE(dims.empty());
  EXPECT_EQ(f.attribute_double("/", "x_mm"), 2.5);
  EXPECT_EQ(f.attribute_string("/g", "note"), "replaced");
  EXPECT_EQ(f.attribute_string("/g/d", "units"), "");
  EXPECT_EQ(f.attribute_names("/g"), (std::vector<std::string>{"note"}));
  // Wrong kinds are input errors that name the file and the object.
  EXPECT_THROW(f.attribute_double("/g", "note"), InputError);
  EXPECT_THROW(f.attribute_string("/", "x_mm"), InputError);
  EXPECT_THROW(f.read_doubles("/g"), InputError);
  try {
    f.attribute_double("/g", "missing");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              p + ": at /g attribute missing: got no attribute, expected a number");
  }
  f.close();
  fs::remove(p);
}
