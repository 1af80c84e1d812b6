#include "uafusion/features/image_file_check.h"

#include <turbojpeg.h>
#include <zlib.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace uafusion {

namespace {

uint32_t BigEndian32(const std::string& b, size_t at) {
  return (uint32_t(uint8_t(b[at])) << 24) | (uint32_t(uint8_t(b[at + 1])) << 16) |
         (uint32_t(uint8_t(b[at + 2])) << 8) | uint32_t(uint8_t(b[at + 3]));
}

// Chunks: 4-byte length, 4-byte type, data, CRC-32 of type and data (PNG spec, section 5.3).
std::string PngProblem(const std::string& b) {
  size_t at = 8;
  while (at + 12 <= b.size()) {
    const uint32_t length = BigEndian32(b, at);
    if (length > 0x7fffffffu) return "damaged PNG (a chunk length beyond 2^31)";
    if (b.size() - at - 12 < length) return "truncated PNG (a chunk runs past the end of the file)";
    const auto* type = reinterpret_cast<const Bytef*>(b.data() + at + 4);
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), type, uInt(length + 4));
    if (crc != BigEndian32(b, at + 8 + length))
      return "damaged PNG (chunk " + b.substr(at + 4, 4) + " fails its CRC)";
    if (b.compare(at + 4, 4, "IEND") == 0) return "";
    at += 12 + length;
  }
  return "truncated PNG (no IEND chunk)";
}

// Marker segments (0xFF, a marker, a 2-byte length counting itself) up to the first start of
// scan; entropy-coded data stuffs every 0xFF it holds, so an end-of-image 0xFF 0xD9 after the
// scan is the image's own (data appended after it, as some cameras do, is allowed).
std::string JpegProblem(const std::string& b) {
  size_t at = 2;
  while (true) {
    while (at < b.size() && uint8_t(b[at]) == 0xFF) ++at;  // fill bytes
    if (at + 3 > b.size()) return "truncated JPEG (ends before its image data)";
    const uint8_t marker = uint8_t(b[at]);
    const size_t length = (size_t(uint8_t(b[at + 1])) << 8) | uint8_t(b[at + 2]);
    if (length < 2) return "damaged JPEG (a segment length below 2)";
    if (marker == 0xDA) break;  // start of scan
    at += 1 + length;
  }
  if (b.find("\xFF\xD9", at) == std::string::npos)
    return "truncated JPEG (no end-of-image marker after its image data)";
  return "";
}

// The entropy-coded data, which the marker walk cannot judge: libjpeg-turbo decodes it at 1/8
// scale (every Huffman code is read; the inverse DCT is cut to the DC term) and stops at the first
// warning, which it keeps instead of printing ("Corrupt JPEG data: ..." on stderr from OpenCV's
// decoder, which then returns an image with damaged blocks).
std::string JpegDataProblem(const std::string& b) {
  const std::unique_ptr<void, int (*)(tjhandle)> tj(tjInitDecompress(), tjDestroy);
  if (!tj) return "";  // out of memory: the decoder will say so
  auto* data = reinterpret_cast<unsigned char*>(const_cast<char*>(b.data()));
  const auto size = static_cast<unsigned long>(b.size());
  const auto message = [&] {
    return "damaged JPEG (" + std::string(tjGetErrorStr2(tj.get())) + ")";
  };
  int width = 0, height = 0, subsampling = 0, colorspace = 0;
  if (tjDecompressHeader3(tj.get(), data, size, &width, &height, &subsampling, &colorspace) != 0)
    return message();
  const tjscalingfactor eighth = {1, 8};
  const int w = TJSCALED(width, eighth), h = TJSCALED(height, eighth);
  // Grey output keeps the buffer at 1 byte a pixel; CMYK and RGB JPEGs have no grey conversion.
  const int format = colorspace == TJCS_CMYK || colorspace == TJCS_YCCK ? TJPF_CMYK
                     : colorspace == TJCS_RGB                           ? TJPF_RGB
                                                                        : TJPF_GRAY;
  std::vector<unsigned char> pixels(size_t(w) * h * tjPixelSize[format]);
  if (tjDecompress2(tj.get(), data, size, pixels.data(), w, 0, h, format,
                    TJFLAG_STOPONWARNING | TJFLAG_FASTDCT | TJFLAG_FASTUPSAMPLE) != 0)
    return message();
  return "";
}

}  // namespace

std::optional<ImageDimensions> ImageDimensionsFromHeader(const std::string& head) {
  // PNG: the signature, then IHDR first (PNG spec, 5.6), width and height big-endian.
  if (head.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0) {
    if (head.size() < 24 || head.compare(12, 4, "IHDR") != 0) return std::nullopt;
    const uint32_t w = BigEndian32(head, 16), h = BigEndian32(head, 20);
    if (w == 0 || h == 0 || w > 0x7fffffffu || h > 0x7fffffffu) return std::nullopt;
    return ImageDimensions{int(w), int(h)};
  }
  if (head.size() < 3 || head.compare(0, 3, "\xFF\xD8\xFF") != 0) return std::nullopt;
  const std::unique_ptr<void, int (*)(tjhandle)> tj(tjInitDecompress(), tjDestroy);
  if (!tj) return std::nullopt;
  int width = 0, height = 0, subsampling = 0, colorspace = 0;
  auto* data = reinterpret_cast<unsigned char*>(const_cast<char*>(head.data()));
  if (tjDecompressHeader3(tj.get(), data, static_cast<unsigned long>(head.size()), &width, &height,
                          &subsampling, &colorspace) != 0 ||
      width <= 0 || height <= 0)
    return std::nullopt;
  return ImageDimensions{width, height};
}

std::string ImageBytesProblem(const std::string& bytes) {
  if (bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0) return PngProblem(bytes);
  if (bytes.size() >= 3 && bytes.compare(0, 3, "\xFF\xD8\xFF") == 0) {
    const std::string problem = JpegProblem(bytes);
    return problem.empty() ? JpegDataProblem(bytes) : problem;
  }
  return "";
}

}  // namespace uafusion
