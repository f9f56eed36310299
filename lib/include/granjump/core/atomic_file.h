// Output files appear complete or not at all: written to a temporary name beside the target
// and renamed into place on commit(). An AtomicFile destroyed without commit() removes its temporary.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace granjump {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ofstream& stream() { return out_; }
  // Flush, close, rename into place. Throws InputError if the file cannot be written.
  void commit();

 private:
  std::filesystem::path target_, temporary_;
  std::ofstream out_;
  bool committed_ = false;
};

// Write `content` to `target` atomically.
void write_file_atomically(const std::filesystem::path& target, const std::string& content);

}  // namespace granjump
