// PNG output through stb_image_write (Debian libstb-dev); the implementation lives here only.
#include "earol/mapping/png.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "earol/core/error.hpp"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wshadow"
#endif
#include <stb/stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace earol::mapping {

namespace {

/// Fig. 5's palette: hue from red (t = 0, low entropy) through yellow, green and blue to
/// purple (t = 1, high entropy).
void palette(double t, std::uint8_t* rgb) {
  t = std::clamp(t, 0.0, 1.0);
  const double h = t * 280.0 / 60.0;  // hue in sextants
  const double x = 1.0 - std::abs(std::fmod(h, 2.0) - 1.0);
  double r = 0, g = 0, b = 0;
  if (h < 1) { r = 1; g = x; }
  else if (h < 2) { r = x; g = 1; }
  else if (h < 3) { g = 1; b = x; }
  else if (h < 4) { g = x; b = 1; }
  else { r = x; b = 1; }
  rgb[0] = static_cast<std::uint8_t>(std::lround(255.0 * r));
  rgb[1] = static_cast<std::uint8_t>(std::lround(255.0 * g));
  rgb[2] = static_cast<std::uint8_t>(std::lround(255.0 * b));
}

}  // namespace

void write_entropy_png(const EntropyImage& image, const std::string& path, double max_bits) {
  EAROL_CHECK(image.width > 0 && image.height > 0 &&
                  image.bits.size() == static_cast<std::size_t>(image.width) * image.height,
              "write_entropy_png: image is empty or inconsistent (" << image.width << " x "
                                                                   << image.height << ")");
  const double scale = max_bits > 0.0 ? max_bits : image.max_column_bits;
  EAROL_CHECK(scale > 0.0, "write_entropy_png: no positive scale for " << path);
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(image.width) * image.height * 3);
  for (int y = 0; y < image.height; ++y) {
    const int row = image.height - 1 - y;  // north up
    for (int x = 0; x < image.width; ++x)
      palette(image.at(x, y) / scale, &rgb[3 * (static_cast<std::size_t>(row) * image.width + x)]);
  }
  const int ok = stbi_write_png(path.c_str(), image.width, image.height, 3, rgb.data(), image.width * 3);
  EAROL_CHECK(ok != 0, "write_entropy_png: cannot write " << path);
}

void write_gray_png(const std::string& path, int width, int height, const std::vector<double>& values) {
  EAROL_CHECK(width > 0 && height > 0 && values.size() == static_cast<std::size_t>(width) * height,
              "write_gray_png: " << values.size() << " values do not make a " << width << " x "
                                 << height << " image");
  std::vector<std::uint8_t> grey(values.size());
  for (std::size_t i = 0; i < values.size(); ++i)
    grey[i] = static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(values[i], 0.0, 1.0)));
  const int ok = stbi_write_png(path.c_str(), width, height, 1, grey.data(), width);
  EAROL_CHECK(ok != 0, "write_gray_png: cannot write " << path);
}

}  // namespace earol::mapping
