// SPDX-License-Identifier: Apache-2.0
// The pbrt-v4 subset parser: good files, every supported directive, skipped
// input with file:line warnings, and malformed input as file:line errors.
#include <pnt/pnt_render.h>
#include "scene.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>

using namespace pntr;

namespace {

bool parse(const std::string &text, Scene *s, std::string *err) {
  const bool ok = parse_scene_buffer(text.data(), text.size(), "t.pbrt", ".", false, s) == PNT_OK;
  *err = ok ? "" : pnt_last_error_message();
  return ok;
}

const char *kGood = R"(# a comment
LookAt 0 0 -5  0 0 0  0 1 0   # eye target up
Camera "perspective" "float fov" [30]
Film "rgb" "integer xresolution" [32] "integer yresolution" [16] "string filename" "x.exr"
Sampler "zsobol" "integer pixelsamples" [8]
Integrator "volpath" "integer maxdepth" [7]
WorldBegin
LightSource "infinite" "rgb L" [0.5 0.25 1] "float scale" 2
LightSource "distant" "point3 from" [0 0 0] "point3 to" [0 0 1] "rgb L" [1 1 1]
MakeNamedMedium "c" "string type" "cloud" "point3 p0" [-1 -1 -1] "point3 p1" [1 1 1]
  "float density" 2 "float g" 0.3 "rgb sigma_a" [0.1 0.1 0.1] "rgb sigma_s" [0.9 0.9 0.9]
AttributeBegin
  Scale 2 2 2
  MediumInterface "c" ""
  Material "interface"
  Shape "sphere" "float radius" 0.5
AttributeEnd
)";

}  // namespace

TEST(RenderParser, GoodScene) {
  Scene s;
  std::string err;
  ASSERT_TRUE(parse(kGood, &s, &err)) << err;
  EXPECT_EQ(PNT_OK, validate_scene(s)) << pnt_last_error_message();
  EXPECT_EQ(s.width, 32);
  EXPECT_EQ(s.height, 16);
  EXPECT_EQ(s.film_filename, "x.exr");
  EXPECT_EQ(s.pixel_samples, 8);
  EXPECT_EQ(s.max_depth, 7);
  EXPECT_FLOAT_EQ(s.fov, 30.0f);
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].type, LightType::Infinite);
  EXPECT_FLOAT_EQ(s.lights[0].L.b, 2.0f);  // rgb * scale
  EXPECT_EQ(s.lights[1].type, LightType::Distant);
  EXPECT_NEAR(s.lights[1].to_light.z, -1.0f, 1e-6f);  // from - to
  ASSERT_EQ(s.media.size(), 1u);
  EXPECT_EQ(s.media[0].type, MediumType::Cloud);
  EXPECT_FLOAT_EQ(s.media[0].density, 2.0f);
  EXPECT_FLOAT_EQ(s.media[0].g, 0.3f);
  EXPECT_EQ(s.boundary.type, BoundaryType::Sphere);
  EXPECT_EQ(s.boundary.medium, "c");
  EXPECT_FLOAT_EQ(s.boundary.render_from_object.m[0][0], 2.0f);  // Scale applied
  // The camera looks down +z from (0,0,-5): the world origin is 5 ahead.
  Vec3 p = s.camera_from_world.point(Vec3(0, 0, 0));
  EXPECT_NEAR(p.z, 5.0f, 1e-5f);
  // Sampler type "zsobol" is noted (independent samples are used).
  bool noted = false;
  for (const std::string &w : s.warnings) noted = noted || w.find("Sampler") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(RenderParser, IncludeSpectrumBlackbodyFromFile) {
  Scene s;
  std::string err;
  ASSERT_EQ(PNT_OK, parse_scene_file(PNT_RENDER_TEST_SCENES "/good_include.pbrt", &s)) << pnt_last_error_message();
  ASSERT_EQ(PNT_OK, validate_scene(s)) << pnt_last_error_message();
  ASSERT_EQ(s.media.size(), 1u);
  EXPECT_EQ(s.media[0].type, MediumType::Homogeneous);
  EXPECT_NEAR(s.media[0].sigma_a.g, 0.1f, 1e-6f);  // flat spectrum -> grey
  EXPECT_NEAR(s.media[0].sigma_a.r, 0.1f, 1e-6f);
  // Blackbody illuminants are normalised to luminance 1; 6500 K is near white.
  Rgb L = s.lights[0].L;
  EXPECT_NEAR(luminance(L), 1.0f, 1e-4f);
  EXPECT_GT(L.b, 0.7f * L.r);
  EXPECT_LT(L.b, 1.4f * L.r);
}

