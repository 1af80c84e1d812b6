#include "uafusion/features/npz_reader.h"

#include <zip.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <regex>

namespace uafusion {

size_t NpyArray::NumElements() const {
  size_t n = 1;
  for (size_t s : shape) n *= s;
  return n;
}

namespace {

// The element count of a shape, or nullopt when a dimension is not a number below 2^63 or the
// product overflows: a header may claim any shape, and the data it has must be checked against it.
std::optional<size_t> CheckedElements(const std::string& shape, std::vector<size_t>* dims) {
  static const std::regex digits("\\d+");
  size_t n = 1;
  for (std::sregex_iterator it(shape.begin(), shape.end(), digits), end; it != end; ++it) {
    const std::string s = it->str();
    if (s.size() > 18) return std::nullopt;  // >= 10^18: no array on this machine
    const size_t d = std::stoull(s);
    if (d != 0 && n > std::numeric_limits<size_t>::max() / d) return std::nullopt;
    n *= d;
    dims->push_back(d);
  }
  return n;
}

// Bytes per element of a little-endian numeric dtype ('<f4' -> 4), 0 when not one.
size_t ItemSize(const std::string& kind) {
  if (kind.size() < 2 || kind.size() > 3 || !std::isdigit(static_cast<unsigned char>(kind[1])))
    return 0;
  return std::stoul(kind.substr(1));
}

template <typename T>
void Convert(const char* src, size_t n, std::vector<double>* out) {
  out->resize(n);
  for (size_t i = 0; i < n; ++i) {
    T v;
    std::memcpy(&v, src + i * sizeof(T), sizeof(T));
    (*out)[i] = static_cast<double>(v);
  }
}

}  // namespace

std::optional<NpyArray> ParseNpy(const std::string& bytes, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<NpyArray> {
    if (error) *error = why;
    return std::nullopt;
  };
  if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0) return fail("not a .npy array");
  const int major = static_cast<unsigned char>(bytes[6]);
  size_t header_len = 0, offset = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
    offset = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) return fail("truncated .npy header");
    for (int i = 0; i < 4; ++i)
      header_len |= size_t(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
    offset = 12;
  } else {
    return fail("unsupported .npy version " + std::to_string(major));
  }
  // A simple dtype's header is some 120 bytes. libstdc++'s regex recurses per character (a
  // 60 KB header overflowed the stack), so a longer header than any simple dtype's is refused.
  if (header_len > 4096) return fail("the .npy header is too long (over 4 KiB)");
  if (bytes.size() < offset + header_len) return fail("truncated .npy header");
  const std::string header = bytes.substr(offset, header_len);
  std::smatch m;
  NpyArray arr;
  static const std::regex descr_re("'descr'\\s*:\\s*'([^']+)'");
  static const std::regex fortran_re("'fortran_order'\\s*:\\s*True");
  static const std::regex shape_re("'shape'\\s*:\\s*\\(([^)]*)\\)");
  if (!std::regex_search(header, m, descr_re)) return fail("no descr in .npy header");
  arr.dtype = m[1];
  if (std::regex_search(header, m, fortran_re))
    return fail("Fortran-order arrays are not supported");
  if (!std::regex_search(header, m, shape_re))
    return fail("no shape in .npy header");
  const std::optional<size_t> elements = CheckedElements(m[1], &arr.shape);
  if (!elements) return fail("the .npy shape (" + std::string(m[1]) + ") is too large");
  const size_t n = *elements;
  const char* data = bytes.data() + offset + header_len;
  const size_t avail = bytes.size() - offset - header_len;
  const std::string& d = arr.dtype;
  const bool little = !d.empty() && (d[0] == '<' || d[0] == '|' || d[0] == '=');
  if (!little) return fail("big-endian dtype " + d + " is not supported");
  const std::string kind = d.substr(1);
  const size_t item = ItemSize(kind);
  if (item == 0) return fail("unsupported dtype " + d);
  if (n > avail / item) return fail("truncated .npy data");
  if (kind == "f4")
    Convert<float>(data, n, &arr.data);
  else if (kind == "f8")
    Convert<double>(data, n, &arr.data);
  else if (kind == "i4")
    Convert<int32_t>(data, n, &arr.data);
  else if (kind == "i8")
    Convert<int64_t>(data, n, &arr.data);
  else if (kind == "i2")
    Convert<int16_t>(data, n, &arr.data);
  else if (kind == "u1" || kind == "b1")
    Convert<uint8_t>(data, n, &arr.data);
  else
    return fail("unsupported dtype " + d);
  return arr;
}

namespace {

// An entry's sizes are the archive's word, and the uncompressed one is allocated before reading:
// it must fit what compressed bytes can expand to (deflate's limit is about 1032:1), its
// compressed size must fit in the file, and it must stay under 256 MiB, far beyond any match
// file. (A 702-byte archive claiming more had this reader allocate 1 GB for 12 s.)
bool PlausibleEntrySize(const zip_stat_t& st, zip_uint64_t file_bytes) {
  constexpr zip_uint64_t kMaxEntryBytes = zip_uint64_t(1) << 28;
  constexpr zip_uint64_t kMaxDeflateRatio = 1032;
  const zip_uint64_t compressed =
      (st.valid & ZIP_STAT_COMP_SIZE) ? std::min(st.comp_size, file_bytes) : file_bytes;
  return st.size <= kMaxEntryBytes && st.size <= kMaxDeflateRatio * compressed + 1024;
}

}  // namespace

std::optional<std::map<std::string, NpyArray>> ReadNpz(const std::string& path,
                                                       std::string* error) {
  int zerr = 0;
  std::unique_ptr<zip_t, decltype(&zip_close)> archive(zip_open(path.c_str(), ZIP_RDONLY, &zerr),
                                                       &zip_close);
  if (!archive) {
    if (error) *error = "cannot open " + path + " as an .npz (zip) archive";
    return std::nullopt;
  }
  std::error_code size_error;
  zip_uint64_t file_bytes = std::filesystem::file_size(path, size_error);
  if (size_error) file_bytes = 0;
  std::map<std::string, NpyArray> out;
  const zip_int64_t count = zip_get_num_entries(archive.get(), 0);
  for (zip_int64_t i = 0; i < count; ++i) {
    zip_stat_t st;
    if (zip_stat_index(archive.get(), i, 0, &st) != 0) continue;
    if (!(st.valid & ZIP_STAT_NAME) || st.name == nullptr || !(st.valid & ZIP_STAT_SIZE)) {
      if (error) *error = path + ": entry " + std::to_string(i) + " has no name or size";
      return std::nullopt;
    }
    std::string name = st.name;
    if (!PlausibleEntrySize(st, file_bytes)) {
      if (error) *error = path + ": entry " + name + " claims more data than the archive holds";
      return std::nullopt;
    }
    std::string bytes(st.size, '\0');
    zip_file_t* f = zip_fopen_index(archive.get(), i, 0);
    const zip_int64_t got = f ? zip_fread(f, bytes.data(), st.size) : -1;
    if (f) zip_fclose(f);
    if (got != static_cast<zip_int64_t>(st.size)) {
      if (error) *error = path + ": cannot read entry " + name;
      return std::nullopt;
    }
    std::string why;
    auto arr = ParseNpy(bytes, &why);
    if (!arr) {
      if (error) *error = path + ": entry " + name + ": " + why;
      return std::nullopt;
    }
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".npy") == 0)
      name.resize(name.size() - 4);
    out.emplace(name, std::move(*arr));
  }
  return out;
}

}  // namespace uafusion
