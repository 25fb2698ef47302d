// The parameter checks and values without GL (parameter_schema.h, parameter_values.h): a value is
// refused outside its range, with the wrong count, not whole for an int, naming the parameter;
// clamping moves it into the range; a parameter with a Material (FrameSettings) field reads and
// sets the field, any other one the uniform_values entry, falling back to the shader's default.
#include "dextwin/render/parameter_values.h"
#include "dextwin/render/parameter_schema.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace dextwin::render {
namespace {

ParamInfo param(std::string name, ParameterType type, std::optional<double> min,
                std::optional<double> max, std::vector<double> default_value,
                ParameterScope scope = ParameterScope::Material) {
  ParamInfo p;
  p.name = name;
  p.uniform = "u_" + name;
  p.type = type;
  p.scope = scope;
  p.min = min;
  p.max = max;
  p.default_value = std::move(default_value);
  return p;
}

TEST(ParameterSchema, ChecksRangeCountAndWholeNumbersNamingTheParameter) {
  const ParamInfo rough = param("roughness", ParameterType::Float, 0.02, 1, {0.3});
  EXPECT_TRUE(checkParamValue(rough, std::vector<double>{0.5}));
  EXPECT_TRUE(checkParamValue(rough, std::vector<double>{0.02}));  // the bounds are inside
  EXPECT_TRUE(checkParamValue(rough, std::vector<double>{1}));
  Status high = checkParamValue(rough, std::vector<double>{1.5});
  ASSERT_FALSE(high);
  EXPECT_EQ(high.error().message, "roughness: 1.5 is outside 0.02 ... 1");
  EXPECT_FALSE(checkParamValue(rough, std::vector<double>{std::nan("")}));
  Status count = checkParamValue(rough, std::vector<double>{0.5, 0.5});
  ASSERT_FALSE(count);
  EXPECT_EQ(count.error().message, "roughness: expected one number, got 2");

  const ParamInfo color = param("base_color", ParameterType::Color3, 0, 1, {0.5, 0.5, 0.5});
  Status component = checkParamValue(color, std::vector<double>{0.5, -0.5, 0.5});
  ASSERT_FALSE(component);
  EXPECT_EQ(component.error().message, "base_color[1]: -0.5 is outside 0 ... 1");
  EXPECT_FALSE(checkParamValue(color, std::vector<double>{0.5, 0.5}));

  const ParamInfo octaves = param("noise_octaves", ParameterType::Int, 0, 8, {2});
  Status fraction = checkParamValue(octaves, std::vector<double>{2.5});
  ASSERT_FALSE(fraction);
  EXPECT_EQ(fraction.error().message, "noise_octaves: 2.5 is not a whole number");

  const ParamInfo legend = param("height_range_um", ParameterType::Vec2, std::nullopt, std::nullopt,
                                 {-3, 3}, ParameterScope::Frame);
  EXPECT_TRUE(checkParamValue(legend, std::vector<double>{-1e6, 1e6}));  // no range: any finite

  EXPECT_EQ(clampParamValue(rough, {1.5}), std::vector<double>{1.0});
  EXPECT_EQ(clampParamValue(rough, {0.0}), std::vector<double>{0.02});
  EXPECT_EQ(clampParamValue(octaves, {9.7}), std::vector<double>{8.0});
  EXPECT_EQ(clampParamValue(color, {0.25, 2, -1}), (std::vector<double>{0.25, 1, 0}));

  EXPECT_EQ(paramName("u_roughness"), "roughness");
  EXPECT_EQ(paramName("grain"), "grain");
  EXPECT_EQ(paramTypeName(ParameterType::Color3), "color");
  EXPECT_EQ(componentCount(ParameterType::Color4), 4u);
}

TEST(ParameterValues, AFieldHoldsItsParameterAndUniformValuesTheOthers) {
  Material m;
  const ParamInfo rough = param("roughness", ParameterType::Float, 0.02, 1, {0.3});
  const ParamInfo octaves = param("noise_octaves", ParameterType::Int, 0, 8, {2});
  const ParamInfo wave = param("noise_wavelength_mm", ParameterType::Vec3, 0.001, 100, {0.5});
  const ParamInfo grain = param("grain", ParameterType::Float, 0, 1, {0.25});
  EXPECT_TRUE(isMaterialField("roughness"));
  EXPECT_FALSE(isMaterialField("grain"));
  EXPECT_FALSE(isMaterialField("patch"));  // not a user's to set

  setMaterialParam(m, rough, std::vector<double>{0.7});
  EXPECT_FLOAT_EQ(m.roughness, 0.7f);
  EXPECT_TRUE(m.uniform_values.empty());
  setMaterialParam(m, octaves, std::vector<double>{5});
  EXPECT_EQ(m.noise_octaves, 5);
  setMaterialParam(m, wave, std::vector<double>{1, 2, 3});
  EXPECT_EQ(m.noise_wavelength_mm, glm::vec3(1, 2, 3));
  EXPECT_NEAR(materialParamValue(m, rough)[0], 0.7, 1e-7);
  EXPECT_EQ(materialParamValue(m, wave), (std::vector<double>{1, 2, 3}));

  EXPECT_EQ(materialParamValue(m, grain), std::vector<double>{0.25});  // the shader's default
  setMaterialParam(m, grain, std::vector<double>{0.5});
  EXPECT_EQ(m.uniform_values.at("grain"), std::vector<float>{0.5f});
  EXPECT_EQ(materialParamValue(m, grain), std::vector<double>{0.5});

  FrameSettings f;
  const ParamInfo exposure =
      param("exposure", ParameterType::Float, 0.05, 8, {1}, ParameterScope::Frame);
  const ParamInfo legend = param("ra_range_um", ParameterType::Vec2, std::nullopt, std::nullopt,
                                 {0, 2}, ParameterScope::Frame);
  const ParamInfo veil = param("veil", ParameterType::Float, 0, 1, {0}, ParameterScope::Frame);
  EXPECT_TRUE(isFrameField("exposure"));
  EXPECT_FALSE(isFrameField("veil"));
  setFrameParam(f, exposure, std::vector<double>{2});
  EXPECT_FLOAT_EQ(f.exposure, 2.0f);
  setFrameParam(f, legend, std::vector<double>{0.5, 4});
  EXPECT_EQ(f.ra_range_um, glm::vec2(0.5f, 4.0f));
  EXPECT_EQ(frameParamValue(f, veil), std::vector<double>{0.0});
  setFrameParam(f, veil, std::vector<double>{0.75});
  EXPECT_EQ(f.uniform_values.at("veil"), std::vector<float>{0.75f});
  EXPECT_EQ(frameParamValue(f, legend), (std::vector<double>{0.5, 4}));
}

TEST(ParameterSchema, ListsMaterialParametersFirstThenTheFrameByName) {
  const ParameterSchema schema(
      {param("veil", ParameterType::Float, 0, 1, {0}, ParameterScope::Frame),
       param("roughness", ParameterType::Float, 0.02, 1, {0.3}),
       param("exposure", ParameterType::Float, 0.05, 8, {1}, ParameterScope::Frame),
       param("ambient", ParameterType::Float, 0, 1, {0.12})});
  std::vector<std::string> names;
  for (const ParamInfo& p : schema.params()) names.push_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"ambient", "roughness", "exposure", "veil"}));
  EXPECT_NE(schema.find(ParameterScope::Frame, "veil"), nullptr);
  EXPECT_EQ(schema.find(ParameterScope::Material, "veil"), nullptr);
  EXPECT_EQ(schema.inScope(ParameterScope::Material).size(), 2u);
}

}  // namespace
}  // namespace dextwin::render
