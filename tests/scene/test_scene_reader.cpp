// Scene reading: valid .prm and .json scenes, overrides, and every kind of bad input turned into
// an InputError that names the source, the full parameter path, the value and what is allowed.
#include "apps/scene/Scene.h"
#include "dsem/base/InputError.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using dsem::InputError;
using dsemfem::Scene;

namespace
{
  std::string write_scene(const std::string &name, const std::string &text)
  {
    const fs::path p = fs::temp_directory_path() / ("dsemfem_scene_" + name);
    std::ofstream(p) << text;
    return p.string();
  }

  // Reads the scene and returns the InputError it must raise.
  InputError error_of(const std::string &file, const std::vector<std::string> &overrides = {})
  {
    Scene scene;
    try
      {
        scene.read(file, overrides);
      }
    catch (const InputError &e)
      {
        return e;
      }
    ADD_FAILURE() << "no InputError for " << file;
    return InputError("", "", "");
  }

  void expect_mentions(const InputError &e, const std::vector<std::string> &words)
  {
    const std::string message = e.what();
    for (const std::string &w : words)
      EXPECT_NE(message.find(w), std::string::npos) << "'" << w << "' missing in: " << message;
  }
} // namespace

TEST(SceneReader, ReadsPrmAndAppliesOverrides)
{
  const std::string file = write_scene("ok.prm", "set title = block\n"
                                                  "subsection Material\n"
                                                  "  set Young modulus = 70e9\n"
                                                  "  set Poisson ratio = 0.33\n"
                                                  "end\n"
                                                  "subsection Geometry\n"
                                                  "  set size = 2, 1, 0.5\n"
                                                  "end\n"
                                                  "subsection Boundary conditions\n"
                                                  "  set constraints = x- : fixed; x+ : displacement x = 1e-3*t, y = 0\n"
                                                  "end\n"
                                                  "subsection Loads\n"
                                                  "  set pressure = z+ : 1e6*min(t, 0.5)\n"
                                                  "end\n");
  Scene scene;
  scene.read(file, {"Material/density = 2700"});
  const dsem::Model &m = scene.model();
  EXPECT_EQ(m.title, "block");
  EXPECT_EQ(m.material.young_modulus, 70e9);
  EXPECT_EQ(m.material.poisson_ratio, 0.33);
  EXPECT_EQ(m.material.density, 2700);
  EXPECT_EQ(m.geometry.size[0], 2.0);
  ASSERT_EQ(m.constraints.size(), 2u);
  EXPECT_EQ(m.constraints[0].type, dsem::Constraint::Type::fixed);
  EXPECT_TRUE(m.constraints[0].components[2]);
  EXPECT_EQ(m.constraints[1].type, dsem::Constraint::Type::displacement);
  EXPECT_TRUE(m.constraints[1].components[1]);
  EXPECT_FALSE(m.constraints[1].components[2]);
  EXPECT_DOUBLE_EQ(m.constraints[1].value[0](2.0), 2e-3);
  ASSERT_EQ(m.loads.pressures.size(), 1u);
  EXPECT_DOUBLE_EQ(m.loads.pressures[0].value(2.0), 0.5e6);
  EXPECT_TRUE(scene.modules().dsem);
  EXPECT_FALSE(scene.modules().fem);
}

TEST(SceneReader, ReadsJsonIncludingDealIIListing)
{
  const std::string file = write_scene("ok.json", R"({"title": "j", "modules": "fem",
      "Material": {"Young modulus": 7e10, "Poisson ratio": "0.25"},
      "Geometry": {"size": [1, 2, 3]},
      "Output": {"write fields": false}})");
  Scene scene;
  scene.read(file);
  EXPECT_EQ(scene.model().material.young_modulus, 7e10);
  EXPECT_EQ(scene.model().geometry.size[2], 3.0);
  EXPECT_FALSE(scene.model().output.write_fields);
  EXPECT_TRUE(scene.modules().fem);

  // deal.II's own JSON listing reads back as a scene.
  std::ostringstream listing;
  scene.print_parameters(listing, Scene::ListingFormat::json);
  const std::string again = write_scene("listing.json", listing.str());
  Scene second;
  second.read(again);
  EXPECT_EQ(second.model().material.young_modulus, 7e10);
}

TEST(SceneReader, PrintedListingIsAValidSceneWithDefaultsAndRanges)
{
  Scene scene;
  std::ostringstream listing;
  scene.print_parameters(listing, Scene::ListingFormat::prm);
  const std::string text = listing.str();
  EXPECT_NE(text.find("# default: 2e+11; allowed: a real number in (0, inf)"), std::string::npos);
  EXPECT_NE(text.find("set Poisson ratio = 0.3"), std::string::npos);
  Scene again;
  EXPECT_NO_THROW(again.read(write_scene("listing.prm", text)));
  // Every declared entry appears in the listing.
  for (const auto &entry : scene.schema().entries())
    EXPECT_NE(text.find("set " + entry.name + " ="), std::string::npos) << entry.full_name();
}

