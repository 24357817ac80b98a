#pragma once
// A scratch folder for tests that write files: a fresh one per object (the pid and a counter keep
// parallel CTest entries apart), removed with everything in it when the object goes.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <system_error>

namespace knitsim::test {

class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "knitsim_test")
      : path_(std::filesystem::temp_directory_path() /
              (prefix + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++))) {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);  // a crashed run with the same pid may have left it
    std::filesystem::create_directories(path_);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

  //! Writes `text` to the file `name` in the folder and returns its path.
  [[nodiscard]] std::filesystem::path file(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name, std::ios::binary) << text;
    return path_ / name;
  }

  //! The names of what the folder holds (to check that a failed command left no file behind).
  [[nodiscard]] std::set<std::string> entries() const {
    std::set<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(path_)) names.insert(e.path().filename().string());
    return names;
  }

 private:
  static inline int counter_ = 0;
  std::filesystem::path path_;
};

}  // namespace knitsim::test
