#include "dextwin/sim/topography/patch_export.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <bit>
#include <cassert>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string_view>
#include <system_error>
#include <variant>

namespace dextwin::sim {
namespace {

constexpr const char* kPrefix = "dextwin:";
constexpr const char* kCsvHeader = "profile,angle_rad,u_mm,height_um";
// Images larger than a scene may ask for (scene_load's patch limit) are refused when read.
constexpr std::int64_t kMaxImagePixels = 50'000'000;

std::string lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The reason the system gave, where it gave one.
std::string reason() {
  return errno != 0 ? " (" + std::generic_category().message(errno) + ")" : std::string();
}

// Shortest text that reads back as the same double.
void appendNumber(std::string& out, double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  assert(ec == std::errc());
  out.append(buf, end);
}

std::string numbersText(const std::vector<double>& values) {
  std::string s;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) s += ' ';
    appendNumber(s, values[i]);
  }
  return s;
}

bool parseNumber(std::string_view text, double& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end;
}

// Numbers separated by single spaces (what numbersText writes).
bool parseNumbers(std::string_view text, std::vector<double>& out) {
  out.clear();
  if (text.empty()) return true;
  std::size_t start = 0;
  while (true) {
    const std::size_t space = text.find(' ', start);
    double v = 0;
    if (!parseNumber(text.substr(start, space - start), v)) return false;
    out.push_back(v);
    if (space == std::string_view::npos) return true;
    start = space + 1;
  }
}

// ---- the patch's metadata: a field is text, a number or a vector of three numbers ----------

using FieldValue = std::variant<std::string, double, Vec3>;
struct Field {
  std::string key;  // without the prefix
  FieldValue value;
};

const char* kindName(PatchParametrisation kind) {
  return kind == PatchParametrisation::Cylindrical ? "cylindrical" : "planar";
}

std::vector<Field> patchFields(const HeightPatch& p) {
  std::vector<double> contour;
  for (const Vec2& c : p.contour_mm) contour.insert(contour.end(), {c.x, c.y});
  return {{"name", p.name},
          {"kind", std::string(kindName(p.kind))},
          {"units", std::string("um")},
          {"u0_mm", p.u0_mm},
          {"u1_mm", p.u1_mm},
          {"v0_mm", p.v0_mm},
          {"v1_mm", p.v1_mm},
          {"nominal_radius_mm", p.nominal_radius_mm},
          {"axis_point_mm", p.axis_point_mm},
          {"axis", p.axis},
          {"contour_mm", numbersText(contour)},
          {"origin_mm", p.origin_mm},
          {"profile_x", p.profile_x},
          {"profile_y", p.profile_y},
          {"sweep_dir", p.sweep_dir}};
}

std::string fieldText(const FieldValue& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  if (const auto* d = std::get_if<double>(&v)) return numbersText({*d});
  const Vec3& x = std::get<Vec3>(v);
  return numbersText({x.x, x.y, x.z});
}

// TIFF keeps no custom attributes: the fields go into ImageDescription, a line each, with
// backslashes and line breaks escaped.
std::string escapeLine(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else {
      out += c;
    }
  }
  return out;
}

