// Figures through gnuplot (Debian's gnuplot-nox): a real plotting program, and each figure's
// script stays beside its PNG to restyle, so no C++ plotting API is needed.
#pragma once

#include <filesystem>
#include <string>

namespace uafusion::cli {

// The canvas of one figure.
struct GnuplotCanvas {
  int width = 900;     // pixels
  int height = 520;    // pixels
  int font_size = 11;  // points, of the sans font
};

// Writes DIR/NAME.gp (a pngcairo header, then body) and runs gnuplot on it to make DIR/NAME.png.
// Text is plain (noenhanced): names such as h_ratio or sigma_t print as written instead of
// turning what follows an underscore into a subscript. Throws CommandError when gnuplot fails or
// is missing.
void RunGnuplot(const std::filesystem::path& dir, const std::string& name, const std::string& body,
                const GnuplotCanvas& canvas = {});

}  // namespace uafusion::cli
