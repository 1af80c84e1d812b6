// Where the files the project ships (models/) are found at run time: beside or above the
// executable's folder (build/uafusion sees the source tree's models/ one level up), or in
// share/uafusion/models beside an installed bin/.
#pragma once

#include <string>

namespace uafusion::cli {

// $env_var when set and not empty; else models/NAME beside or above the executable's folder, or
// ../share/uafusion/models/NAME, when it exists; else "models/NAME" (relative to the working
// folder).
std::string FindShippedFile(const std::string& name, const char* env_var);

}  // namespace uafusion::cli
