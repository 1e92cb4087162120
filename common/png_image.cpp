#include "common/png_image.hpp"

#include <cairo.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "common/atomic_file.hpp"

namespace wovenform::common {

Image::Image(int width, int height, Rgb background) : w_(width), h_(height) {
  if (width <= 0 || height <= 0 || width > 1 << 15 || height > 1 << 15)
    throw std::invalid_argument("image size " + std::to_string(width) + " x " +
                                std::to_string(height) + ", expected 1..32768 pixels each way");
  const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  px_.assign(n, background);
  depth_.assign(n, std::numeric_limits<double>::infinity());
}

void Image::set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
  px_[static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(x)] = c;
}

Rgb Image::get(int x, int y) const {
  if (x < 0 || y < 0 || x >= w_ || y >= h_)
    throw std::out_of_range("pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                            ") outside " + std::to_string(w_) + " x " + std::to_string(h_));
  return px_[static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) +
             static_cast<std::size_t>(x)];
}

void Image::triangle(const double x[3], const double y[3], const double depth[3], const Rgb c[3]) {
  // Twice the signed area; edge functions divided by it are the barycentric coordinates.
  const double area = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
  if (!(std::abs(area) > 0) || !std::isfinite(area)) return;
  const double inv = 1.0 / area;
  const int i0 = std::max(0, static_cast<int>(std::floor(std::min({x[0], x[1], x[2]}))));
  const int i1 = std::min(w_ - 1, static_cast<int>(std::ceil(std::max({x[0], x[1], x[2]}))));
  const int j0 = std::max(0, static_cast<int>(std::floor(std::min({y[0], y[1], y[2]}))));
  const int j1 = std::min(h_ - 1, static_cast<int>(std::ceil(std::max({y[0], y[1], y[2]}))));
  for (int j = j0; j <= j1; ++j) {
    const double py = j + 0.5;
    for (int i = i0; i <= i1; ++i) {
      const double px = i + 0.5;
      const double b0 = ((x[1] - px) * (y[2] - py) - (x[2] - px) * (y[1] - py)) * inv;
      const double b1 = ((x[2] - px) * (y[0] - py) - (x[0] - px) * (y[2] - py)) * inv;
      const double b2 = 1.0 - b0 - b1;
      if (b0 < 0 || b1 < 0 || b2 < -1e-12) continue;
      const double d = b0 * depth[0] + b1 * depth[1] + b2 * depth[2];
      const std::size_t k =
          static_cast<std::size_t>(j) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(i);
      if (!(d < depth_[k])) continue;
      depth_[k] = d;
      auto mix = [&](unsigned char Rgb::*ch) {
        const double v = b0 * (c[0].*ch) + b1 * (c[1].*ch) + b2 * (c[2].*ch);
        return static_cast<unsigned char>(std::clamp(std::lround(v), 0L, 255L));
      };
      px_[k] = {mix(&Rgb::r), mix(&Rgb::g), mix(&Rgb::b)};
    }
  }
}

void Image::line(double x0, double y0, double x1, double y1, Rgb c) {
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
  // Clip the parameter range to a margin around the image so huge coordinates stay cheap.
  const double n = std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)));
  const double steps = std::min(n, 4.0 * (w_ + h_));
  for (int s = 0; s <= static_cast<int>(steps); ++s) {
    const double t = steps > 0 ? s / steps : 0.0;
    set(static_cast<int>(std::floor(x0 + t * (x1 - x0))),
        static_cast<int>(std::floor(y0 + t * (y1 - y0))), c);
  }
}

// Text through cairo and fontconfig: DejaVu Sans (Debian fonts-dejavu-core), antialiased, any
// Unicode character the font has (gamma, epsilon, degree). Each text is drawn as coverage into
// an A8 surface of its size and blended into the raster in the text's colour.
namespace {
constexpr const char* kFont = "DejaVu Sans";
double font_px(int scale) { return 7.0 * std::max(1, scale); }  // em: cap height ~5.1 px per scale
int line_px(int scale) { return static_cast<int>(std::ceil(1.3 * font_px(scale))); }

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out(1);
  for (char ch : s) {
    if (ch == '\n')
      out.emplace_back();
    else
      out.back() += ch;
  }
  return out;
}

/// A cairo context on `surface` with the font set at `scale`.
cairo_t* text_context(cairo_surface_t* surface, int scale) {
  cairo_t* cr = cairo_create(surface);
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, font_px(scale));
  return cr;
}