TEST(SceneReader, UnknownParameterNamesPathValueAndAlternatives)
{
  const InputError e = error_of(write_scene("unknown.prm", "subsection Material\n  set Young modulas = 5\nend\n"));
  EXPECT_EQ(e.parameter(), "Material/Young modulas");
  EXPECT_EQ(e.value(), "5");
  expect_mentions(e, {"dsemfem_scene_unknown.prm", "line 2", "Young modulus", "Poisson ratio"});
}

TEST(SceneReader, UnknownSubsection)
{
  const InputError e = error_of(write_scene("unknown_sub.prm", "subsection Materia\n  set Young modulus = 5\nend\n"));
  expect_mentions(e, {"Materia", "line 1", "Material", "Geometry"});
}

TEST(SceneReader, ValueOutOfRangeNamesExactRange)
{
  const InputError e = error_of(write_scene("range.prm", "subsection Material\n  set Poisson ratio = 0.5\nend\n"));
  EXPECT_EQ(e.parameter(), "Material/Poisson ratio");
  EXPECT_EQ(e.value(), "0.5");
  expect_mentions(e, {"dsemfem_scene_range.prm", "(-1, 0.5)"});
  const InputError zero = error_of(write_scene("zero.prm", "subsection Material\n  set Young modulus = 0\nend\n"));
  expect_mentions(zero, {"Material/Young modulus", "'0'", "(0, inf)"});
}

TEST(SceneReader, WrongTypeNamesLineAndAllowed)
{
  const InputError e = error_of(write_scene("type.prm", "subsection Analysis\n  set load steps = many\nend\n"));
  EXPECT_EQ(e.parameter(), "Analysis/load steps");
  EXPECT_EQ(e.value(), "many");
  expect_mentions(e, {"line 2", "an integer in [1, 1000000]"});
  const InputError sel = error_of(write_scene("sel.prm", "set modules = dsen\n"));
  expect_mentions(sel, {"modules", "dsen", "dsem, fem, hybrid"});
}

TEST(SceneReader, MissingAndMalformedFiles)
{
  expect_mentions(error_of("/nonexistent/scene.prm"), {"/nonexistent/scene.prm", "no such file"});
  expect_mentions(error_of(write_scene("ext.txt", "set title = a\n")), {"ext.txt", ".prm or .json"});
  expect_mentions(error_of(write_scene("unbalanced.prm", "subsection Material\n  set density = 1\n")),
                  {"unbalanced", "subsection"});
  expect_mentions(error_of(write_scene("garbage.prm", "subsection Material\n  density 1\nend\n")),
                  {"line 2", "density 1", "set NAME = VALUE"});
  expect_mentions(error_of(write_scene("bad.json", "{\"Material\": {\"density\": ")), {"bad.json", "JSON"});
  expect_mentions(error_of(write_scene("unknown.json", "{\"Material\": {\"dencity\": 1}}")),
                  {"Material/dencity", "density"});
  expect_mentions(error_of(write_scene("range.json", "{\"Material\": {\"density\": -1}}")),
                  {"Material/density", "-1", "(0, inf)"});
}

TEST(SceneReader, BadOverride)
{
  const std::string ok = write_scene("plain.prm", "set title = x\n");
  expect_mentions(error_of(ok, {"Material/Young modulus"}), {"--set"});
  expect_mentions(error_of(ok, {"Material/Young modulus = abc"}), {"--set", "Material/Young modulus", "abc"});
  expect_mentions(error_of(ok, {"Materiel/density = 1"}), {"Materiel", "Material"});
}

TEST(SceneReader, BadListEntriesNameTheParameter)
{
  auto scene_with = [](const std::string &name, const std::string &section, const std::string &line) {
    return write_scene(name, "subsection " + section + "\n  " + line + "\nend\n");
  };
  expect_mentions(error_of(scene_with("bc1.prm", "Boundary conditions", "set constraints = w- : fixed")),
                  {"Boundary conditions/constraints", "w- : fixed", "region"});
  expect_mentions(error_of(scene_with("bc2.prm", "Boundary conditions", "set constraints = x- : glued")),
                  {"Boundary conditions/constraints", "glued"});
  expect_mentions(error_of(scene_with("bc3.prm", "Boundary conditions", "set constraints = x- : fixed q")),
                  {"Boundary conditions/constraints", "x, y or z"});
  expect_mentions(error_of(scene_with("load1.prm", "Loads", "set pressure = z+ : 1e6*(t")),
                  {"Loads/pressure"});
  expect_mentions(error_of(scene_with("load2.prm", "Loads", "set pressure = z+ : 1e6*tt")),
                  {"Loads/pressure", "1e6*tt", "expression in t"});
  expect_mentions(error_of(scene_with("load3.prm", "Loads", "set pressure = box(0,0,0,1,1,1) : 1")),
                  {"Loads/pressure", "bounding face"});
  expect_mentions(error_of(scene_with("load4.prm", "Loads", "set forces = x+ : 0, 1")), {"Loads/forces", "three"});
  expect_mentions(error_of(scene_with("geo.prm", "Geometry", "set size = 1, 0, 1")), {"Geometry/size", "positive"});
  expect_mentions(error_of(scene_with("probe.prm", "Output", "set probes = a : x+; a : x-")),
                  {"Output/probes", "twice"});
}
