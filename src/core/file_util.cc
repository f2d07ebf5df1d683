#include "gausshand/core/file_util.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace gausshand {

Status ReadFile(const std::string& path, std::string* content) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return Status::Error(path + ": file not found");
  if (std::filesystem::is_directory(path, ec)) return Status::Error(path + ": is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Error(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Status::Error(path + ": read error");
  *content = ss.str();
  return Status::Ok();
}

Status WriteFileAtomically(const std::string& path, const std::string& content,
                           Durability durability) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Status::Error(path + ": cannot create: " + std::strerror(errno));
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      return Status::Error(path + ": write failed: " + why);
    }
    written += static_cast<size_t>(n);
  }
  const bool synced = durability == Durability::kNoFsync || ::fsync(fd) == 0;
  const bool closed = ::close(fd) == 0;
  return FinishAtomicWrite(synced && closed, tmp, path);
}

Status FinishAtomicWrite(bool flushed, const std::string& tmp, const std::string& path) {
  if (!flushed) {
    ::unlink(tmp.c_str());
    return Status::Error(path + ": cannot flush to disk");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    return Status::Error(path + ": cannot rename into place: " + why);
  }
  return Status::Ok();
}

Status CreateDirectories(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    if (!std::filesystem::is_directory(path, ec))
      return Status::Error(path + ": exists and is not a folder");
    return Status::Ok();
  }
  std::filesystem::create_directories(path, ec);
  if (ec) return Status::Error(path + ": cannot create folder: " + ec.message());
  return Status::Ok();
}

}  // namespace gausshand