/// The box of `s` at `scale` (pixels: the widest line's advance, the lines' height) and the
/// font's ascent, from one probe context.
struct TextBox {
  int w, h;
  double ascent;
};
TextBox measure(const std::string& s, int scale) {
  cairo_surface_t* probe = cairo_image_surface_create(CAIRO_FORMAT_A8, 1, 1);
  cairo_t* cr = text_context(probe, scale);
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  const auto lines = lines_of(s);
  double w = 0;
  for (const auto& line : lines) {
    cairo_text_extents_t e;
    cairo_text_extents(cr, line.c_str(), &e);
    w = std::max(w, e.x_advance);
  }
  cairo_destroy(cr);
  cairo_surface_destroy(probe);
  const int h = (static_cast<int>(lines.size()) - 1) * line_px(scale) +
                static_cast<int>(std::ceil(fe.ascent + fe.descent));
  return {s.empty() ? 0 : static_cast<int>(std::ceil(w)), h, fe.ascent};
}
}  // namespace

void Image::text(int x, int y, const std::string& s, Rgb c, int scale) {
  const TextBox box = measure(s, scale);
  const int w = box.w, h = box.h;
  if (w <= 0 || h <= 0) return;
  cairo_surface_t* mask = cairo_image_surface_create(CAIRO_FORMAT_A8, w, h);
  cairo_t* cr = text_context(mask, scale);
  const auto lines = lines_of(s);
  for (std::size_t k = 0; k < lines.size(); ++k) {
    cairo_move_to(cr, 0, box.ascent + static_cast<double>(k) * line_px(scale));
    cairo_show_text(cr, lines[k].c_str());
  }
  cairo_destroy(cr);
  cairo_surface_flush(mask);
  const unsigned char* a = cairo_image_surface_get_data(mask);
  const int stride = cairo_image_surface_get_stride(mask);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const int cov = a[j * stride + i];
      if (cov == 0 || x + i < 0 || y + j < 0 || x + i >= w_ || y + j >= h_) continue;
      Rgb& p = px_[static_cast<std::size_t>(y + j) * static_cast<std::size_t>(w_) +
                   static_cast<std::size_t>(x + i)];
      auto mix = [&](unsigned char bg, unsigned char fg) {
        return static_cast<unsigned char>((bg * (255 - cov) + fg * cov + 127) / 255);
      };
      p = {mix(p.r, c.r), mix(p.g, c.g), mix(p.b, c.b)};
    }
  cairo_surface_destroy(mask);
}

int text_width(const std::string& s, int scale) { return measure(s, scale).w; }

int text_height(const std::string& s, int scale) { return measure(s, scale).h; }

namespace {
void put_u32(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out += static_cast<char>((v >> shift) & 0xFF);
}
void put_chunk(std::string& out, const char type[5], const std::string& data) {
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  const std::string body = std::string(type, 4) + data;
  out += body;
  put_u32(out, static_cast<std::uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(body.data()),
                                                static_cast<uInt>(body.size()))));
}
}  // namespace

std::string Image::png_bytes() const {
  // Raw scanlines: filter type 0 (none) then RGB triples.
  std::string raw;
  raw.reserve(static_cast<std::size_t>(h_) * (1 + 3 * static_cast<std::size_t>(w_)));
  for (int j = 0; j < h_; ++j) {
    raw += '\0';
    for (int i = 0; i < w_; ++i) {
      const Rgb p = px_[static_cast<std::size_t>(j) * static_cast<std::size_t>(w_) +
                        static_cast<std::size_t>(i)];
      raw += static_cast<char>(p.r);
      raw += static_cast<char>(p.g);
      raw += static_cast<char>(p.b);
    }
  }
  uLongf zlen = compressBound(static_cast<uLong>(raw.size()));
  std::string z(zlen, '\0');
  if (compress2(reinterpret_cast<Bytef*>(z.data()), &zlen,
                reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()),
                6) != Z_OK)
    throw std::runtime_error("png: zlib compression failed");
  z.resize(zlen);

  std::string ihdr;
  put_u32(ihdr, static_cast<std::uint32_t>(w_));
  put_u32(ihdr, static_cast<std::uint32_t>(h_));
  ihdr += std::string("\x08\x02\x00\x00\x00",
                      5);  // 8 bit, RGB, deflate, adaptive filters, no interlace
  std::string out("\x89PNG\r\n\x1a\n", 8);
  put_chunk(out, "IHDR", ihdr);
  put_chunk(out, "IDAT", z);
  put_chunk(out, "IEND", "");
  return out;
}