std::string unescapeLine(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\\' && i + 1 < s.size()) {
      const char c = s[++i];
      out += c == 'n' ? '\n' : c == 'r' ? '\r' : c;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string descriptionOf(const std::vector<Field>& fields) {
  std::string d = "dextwin height patch (offsets from the nominal surface, um)\n";
  for (const Field& f : fields) d += kPrefix + f.key + "=" + escapeLine(fieldText(f.value)) + "\n";
  return d;
}

// The fields found in a file, as text: typed attributes (EXR) first, then ImageDescription lines.
std::map<std::string, std::string> fieldsOf(const OIIO::ImageSpec& spec) {
  std::map<std::string, std::string> out;
  const std::string prefix = kPrefix;
  for (const OIIO::ParamValue& p : spec.extra_attribs) {
    const std::string name = p.name().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string key = name.substr(prefix.size());
    const OIIO::TypeDesc t = p.type();
    if (t == OIIO::TypeString) {
      out[key] = p.get_string();
    } else if (t == OIIO::TypeDesc::DOUBLE) {
      out[key] = numbersText({p.get<double>()});
    } else if (t.basetype == OIIO::TypeDesc::DOUBLE && t.aggregate == OIIO::TypeDesc::VEC3 &&
               !t.is_array()) {
      const auto* d = static_cast<const double*>(p.data());
      out[key] = numbersText({d[0], d[1], d[2]});
    }
  }
  const std::string description = spec.get_string_attribute("ImageDescription");
  std::size_t start = 0;
  while (start < description.size()) {
    std::size_t end = description.find('\n', start);
    if (end == std::string::npos) end = description.size();
    const std::string_view line(description.data() + start, end - start);
    start = end + 1;
    const std::size_t eq = line.find('=');
    if (line.rfind(prefix, 0) != 0 || eq == std::string_view::npos) continue;
    const std::string key(line.substr(prefix.size(), eq - prefix.size()));
    out.try_emplace(key, unescapeLine(line.substr(eq + 1)));
  }
  return out;
}

// Parses the fields back into a patch (its samples aside).
class FieldReader {
 public:
  FieldReader(const std::string& path, std::map<std::string, std::string> fields)
      : path_(path), fields_(std::move(fields)) {}

  const std::string* text(const std::string& key, bool required) {
    const auto it = fields_.find(key);
    if (it != fields_.end()) return &it->second;
    if (required && error_.empty()) {
      error_ = "patch image '" + path_ + "': no " + kPrefix + key +
               " metadata (not a patch dextwin wrote)";
    }
    return nullptr;
  }
  void number(const std::string& key, double& out) {
    const std::string* t = text(key, true);
    if (t != nullptr && !parseNumber(*t, out)) bad(key, *t, "a number");
  }
  void vec3(const std::string& key, Vec3& out) {
    const std::string* t = text(key, true);
    std::vector<double> v;
    if (t == nullptr) return;
    if (!parseNumbers(*t, v) || v.size() != 3) return bad(key, *t, "three numbers");
    out = Vec3(v[0], v[1], v[2]);
  }
  void bad(const std::string& key, const std::string& value, const char* expected) {
    if (error_.empty()) {
      error_ =
          "patch image '" + path_ + "': " + kPrefix + key + " is '" + value + "', not " + expected;
    }
  }
  const std::string& error() const { return error_; }

 private:
  std::string path_;
  std::map<std::string, std::string> fields_;
  std::string error_;
};

// ---- CSV -------------------------------------------------------------------------------------

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// One record of the CSV: fields split at commas, a leading quoted field as RFC 4180 writes it
// (which may span lines: `more` gives the next line).
template <typename NextLine>
bool splitRecord(std::string line, NextLine more, std::vector<std::string>& fields) {
  fields.clear();
  std::size_t i = 0;
  std::string field;
  while (true) {
    field.clear();
    if (i < line.size() && line[i] == '"') {
      ++i;
      while (true) {
        if (i >= line.size()) {
          std::string next;
          if (!more(next)) return false;  // an unclosed quote
          line += '\n';
          line += next;
          continue;
        }
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        field += line[i++];
      }
      if (i < line.size() && line[i] != ',') return false;
    } else {
      const std::size_t comma = std::min(line.find(',', i), line.size());
      field.assign(line, i, comma - i);
      i = comma;
    }
    fields.push_back(field);
    if (i >= line.size()) return true;
    ++i;  // the comma
  }
}

// A spacing that puts every sample where the file says: the mean spacing or a double within 64
// steps of it that reproduces u exactly, else the mean spacing if u strays from it by rounding
// only.
bool recoverSpacing(const std::vector<double>& u, double& spacing) {
  const std::size_t n = u.size();
  if (n < 2) {
    spacing = 0;
    return true;
  }
  const double mean = (u[n - 1] - u[0]) / static_cast<double>(n - 1);
  auto reproduces = [&](double s) {
    for (std::size_t i = 1; i < n; ++i) {
      if (u[0] + static_cast<double>(i) * s != u[i]) return false;
    }
    return true;
  };
  double up = mean, down = mean;
  for (int k = 0; k <= 64; ++k) {
    for (const double s : {up, down}) {
      if (reproduces(s)) {
        spacing = s;
        return true;
      }
    }
    up = std::nextafter(up, std::numeric_limits<double>::infinity());
    down = std::nextafter(down, -std::numeric_limits<double>::infinity());
  }
  const double scale = std::max({std::abs(u[0]), std::abs(u[n - 1]), std::abs(mean)});
  for (std::size_t i = 1; i < n; ++i) {
    if (!(std::abs(u[0] + static_cast<double>(i) * mean - u[i]) <= 1e-12 * scale)) return false;
  }
  spacing = mean;
  return true;
}

}  // namespace

Result<PatchImageFormat> patchImageFormatOf(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  const std::string lower = lowercase(ext);
  if (lower == ".exr") return PatchImageFormat::Exr;
  if (lower == ".tif" || lower == ".tiff") return PatchImageFormat::Tiff;
  const std::string what = ext.empty() ? "has no extension" : "has extension '" + ext + "'";
  return Error{"patch image '" + path + "' " + what +
               "; use .exr (OpenEXR) or .tif / .tiff (TIFF), in any case"};
}

