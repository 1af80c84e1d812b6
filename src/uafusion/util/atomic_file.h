// Files that are whole or absent: written under a temporary sibling name, then renamed over the
// final one (rename is atomic within a file system), so a killed writer never leaves a partial
// file under the final name.
#pragma once

#include <functional>
#include <string>

namespace uafusion {

// The temporary name WriteFileAtomically writes `path` under.
std::string TemporaryPathFor(const std::string& path);

// write(tmp, error) writes the whole content to tmp; it returns false with *error or throws a
// std::exception. Then tmp is renamed to path. On any failure the temporary is removed and
// *error reads "PATH: cannot write WHAT (reason)". Returns success. A path that exists and is
// neither a regular file nor a folder (a device such as /dev/stdout or /dev/full, a FIFO) is
// written directly, with no temporary and no rename; write() must then report its own errors
// (close the stream before checking it).
bool WriteFileAtomically(
    const std::string& path, const std::string& what,
    const std::function<bool(const std::string& tmp, std::string* error)>& write,
    std::string* error);

// content into path (truncated first), closed and checked; false with *error the system's reason.
bool WriteStringToFile(const std::string& path, const std::string& content, std::string* error);

// content appended to path (created if absent), closed and checked: a log that grows a line at a
// time. false with *error "PATH: cannot append to WHAT (reason)".
bool AppendStringToFile(const std::string& path, const std::string& what,
                        const std::string& content, std::string* error);

// WriteFileAtomically of a content already in memory.
bool WriteStringAtomically(const std::string& path, const std::string& what,
                           const std::string& content, std::string* error);

}  // namespace uafusion
