#include "uafusion/io/hdf5_file.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <mutex>

namespace uafusion::h5 {

namespace {

template <typename T>
hid_t NativeType();
template <>
hid_t NativeType<uint8_t>() {
  return H5T_NATIVE_UINT8;
}
template <>
hid_t NativeType<int8_t>() {
  return H5T_NATIVE_INT8;
}
template <>
hid_t NativeType<int32_t>() {
  return H5T_NATIVE_INT32;
}
template <>
hid_t NativeType<int64_t>() {
  return H5T_NATIVE_INT64;
}
template <>
hid_t NativeType<float>() {
  return H5T_NATIVE_FLOAT;
}
template <>
hid_t NativeType<double>() {
  return H5T_NATIVE_DOUBLE;
}

// The dataset's shape, rows first.
std::vector<hsize_t> Shape(hid_t dataset) {
  Handle space(H5Dget_space(dataset), H5Sclose);
  if (!space.valid()) return {};
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank <= 0) return {};
  std::vector<hsize_t> dims(rank);
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

// A hyperslab of `count` rows from `begin`, with its memory space.
bool SelectRows(hid_t dataset, hsize_t begin, hsize_t count, Handle* file_space,
                Handle* mem_space) {
  std::vector<hsize_t> dims = Shape(dataset);
  if (dims.empty() || begin + count > dims[0]) return false;
  *file_space = Handle(H5Dget_space(dataset), H5Sclose);
  std::vector<hsize_t> start(dims.size(), 0), n = dims;
  start[0] = begin;
  n[0] = count;
  if (H5Sselect_hyperslab(file_space->get(), H5S_SELECT_SET, start.data(), nullptr, n.data(),
                          nullptr) < 0)
    return false;
  *mem_space = Handle(H5Screate_simple(static_cast<int>(n.size()), n.data(), nullptr), H5Sclose);
  return mem_space->valid();
}

}  // namespace

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    Reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}

void Handle::Reset() { Close(); }

bool Handle::Close() {
  const bool ok = id_ < 0 || !close_ || close_(id_) >= 0;
  id_ = H5I_INVALID_HID;
  return ok;
}

void QuietErrors() {
  // Once per process, before HDF5's first use: no clean-up at exit. libhdf5 1.10 crashed there
  // (SIGSEGV in H5F__close_cb) after a file's creation had failed on a full disk; every file this
  // layer opens is closed by its Handle.
  static std::once_flag once;
  std::call_once(once, [] { H5dont_atexit(); });
  // Once per thread: a thread-safe libhdf5 keeps the automatic error printing per thread (the
  // prepare workers printed HDF5's error stack).
  thread_local bool quiet = false;
  if (!quiet) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    quiet = true;
  }
}

Handle OpenFile(const std::string& path, bool writable) {
  QuietErrors();
  if (H5Fis_hdf5(path.c_str()) <= 0) return {};
  return Handle(H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, H5P_DEFAULT),
                H5Fclose);
}

Handle CreateFile(const std::string& path, bool checksummed) {
  QuietErrors();
  const Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // V110 at both ends, not LATEST: the format stays the one libhdf5 1.10 and h5py read.
  if (checksummed && H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_V110) < 0)
    return {};
  return Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
}

std::optional<int> SuperblockVersion(const std::string& path) {
  static constexpr char kSignature[] = "\x89HDF\r\n\x1a\n";
  char head[9];
  std::ifstream in(path, std::ios::binary);
  if (!in.read(head, sizeof head) || std::memcmp(head, kSignature, 8) != 0) return std::nullopt;
  return static_cast<unsigned char>(head[8]);
}

bool Exists(hid_t loc, const std::string& path) {
  // H5Lexists needs every intermediate link to exist, so walk the path.
  size_t pos = 0;
  while (true) {
    const size_t next = path.find('/', pos);
    const std::string prefix = path.substr(0, next);
    if (!prefix.empty() && H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (next == std::string::npos) return true;
    pos = next + 1;
  }
}

Handle OpenGroup(hid_t loc, const std::string& path) {
  if (!Exists(loc, path)) return {};
  return Handle(H5Gopen2(loc, path.c_str(), H5P_DEFAULT), H5Gclose);
}

Handle OpenDataset(hid_t loc, const std::string& path) {
  if (!Exists(loc, path)) return {};
  return Handle(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), H5Dclose);
}

