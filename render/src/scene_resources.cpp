#include "dextwin/render/scene_resources.h"

#include "dextwin/render/legend_ranges.h"

#include "dextwin/sim/core/stopwatch.h"
#include "environment.h"
#include "height_texture.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <vector>

namespace dextwin::render {

struct SceneResources::Impl {
  Impl(MaterialTable m, CutMaterials c) : materials(std::move(m)), cuts(std::move(c)) {}

  MaterialTable materials;
  CutMaterials cuts;
  std::vector<float> ra_of_process;
  std::vector<HeightTexture> textures;
  std::vector<const HeightTexture*> texture_ptrs;
  std::vector<const sim::HeightPatch*> sources;  // per texture
  std::optional<Environment> environment;
  EnvironmentSource environment_source;
  std::vector<std::filesystem::path> environment_directories;
  StudioSettings studio;
  FilterSettings image_filter;
  std::vector<Light> lights;
  std::vector<Light> tool_lights = studioLights();
  LegendRanges legends;
  double environment_ms = 0;
};

StudioSettings SceneResourcesOptions::productStudio() {
  StudioSettings s;
  s.width_px = 256;
  s.filter.max_width_px = 256;
  s.zenith = glm::vec3(0.75f);
  s.horizon = glm::vec3(0.22f);
  s.floor = glm::vec3(0.45f, 0.45f, 0.46f);
  s.softboxes = {
      {35.0f, 40.0f, 50.0f, 30.0f, glm::vec3(9.0f)},    // key, above front left
      {-60.0f, 65.0f, 18.0f, 70.0f, glm::vec3(5.0f)},   // strip overhead
      {-140.0f, 15.0f, 70.0f, 22.0f, glm::vec3(3.0f)},  // fill, behind right
      {-90.0f, -25.0f, 60.0f, 25.0f, glm::vec3(4.0f)},  // below the front (walls seen from above)
      {20.0f, -35.0f, 40.0f, 20.0f, glm::vec3(2.5f)},   // below, right
  };
  return s;
}

Result<SceneResources> SceneResources::create(const sim::Scene& scene, const sim::TriDexel& model,
                                              std::span<const sim::PatchSource> patches,
                                              const SceneResourcesOptions& options) {
  return create(scene, model.cutRecords(), patches, options);
}

Result<SceneResources> SceneResources::create(const sim::Scene& scene,
                                              std::span<const sim::CutRecord> records,
                                              std::span<const sim::PatchSource> patches,
                                              const SceneResourcesOptions& options) {
  PatchOfProcess patch_of_process(scene.processes.size(), -1);
  std::vector<float> ra_of_process(scene.processes.size(), 0.0f);
  std::vector<HeightTexture> textures;
  std::vector<const sim::HeightPatch*> sources;
  for (const sim::PatchSource& p : patches) {
    if (!p.patch || p.process >= scene.processes.size())
      return Error{"patch source for processes[" + std::to_string(p.process) +
                   "]: no such process or no patch"};
    auto texture = HeightTexture::create(*p.patch);
    if (!texture)
      return Error{"processes[" + std::to_string(p.process) + "] patch \"" + p.patch->name +
                   "\": " + texture.error().message};
    texture->setExaggeration(options.height_exaggeration);
    if (p.ra_map) {
      if (Status s = texture->setRoughnessMap(*p.ra_map); !s)
        return Error{"processes[" + std::to_string(p.process) + "] patch \"" + p.patch->name +
                     "\": " + s.error().message};
    }
    patch_of_process[p.process] = static_cast<int>(textures.size());
    ra_of_process[p.process] = p.ra_um;
    textures.push_back(std::move(texture).value());
    sources.push_back(p.patch);
  }
  auto r = std::make_unique<Impl>(MaterialTable(stockMaterial(options.metal)),
                                  CutMaterials(patch_of_process, options.metal));
  r->ra_of_process = std::move(ra_of_process);
  r->textures = std::move(textures);
  r->sources = std::move(sources);
  for (const HeightTexture& t : r->textures) r->texture_ptrs.push_back(&t);
  r->legends = legendRanges(patches);
  r->environment_directories = options.environment_directories;
  r->studio = options.studio;
  r->image_filter = options.image_filter;
  r->lights = studioLights();
  SceneResources resources(std::move(r));
  if (options.environment) {
    if (Status s = resources.setEnvironment(options.environment_name); !s) return s.error();
  }
  resources.addCutRecords(scene, records);
  return resources;
}

SceneResources::SceneResources(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

void SceneResources::addCutRecords(const sim::Scene& scene,
                                   std::span<const sim::CutRecord> records) {
  const std::size_t first = impl_->cuts.assigned();
  impl_->cuts.assign(impl_->materials, scene, records);
  for (std::size_t i = first; i < records.size(); ++i) {
    const std::uint32_t process = records[i].process;
    const std::uint32_t m =
        impl_->materials.materialOf(sim::kFirstCutTag + static_cast<std::uint32_t>(i));
    if (process < impl_->ra_of_process.size()) {
      impl_->materials.material(m).ra_um = impl_->ra_of_process[process];
    }
  }
}
SceneResources::SceneResources(SceneResources&&) noexcept = default;
SceneResources& SceneResources::operator=(SceneResources&&) noexcept = default;
SceneResources::~SceneResources() = default;

MaterialTable& SceneResources::materials() {
  return impl_->materials;
}
const MaterialTable& SceneResources::materials() const {
  return impl_->materials;
}
const Environment* SceneResources::environment() const {
  return impl_->environment ? &*impl_->environment : nullptr;
}
const EnvironmentSource& SceneResources::environmentSource() const {
  return impl_->environment_source;
}
double SceneResources::environmentMs() const {
  return impl_->environment_ms;
}

Status SceneResources::setEnvironment(std::string_view value) {
  const auto t0 = std::chrono::steady_clock::now();
  Result<EnvironmentSource> source =
      value.empty() ? Result<EnvironmentSource>(defaultEnvironment(impl_->environment_directories))
                    : resolveEnvironment(value, impl_->environment_directories);
  if (!source) return source.error();
  Result<Environment> env = source->procedural()
                                ? Environment::studio(impl_->studio)
                                : Environment::fromFile(source->file, impl_->image_filter);
  if (!env) return Error{"environment \"" + source->name + "\": " + env.error().message};
  impl_->environment.emplace(std::move(env).value());
  impl_->environment_source = std::move(source).value();
  impl_->lights = impl_->environment->lights();
  impl_->environment_ms = sim::msSince(t0);
  return {};
}

SceneLook SceneResources::look() const {
  SceneLook look;
  look.materials = &impl_->materials;
  look.patches = impl_->texture_ptrs;
  look.environment = environment();
  look.lights = impl_->lights;
  look.lights_in_environment_frame = impl_->environment.has_value();
  look.tool_lights = impl_->tool_lights;
  return look;
}

PatchCoordinatesFn SceneResources::patchCoordinates() const {
  bool any_planar = false;
  for (const sim::HeightPatch* p : impl_->sources)
    any_planar = any_planar || p->kind == sim::PatchParametrisation::Planar;
  if (!any_planar) return {};
  const Impl* impl = impl_.get();
  return [impl](std::uint32_t tag, const sim::Vec3& world) -> std::optional<PatchCoordinates> {
    const int p = impl->materials.material(impl->materials.materialOf(tag)).patch;
    if (p < 0) return std::nullopt;
    const sim::HeightPatch& patch = *impl->sources[static_cast<std::size_t>(p)];
    if (patch.kind != sim::PatchParametrisation::Planar) return std::nullopt;
    const PlanarCoordinates pc = planarCoordinates(patch, world);
    return PatchCoordinates{glm::vec2(pc.u_mm, pc.v_mm), glm::vec3(pc.tangent)};
  };
}

void SceneResources::applyLegends(FrameSettings& settings) const {
  settings.height_range_um = impl_->legends.height_um;
  settings.ra_range_um = impl_->legends.ra_um;
}

}  // namespace dextwin::render