void Image::write_png(const std::string& path) const { write_text_atomic(path, png_bytes()); }

Rgb colormap(double t) {
  if (std::isnan(t)) return {128, 128, 128};
  // Ten stops along viridis (sRGB), interpolated linearly.
  static const std::array<Rgb, 10> stops{{{0x44, 0x01, 0x54},
                                          {0x48, 0x28, 0x78},
                                          {0x3e, 0x49, 0x89},
                                          {0x31, 0x68, 0x8e},
                                          {0x26, 0x82, 0x8e},
                                          {0x1f, 0x9e, 0x89},
                                          {0x35, 0xb7, 0x79},
                                          {0x6e, 0xce, 0x58},
                                          {0xb5, 0xde, 0x2b},
                                          {0xfd, 0xe7, 0x25}}};
  const double s = std::clamp(t, 0.0, 1.0) * (stops.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(s), stops.size() - 2);
  const double f = s - static_cast<double>(i);
  auto lerp = [&](unsigned char a, unsigned char b) {
    return static_cast<unsigned char>(std::lround(a + f * (b - a)));
  };
  return {lerp(stops[i].r, stops[i + 1].r), lerp(stops[i].g, stops[i + 1].g),
          lerp(stops[i].b, stops[i + 1].b)};
}

namespace {
/// A 1-2-5 step giving about `target` intervals over `span`.
double nice_step(double span, int target) {
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / mag;
  return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * mag;
}
}  // namespace

void colorbar(Image& img, int x, int y, int w, int h, double vmin, double vmax,
              const std::string& title) {
  if (!std::isfinite(vmin) || !std::isfinite(vmax))
    throw std::invalid_argument("colorbar: range " + std::to_string(vmin) + " .. " +
                                std::to_string(vmax) + ", expected finite values");
  if (vmax < vmin) std::swap(vmin, vmax);
  if (vmax == vmin) {
    const double pad = vmin == 0 ? 0.5 : 0.5 * std::abs(vmin);
    vmin -= pad;
    vmax += pad;
  }
  const Rgb black{0, 0, 0};
  // Labels at 14 px; a title too wide for the box goes onto two lines before its unit, "(...)".
  const int s = h < 120 ? 1 : 2;
  std::string shown = title;
  if (text_width(shown, s) > w)
    if (const auto cut = shown.rfind(" ("); cut != std::string::npos) shown[cut] = '\n';
  img.text(x, y, shown, black, text_width(shown, s) > w ? 1 : s);
  const int label_h = text_height("0", s);
  const int half = label_h / 2 + 1;  // room for the end labels
  const int top = y + text_height(shown, s) + 3 * s + half, bottom = y + h - 1 - half;
  const int bar_w = std::max(8, std::min(w / 4, 12 * s));
  if (bottom - top < 4) return;
  for (int j = top; j <= bottom; ++j) {
    const Rgb c = colormap(static_cast<double>(bottom - j) / (bottom - top));
    for (int i = x; i < x + bar_w; ++i) img.set(i, j, c);
  }
  img.line(x, top, x + bar_w - 1, top, black);
  img.line(x, bottom, x + bar_w - 1, bottom, black);
  img.line(x, top, x, bottom, black);
  img.line(x + bar_w - 1, top, x + bar_w - 1, bottom, black);
  const int ticks = std::clamp((bottom - top) / (label_h * 2), 1, 8);
  const double step = nice_step(vmax - vmin, ticks);
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  for (double v = std::ceil(vmin / step - 1e-9) * step; v <= vmax + 1e-9 * step; v += step) {
    const int j =
        static_cast<int>(std::lround(bottom - (v - vmin) / (vmax - vmin) * (bottom - top)));
    img.line(x + bar_w, j, x + bar_w + 3 * s, j, black);
    char label[32];
    std::snprintf(label, sizeof label, "%.*f", decimals, std::abs(v) < 1e-12 * step ? 0.0 : v);
    img.text(x + bar_w + 5 * s, j - label_h / 2, label, black, s);
  }
}

}  // namespace wovenform::common
