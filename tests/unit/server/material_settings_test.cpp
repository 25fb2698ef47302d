// MaterialSettings and the parameters behind it (render/material_params.h): every parameter reads
// back what was set; a bad update (a value out of range, a wrong shape, an unknown parameter or
// material) is refused naming the field and changes nothing; what was set survives new cut
// materials and is applied to a renderer's table by material name.
#include "material_settings.h"

#include "dextwin/render/material_params.h"
#include "dextwin/sim/scene/scene_load.h"

#include <gtest/gtest.h>
#include <boost/json/parse.hpp>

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

const boost::json::object& materialNamed(const boost::json::object& list, std::string_view name) {
  for (const auto& m : list.at("materials").as_array())
    if (m.at("name").as_string() == name) return m.as_object();
  ADD_FAILURE() << "no material " << name;
  static const boost::json::object none;
  return none;
}

const boost::json::value& valueOf(const boost::json::object& material, std::string_view param) {
  for (const auto& p : material.at("params").as_array())
    if (p.at("name").as_string() == param) return p.at("value");
  ADD_FAILURE() << "no parameter " << param;
  static const boost::json::value none;
  return none;
}

TEST(MaterialParams, EveryParameterReadsBackWhatWasSetAndRangesHold) {
  for (const render::ParamInfo& p : render::materialParams()) {
    render::Material m;
    const std::size_t n = render::paramValue(m, p).size();
    ASSERT_TRUE(n == 1 || n == 3) << p.name;
    // A value inside the range, away from the default.
    const double inside = p.type == render::ParamType::Int ? std::floor(0.5 * (p.min + p.max))
                                                           : p.min + 0.37 * (p.max - p.min);
    const std::vector<double> v(n, inside);
    ASSERT_TRUE(render::setParamValue(m, p, v)) << p.name;
    const std::vector<double> back = render::paramValue(m, p);
    for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(back[i], inside, 1e-6 * (1 + inside)) << p.name;
    // Outside the range, or the wrong count: refused, named, unchanged.
    const render::Status high = render::setParamValue(m, p, std::vector<double>(n, p.max + 1));
    ASSERT_FALSE(high) << p.name;
    EXPECT_NE(high.error().message.find(std::string(p.name)), std::string::npos);
    EXPECT_NE(high.error().message.find("outside"), std::string::npos) << high.error().message;
    EXPECT_FALSE(render::setParamValue(m, p, std::vector<double>(n + 1, inside))) << p.name;
    EXPECT_FALSE(render::setParamValue(m, p, std::vector<double>(n, std::nan("")))) << p.name;
    EXPECT_EQ(render::paramValue(m, p), back) << p.name;
  }
  render::Material m;
  EXPECT_FALSE(render::setParamValue(m, *render::findMaterialParam("noise_octaves"),
                                     std::vector<double>{2.5}));
  EXPECT_EQ(render::findMaterialParam("patch"), nullptr);  // not a user's to set
}

TEST(MaterialSettings, UpdatesAllOrNothingAndAppliesByName) {
  const sim::Scene scene = pocket();
  MaterialSettings settings;
  std::vector<sim::CutRecord> records;  // nothing cut yet: only the stock
  boost::json::object list = settings.list(scene, records);
  EXPECT_EQ(list.at("generation").to_number<std::uint64_t>(), 0u);
  ASSERT_EQ(list.at("materials").as_array().size(), 1u);
  EXPECT_NEAR(valueOf(materialNamed(list, "stock"), "roughness").as_double(), 0.55, 1e-6);

  // One bad parameter among good ones: nothing applied.
  auto refused = settings.update(
      boost::json::parse(R"({"materials": {"stock": {"roughness": 0.3, "shininess": 0}}})"), scene,
      records);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->field, "materials.stock.shininess");
  EXPECT_NE(refused->message.find("0 is outside 1 ... 2000"), std::string::npos)
      << refused->message;
  EXPECT_EQ(settings.generation(), 0u);
  EXPECT_NEAR(
      valueOf(materialNamed(settings.list(scene, records), "stock"), "roughness").as_double(), 0.55,
      1e-6);

  for (const auto& [body, field] : std::vector<std::pair<std::string, std::string>>{
           {R"({"materials": {"stock": {"base_color": [0.5, 0.5]}}})",
            "materials.stock.base_color"},
           {R"({"materials": {"stock": {"base_color": "red"}}})", "materials.stock.base_color"},
           {R"({"materials": {"stock": {"gloss": 1}}})", "materials.stock.gloss"},
           {R"({"materials": {"milled tool 1 tooth 0": {"roughness": 0.4}}})",
            "materials.milled tool 1 tooth 0"},
           {R"({"stock": {"roughness": 0.4}})", "materials"},
       }) {
    auto r = settings.update(boost::json::parse(body), scene, records);
    ASSERT_TRUE(r) << body;
    EXPECT_EQ(r->field, field) << body << ": " << r->message;
  }
  EXPECT_EQ(settings.generation(), 0u);

  ASSERT_FALSE(settings.update(
      boost::json::parse(
          R"({"materials": {"stock": {"roughness": 0.3, "tag_color": [0.8, 0.2, 0.1]}}})"),
      scene, records));
  EXPECT_EQ(settings.generation(), 1u);

  // The tool cuts: its material appears, the stock keeps what was set; then the tool's is set.
  records.push_back(sim::CutRecord{1, 0, 0, 0, 0});
  list = settings.list(scene, records);
  ASSERT_EQ(list.at("materials").as_array().size(), 2u);
  EXPECT_NEAR(valueOf(materialNamed(list, "stock"), "roughness").as_double(), 0.3, 1e-6);
  EXPECT_NEAR(valueOf(materialNamed(list, "stock"), "tag_color").as_array()[0].as_double(), 0.8,
              1e-6);
  ASSERT_FALSE(settings.update(
      boost::json::parse(R"({"materials": {"milled tool 1 tooth 0": {"noise_octaves": 5}}})"),
      scene, records));

  // A renderer's table, made from its own records, gets both by name.
  render::MaterialTable table(render::stockMaterial());
  render::CutMaterials cuts({}, render::Metal::Steel);
  cuts.assign(table, scene, records);
  settings.apply(table);
  EXPECT_FLOAT_EQ(table.material(0).roughness, 0.3f);
  EXPECT_FLOAT_EQ(table.material(0).tag_color.x, 0.8f);
  EXPECT_EQ(table.material(table.materialOf(sim::kFirstCutTag)).noise_octaves, 5);
}

}  // namespace
}  // namespace dextwin::server
