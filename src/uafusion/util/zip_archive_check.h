// A zip archive's integrity, checked before a library parses it. LibTorch's archive reader
// (PyTorch's copy of miniz) does not compare an entry's bytes with the CRC-32 the archive records,
// nor its local headers with its directory: a model file with one byte flipped in a tensor loaded,
// and one with 15 bytes changed (its headers no longer agreeing with its directory) made the
// TorchScript type parser die of SIGSEGV (the model fuzz target found it). Here libzip checks the
// headers against the directory, reads every entry whole and compares its CRC-32.
#pragma once

#include <string>

namespace uafusion {

// Empty when the file is a zip archive whose directory agrees with its local headers (libzip's
// ZIP_CHECKCONS) and whose every entry reads whole with the CRC-32 recorded for it; otherwise the
// reason, in a few words. stored_only: an entry that claims more bytes than the file holds is
// refused unread (LibTorch stores its entries uncompressed, so only damage claims more).
std::string ZipArchiveProblem(const std::string& path, bool stored_only);

}  // namespace uafusion
