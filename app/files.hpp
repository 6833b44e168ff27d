// Whole text files for the subcommands, every read, write and close checked.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>

namespace panservo {

// The file's bytes; std::invalid_argument naming it when it cannot be read (a usage error).
inline std::string read_text_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::invalid_argument(path + ": cannot read");
  std::string s;
  char b[65536];
  for (std::size_t n; (n = std::fread(b, 1, sizeof b, f)) > 0;) s.append(b, n);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) throw std::invalid_argument(path + ": cannot read");
  return s;
}

// Writes (or replaces) the file; std::runtime_error naming it when a write or the close fails.
inline void write_text_file(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error(path + ": cannot write");
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error(path + ": cannot write");
}

}  // namespace panservo
