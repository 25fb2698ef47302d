// MaterialSettings against the renderer's parameter list (the shipped shaders' annotations,
// read without GL): the list has every material's and the frame's parameters with their
// values; a bad update (a value out of range, a wrong shape, an unknown parameter or material)
// is refused naming the field and changes nothing; what was set survives new cut materials and
// is applied by name — a Material field, or a uniform no field stands for; and a newer list
// (a shader reload) clamps a value whose range narrowed and drops one whose parameter went,
// logging each. The environment: listed with the names installed, set all or nothing with the
// rest (an unknown name refused naming the field and the names), a file listed as given, and a
// failure the render thread answers back puts back what it shows, with the error.
#include "material_settings.h"

#include "dextwin/render/frame_renderer.h"
#include "dextwin/render/shader_library.h"
#include "dextwin/sim/scene/scene_load.h"

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <boost/json/parse.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace dextwin::server {
namespace {

sim::Scene pocket() {
  std::ifstream in(std::string(DEXTWIN_SCENES_DIR) + "/pocket.json");
  std::stringstream s;
  s << in.rdbuf();
  auto scene = sim::loadSceneJson(s.str());
  EXPECT_TRUE(scene) << scene.error().message;
  return *scene;
}

// The shipped shaders' parameters (their built-in copies), revision 1.
ShaderParameters shipped() {
  render::ShaderLibrary library({}, nullptr);
  auto schema = render::FrameRenderer::parameterSchema(library);
  EXPECT_TRUE(schema) << schema.error().message;
  return {*schema, 1};
}

// The same with one more material parameter, as a reload of an edited shader gives.
ShaderParameters withGrain(const ShaderParameters& base, double max, std::uint64_t revision) {
  std::vector<render::ParamInfo> params(base.schema.params().begin(), base.schema.params().end());
  render::ParamInfo grain;
  grain.name = "grain";
  grain.uniform = "u_grain";
  grain.min = 0.0;
  grain.max = max;
  grain.label = "Grain";
  grain.default_value = {0.0};
  params.push_back(grain);
  return {render::ParameterSchema(std::move(params)), revision};
}

const boost::json::object& materialNamed(const boost::json::object& list, std::string_view name) {
  for (const auto& m : list.at("materials").as_array())
    if (m.at("name").as_string() == name) return m.as_object();
  ADD_FAILURE() << "no material " << name;
  static const boost::json::object none;
  return none;
}

const boost::json::object& paramOf(const boost::json::object& owner, std::string_view param) {
  for (const auto& p : owner.at("params").as_array())
    if (p.at("name").as_string() == param) return p.as_object();
  ADD_FAILURE() << "no parameter " << param;
  static const boost::json::object none;
  return none;
}

const boost::json::value& valueOf(const boost::json::object& owner, std::string_view param) {
  return paramOf(owner, param).at("value");
}

TEST(MaterialSettings, ListsEveryMaterialAndTheFrameWithTheShadersRangesAndLabels) {
  const sim::Scene scene = pocket();
  const ShaderParameters params = shipped();
  MaterialSettings settings;
  std::vector<sim::CutRecord> records{sim::CutRecord{1, 0, 0, 0, 0}};
  const boost::json::object list = settings.list(params, scene, records);
  EXPECT_EQ(list.at("generation").to_number<std::uint64_t>(), 0u);
  EXPECT_EQ(list.at("shader_revision").to_number<std::uint64_t>(), 1u);
  ASSERT_EQ(list.at("materials").as_array().size(), 2u);
  const boost::json::object& stock = materialNamed(list, "stock");
  EXPECT_EQ(stock.at("params").as_array().size(), 12u);
  const boost::json::object& rough = paramOf(stock, "roughness");
  EXPECT_EQ(rough.at("type").as_string(), "float");
  EXPECT_EQ(rough.at("min").as_double(), 0.02);
  EXPECT_EQ(rough.at("max").as_double(), 1.0);
  EXPECT_EQ(rough.at("label").as_string(), "GGX roughness (pbr view; alpha = r^2)");
  EXPECT_NEAR(rough.at("value").as_double(), 0.55, 1e-6);  // the stock's, not the shader's 0.3
  EXPECT_NEAR(rough.at("default").as_double(), 0.3, 1e-12);
  EXPECT_EQ(paramOf(stock, "base_color").at("type").as_string(), "color");
  EXPECT_EQ(paramOf(stock, "noise_octaves").at("value").as_int64(), 2);
  const boost::json::object& frame = list.at("frame").as_object();
  // exposure, the legends, the normals' length, the environment's rotation and strength, the
  // tone curve, ambient occlusion's radius and strength, the background and its contact shadow
  EXPECT_EQ(frame.at("params").as_array().size(), 11u);
  EXPECT_EQ(paramOf(frame, "exposure").at("value").as_double(), 1.0);
  EXPECT_EQ(paramOf(frame, "tone_curve").at("type").as_string(), "int");
  EXPECT_EQ(paramOf(frame, "height_range_um").at("type").as_string(), "vec2");
  EXPECT_TRUE(paramOf(frame, "height_range_um").at("min").is_null());  // no range annotated
}

TEST(MaterialSettings, UpdatesAllOrNothingAndAppliesByName) {
  const sim::Scene scene = pocket();
  const ShaderParameters params = shipped();
  MaterialSettings settings;
  std::vector<sim::CutRecord> records;  // nothing cut yet: only the stock
  boost::json::object list = settings.list(params, scene, records);
  ASSERT_EQ(list.at("materials").as_array().size(), 1u);

  // One bad parameter among good ones: nothing applied.
  auto refused = settings.update(
      boost::json::parse(R"({"materials": {"stock": {"roughness": 0.3, "shininess": 0}}})"), params,
      scene, records);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->field, "materials.stock.shininess");
  EXPECT_NE(refused->message.find("0 is outside 1 ... 2000"), std::string::npos)
      << refused->message;
  refused = settings.update(boost::json::parse(R"({"materials": {"stock": {"roughness": 1.5}}})"),
                            params, scene, records);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->message, "materials.stock.roughness: 1.5 is outside 0.02 ... 1");
  EXPECT_EQ(settings.generation(), 0u);
  EXPECT_NEAR(valueOf(materialNamed(settings.list(params, scene, records), "stock"), "roughness")
                  .as_double(),
              0.55, 1e-6);

  for (const auto& [body, field] : std::vector<std::pair<std::string, std::string>>{
           {R"({"materials": {"stock": {"base_color": [0.5, 0.5]}}})",
            "materials.stock.base_color"},
           {R"({"materials": {"stock": {"base_color": "red"}}})", "materials.stock.base_color"},
           {R"({"materials": {"stock": {"gloss": 1}}})", "materials.stock.gloss"},
           {R"({"materials": {"stock": {"exposure": 1}}})", "materials.stock.exposure"},
           {R"({"materials": {"stock": {"noise_octaves": 2.5}}})", "materials.stock.noise_octaves"},
           {R"({"materials": {"milled tool 1 tooth 0": {"roughness": 0.4}}})",
            "materials.milled tool 1 tooth 0"},
           {R"({"frame": {"exposure": 9}})", "frame.exposure"},
           {R"({"frame": {"roughness": 0.5}})", "frame.roughness"},
           {R"({"materials": {"stock": {"roughness": 0.4}}, "frame": {"exposure": 0}})",
            "frame.exposure"},
           {R"({"stock": {"roughness": 0.4}})", "materials"},
       }) {
    auto r = settings.update(boost::json::parse(body), params, scene, records);
    ASSERT_TRUE(r) << body;
    EXPECT_EQ(r->field, field) << body << ": " << r->message;
  }
  EXPECT_EQ(settings.generation(), 0u);

  ASSERT_FALSE(settings.update(
      boost::json::parse(R"({"materials": {"stock": {"roughness": 0.3, "tag_color": [0.8, 0.2, )"
                         R"(0.1]}}, "frame": {"exposure": 1.5}})"),
      params, scene, records));
  EXPECT_EQ(settings.generation(), 1u);

  // The tool cuts: its material appears, the stock keeps what was set; then the tool's is set.
  records.push_back(sim::CutRecord{1, 0, 0, 0, 0});
  list = settings.list(params, scene, records);
  ASSERT_EQ(list.at("materials").as_array().size(), 2u);
  EXPECT_NEAR(valueOf(materialNamed(list, "stock"), "roughness").as_double(), 0.3, 1e-6);
  EXPECT_NEAR(valueOf(materialNamed(list, "stock"), "tag_color").as_array()[0].as_double(), 0.8,
              1e-6);
  EXPECT_NEAR(valueOf(list.at("frame").as_object(), "exposure").as_double(), 1.5, 1e-6);
  ASSERT_FALSE(settings.update(
      boost::json::parse(R"({"materials": {"milled tool 1 tooth 0": {"noise_octaves": 5}}})"),
      params, scene, records));

  // A renderer's table, made from its own records, gets both by name, and the frame its value.
  render::MaterialTable table(render::stockMaterial());
  render::CutMaterials cuts({}, render::Metal::Steel);
  cuts.assign(table, scene, records);
  render::FrameSettings frame;
  settings.apply(params, table, frame);
  EXPECT_FLOAT_EQ(table.material(0).roughness, 0.3f);
  EXPECT_FLOAT_EQ(table.material(0).tag_color.x, 0.8f);
  EXPECT_EQ(table.material(table.materialOf(sim::kFirstCutTag)).noise_octaves, 5);
  EXPECT_FLOAT_EQ(frame.exposure, 1.5f);
}

