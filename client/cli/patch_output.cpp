#include "patch_output.h"

#include <algorithm>
#include <filesystem>
#include <string_view>
#include <system_error>

namespace dextwin::cli {

std::string patchFileStem(const std::string& patch_name, std::vector<std::string>& taken) {
  constexpr std::size_t kMaxBytes = 200;  // room for "_profiles.csv" and a suffix under 255
  std::string stem;
  for (const char c : patch_name) {
    const auto u = static_cast<unsigned char>(c);
    const bool bad =
        u < 0x20 || u == 0x7f || std::string_view("/\\:*?\"<>|").find(c) != std::string_view::npos;
    stem += bad ? '_' : c;
  }
  if (stem.size() > kMaxBytes) {
    std::size_t end = kMaxBytes;  // not inside a UTF-8 sequence
    while (end > 0 && (static_cast<unsigned char>(stem[end]) & 0xC0) == 0x80) --end;
    stem.resize(end);
  }
  if (stem.empty()) stem = "patch";
  if (stem.front() == '.') stem.front() = '_';
  std::string name = stem;
  for (int n = 2; std::find(taken.begin(), taken.end(), name) != taken.end(); ++n) {
    name = stem + "_" + std::to_string(n);
  }
  taken.push_back(name);
  return name;
}

sim::Result<std::vector<PatchFiles>> writePatchFiles(const std::vector<sim::PatchSource>& sources,
                                                     const std::string& dir,
                                                     sim::PatchImageFormat format) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    return sim::Error{"patch directory '" + dir + "': cannot create it" +
                      (ec ? " (" + ec.message() + ")" : std::string(" (not a directory)"))};
  }
  std::vector<PatchFiles> written;
  std::vector<std::string> taken;
  for (const sim::PatchSource& s : sources) {
    PatchFiles f;
    f.process = s.process;
    f.patch_name = s.patch->name;
    f.format = format;
    const std::string stem = patchFileStem(s.patch->name, taken);
    f.image_path = (fs::path(dir) / (stem + sim::patchImageExtension(format))).string();
    if (auto image = sim::writePatchImage(*s.patch, f.image_path); !image) return image.error();
    if (s.profiles != nullptr && !s.profiles->empty()) {
      f.profiles_path = (fs::path(dir) / (stem + "_profiles.csv")).string();
      auto rows = sim::writeProfilesCsv(*s.profiles, f.profiles_path);
      if (!rows) return rows.error();
      f.profile_rows = *rows;
    }
    written.push_back(std::move(f));
  }
  return written;
}

boost::json::array patchFilesReport(const std::vector<PatchFiles>& files) {
  boost::json::array out;
  for (const PatchFiles& f : files) {
    boost::json::object e{{"process", f.process},
                          {"patch", f.patch_name},
                          {"image", f.image_path},
                          {"format", f.format == sim::PatchImageFormat::Exr ? "exr" : "tiff"}};
    if (!f.profiles_path.empty()) {
      e["profiles"] = f.profiles_path;
      e["profile_rows"] = f.profile_rows;
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace dextwin::cli
