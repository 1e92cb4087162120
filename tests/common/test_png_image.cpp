#include <gtest/gtest.h>
#include <zlib.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/png_image.hpp"

using namespace wovenform::common;
namespace fs = std::filesystem;

namespace {

/// CRC-32 (ISO-HDLC, the PNG one), bit by bit, independent of the writer's zlib crc32.
std::uint32_t crc_bitwise(const std::string& bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
  }
  return c ^ 0xFFFFFFFFu;
}

std::uint32_t be32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int k = 0; k < 4; ++k)
    v = (v << 8) | static_cast<unsigned char>(s[at + static_cast<std::size_t>(k)]);
  return v;
}

struct Decoded {
  int width = 0, height = 0;
  std::vector<Rgb> px;
  std::vector<std::string> chunk_types;
};

/// A minimal PNG reader for what the writer produces (8-bit RGB, filter type 0 rows).
Decoded decode_png(const std::string& png) {
  Decoded d;
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  std::string idat;
  std::size_t at = 8;
  while (at + 12 <= png.size()) {
    const std::uint32_t len = be32(png, at);
    const std::string type = png.substr(at + 4, 4);
    const std::string data = png.substr(at + 8, len);
    EXPECT_EQ(be32(png, at + 8 + len), crc_bitwise(type + data)) << "CRC of " << type;
    d.chunk_types.push_back(type);
    if (type == "IHDR") {
      d.width = static_cast<int>(be32(data, 0));
      d.height = static_cast<int>(be32(data, 4));
      EXPECT_EQ(data[8], 8);  // bit depth
      EXPECT_EQ(data[9], 2);  // RGB
    } else if (type == "IDAT") {
      idat += data;
    }
    at += 12 + len;
  }
  EXPECT_EQ(at, png.size());
  const std::size_t stride = 1 + 3 * static_cast<std::size_t>(d.width);
  std::string raw(stride * static_cast<std::size_t>(d.height), '\0');
  uLongf raw_len = static_cast<uLongf>(raw.size());
  EXPECT_EQ(
      uncompress(reinterpret_cast<Bytef*>(raw.data()), &raw_len,
                 reinterpret_cast<const Bytef*>(idat.data()), static_cast<uLong>(idat.size())),
      Z_OK);
  EXPECT_EQ(raw_len, raw.size());
  for (int j = 0; j < d.height; ++j) {
    const std::size_t row = static_cast<std::size_t>(j) * stride;
    EXPECT_EQ(raw[row], '\0');
    for (int i = 0; i < d.width; ++i) {
      const std::size_t p = row + 1 + 3 * static_cast<std::size_t>(i);
      d.px.push_back({static_cast<unsigned char>(raw[p]), static_cast<unsigned char>(raw[p + 1]),
                      static_cast<unsigned char>(raw[p + 2])});
    }
  }
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int count_colour(const Image& img, Rgb c) {
  int n = 0;
  for (int j = 0; j < img.height(); ++j)
    for (int i = 0; i < img.width(); ++i) n += img.get(i, j) == c;
  return n;
}

const Rgb white{255, 255, 255}, red{255, 0, 0}, blue{0, 0, 255};

}  // namespace

TEST(PngImage, WrittenFileDecodesToThePixels) {
  Image img(7, 5, {10, 20, 30});
  img.set(0, 0, red);
  img.set(6, 4, blue);
  img.set(3, 2, {1, 2, 3});
  img.set(-1, 0, red);  // clipped, no effect
  img.set(7, 4, red);
  const fs::path p = fs::temp_directory_path() / "wovenform_test_png.png";
  img.write_png(p.string());
  EXPECT_FALSE(fs::exists(p.string() + ".partial"));
  const Decoded d = decode_png(slurp(p));
  fs::remove(p);
  EXPECT_EQ(d.chunk_types, (std::vector<std::string>{"IHDR", "IDAT", "IEND"}));
  ASSERT_EQ(d.width, 7);
  ASSERT_EQ(d.height, 5);
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 7; ++i) EXPECT_EQ(d.px[static_cast<std::size_t>(j * 7 + i)], img.get(i, j));
  EXPECT_EQ(d.px[0], red);
  EXPECT_EQ(d.px[34], blue);
  EXPECT_EQ(d.px[2 * 7 + 3], (Rgb{1, 2, 3}));
  EXPECT_EQ(d.px[1], (Rgb{10, 20, 30}));
  EXPECT_THROW(img.get(7, 0), std::out_of_range);
}

