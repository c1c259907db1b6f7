// Whole-file reading and atomic writing (temporary file + rename, so a failure leaves no partial
// output behind).
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.hpp"

namespace figurine::core {

/// Reads a whole file as bytes. Fails with kNotFound / kIoError naming the path.
Result<std::vector<std::uint8_t>> readFileBytes(const std::filesystem::path& path);

/// Reads a whole file as text.
Result<std::string> readFileText(const std::filesystem::path& path);

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, then rename.
/// On failure the target is untouched and the temporary file removed.
Status writeFileAtomic(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);

/// Text overload of writeFileAtomic.
Status writeFileAtomic(const std::filesystem::path& path, std::string_view text);

/// A temporary path beside `path` (same folder, unique name) for writers that need a file name
/// (e.g. libraries that write by themselves); rename it with commitTempFile.
std::filesystem::path tempPathFor(const std::filesystem::path& path);

/// Renames `temp` to `path`; removes `temp` on failure.
Status commitTempFile(const std::filesystem::path& temp, const std::filesystem::path& path);

/// Checks that `path` can be written, before any work is done: it is not empty and not a folder,
/// its folder exists, and a file can be created there (probed with a temporary file beside it,
/// removed at once). Commands with several outputs check them all first, so a bad one fails at
/// once instead of after a long computation, and never after another output was written.
/// Fails with kInvalidArgument, kNotFound or kIoError naming the path and the reason.
Status checkOutputPath(const std::filesystem::path& path);

}  // namespace figurine::core
