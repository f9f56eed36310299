#include "granjump/core/atomic_file.h"

#include <unistd.h>

#include <fmt/format.h>
#include <system_error>

#include "granjump/core/errors.h"

namespace granjump {

namespace fs = std::filesystem;

AtomicFile::AtomicFile(fs::path target) : target_(std::move(target)) {
  temporary_ = target_;
  temporary_ += fmt::format(".tmp.{}", static_cast<long>(::getpid()));
  out_.open(temporary_, std::ios::binary | std::ios::trunc);
  if (!out_) throw InputError(fmt::format("cannot write '{}': cannot create a file there", target_.string()));
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::error_code ec;
  fs::remove(temporary_, ec);
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok) throw InputError(fmt::format("cannot write '{}': write failed (disk full?)", target_.string()));
  std::error_code ec;
  fs::rename(temporary_, target_, ec);
  if (ec) throw InputError(fmt::format("cannot write '{}': {}", target_.string(), ec.message()));
  committed_ = true;
}

void write_file_atomically(const fs::path& target, const std::string& content) {
  AtomicFile f(target);
  f.stream() << content;
  f.commit();
}

}  // namespace granjump
