// A structural check of an image file before it is decoded. libpng and libjpeg print their own
// complaints to stderr (a second line before ours) and libjpeg decodes a truncated file into a
// partly grey image without an error; walking the container first turns both into one clean
// error. PNG: the signature, then every chunk's length and CRC-32 up to IEND. JPEG: the marker
// segments up to the first scan, then an end-of-image marker after it, then the entropy-coded data
// (libjpeg-turbo at 1/8 scale, stopping at its first warning, e.g. "Corrupt JPEG data: premature
// end of data segment", which OpenCV's decoder prints and decodes through). Other formats pass.
#pragma once

#include <optional>
#include <string>

namespace uafusion {

// Empty when the bytes are a whole PNG or JPEG (or another format), else why not, e.g.
// "truncated PNG (no IEND chunk)".
std::string ImageBytesProblem(const std::string& bytes);

struct ImageDimensions {
  int width = 0, height = 0;  // pixels, as stored (before any EXIF orientation)
};

// The size a PNG's IHDR chunk or a JPEG's frame header gives, from the file's first bytes alone
// (no pixel is decoded: for sizing memory before the decode); nullopt for another format, or where
// `head` ends before the header.
std::optional<ImageDimensions> ImageDimensionsFromHeader(const std::string& head);

}  // namespace uafusion