TEST(RenderParser, ShippedScenesParse) {
  for (const char *name : {"cloud.pbrt", "uniformgrid_box.pbrt", "fog_sphere.pbrt"}) {
    Scene s;
    std::string err;
    std::string path = std::string(PNT_SOURCE_DIR) + "/scenes/" + name;
    ASSERT_EQ(PNT_OK, parse_scene_file(path, &s)) << pnt_last_error_message();
    EXPECT_EQ(PNT_OK, validate_scene(s)) << name << ": " << pnt_last_error_message();
  }
  Scene s;
  std::string err;
  ASSERT_EQ(PNT_OK, parse_scene_file(std::string(PNT_SOURCE_DIR) + "/scenes/uniformgrid_box.pbrt", &s));
  EXPECT_EQ(s.boundary.type, BoundaryType::Box);
  EXPECT_FLOAT_EQ(s.boundary.lo.x, -1.0f);
  EXPECT_FLOAT_EQ(s.boundary.hi.z, 1.0f);
  ASSERT_EQ(s.media[0].grid.size(), 64u);
}

TEST(RenderParser, UnknownDirectivesAreSkippedWithFileLine) {
  std::string text = std::string(kGood) + "Frobnicate \"x\" [1 2 3] \"float y\" 2\nPixelFilter \"gaussian\"\n";
  Scene s;
  std::string err;
  ASSERT_TRUE(parse(text, &s, &err)) << err;
  bool found = false, found2 = false;
  for (const std::string &w : s.warnings) {
    found = found || w.find("t.pbrt:18: directive 'Frobnicate' not supported: skipped") != std::string::npos;
    found2 = found2 || w.find("t.pbrt:19: directive 'PixelFilter'") != std::string::npos;
  }
  EXPECT_TRUE(found);
  EXPECT_TRUE(found2);
  // Unused parameters are reported too.
  Scene s2;
  ASSERT_TRUE(parse("Camera \"perspective\" \"float lensradius\" 0.1\n", &s2, &err)) << err;
  ASSERT_EQ(s2.warnings.size(), 1u);
  EXPECT_NE(s2.warnings[0].find("t.pbrt:1:"), std::string::npos);
}

struct Bad {
  const char *text;
  const char *where;  // expected "file:line:" prefix
  const char *what;   // a word of the message
};

TEST(RenderParser, MalformedInputIsAnErrorWithFileLine) {
  const Bad cases[] = {
      {"LookAt 0 0 0  0 0 1\n", "t.pbrt:1:", "9 numbers"},
      {"\n\nCamera \"perspective\" \"float fov\" [30\n", "t.pbrt:3:", "unterminated"},
      {"Camera \"perspective\n\"", "t.pbrt:1:", "newline"},
      {"Camera \"perspective\" \"float\" 30\n", "t.pbrt:1:", "type name"},
      {"Camera \"perspective\" \"float fov\"\n", "t.pbrt:1:", "no value"},
      {"Camera \"orthographic\"\n", "t.pbrt:1:", "not supported"},
      {"Camera \"perspective\" \"float fov\" 200\n", "t.pbrt:1:", "fov"},
      {"Film \"rgb\" \"integer xresolution\" [1.5]\n", "t.pbrt:1:", "integer"},
      {"Film \"rgb\" \"integer xresolution\" [0]\n", "t.pbrt:1:", "integer"},
      {"Translate 1 2 1e999\n", "t.pbrt:1:", "bad number"},
      {"Translate 1 2 abc\n", "t.pbrt:1:", "3 numbers"},
      {"Translate 1 2 1e300\n", "t.pbrt:1:", "bad number"},
      {"AttributeEnd\n", "t.pbrt:1:", "without"},
      {"\nAttributeBegin\n", "t.pbrt:2:", "without AttributeEnd"},
      {"[ 1 2 ]\n", "t.pbrt:1:", "expected a directive"},
      {"\"x\"\n", "t.pbrt:1:", "expected a directive"},
      {"Rotate 30 0 0 0\n", "t.pbrt:1:", "zero axis"},
      {"Transform [1 0 0 0 0 1 0 0 0 0 0 0 0 0 0 1]\n", "t.pbrt:1:", "singular"},
      {"LookAt 0 0 0  0 0 0  0 1 0\n", "t.pbrt:1:", "degenerate"},
      {"MakeNamedMedium \"m\" \"string type\" \"rgbgrid\"\n", "t.pbrt:1:", "not supported"},
      {"MakeNamedMedium \"m\" \"string type\" \"nanovdb\"\n", "t.pbrt:1:", "filename"},
      {"MakeNamedMedium \"m\" \"string type\" \"uniformgrid\" \"integer nx\" 2 \"float density\" [1]\n",
       "t.pbrt:1:", "nx*ny*nz"},
      {"MakeNamedMedium \"m\" \"string type\" \"cloud\" \"point3 p0\" [1 1 1]\n", "t.pbrt:1:", "p0 < p1"},
      {"MakeNamedMedium \"m\" \"string type\" \"cloud\" \"float g\" 1\n", "t.pbrt:1:", "g < 1"},
      {"MakeNamedMedium \"m\" \"string type\" \"cloud\" \"rgb sigma_a\" [1 2]\n", "t.pbrt:1:", "3 numbers"},
      {"MakeNamedMedium \"m\" \"string type\" \"cloud\" \"spectrum sigma_a\" [500 1 400 2]\n", "t.pbrt:1:",
       "increase"},
      {"MakeNamedMedium \"m\" \"string type\" \"cloud\" \"rgb sigma_a\" [1 -1 0]\n", "t.pbrt:1:", ">= 0"},
      {"LightSource \"distant\" \"blackbody L\" [-5]\n", "t.pbrt:1:", "temperature"},
      {"LightSource \"distant\" \"point3 from\" [0 0 1] \"point3 to\" [0 0 1]\n", "t.pbrt:1:", "from == to"},
      {"Include \"x.pbrt\"\n", "t.pbrt:1:", "disabled"},
      {"MediumInterface \"a\" \"\"\nMaterial \"interface\"\nShape \"sphere\" \"float zmax\" 0.5\n",
       "t.pbrt:3:", "partial"},
      {"MediumInterface \"a\" \"\"\nMaterial \"interface\"\nShape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0 0 0 1 1 1 0 1 0 1 0 1 1 0.5 0.5 1]\n",
       "t.pbrt:3:", "not an axis-aligned box"},
      {"MediumInterface \"a\" \"\"\nMaterial \"interface\"\nShape \"disk\"\n", "t.pbrt:3:", "not supported"},
      {"MediumInterface \"a\" \"\"\nMaterial \"interface\"\nShape \"sphere\"\nShape \"sphere\"\n", "t.pbrt:4:",
       "second medium boundary"},
      {"Camera \"perspective\" \"integer fov\" [1 2]\n", "t.pbrt:1:", "one float"},
      {"Camera \"perspective\" \"float fov\" [\"x\" 2]\n", "t.pbrt:1:", "mixes"},
      {"Camera \"perspective\" \"pointy fov\" 2\n", "t.pbrt:1:", "unknown parameter type"},
      {"LookAt 0 0 0 0 0 1 0 1 0\n@\n", "t.pbrt:2:", "unexpected character"},
  };
  for (const Bad &b : cases) {
    Scene s;
    std::string err;
    EXPECT_FALSE(parse(b.text, &s, &err)) << b.text;
    EXPECT_EQ(err.rfind(b.where, 0), 0u) << "input: " << b.text << "\nerror: " << err;
    EXPECT_NE(err.find(b.what), std::string::npos) << "input: " << b.text << "\nerror: " << err;
  }
}

