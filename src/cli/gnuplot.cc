#include "gnuplot.h"

#include <cstdlib>
#include <fstream>

#include "commands.h"

namespace uafusion::cli {

void RunGnuplot(const std::filesystem::path& dir, const std::string& name,
                const std::string& body) {
  const std::filesystem::path script = dir / (name + ".gp");
  std::ofstream(script) << "set terminal pngcairo size 900,520 font 'sans,11'\nset output '"
                        << (dir / (name + ".png")).string() << "'\nset datafile separator ','\n"
                        << "set key top left\nset grid\n"
                        << body;
  const std::string cmd = "gnuplot '" + script.string() + "' 2>&1";
  if (std::system(cmd.c_str()) != 0)
    throw CommandError("gnuplot failed on " + script.string() +
                       " (install it: apt-get install gnuplot-nox); the CSVs are written");
}

}  // namespace uafusion::cli
