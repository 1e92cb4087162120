#include "meso/mesh/cell_picture.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "common/atomic_file.hpp"

namespace wovenform::meso {
namespace {

std::uint32_t crc32(const std::string& data) {
  static std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xffffffffu;
  for (unsigned char b : data) c = table[(c ^ b) & 0xff] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

void put32(std::string& s, std::uint32_t v) {
  for (int k = 3; k >= 0; --k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
}

void chunk(std::string& png, const char* type, const std::string& data) {
  put32(png, static_cast<std::uint32_t>(data.size()));
  const std::string body = std::string(type, 4) + data;
  png += body;
  put32(png, crc32(body));
}

/// PNG with an uncompressed (stored-block) zlib stream: no zlib dependency, a few MB at most.
std::string encode_png(const std::vector<std::uint8_t>& rgb, int w, int h) {
  std::string raw;
  for (int y = 0; y < h; ++y) {
    raw.push_back(0);  // filter: none
    raw.append(reinterpret_cast<const char*>(&rgb[3 * w * y]), 3 * w);
  }
  std::string z = "\x78\x01";
  std::uint32_t a = 1, b = 0;
  for (unsigned char c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
  for (std::size_t pos = 0; pos < raw.size() || pos == 0;) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - pos);
    const bool last = pos + n == raw.size();
    z.push_back(last ? 1 : 0);
    z.push_back(static_cast<char>(n & 0xff));
    z.push_back(static_cast<char>(n >> 8));
    z.push_back(static_cast<char>(~n & 0xff));
    z.push_back(static_cast<char>((~n >> 8) & 0xff));
    z.append(raw, pos, n);
    pos += n;
    if (last) break;
  }
  put32(z, (b << 16) | a);
  std::string png = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  put32(ihdr, static_cast<std::uint32_t>(w));
  put32(ihdr, static_cast<std::uint32_t>(h));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8 bit, RGB, deflate, no filter, no interlace
  chunk(png, "IHDR", ihdr);
  chunk(png, "IDAT", z);
  chunk(png, "IEND", "");
  return png;
}

}  // namespace

void write_cell_png(const HexMesh& m, const std::string& path, int w, int h) {
  // View: azimuth -35 deg about z, then 50 deg tilt about the screen x axis.
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(-0.95, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(-0.6, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  std::vector<Eigen::Vector3d> p(m.nodes.size());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (std::size_t n = 0; n < p.size(); ++n) {
    p[n] = R * m.nodes[n];
    lo = lo.cwiseMin(p[n]);
    hi = hi.cwiseMax(p[n]);
  }
  const double scale = 0.92 * std::min(w / (hi.x() - lo.x()), h / (hi.y() - lo.y()));
  const double ox = 0.5 * (w - scale * (hi.x() - lo.x())), oy = 0.5 * (h - scale * (hi.y() - lo.y()));
  const auto screen = [&](const Eigen::Vector3d& q) {
    return Eigen::Vector3d(ox + scale * (q.x() - lo.x()), h - (oy + scale * (q.y() - lo.y())), q.z());
  };
  std::vector<std::uint8_t> rgb(3 * w * h, 255);
  std::vector<double> depth(w * h, -std::numeric_limits<double>::infinity());
  const Eigen::Vector3d light = Eigen::Vector3d(0.3, 0.5, 1).normalized();
  for (std::size_t y = 0; y < m.yarn_surface.size(); ++y) {
    const bool warp = m.yarns[y].family == YarnFamily::warp;
    const Eigen::Vector3d base = warp ? Eigen::Vector3d(60, 110, 200) : Eigen::Vector3d(230, 140, 50);
    for (const auto& q : m.yarn_surface[y]) {
      const Eigen::Vector3d nrm =
          (p[q.nodes[2]] - p[q.nodes[0]]).cross(p[q.nodes[3]] - p[q.nodes[1]]).normalized();
      const double shade = 0.3 + 0.7 * std::abs(nrm.dot(light));
      const Eigen::Vector3d col = base * shade;
      for (int t = 0; t < 2; ++t) {
        const Eigen::Vector3d a = screen(p[q.nodes[0]]), b = screen(p[q.nodes[1 + t]]),
                              c = screen(p[q.nodes[2 + t]]);
        const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
        const int x1 = std::min(w - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
        const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
        const int y1 = std::min(h - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
        const double area = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
        if (std::abs(area) < 1e-12) continue;
        for (int py = y0; py <= y1; ++py)
          for (int px = x0; px <= x1; ++px) {
            const double sx = px + 0.5, sy = py + 0.5;
            const double l1 = ((b.x() - sx) * (c.y() - sy) - (c.x() - sx) * (b.y() - sy)) / area;
            const double l2 = ((c.x() - sx) * (a.y() - sy) - (a.x() - sx) * (c.y() - sy)) / area;
            const double l3 = 1 - l1 - l2;
            if (l1 < 0 || l2 < 0 || l3 < 0) continue;
            const double d = l1 * a.z() + l2 * b.z() + l3 * c.z();
            if (d <= depth[py * w + px]) continue;
            depth[py * w + px] = d;
            for (int k = 0; k < 3; ++k)
              rgb[3 * (py * w + px) + k] = static_cast<std::uint8_t>(std::clamp(col[k], 0.0, 255.0));
          }
      }
    }
  }
  common::write_text_atomic(path, encode_png(rgb, w, h));
}

}  // namespace wovenform::meso