Handle CreateGroup(hid_t loc, const std::string& path) {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  return Handle(H5Gcreate2(loc, path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
}

std::vector<std::string> ChildNames(hid_t group) {
  std::vector<std::string> names;
  auto collect = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->push_back(name);
    return 0;
  };
  hsize_t idx = 0;
  H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, &idx, collect, &names);
  return names;
}

template <typename T>
std::optional<std::vector<T>> ReadAll(hid_t loc, const std::string& path,
                                      std::vector<hsize_t>* dims) {
  const Handle ds = OpenDataset(loc, path);
  if (!ds.valid()) return std::nullopt;
  const std::vector<hsize_t> shape = Shape(ds.get());
  if (shape.empty()) return std::nullopt;
  // The shape is the file's word: a damaged or hostile one may claim more than memory holds. So
  // is the stored element type: libhdf5 sizes its conversion buffer by it, and a damaged one
  // claimed 4 GB elements (a 4 GB malloc inside H5Dread, found by the demon_h5 fuzz target).
  const Handle type(H5Dget_type(ds.get()), H5Tclose);
  const H5T_class_t type_class = H5Tget_class(type.get());
  const size_t stored = H5Tget_size(type.get());
  if ((type_class != H5T_INTEGER && type_class != H5T_FLOAT) || stored == 0 || stored > 16)
    return std::nullopt;
  const hsize_t element = std::max<hsize_t>(sizeof(T), stored);
  hsize_t n = 1;
  for (hsize_t d : shape) {
    if (d != 0 && n > kMaxReadAllBytes / element / d) return std::nullopt;
    n *= d;
  }
  std::vector<T> out(n);
  if (n > 0 && H5Dread(ds.get(), NativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    return std::nullopt;
  if (dims) *dims = shape;
  return out;
}

namespace {

template <typename T>
std::optional<std::vector<T>> ReadAttribute(hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0) return std::nullopt;
  const Handle attr(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose);
  const Handle space(H5Aget_space(attr.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0 || n > kMaxAttributeElements) return std::nullopt;
  std::vector<T> out(n);
  const Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_INTEGER && H5Tget_class(type.get()) != H5T_FLOAT)
    return std::nullopt;
  if (H5Aread(attr.get(), NativeType<T>(), out.data()) < 0) return std::nullopt;
  return out;
}

}  // namespace

std::optional<std::vector<int64_t>> ReadIntAttribute(hid_t obj, const std::string& name) {
  return ReadAttribute<int64_t>(obj, name);
}

std::optional<std::vector<double>> ReadDoubleAttribute(hid_t obj, const std::string& name) {
  return ReadAttribute<double>(obj, name);
}

std::optional<std::string> ReadStringAttribute(hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0) return std::nullopt;
  const Handle attr(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose);
  const Handle type(H5Aget_type(attr.get()), H5Tclose);
  // Fixed-length only: a variable-length string lives in the global heap, whose reader does not
  // check a damaged file's addresses (libhdf5 1.10 crashes).
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) != 0)
    return std::nullopt;
  const size_t size = H5Tget_size(type.get());
  if (size == 0 || size > kMaxStringAttributeBytes) return std::nullopt;
  std::string out(size, '\0');
  // Read as stored (HDF5 does not convert between ASCII and UTF-8), padding stripped below.
  if (H5Aread(attr.get(), type.get(), out.data()) < 0) return std::nullopt;
  out.resize(out.find('\0') == std::string::npos ? size : out.find('\0'));
  return out;
}

bool WriteStringAttribute(hid_t obj, const std::string& name, const std::string& value) {
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  const Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), std::max<size_t>(1, value.size()));  // HDF5 has no 0-length string
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  const Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const Handle attr(
      H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const std::string padded = value.empty() ? std::string(1, '\0') : value;
  return attr.valid() && H5Awrite(attr.get(), type.get(), padded.data()) >= 0;
}