TEST(MaterialSettings, AShaderReloadAddsParametersClampsNarrowedValuesAndDropsGoneOnes) {
  const sim::Scene scene = pocket();
  const ShaderParameters base = shipped();
  std::ostringstream logged;
  auto logger = std::make_shared<spdlog::logger>(
      "test", std::make_shared<spdlog::sinks::ostream_sink_mt>(logged));
  MaterialSettings settings(logger, "look");
  const std::vector<sim::CutRecord> records;

  // Not a parameter before the reload; one after it, listed with its default.
  const boost::json::value grain_body =
      boost::json::parse(R"({"materials": {"stock": {"grain": 0.9}}})");
  auto refused = settings.update(grain_body, base, scene, records);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->field, "materials.stock.grain");
  const ShaderParameters reloaded = withGrain(base, 1.0, 2);
  boost::json::object list = settings.list(reloaded, scene, records);
  EXPECT_EQ(list.at("shader_revision").to_number<std::uint64_t>(), 2u);
  EXPECT_EQ(valueOf(materialNamed(list, "stock"), "grain").as_double(), 0.0);
  EXPECT_EQ(paramOf(materialNamed(list, "stock"), "grain").at("label").as_string(), "Grain");
  ASSERT_FALSE(settings.update(grain_body, reloaded, scene, records));
  ASSERT_FALSE(
      settings.update(boost::json::parse(R"({"materials": {"stock": {"roughness": 0.4}}})"),
                      reloaded, scene, records));
  EXPECT_EQ(settings.generation(), 2u);

  // Applied: no Material field stands for it, so it is among the uniform values.
  render::MaterialTable table(render::stockMaterial());
  render::FrameSettings frame;
  settings.apply(reloaded, table, frame);
  EXPECT_EQ(table.material(0).uniform_values.at("grain"), std::vector<float>{0.9f});

  // Its range narrows to 0 ... 0.5: clamped (and logged), the generation rises.
  const ShaderParameters narrowed = withGrain(base, 0.5, 3);
  list = settings.list(narrowed, scene, records);
  EXPECT_EQ(valueOf(materialNamed(list, "stock"), "grain").as_double(), 0.5);
  EXPECT_EQ(settings.generation(), 3u);
  EXPECT_NE(logged.str().find("session look: shader reload (parameter list revision 3): "
                              "materials.stock.grain clamped from 0.9 to 0.5"),
            std::string::npos)
      << logged.str();

  // The uniform goes: dropped (and logged); what else was set stays.
  list = settings.list(withGrain(base, 1.0, 2), scene, records);  // an older revision: ignored
  EXPECT_EQ(valueOf(materialNamed(list, "stock"), "grain").as_double(), 0.5);
  list = settings.list(ShaderParameters{base.schema, 4}, scene, records);
  const boost::json::object& stock = materialNamed(list, "stock");
  for (const auto& p : stock.at("params").as_array()) EXPECT_NE(p.at("name").as_string(), "grain");
  EXPECT_NEAR(valueOf(stock, "roughness").as_double(), 0.4, 1e-6);
  EXPECT_EQ(settings.generation(), 4u);
  EXPECT_NE(logged.str().find("materials.stock.grain dropped: the shaders no longer declare an "
                              "annotated u_grain"),
            std::string::npos)
      << logged.str();
}