const char* patchImageExtension(PatchImageFormat format) {
  return format == PatchImageFormat::Exr ? ".exr" : ".tif";
}

Result<PatchImageFormat> writePatchImage(const HeightPatch& patch, const std::string& path) {
  Result<PatchImageFormat> format = patchImageFormatOf(path);
  if (!format) return format;
  if (patch.rows <= 0 || patch.cols <= 0) {
    return Error{"patch image '" + path + "': the patch '" + patch.name + "' has no samples (" +
                 std::to_string(patch.rows) + " x " + std::to_string(patch.cols) + ")"};
  }
  assert(patch.offsets_um.size() ==
         static_cast<std::size_t>(patch.rows) * static_cast<std::size_t>(patch.cols));

  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path);
  if (!out) return Error{"patch image '" + path + "': " + OIIO::geterror()};
  OIIO::ImageSpec spec(patch.cols, patch.rows, 1, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"Y"};
  spec.attribute("compression", "zip");  // lossless in both formats (deflate)
  const std::vector<Field> fields = patchFields(patch);
  if (*format == PatchImageFormat::Exr) {
    for (const Field& f : fields) {
      const std::string name = kPrefix + f.key;
      if (const auto* s = std::get_if<std::string>(&f.value)) {
        spec.attribute(name, *s);
      } else if (const auto* d = std::get_if<double>(&f.value)) {
        spec.attribute(name, OIIO::TypeDesc::DOUBLE, d);
      } else {
        const Vec3& v = std::get<Vec3>(f.value);
        const double xyz[3] = {v.x, v.y, v.z};
        spec.attribute(name, OIIO::TypeDesc(OIIO::TypeDesc::DOUBLE, OIIO::TypeDesc::VEC3), xyz);
      }
    }
  } else {
    spec.attribute("ImageDescription", descriptionOf(fields));
  }
  if (!out->open(path, spec)) return Error{"patch image '" + path + "': " + out->geterror()};
  if (!out->write_image(OIIO::TypeDesc::FLOAT, patch.offsets_um.data())) {
    const std::string why = out->geterror();
    out->close();
    return Error{"patch image '" + path + "': writing failed: " + why};
  }
  if (!out->close()) {
    return Error{"patch image '" + path + "': writing failed: " + out->geterror()};
  }
  return format;
}

Result<HeightPatch> readPatchImage(const std::string& path) {
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
  if (!in) return Error{"patch image '" + path + "': " + OIIO::geterror()};
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels != 1) {
    return Error{"patch image '" + path + "': has " + std::to_string(spec.nchannels) +
                 " channels; a height patch has one"};
  }
  if (spec.width <= 0 || spec.height <= 0 || spec.depth != 1 ||
      std::int64_t{spec.width} * spec.height > kMaxImagePixels) {
    return Error{"patch image '" + path + "': " + std::to_string(spec.width) + " x " +
                 std::to_string(spec.height) + " x " + std::to_string(spec.depth) +
                 " is not a patch size (at most 5e7 samples)"};
  }
  HeightPatch p;
  FieldReader fields(path, fieldsOf(spec));
  if (const std::string* name = fields.text("name", false)) p.name = *name;
  if (const std::string* kind = fields.text("kind", true)) {
    if (*kind == "cylindrical") {
      p.kind = PatchParametrisation::Cylindrical;
    } else if (*kind == "planar") {
      p.kind = PatchParametrisation::Planar;
    } else {
      fields.bad("kind", *kind, "cylindrical or planar");
    }
  }
  if (const std::string* units = fields.text("units", true); units && *units != "um") {
    fields.bad("units", *units, "um");
  }
  fields.number("u0_mm", p.u0_mm);
  fields.number("u1_mm", p.u1_mm);
  fields.number("v0_mm", p.v0_mm);
  fields.number("v1_mm", p.v1_mm);
  fields.number("nominal_radius_mm", p.nominal_radius_mm);
  fields.vec3("axis_point_mm", p.axis_point_mm);
  fields.vec3("axis", p.axis);
  fields.vec3("origin_mm", p.origin_mm);
  fields.vec3("profile_x", p.profile_x);
  fields.vec3("profile_y", p.profile_y);
  fields.vec3("sweep_dir", p.sweep_dir);
  if (const std::string* contour = fields.text("contour_mm", false)) {
    std::vector<double> xy;
    if (!parseNumbers(*contour, xy) || xy.size() % 2 != 0) {
      fields.bad("contour_mm", *contour, "pairs of numbers");
    } else {
      for (std::size_t i = 0; i < xy.size(); i += 2) p.contour_mm.emplace_back(xy[i], xy[i + 1]);
    }
  }
  if (!fields.error().empty()) return Error{fields.error()};

  p.rows = spec.height;
  p.cols = spec.width;
  p.offsets_um.resize(static_cast<std::size_t>(p.rows) * static_cast<std::size_t>(p.cols));
  if (!in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, p.offsets_um.data())) {
    return Error{"patch image '" + path + "': reading failed: " + in->geterror()};
  }
  return p;
}