TEST(PngImage, TriangleCoversPixelCentresInside) {
  Image img(20, 20);
  const double x[3] = {0, 10, 0}, y[3] = {0, 0, 10}, z[3] = {0, 0, 0};
  const Rgb c[3] = {red, red, red};
  img.triangle(x, y, z, c);
  // Centres (i+0.5, j+0.5) with i + j + 1 <= 10.
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 20; ++i) EXPECT_EQ(img.get(i, j) == red, i + j <= 9) << i << " " << j;
  EXPECT_EQ(count_colour(img, red), 55);
  // Orientation does not matter; a degenerate triangle draws nothing.
  Image img2(20, 20);
  const double xr[3] = {0, 0, 10}, yr[3] = {0, 10, 0};
  img2.triangle(xr, yr, z, c);
  EXPECT_EQ(count_colour(img2, red), 55);
  const double xd[3] = {0, 5, 10}, yd[3] = {0, 5, 10};
  Image img3(20, 20);
  img3.triangle(xd, yd, z, c);
  EXPECT_EQ(count_colour(img3, red), 0);
}

TEST(PngImage, GouraudInterpolatesColour) {
  Image img(101, 3);
  const double x[3] = {0.5, 100.5, 0.5}, y[3] = {-10, 1.5, 13}, z[3] = {0, 0, 0};
  const Rgb c[3] = {{0, 0, 0}, {200, 100, 50}, {0, 0, 0}};
  img.triangle(x, y, z, c);
  // Along the row y = 1.5 the weight of vertex 1 grows linearly with x.
  EXPECT_EQ(img.get(0, 1), (Rgb{0, 0, 0}));
  const Rgb mid = img.get(50, 1);
  EXPECT_NEAR(mid.r, 100, 1);
  EXPECT_NEAR(mid.g, 50, 1);
  EXPECT_NEAR(mid.b, 25, 1);
}

TEST(PngImage, SmallerDepthWins) {
  const double x[3] = {0, 20, 0}, y[3] = {0, 0, 20};
  const double near_z[3] = {1, 1, 1}, far_z[3] = {2, 2, 2};
  const Rgb reds[3] = {red, red, red}, blues[3] = {blue, blue, blue};
  Image a(10, 10), b(10, 10);
  a.triangle(x, y, near_z, reds);
  a.triangle(x, y, far_z, blues);  // behind: hidden
  b.triangle(x, y, far_z, blues);
  b.triangle(x, y, near_z, reds);  // in front: drawn over
  EXPECT_EQ(a.get(2, 2), red);
  EXPECT_EQ(b.get(2, 2), red);
  // Two crossing planes: each wins where it is nearer.
  Image c(40, 1);
  const double xs[3] = {0, 40, 0}, ys[3] = {-1, -1, 30};
  const double rising[3] = {0, 4, 0}, falling[3] = {4, 0, 4};
  c.triangle(xs, ys, rising, reds);
  c.triangle(xs, ys, falling, blues);
  EXPECT_EQ(c.get(5, 0), red);
  EXPECT_EQ(c.get(30, 0), blue);
}

TEST(PngImage, Lines) {
  Image img(30, 30);
  img.line(2, 3, 12, 3, red);
  for (int i = 2; i <= 12; ++i) EXPECT_EQ(img.get(i, 3), red);
  EXPECT_EQ(img.get(13, 3), white);
  img.line(20.5, 0.5, 20.5, 29.5, blue);
  EXPECT_EQ(count_colour(img, blue), 30);
}

namespace {
/// The box of the pixels text changed: {x0, y0, x1, y1} (inclusive), or x0 = -1 when none.
std::array<int, 4> inked_box(const Image& img) {
  std::array<int, 4> b{-1, -1, -1, -1};
  for (int j = 0; j < img.height(); ++j)
    for (int i = 0; i < img.width(); ++i)
      if (img.get(i, j) != Rgb{255, 255, 255}) {
        if (b[0] < 0) b = {i, j, i, j};
        b = {std::min(b[0], i), std::min(b[1], j), std::max(b[2], i), std::max(b[3], j)};
      }
  return b;
}
}  // namespace

