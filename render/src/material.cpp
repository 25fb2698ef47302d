#include "dextwin/render/material.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

namespace dextwin::render {

namespace {

struct MetalInfo {
  Metal metal;
  std::string_view name;
  glm::vec3 f0;
};
// Linear RGB F0. Iron, aluminium, titanium and brass (C260): Real-Time Rendering, 4th ed., table
// 9.2 (from measured complex indices). Tungsten carbide: about n = 2.9, k = 2.0 across the
// visible (WC films, refractiveindex.info), |(n - 1 + ik) / (n + 1 + ik)|^2 = 0.45, nearly grey.
constexpr MetalInfo kMetals[] = {
    {Metal::Steel, "steel", {0.562f, 0.565f, 0.578f}},
    {Metal::Aluminium, "aluminium", {0.913f, 0.922f, 0.924f}},
    {Metal::Titanium, "titanium", {0.542f, 0.497f, 0.449f}},
    {Metal::Brass, "brass", {0.910f, 0.778f, 0.423f}},
    {Metal::Carbide, "carbide", {0.45f, 0.45f, 0.46f}},
};

const MetalInfo& metalInfo(Metal metal) {
  for (const MetalInfo& m : kMetals)
    if (m.metal == metal) return m;
  return kMetals[0];
}

}  // namespace

glm::vec3 metalF0(Metal metal) {
  return metalInfo(metal).f0;
}

std::string_view metalName(Metal metal) {
  return metalInfo(metal).name;
}

Result<Metal> parseMetal(std::string_view name) {
  std::string choices;
  for (const MetalInfo& m : kMetals) {
    if (m.name == name) return m.metal;
    choices += (choices.empty() ? "" : ", ") + std::string(m.name);
  }
  return Error{"metal \"" + std::string(name) + "\": not one of " + choices};
}

MaterialTable::MaterialTable(Material fallback) {
  materials_.push_back(std::move(fallback));
}

std::uint32_t MaterialTable::add(Material material) {
  materials_.push_back(std::move(material));
  return static_cast<std::uint32_t>(materials_.size() - 1);
}

std::uint32_t MaterialTable::materialOf(std::uint32_t tag) const {
  const auto it = by_tag_.find(tag);
  return it == by_tag_.end() ? 0u : it->second;
}

bool MaterialTable::anyNoisy() const {
  for (const Material& m : materials_)
    if (m.noisy()) return true;
  return false;
}

bool MaterialTable::anyPatch() const {
  for (const Material& m : materials_)
    if (m.patch >= 0) return true;
  return false;
}

glm::vec3 distinctColor(std::uint32_t index) {
  const double hue = std::fmod(0.08 + 0.618033988749895 * index, 1.0) * 6.0;
  const double x = 1.0 - std::abs(std::fmod(hue, 2.0) - 1.0);
  glm::dvec3 rgb;
  switch (static_cast<int>(hue)) {
    case 0:
      rgb = {1, x, 0};
      break;
    case 1:
      rgb = {x, 1, 0};
      break;
    case 2:
      rgb = {0, 1, x};
      break;
    case 3:
      rgb = {0, x, 1};
      break;
    case 4:
      rgb = {x, 0, 1};
      break;
    default:
      rgb = {1, 0, x};
      break;
  }
  // Saturation 0.7, value 0.85, then to linear light.
  const glm::dvec3 srgb = 0.85 * (glm::dvec3(0.3) + 0.7 * rgb);
  return glm::vec3(glm::pow(srgb, glm::dvec3(2.2)));
}

namespace {

// A bare cut metal: no diffuse lobe, highlights and the environment's reflection only.
Material cutMaterial(const sim::Process* process, glm::vec3 f0) {
  Material m;
  m.f0 = f0;
  m.base_color = f0 * 0.85f;
  if (process && process->turning) {
    m.name = "turned";
    m.roughness = 0.2f;
    m.shininess = 140.0f;
  } else if (process && process->grinding) {
    // Ground: fine grit streaks along the circumference, short across it (the paper's Fig. 18).
    m.name = "ground";
    m.roughness = 0.22f;
    m.shininess = 110.0f;
    m.noise_wavelength_mm = glm::vec3(0.8f, 0.8f, 0.05f);
    m.noise_amplitude = 0.25f;
    m.noise_octaves = 3;
  } else if (process && process->broaching) {
    // Broached: streaks along the stroke (the paper's Fig. 17).
    m.name = "broached";
    m.roughness = 0.28f;
    m.shininess = 80.0f;
    m.noise_wavelength_mm = glm::vec3(0.12f);
    m.noise_amplitude = 0.2f;
    m.noise_octaves = 2;
  } else {
    m.name = "milled";
    m.roughness = 0.32f;
    m.shininess = 60.0f;
    m.noise_wavelength_mm = glm::vec3(0.3f);
    m.noise_amplitude = 0.08f;
    m.noise_octaves = 2;
  }
  return m;
}

}  // namespace

Material stockMaterial(Metal metal) {
  // Raw stock: a thin oxide and mill scale over the metal, so a little diffuse, a duller
  // reflection and broader highlights than a cut face.
  const glm::vec3 f0 = metalF0(metal);
  Material stock;
  stock.name = "stock";
  stock.f0 = f0 * 0.8f;
  stock.base_color = f0 * 0.6f;
  stock.tag_color = glm::vec3(0.35f);
  stock.roughness = 0.55f;
  stock.shininess = 20.0f;
  stock.ambient = 0.1f;
  stock.diffuse = 0.25f;
  stock.specular = 0.3f;
  stock.reflection = 0.5f;
  return stock;
}

CutMaterials::CutMaterials(PatchOfProcess patches, Metal metal)
    : patches_(std::move(patches)), f0_(metalF0(metal)) {}

void CutMaterials::assign(MaterialTable& table, const sim::Scene& scene,
                          std::span<const sim::CutRecord> records) {
  // One material per (process, tool, tooth): the paper groups triangles by the tooth that made
  // them.
  for (std::size_t i = assigned_; i < records.size(); ++i) {
    const sim::CutRecord& r = records[i];
    const auto key = std::make_tuple(r.process, r.tool_id, r.tooth_id);
    auto it = made_.find(key);
    if (it == made_.end()) {
      const sim::Process* process =
          r.process < scene.processes.size() ? &scene.processes[r.process] : nullptr;
      Material m = cutMaterial(process, f0_);
      m.name += " tool " + std::to_string(r.tool_id) + " tooth " + std::to_string(r.tooth_id);
      m.tag_color = distinctColor(static_cast<std::uint32_t>(made_.size()));
      m.patch = r.process < patches_.size() ? patches_[r.process] : -1;
      it = made_.emplace(key, table.add(std::move(m))).first;
    }
    table.assign(sim::kFirstCutTag + static_cast<std::uint32_t>(i), it->second);
  }
  assigned_ = std::max(assigned_, records.size());
}

MaterialTable defaultMaterials(const sim::Scene& scene, const sim::TriDexel& model,
                               const PatchOfProcess& patches, Metal metal) {
  MaterialTable table(stockMaterial(metal));
  CutMaterials cuts(patches, metal);
  cuts.assign(table, scene, model.cutRecords());
  return table;
}

}  // namespace dextwin::render
