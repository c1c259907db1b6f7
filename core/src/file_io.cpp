#include "core/file_io.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>

namespace figurine::core {
namespace fs = std::filesystem;

Result<std::vector<std::uint8_t>> readFileBytes(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status::notFound(path.string() + ": no such file");
  if (fs::is_directory(path, ec)) return Status::ioError(path.string() + ": is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::ioError(path.string() + ": cannot open for reading");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) return Status::ioError(path.string() + ": cannot determine size");
  in.seekg(0, std::ios::beg);
  std::vector<std::uint8_t> bytes(static_cast<size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) {
    return Status::ioError(path.string() + ": read failed");
  }
  return bytes;
}

Result<std::string> readFileText(const fs::path& path) {
  auto bytes = readFileBytes(path);
  if (!bytes) return bytes.status();
  return std::string(bytes->begin(), bytes->end());
}

fs::path tempPathFor(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  fs::path temp = path;
  temp += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  return temp;
}

Status commitTempFile(const fs::path& temp, const fs::path& path) {
  std::error_code ec;
  fs::rename(temp, path, ec);
  if (ec) {
    const std::string reason = ec.message();
    fs::remove(temp, ec);
    return Status::ioError(path.string() + ": cannot write (" + reason + ")");
  }
  return Status::ok();
}

Status checkOutputPath(const fs::path& path) {
  if (path.empty()) return Status::invalidArgument("the output path is empty");
  std::error_code ec;
  if (fs::is_directory(path, ec)) return Status::invalidArgument(path.string() + ": is a folder, not a file");
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::exists(folder, ec)) return Status::notFound(path.string() + ": folder " + folder.string() + " does not exist");
  if (!fs::is_directory(folder, ec)) return Status::invalidArgument(path.string() + ": " + folder.string() + " is not a folder");
  const fs::path probe = tempPathFor(path);
  {
    std::ofstream out(probe, std::ios::binary | std::ios::trunc);
    if (!out) return Status::ioError(path.string() + ": cannot write there (" + std::strerror(errno) + ")");
  }
  fs::remove(probe, ec);
  return Status::ok();
}

Status writeFileAtomic(const fs::path& path, std::span<const std::uint8_t> bytes) {
  const fs::path temp = tempPathFor(path);
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) {
      return Status::ioError(path.string() + ": cannot open for writing (" +
                             std::strerror(errno) + ")");
    }
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(temp, ec);
      return Status::ioError(path.string() + ": write failed");
    }
  }
  return commitTempFile(temp, path);
}

Status writeFileAtomic(const fs::path& path, std::string_view text) {
  return writeFileAtomic(
      path, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()),
                                          text.size()));
}

}  // namespace figurine::core