Result<std::size_t> writeProfilesCsv(const std::vector<ProfileTrace>& traces,
                                     const std::string& path) {
  std::size_t rows = 0;
  std::set<std::string> labels;
  for (const ProfileTrace& t : traces) {
    if (!labels.insert(t.label).second) {
      return Error{"profiles CSV '" + path + "': two profiles are labelled '" + t.label +
                   "'; labels must be distinct"};
    }
    rows += t.heights_um.size();
  }
  if (rows > kMaxProfileCsvRows) {
    return Error{"profiles CSV '" + path + "': " + std::to_string(rows) + " samples; at most " +
                 std::to_string(kMaxProfileCsvRows) + " rows are written"};
  }
  errno = 0;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Error{"profiles CSV '" + path + "': cannot open for writing" + reason()};
  std::string text = std::string(kCsvHeader) + "\n";
  for (const ProfileTrace& t : traces) {
    const std::string label = csvField(t.label);
    std::string angle;
    appendNumber(angle, t.angle_rad);
    for (std::size_t i = 0; i < t.heights_um.size(); ++i) {
      text += label;
      text += ',';
      text += angle;
      text += ',';
      appendNumber(text, t.u0_mm + static_cast<double>(i) * t.spacing_mm);
      text += ',';
      appendNumber(text, t.heights_um[i]);
      text += '\n';
      if (text.size() > (1u << 20)) {
        out.write(text.data(), static_cast<std::streamsize>(text.size()));
        text.clear();
      }
    }
  }
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) return Error{"profiles CSV '" + path + "': writing failed" + reason()};
  return rows;
}

Result<std::vector<ProfileTrace>> readProfilesCsv(const std::string& path) {
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{"profiles CSV '" + path + "': cannot open" + reason()};
  std::size_t line_no = 0;
  auto next = [&](std::string& line) {
    if (!std::getline(in, line)) return false;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  };
  std::string line;
  if (!next(line) || line != kCsvHeader) {
    return Error{"profiles CSV '" + path + "': the first line is not '" + kCsvHeader + "'"};
  }
  std::vector<ProfileTrace> traces;
  std::vector<std::vector<double>> positions;
  std::vector<std::string> fields;
  std::size_t rows = 0;
  while (next(line)) {
    if (line.empty()) continue;
    const std::size_t at = line_no;
    const std::string where = "profiles CSV '" + path + "' line " + std::to_string(at);
    if (!splitRecord(line, next, fields) || fields.size() != 4) {
      return Error{where + ": not four fields (profile,angle_rad,u_mm,height_um)"};
    }
    double angle = 0, u = 0, h = 0;
    if (!parseNumber(fields[1], angle) || !parseNumber(fields[2], u) ||
        !parseNumber(fields[3], h)) {
      return Error{where + ": angle_rad, u_mm and height_um must be numbers"};
    }
    if (++rows > kMaxProfileCsvRows) {
      return Error{"profiles CSV '" + path + "': more than " + std::to_string(kMaxProfileCsvRows) +
                   " rows"};
    }
    if (traces.empty() || traces.back().label != fields[0]) {
      ProfileTrace t;
      t.label = fields[0];
      t.angle_rad = angle;
      t.u0_mm = u;
      traces.push_back(std::move(t));
      positions.emplace_back();
    } else if (std::bit_cast<std::uint64_t>(angle) !=
               std::bit_cast<std::uint64_t>(traces.back().angle_rad)) {
      return Error{where + ": angle_rad changes within the profile '" + fields[0] + "'"};
    }
    traces.back().heights_um.push_back(h);
    positions.back().push_back(u);
  }
  for (std::size_t i = 0; i < traces.size(); ++i) {
    if (!recoverSpacing(positions[i], traces[i].spacing_mm)) {
      return Error{"profiles CSV '" + path + "': the u_mm of the profile '" + traces[i].label +
                   "' are not equally spaced"};
    }
  }
  return traces;
}

}  // namespace dextwin::sim
