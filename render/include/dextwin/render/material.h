// Material: how one kind of surface looks — base colour, the Phong terms of the paper's look,
// Cook-Torrance terms, the environment reflection blend and the noise that shapes it — and
// MaterialTable, the material of every surface tag (stock face, or the tool and tooth of a cut).
#pragma once

#include "dextwin/render/error.h"
#include "dextwin/sim/kernel/tri_dexel.h"
#include "dextwin/sim/process/scene.h"

#include <glm/vec3.hpp>

#include <map>
#include <span>
#include <tuple>

#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace dextwin::render {

// Conductors by their measured normal-incidence reflectance (linear RGB F0, the Fresnel of
// their complex index of refraction at 0 degrees): the workpiece metals, and tungsten carbide
// for tools.
enum class Metal { Steel, Aluminium, Titanium, Brass, Carbide };
glm::vec3 metalF0(Metal metal);
// "steel", "aluminium", "titanium", "brass", "carbide"; errors name the value and the choices.
std::string_view metalName(Metal metal);
Result<Metal> parseMetal(std::string_view name);

struct Material {
  std::string name;
  glm::vec3 base_color{0.6f};  // linear RGB: Phong diffuse colour, and the tool view's colour
  glm::vec3 tag_color{0.6f};   // the by-tool/tooth view's colour (linear RGB)
  // Blinn-Phong (the metal view): ambient and diffuse factors (0: a bare metal has no diffuse
  // lobe; oxide and mill scale have one), the highlights' factor and exponent.
  float ambient = 0.0f;
  float diffuse = 0.0f;
  float specular = 1.0f;
  float shininess = 60.0f;
  float reflection = 1.0f;  // the environment's reflection added, 0 ... 1
  // Cook-Torrance (the PBR view): normal-incidence reflectance and GGX roughness (alpha = r^2).
  glm::vec3 f0{0.56f, 0.57f, 0.58f};
  float roughness = 0.3f;
  // Noise normal perturbation: wavelength of the first octave along each world axis (mm; a large
  // value stretches the marks along that axis), slope amplitude (0: no noise), octaves.
  glm::vec3 noise_wavelength_mm{0.5f};
  float noise_amplitude = 0.0f;
  int noise_octaves = 2;
  // Height patch drawn on this material's triangles (index into the renderer's patches), or -1.
  int patch = -1;
  // Ra of the surface this material covers (µm, from the roughness analysis; 0: not measured),
  // for the roughness view.
  float ra_um = 0.0f;
  // Values set for annotated material uniforms that no field above stands for, by parameter
  // name (the uniform's without "u_"; parameter_values.h). A uniform not here gets its shader
  // default on this material's triangles.
  std::map<std::string, std::vector<float>> uniform_values;

  bool noisy() const { return noise_amplitude > 0.0f && noise_octaves > 0; }
};

class MaterialTable {
 public:
  // Material 0, the fallback for tags without one.
  explicit MaterialTable(Material fallback);

  std::uint32_t add(Material material);
  void assign(std::uint32_t tag, std::uint32_t material) { by_tag_[tag] = material; }
  std::uint32_t materialOf(std::uint32_t tag) const;
  const Material& material(std::uint32_t index) const { return materials_[index]; }
  Material& material(std::uint32_t index) { return materials_[index]; }
  const std::vector<Material>& materials() const { return materials_; }
  bool anyNoisy() const;
  bool anyPatch() const;

 private:
  std::vector<Material> materials_;
  std::unordered_map<std::uint32_t, std::uint32_t> by_tag_;
};

// Where each process's height patch sits in the renderer's patch list (-1: none), by process index.
using PatchOfProcess = std::vector<int>;

// The materials of cut records as they appear: one per (process, tool, tooth), each in steel (or
// the metal given) shaped by its process (fine turned, noisy ground grit, broached streaks along
// the stroke, milled; a process beyond the scene's, such as a live path, is milled), with its own
// distinct colour for the tool view (golden-ratio hues) and its process's patch. assign() gives
// the records added since the last call theirs, so a live session's new cuts get their look.
class CutMaterials {
 public:
  CutMaterials(PatchOfProcess patches, Metal metal);
  // Assigns records[assigned() ...] (records: all of a model's, in tag order) in `table`.
  void assign(MaterialTable& table, const sim::Scene& scene,
              std::span<const sim::CutRecord> records);
  std::size_t assigned() const { return assigned_; }

 private:
  PatchOfProcess patches_;
  glm::vec3 f0_;
  std::map<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>, std::uint32_t> made_;
  std::size_t assigned_ = 0;
};

// The look of raw stock faces: slightly rougher and darker than a cut in the same metal.
Material stockMaterial(Metal metal = Metal::Steel);

// The default look of a scene: the stock material and every cut record's (CutMaterials).
MaterialTable defaultMaterials(const sim::Scene& scene, const sim::TriDexel& model,
                               const PatchOfProcess& patches, Metal metal = Metal::Steel);

// A distinct, saturated colour for the index (golden-ratio steps around the hue circle), linear
// RGB.
glm::vec3 distinctColor(std::uint32_t index);

}  // namespace dextwin::render