bool WriteIntAttribute(hid_t obj, const std::string& name, const std::vector<int64_t>& values) {
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  const hsize_t n = values.size();
  const Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  const Handle attr(
      H5Acreate2(obj, name.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose);
  return attr.valid() && H5Awrite(attr.get(), H5T_NATIVE_INT64, values.data()) >= 0;
}

template <typename T>
bool WriteAll(hid_t loc, const std::string& path, const std::vector<hsize_t>& dims, const T* data) {
  const Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                     H5Sclose);
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  const Handle ds(H5Dcreate2(loc, path.c_str(), NativeType<T>(), space.get(), lcpl.get(),
                             H5P_DEFAULT, H5P_DEFAULT),
                  H5Dclose);
  return ds.valid() &&
         H5Dwrite(ds.get(), NativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0;
}

namespace {

Handle CreateExtendible(hid_t loc, const std::string& path, hid_t type,
                        const std::vector<hsize_t>& row_shape, hsize_t chunk_rows, int deflate) {
  std::vector<hsize_t> dims{0}, max{H5S_UNLIMITED}, chunk{std::max<hsize_t>(1, chunk_rows)};
  for (hsize_t d : row_shape) {
    dims.push_back(d);
    max.push_back(d);
    chunk.push_back(d);
  }
  const Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max.data()),
                     H5Sclose);
  const Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data());
  if (deflate > 0) {
    H5Pset_shuffle(dcpl.get());
    H5Pset_deflate(dcpl.get(), deflate);
  }
  H5Pset_fletcher32(dcpl.get());  // last on write, so first on read: checked before inflating
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  return Handle(
      H5Dcreate2(loc, path.c_str(), type, space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT),
      H5Dclose);
}

// Grows the dataset by `rows` and selects the new rows.
bool Grow(hid_t dataset, hsize_t rows, Handle* file_space, Handle* mem_space) {
  std::vector<hsize_t> dims = Shape(dataset);
  if (dims.empty()) return false;
  const hsize_t begin = dims[0];
  dims[0] += rows;
  if (H5Dset_extent(dataset, dims.data()) < 0) return false;
  return SelectRows(dataset, begin, rows, file_space, mem_space);
}

}  // namespace

template <typename T>
Handle CreateRows(hid_t loc, const std::string& path, const std::vector<hsize_t>& row_shape,
                  hsize_t chunk_rows, int deflate) {
  return CreateExtendible(loc, path, NativeType<T>(), row_shape, chunk_rows, deflate);
}

hsize_t NumRows(hid_t dataset) {
  const std::vector<hsize_t> dims = Shape(dataset);
  return dims.empty() ? 0 : dims[0];
}

bool HasChunkChecksums(hid_t dataset) {
  const Handle dcpl(H5Dget_create_plist(dataset), H5Pclose);
  unsigned flags = 0;
  size_t n = 0;
  return dcpl.valid() && H5Pget_filter_by_id2(dcpl.get(), H5Z_FILTER_FLETCHER32, &flags, &n,
                                              nullptr, 0, nullptr, nullptr) >= 0;
}

std::vector<hsize_t> RowShape(hid_t dataset) {
  std::vector<hsize_t> dims = Shape(dataset);
  if (!dims.empty()) dims.erase(dims.begin());
  return dims;
}

template <typename T>
bool AppendRows(hid_t dataset, const T* data, hsize_t rows) {
  if (rows == 0) return true;
  Handle fs, ms;
  return Grow(dataset, rows, &fs, &ms) &&
         H5Dwrite(dataset, NativeType<T>(), ms.get(), fs.get(), H5P_DEFAULT, data) >= 0;
}

template <typename T>
bool ReadRows(hid_t dataset, hsize_t begin, hsize_t count, T* out) {
  if (count == 0) return true;
  Handle fs, ms;
  return SelectRows(dataset, begin, count, &fs, &ms) &&
         H5Dread(dataset, NativeType<T>(), ms.get(), fs.get(), H5P_DEFAULT, out) >= 0;
}

#define UAFUSION_H5_INSTANTIATE(T)                                                               \
  template std::optional<std::vector<T>> ReadAll<T>(hid_t, const std::string&,                   \
                                                    std::vector<hsize_t>*);                      \
  template bool WriteAll<T>(hid_t, const std::string&, const std::vector<hsize_t>&, const T*);   \
  template Handle CreateRows<T>(hid_t, const std::string&, const std::vector<hsize_t>&, hsize_t, \
                                int);                                                            \
  template bool AppendRows<T>(hid_t, const T*, hsize_t);                                         \
  template bool ReadRows<T>(hid_t, hsize_t, hsize_t, T*);
UAFUSION_H5_INSTANTIATE(uint8_t)
UAFUSION_H5_INSTANTIATE(int8_t)
UAFUSION_H5_INSTANTIATE(int32_t)
UAFUSION_H5_INSTANTIATE(int64_t)
UAFUSION_H5_INSTANTIATE(float)
UAFUSION_H5_INSTANTIATE(double)
#undef UAFUSION_H5_INSTANTIATE

}  // namespace uafusion::h5
