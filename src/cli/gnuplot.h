// Figures through gnuplot (Debian's gnuplot-nox): a real plotting program, and each figure's
// script stays beside its PNG to restyle, so no C++ plotting API is needed.
#pragma once

#include <filesystem>
#include <string>

namespace uafusion::cli {

// Writes DIR/NAME.gp (a pngcairo header, then body) and runs gnuplot on it to make DIR/NAME.png.
// Throws CommandError when gnuplot fails or is missing.
void RunGnuplot(const std::filesystem::path& dir, const std::string& name, const std::string& body);

}  // namespace uafusion::cli
