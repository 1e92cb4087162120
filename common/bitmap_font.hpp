#pragma once
/// A 5 x 7 pixel bitmap font (with 2 rows below the baseline for descenders), drawn for
/// wovenform's pictures: digits, A-Z, a-z, space and . , - + _ ( ) : / % ° = [ ] ! ? ' * < > #.
#include <cstdint>
#include <string>
#include <vector>

namespace wovenform::common {

inline constexpr int glyph_width = 5;    ///< pixels
inline constexpr int glyph_height = 9;   ///< pixels: rows 0..6 above the baseline, 7..8 below
inline constexpr int glyph_advance = 6;  ///< pixels from one character to the next
inline constexpr int line_advance = 11;  ///< pixels from one text line to the next

/// True if the font has a glyph for code point `c`.
bool has_glyph(char32_t c);
/// Whether pixel (col, row) of the glyph is set; an unknown code point gives a hollow box.
bool glyph_pixel(char32_t c, int col, int row);
/// UTF-8 to code points (an invalid byte becomes U+FFFD).
std::vector<char32_t> decode_utf8(const std::string& s);

}  // namespace wovenform::common