TEST(RenderParser, ValidationNamesWhatIsMissing) {
  Scene s;
  std::string err;
  ASSERT_TRUE(parse("WorldBegin\nLightSource \"infinite\"\n", &s, &err)) << err;
  EXPECT_NE(PNT_OK, validate_scene(s));
  err = pnt_last_error_message();
  EXPECT_NE(err.find("boundary"), std::string::npos);
  ASSERT_TRUE(parse("LightSource \"infinite\"\nMediumInterface \"nope\" \"\"\nMaterial \"interface\"\n"
                    "Shape \"sphere\"\n", &s, &err)) << err;
  EXPECT_NE(PNT_OK, validate_scene(s));
  err = pnt_last_error_message();
  EXPECT_NE(err.find("t.pbrt:4:"), std::string::npos) << err;
  EXPECT_NE(err.find("nope"), std::string::npos) << err;
}

// The C entry point (the fuzz target's) survives truncations and random
// byte flips of a good scene: it returns 0 or 1 with a message, never
// crashes. ASan/UBSan builds make this a real check.
TEST(RenderParser, CEntryPointSurvivesMutations) {
  char err[256];
  ASSERT_EQ(pnt_render_parse_scene(kGood, std::strlen(kGood), err, sizeof err), 0) << err;
  EXPECT_EQ(pnt_render_parse_scene(kGood, 10, err, sizeof err), 1);
  EXPECT_NE(std::strchr(err, ':'), nullptr);
  EXPECT_EQ(pnt_render_parse_scene(nullptr, 0, nullptr, 0), 1);
  std::mt19937 rng(12345);
  const std::string good = kGood;
  const char alphabet[] = "[]\"# \n0123456789.-eE+abcAttributeBeginEnd\\\0\xff";
  for (int i = 0; i < 3000; ++i) {
    std::string m = good;
    int edits = 1 + int(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      size_t at = rng() % m.size();
      switch (rng() % 3) {
        case 0: m[at] = alphabet[rng() % (sizeof alphabet - 1)]; break;
        case 1: m.erase(at, 1 + rng() % 8); break;
        default: m.insert(at, 1, alphabet[rng() % (sizeof alphabet - 1)]);
      }
      if (m.empty()) m = "x";
    }
    int r = pnt_render_parse_scene(m.data(), m.size(), err, sizeof err);
    ASSERT_TRUE(r == 0 || r == 1);
    if (r == 1) ASSERT_GT(std::strlen(err), 0u) << m;
  }
}
