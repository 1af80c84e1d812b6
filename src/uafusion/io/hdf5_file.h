// A thin RAII layer over the HDF5 C API (Debian's libhdf5, built thread-safe): handles that close
// themselves, typed reads that return nullopt instead of printing HDF5's error stack, and
// extendible, chunked 2-D-or-more datasets that grow one block of rows at a time (the training
// cache). Reads and writes are row blocks (hyperslabs), so nothing is ever loaded whole.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace uafusion::h5 {

// An owned hid_t, closed with the matching H5*close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { Reset(); }
  void Reset();
  // Closes now; false when HDF5's close failed (a file's last writes, e.g. on a full disk).
  bool Close();
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

// Silences HDF5's default error printing in the calling thread and turns off HDF5's clean-up at
// exit (OpenFile and CreateFile call it; call it first in a thread that uses HDF5 otherwise).
void QuietErrors();

// Files. Invalid handle on failure (not HDF5, missing, no permission).
Handle OpenFile(const std::string& path, bool writable);
// Truncates. checksummed: the HDF5 1.10 file format (superblock 3, object header 2, chunk
// indexes with checksums), in which libhdf5 verifies a checksum of every piece of metadata before
// it parses it; else the earliest format (superblock 0, no checksums; what h5py writes too).
Handle CreateFile(const std::string& path, bool checksummed = false);
// The superblock version of an HDF5 file whose signature is at offset 0, read from its first 9
// bytes without libhdf5; nullopt when the file is not that (missing, short, another format).
// Versions 2 and 3 carry metadata checksums.
std::optional<int> SuperblockVersion(const std::string& path);

bool Exists(hid_t loc, const std::string& path);  // every link on the path exists
Handle OpenGroup(hid_t loc, const std::string& path);
Handle OpenDataset(hid_t loc, const std::string& path);
Handle CreateGroup(hid_t loc, const std::string& path);
// Names of the links in a group, in increasing name order (as h5py's keys()).
std::vector<std::string> ChildNames(hid_t group);

// The most ReadAll and a numeric attribute read: beyond it the file is refused (nullopt), since
// its shape is the file's word and a damaged one may claim more than memory holds.
inline constexpr hsize_t kMaxReadAllBytes = hsize_t(1) << 30;
inline constexpr hssize_t kMaxAttributeElements = hssize_t(1) << 20;
inline constexpr size_t kMaxStringAttributeBytes = size_t(1) << 20;

// The whole of a small dataset, converted to T; *dims gets its shape. nullopt when it is missing,
// unreadable, not stored as integers or floats of at most 16 bytes, or larger than
// kMaxReadAllBytes (counted at the larger of T and the stored element).
template <typename T>
std::optional<std::vector<T>> ReadAll(hid_t loc, const std::string& path,
                                      std::vector<hsize_t>* dims = nullptr);

// Attributes on an object (a file, group or dataset). Strings are fixed-length UTF-8, written
// and read (a variable-length one reads as nullopt: see ReadStringAttribute).
std::optional<std::string> ReadStringAttribute(hid_t obj, const std::string& name);
std::optional<std::vector<int64_t>> ReadIntAttribute(hid_t obj, const std::string& name);
std::optional<std::vector<double>> ReadDoubleAttribute(hid_t obj, const std::string& name);
bool WriteStringAttribute(hid_t obj, const std::string& name, const std::string& value);
bool WriteIntAttribute(hid_t obj, const std::string& name, const std::vector<int64_t>& values);

// A fixed-size dataset written at once (small metadata).
template <typename T>
bool WriteAll(hid_t loc, const std::string& path, const std::vector<hsize_t>& dims, const T* data);

// Extendible datasets: shape [rows, row_shape...], chunked by chunk_rows rows, deflated at
// `deflate` (0: none), each chunk stored with a Fletcher-32 checksum that libhdf5 verifies before
// it inflates or copies the chunk (a damaged chunk is a failed read, not wrong rows).
template <typename T>
Handle CreateRows(hid_t loc, const std::string& path, const std::vector<hsize_t>& row_shape,
                  hsize_t chunk_rows, int deflate);
hsize_t NumRows(hid_t dataset);
bool HasChunkChecksums(hid_t dataset);         // its filter pipeline holds Fletcher-32
std::vector<hsize_t> RowShape(hid_t dataset);  // the shape after the first dimension
template <typename T>
bool AppendRows(hid_t dataset, const T* data, hsize_t rows);
template <typename T>
bool ReadRows(hid_t dataset, hsize_t begin, hsize_t count, T* out);

}  // namespace uafusion::h5
