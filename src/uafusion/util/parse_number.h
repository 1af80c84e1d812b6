// Strict number parsing for text formats (pairs files, dataset listings, flags): the whole token
// must be a finite number, so "1.5x", "", "nan" and "1e999" are rejected instead of read as
// something else.
#pragma once

#include <string>

namespace uafusion {

// True and *v on a finite double that spans the whole of s.
bool ParseDouble(const std::string& s, double* v);

}  // namespace uafusion
