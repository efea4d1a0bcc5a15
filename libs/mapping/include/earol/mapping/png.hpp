#pragma once
/// \file
/// PNG output of 2-D maps (stb_image_write, compiled in src/png.cpp only).

#include <string>
#include <vector>

#include "earol/mapping/entropy_map.hpp"

namespace earol::mapping {

/// Write the entropy image as a colour PNG that a person can open: the paper's palette, red =
/// low entropy (known), purple = high (unknown). Values are scaled by `max_bits` (≤ 0: the
/// image's own max_column_bits). Row 0 of the file is the largest y (north up).
/// Throws earol::Error when the image is empty or the file cannot be written.
void write_entropy_png(const EntropyImage& image, const std::string& path, double max_bits = 0.0);

/// Write a grey-scale PNG of values in [0, 1] (row-major, width × height, row 0 at the top).
void write_gray_png(const std::string& path, int width, int height, const std::vector<double>& values);

}  // namespace earol::mapping