// The names of an environment list's options.
std::vector<std::string> optionsOf(const boost::json::object& list) {
  std::vector<std::string> names;
  for (const auto& o : list.at("environment").at("options").as_array())
    names.emplace_back(o.as_string());
  return names;
}

TEST(MaterialSettings, TheEnvironmentIsListedSetAllOrNothingAndAnsweredBack) {
  const sim::Scene scene = pocket();
  const ShaderParameters params = shipped();
  const std::vector<sim::CutRecord> records;
  // Two installed (what a name resolves to is only checked to be a file here: no GL).
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("dextwin-material-settings-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "window.exr") << "x";
  std::ofstream(dir / "dusk.hdr") << "x";
  std::ofstream(dir / "notes.txt") << "x";

  // Without a value: the default, interior where installed (it is not here), else procedural.
  EXPECT_EQ(MaterialSettings(nullptr, "look", {"", {dir}}).environment().value, "procedural");
  MaterialSettings settings(nullptr, "look", {"window", {dir}});
  boost::json::object list = settings.list(params, scene, records);
  const boost::json::object& environment = list.at("environment").as_object();
  EXPECT_EQ(environment.at("value").as_string(), "window");
  EXPECT_EQ(environment.at("label").as_string(), "Environment");
  EXPECT_FALSE(environment.contains("error"));
  EXPECT_EQ(optionsOf(list), (std::vector<std::string>{"procedural", "dusk", "window"}));
  EXPECT_EQ(settings.environment().request, 0u);

  // Refused whole, naming the field and the value, and listing the names.
  auto refused =
      settings.update(boost::json::parse(R"({"environment": "indoor", "frame": {"exposure": 2}})"),
                      params, scene, records);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 400);
  EXPECT_EQ(refused->field, "environment");
  EXPECT_NE(refused->message.find("environment \"indoor\": no such environment; installed: "
                                  "procedural, dusk, window"),
            std::string::npos)
      << refused->message;
  for (const auto& [body, field] : std::vector<std::pair<std::string, std::string>>{
           {R"({"environment": 3})", "environment"},
           {R"({"environment": ""})", "environment"},
           {R"({"environment": "dusk", "frame": {"exposure": 0}})", "frame.exposure"},
           {R"({"environment": "dusk", "materials": {"steel": {}}})", "materials.steel"},
       }) {
    auto r = settings.update(boost::json::parse(body), params, scene, records);
    ASSERT_TRUE(r) << body;
    EXPECT_EQ(r->field, field) << body << ": " << r->message;
  }
  EXPECT_EQ(settings.generation(), 0u);
  EXPECT_EQ(settings.environment().value, "window");
  EXPECT_EQ(settings.environment().request, 0u);
  EXPECT_EQ(valueOf(settings.list(params, scene, records).at("frame").as_object(), "exposure")
                .as_double(),
            1.0);

  // Set alone, and with the frame's.
  ASSERT_FALSE(
      settings.update(boost::json::parse(R"({"environment": "dusk"})"), params, scene, records));
  EXPECT_EQ(settings.generation(), 1u);
  EXPECT_EQ(settings.environment().value, "dusk");
  EXPECT_EQ(settings.environment().request, 1u);
  ASSERT_FALSE(settings.update(
      boost::json::parse(R"({"environment": "procedural", "frame": {"exposure": 2}})"), params,
      scene, records));
  EXPECT_EQ(settings.environment().value, "procedural");
  EXPECT_EQ(settings.environment().request, 2u);
  list = settings.list(params, scene, records);
  EXPECT_EQ(valueOf(list.at("frame").as_object(), "exposure").as_double(), 2.0);
  EXPECT_EQ(list.at("environment").at("value").as_string(), "procedural");

  // A file, as given: listed last.
  const std::string file = (dir / "window.exr").string();
  ASSERT_FALSE(settings.update(boost::json::object{{"environment", file}}, params, scene, records));
  list = settings.list(params, scene, records);
  EXPECT_EQ(list.at("environment").at("value").as_string(), file);
  EXPECT_EQ(optionsOf(list), (std::vector<std::string>{"procedural", "dusk", "window", file}));
  EXPECT_EQ(settings.environment().request, 3u);

  // The render thread's answers: an older request's changes nothing; the newest one's failure
  // puts back what is shown, with the error, until the next request.
  settings.environmentOutcome(2, "procedural", "environment \"procedural\": late");
  EXPECT_EQ(settings.environment().value, file);
  EXPECT_FALSE(
      settings.list(params, scene, records).at("environment").as_object().contains("error"));
  settings.environmentOutcome(3, "procedural", "environment file " + file + ": cannot be read");
  list = settings.list(params, scene, records);
  EXPECT_EQ(list.at("environment").at("value").as_string(), "procedural");
  EXPECT_EQ(list.at("environment").at("error").as_string(),
            "environment file " + file + ": cannot be read");
  EXPECT_EQ(optionsOf(list), (std::vector<std::string>{"procedural", "dusk", "window"}));
  EXPECT_EQ(settings.environment().value, "procedural");
  ASSERT_FALSE(
      settings.update(boost::json::parse(R"({"environment": "window"})"), params, scene, records));
  EXPECT_FALSE(
      settings.list(params, scene, records).at("environment").as_object().contains("error"));
  settings.environmentOutcome(4, "window", "");
  EXPECT_EQ(settings.environment().value, "window");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dextwin::server
