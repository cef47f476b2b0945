#include "io/output_dir.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace fs = std::filesystem;

namespace ddem {

OutputDir::OutputDir(std::string dir) : dir_(std::move(dir)) {
  while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
  partial_ = dir_ + ".partial";
  std::error_code ec;
  fs::remove_all(partial_, ec);
  fs::create_directories(partial_);
}

OutputDir::~OutputDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(partial_, ec);
  }
}

std::string OutputDir::file(const std::string& name) const { return partial_ + "/" + name; }

void OutputDir::commit() {
  std::error_code ec;
  const std::string old = dir_ + ".old";
  fs::remove_all(old, ec);
  if (fs::exists(dir_)) fs::rename(dir_, old);
  fs::rename(partial_, dir_);
  fs::remove_all(old, ec);
  committed_ = true;
}

void write_text_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw std::runtime_error("cannot write " + tmp);
    f << text;
    if (!f) throw std::runtime_error("write failed: " + tmp);
  }
  fs::rename(tmp, path);
}

}  // namespace ddem
