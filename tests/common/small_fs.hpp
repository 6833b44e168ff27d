// A small real file system for the full-disk tests: a tmpfs of a given size mounted on a fresh
// folder (root may mount; elsewhere the tests skip saying why), unmounted at the end.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace panservo::test {

class SmallFs {
 public:
  // Mounts a tmpfs of `size` ("64k", "1m") on `dir` (made, emptied).
  SmallFs(const std::string& dir, const std::string& size) : dir_(dir) {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
    std::filesystem::create_directories(dir_, ec);
    mounted_ =
        std::system(
            ("mount -t tmpfs -o size=" + size + " tmpfs " + dir_ + " 2>/dev/null").c_str()) == 0;
  }
  ~SmallFs() {
    if (mounted_) {
      const int rc = std::system(("umount " + dir_).c_str());
      (void)rc;
    }
  }
  SmallFs(const SmallFs&) = delete;
  SmallFs& operator=(const SmallFs&) = delete;

  bool mounted() const { return mounted_; }
  const std::string& dir() const { return dir_; }
  static constexpr const char* kWhyNot = "cannot mount a small tmpfs here (needs root)";

 private:
  std::string dir_;
  bool mounted_ = false;
};

}  // namespace panservo::test