TEST(PngImage, TextIsAntialiasedInsideItsMeasuredBox) {
  Image t(200, 60);
  const std::string s = "shear angle 12.5\u00B0";
  t.text(10, 5, s, red, 2);
  const auto b = inked_box(t);
  ASSERT_GE(b[0], 0) << "no text drawn (is fonts-dejavu-core installed?)";
  EXPECT_GE(b[0], 10);
  EXPECT_GE(b[1], 5);
  EXPECT_LT(b[2], 10 + text_width(s, 2));
  EXPECT_LT(b[3], 5 + text_height(s, 2));
  EXPECT_GT(b[2] - b[0], text_width(s, 2) / 2);  // the whole string, not one glyph
  // antialiased: pixels between the background and the text colour, all of its hue
  int full = 0, partial = 0;
  for (int j = 0; j < t.height(); ++j)
    for (int i = 0; i < t.width(); ++i) {
      const Rgb p = t.get(i, j);
      if (p == white) continue;
      EXPECT_EQ(p.r, 255);
      EXPECT_EQ(p.g, p.b);
      (p == red ? full : partial)++;
    }
  EXPECT_GT(full, 20);
  EXPECT_GT(partial, 20);
  // a larger scale, a larger box; lines stack; clipping at the image's edge is silent
  EXPECT_GT(text_width(s, 3), text_width(s, 2));
  EXPECT_GT(text_height("a\nb", 2), text_height("a", 2));
  EXPECT_EQ(text_width("12\n345", 2), text_width("345", 2));
  EXPECT_EQ(text_width("", 2), 0);
  t.text(190, 50, s, blue, 2);
}

TEST(PngImage, TextHasTheSymbolsOfTheLabels) {
  // gamma, epsilon, degree, micro: each draws something distinct from a missing-glyph box
  const std::vector<std::string> symbols{"\u03B3", "\u03B5", "\u00B0", "\u00B5"};
  std::vector<std::vector<Rgb>> seen;
  for (const auto& g : symbols) {
    Image t(40, 40);
    t.text(5, 5, g, red, 3);
    ASSERT_GE(inked_box(t)[0], 0) << g;
    std::vector<Rgb> px;
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i) px.push_back(t.get(i, j));
    for (const auto& other : seen) EXPECT_NE(px, other) << g;
    seen.push_back(px);
  }
}

TEST(PngImage, ColormapIsOrderedByLightness) {
  double last = -1;
  for (int k = 0; k <= 100; ++k) {
    const Rgb c = colormap(k / 100.0);
    const double luma = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
    EXPECT_GT(luma, last) << k;
    last = luma;
  }
  EXPECT_EQ(colormap(-3), colormap(0));
  EXPECT_EQ(colormap(7), colormap(1));
  EXPECT_EQ(colormap(std::nan("")), (Rgb{128, 128, 128}));
}

TEST(PngImage, ColorbarStaysInItsBox) {
  Image img(200, 300);
  colorbar(img, 20, 30, 120, 240, 0.0, 42.0, "shear angle (deg)");
  int inked = 0;
  for (int j = 0; j < 300; ++j)
    for (int i = 0; i < 200; ++i) {
      const bool inside = i >= 20 && i < 140 && j >= 30 && j < 270;
      if (!inside) {
        EXPECT_EQ(img.get(i, j), white) << i << " " << j;
      }
      inked += img.get(i, j) != white;
    }
  EXPECT_GT(inked, 1000);
  // Top of the bar is the high end of the map, bottom the low end.
  auto coloured = [](Rgb c) { return !(c.r == c.g && c.g == c.b); };  // not the (grey) text
  int top = -1, bottom = -1;
  for (int j = 30; j < 270 && top < 0; ++j)
    if (coloured(img.get(25, j))) top = j;
  for (int j = 269; j >= 30 && bottom < 0; --j)
    if (coloured(img.get(25, j))) bottom = j;
  ASSERT_GT(top, 30);
  ASSERT_GT(bottom, top + 100);
  auto near = [](Rgb a, Rgb b) {
    return std::abs(a.r - b.r) <= 8 && std::abs(a.g - b.g) <= 8 && std::abs(a.b - b.b) <= 8;
  };
  EXPECT_TRUE(near(img.get(25, top), colormap(1.0)));
  EXPECT_TRUE(near(img.get(25, bottom), colormap(0.0)));
  EXPECT_THROW(colorbar(img, 0, 0, 50, 50, 0, std::nan(""), "x"), std::invalid_argument);
}
