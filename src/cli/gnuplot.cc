#include "gnuplot.h"

#include <fmt/format.h>

#include <cstdlib>
#include <fstream>

#include "commands.h"

namespace uafusion::cli {

void RunGnuplot(const std::filesystem::path& dir, const std::string& name, const std::string& body,
                const GnuplotCanvas& canvas) {
  const std::filesystem::path script = dir / (name + ".gp");
  std::ofstream(script) << fmt::format(
                               "set terminal pngcairo noenhanced size {},{} font 'sans,{}'\n"
                               "set termoption noenhanced\nset output '{}'\n",
                               canvas.width, canvas.height, canvas.font_size,
                               (dir / (name + ".png")).string())
                        << "set datafile separator ','\nset key top left\nset grid\n"
                        << body;
  const std::string cmd = "gnuplot '" + script.string() + "' 2>&1";
  if (std::system(cmd.c_str()) != 0)
    throw CommandError("gnuplot failed on " + script.string() +
                       " (install it: apt-get install gnuplot-nox); the CSVs are written");
}

}  // namespace uafusion::cli
