// figurine drape: bad input fails with exit 2, one stderr line, nothing on stdout and no file;
// a coarse drape of the skirt on the female pool's base member writes the dressed glTF and a fit
// report of the documented shape; on the default person (women's size 38) the T-shirt and skirt
// of size 38 fit, one size smaller is too tight where it should be, a much larger skirt is loose,
// and no garment vertex lies inside the body by more than the skin offset.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "run_cli.hpp"

namespace {

using namespace figurine::test;

const std::string kFigurine = std::string(FIGURINE_SOURCE_DIR) + "/assets/pools/female.glb";

void expectUsageError(const std::vector<std::string>& args, const std::string& fragment,
                      const std::filesystem::path& must_not_exist) {
  const CliResult r = runFigurine(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(must_not_exist));
}

TEST(DrapeCli, RejectsBadInput) {
  const auto dir = scratchDir("drape_bad");
  const auto out = dir / "dressed.glb";
  expectUsageError({"drape", kFigurine, "--out", out.string()}, "--garment", out);
  expectUsageError({"drape", kFigurine, "--garment", "tshirt", "--out", out.string()}, "NAME:SIZE", out);
  expectUsageError({"drape", kFigurine, "--garment", "kilt:38", "--out", out.string()}, "kilt", out);
  expectUsageError({"drape", kFigurine, "--garment", "tshirt:99", "--out", out.string()}, "size '99'", out);
  expectUsageError({"drape", (dir / "missing.glb").string(), "--garment", "skirt:38", "--out", out.string()},
                   "missing.glb", out);
  expectUsageError({"drape", kFigurine, "--garment", "skirt:38", "--edge-cm", "0", "--out", out.string()},
                   "edge-cm", out);
  std::ofstream(dir / "bad.json") << "{\"format\": \"figurine-garment\", \"version\": 1}";
  expectUsageError({"drape", kFigurine, "--garment", (dir / "bad.json").string() + ":38", "--out", out.string()},
                   "bad.json", out);
}

TEST(DrapeCli, SkirtOnTheFemaleFigurine) {
  const auto dir = scratchDir("drape_skirt");
  const auto out = dir / "dressed.glb";
  const auto rep = dir / "fit.json";
  const CliResult r = runFigurine({"drape", kFigurine, "--garment", "skirt:38", "--edge-cm", "5",
                                   "--out", out.string(), "--report", rep.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find("frames"), std::string::npos);  // the progress bar
  ASSERT_TRUE(std::filesystem::exists(out));
  std::ifstream f(rep);
  std::stringstream ss;
  ss << f.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(ss.str());
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["garment"], "skirt");
  EXPECT_EQ(j[0]["size"], "38");
  ASSERT_TRUE(j[0]["regions"].is_array());
  EXPECT_FALSE(j[0]["regions"].empty());
  for (const auto& reg : j[0]["regions"]) {
    for (const char* k : {"region", "garment_girth_cm", "body_girth_cm", "ease_cm", "max_strain", "verdict"})
      EXPECT_TRUE(reg.contains(k)) << k;
    const std::string v = reg["verdict"];
    EXPECT_TRUE(v == "too_tight" || v == "fits" || v == "loose") << v;
  }
  EXPECT_TRUE(j[0].contains("max_penetration_mm"));
}

// Verdicts on the default person's figurine (women's size 38: chest 88, waist 79, hip 99 cm).
TEST(DrapeCli, VerdictsOnTheDefaultPerson) {
  const auto dir = scratchDir("drape_verdicts");
  const auto fig = dir / "female38.glb";
  const CliResult b = runFigurine({"build", "--sex", "female", "--size", "38", "--out", fig.string(), "--quiet"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  // One run per garment: garments given together are layered, these are alternatives.
  nlohmann::json j = nlohmann::json::array();
  for (const char* g : {"tshirt:38", "tshirt:34", "skirt:38", "skirt:36", "skirt:46"}) {
    const auto rep = dir / "fit.json";
    const CliResult r = runFigurine({"drape", fig.string(), "--garment", g, "--edge-cm", "3", "--report",
                                     rep.string(), "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << g << ": " << r.err;
    std::ifstream f(rep);
    std::stringstream ss;
    ss << f.rdbuf();
    const nlohmann::json one = nlohmann::json::parse(ss.str());
    ASSERT_EQ(one.size(), 1u);
    j.push_back(one[0]);
  }
  auto region = [&](int g, const std::string& name) -> nlohmann::json {
    for (const auto& reg : j[static_cast<std::size_t>(g)]["regions"])
      if (reg["region"] == name) return reg;
    ADD_FAILURE() << j[static_cast<std::size_t>(g)]["garment"] << " has no region " << name << ": " << j.dump(1);
    return nlohmann::json{{"verdict", "missing"}, {"girth_strain", 0.0}, {"ease_cm", 0.0}};
  };
  enum { kT34 = 1, kT38 = 0, kS38 = 2, kS36 = 3, kS46 = 4 };
  for (const char* reg : {"chest", "waist", "hip"}) EXPECT_EQ(region(kT38, reg)["verdict"], "fits") << "tshirt:38 " << reg;
  for (const char* reg : {"waist", "hip"}) EXPECT_EQ(region(kS38, reg)["verdict"], "fits") << "skirt:38 " << reg;
  // Smaller sizes: the skirt one size smaller is stretched round the waist; the T-shirt 36 still
  // has 4.6 cm chest ease (92.6 cm on 88), so the tight T-shirt is 34 (0.6 cm ease): too tight
  // at the chest.
  EXPECT_EQ(region(kT34, "chest")["verdict"], "too_tight");
  EXPECT_GT(region(kT34, "chest")["girth_strain"].get<double>(), region(kT38, "chest")["girth_strain"].get<double>());
  EXPECT_LT(region(kT34, "chest")["ease_cm"].get<double>(), region(kT38, "chest")["ease_cm"].get<double>() - 3.0);
  EXPECT_EQ(region(kS36, "waist")["verdict"], "too_tight");
  EXPECT_GT(region(kS36, "waist")["girth_strain"].get<double>(), region(kS38, "waist")["girth_strain"].get<double>() + 0.01);
  // Four sizes larger: loose at the hip (and at the waist, which its band holds with 16 cm ease).
  EXPECT_EQ(region(kS46, "hip")["verdict"], "loose");
  EXPECT_GT(region(kS46, "hip")["ease_cm"].get<double>(), region(kS38, "hip")["ease_cm"].get<double>() + 6.0);
  // Exact signed distance of every draped vertex to the body (closest triangle, independent of
  // the solver): none deeper than the skin offset (fabric thickness 1 mm + 2 mm).
  for (const auto& g : j) EXPECT_LE(g["max_penetration_mm"].get<double>(), 3.0) << g["garment"] << ":" << g["size"];
}

// Verdicts do not depend on the cloth mesh resolution: the T-shirt two sizes small is too tight
// at the chest and the wearer's size fits, at 2 and at 3 cm edges alike.
TEST(DrapeCli, TshirtVerdictsDoNotDependOnResolution) {
  const auto dir = scratchDir("drape_resolution");
  const auto fig = dir / "female38.glb";
  const CliResult b = runFigurine({"build", "--sex", "female", "--size", "38", "--out", fig.string(), "--quiet"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  for (const char* edge : {"2", "3"})
    for (const auto& [garment, verdict] : {std::pair{"tshirt:34", "too_tight"}, std::pair{"tshirt:38", "fits"}}) {
      const auto rep = dir / "fit.json";
      const CliResult r = runFigurine({"drape", fig.string(), "--garment", garment, "--edge-cm", edge, "--report",
                                       rep.string(), "--quiet"});
      ASSERT_EQ(r.exit_code, 0) << garment << ": " << r.err;
      std::ifstream f(rep);
      std::stringstream ss;
      ss << f.rdbuf();
      const nlohmann::json j = nlohmann::json::parse(ss.str());
      bool found = false;
      for (const auto& reg : j[0]["regions"])
        if (reg["region"] == "chest") {
          found = true;
          EXPECT_EQ(reg["verdict"], verdict) << garment << " at " << edge << " cm: " << reg.dump();
          EXPECT_TRUE(reg.contains("rest_ease_cm")) << reg.dump();
        }
      EXPECT_TRUE(found) << garment << " at " << edge << " cm has no chest region: " << j.dump(1);
    }
}

// The shorts come to rest on the default person at 2 and 3 cm edges (the drape stops before its
// frame limit: "at rest" in the summary line). With the solver's default cloth-cloth contact
// thickness (half the mean edge: 1 cm at 2 cm edges, 1.5 cm at 3 cm) the two legs, hanging
// against each other between the thighs, popped in and out of contact and the drape ran to its
// 350-frame limit at every resolution; garment::fabricSimParams now sets the fabric's skin offset.
TEST(DrapeCli, ShortsComeToRest) {
  const auto dir = scratchDir("drape_shorts_rest");
  const auto fig = dir / "female38.glb";
  const CliResult b = runFigurine({"build", "--sex", "female", "--size", "38", "--out", fig.string(), "--quiet"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  for (const char* edge : {"2", "3"}) {
    const auto rep = dir / "fit.json";
    const CliResult r = runFigurine({"drape", fig.string(), "--garment", "shorts:38", "--edge-cm", edge, "--report",
                                     rep.string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("frames (at rest)"), std::string::npos) << "shorts:38 at " << edge << " cm: " << r.err;
    EXPECT_EQ(r.err.find("frame limit"), std::string::npos) << "shorts:38 at " << edge << " cm: " << r.err;
  }
}

// Layering: the T-shirt (layer 2) is draped over the skirt (layer 1) whatever the order given,
// colliding with the skirt's surface offset by its thickness. Exact, solver-independent check
// (garment::layerPenetration, the report's under_penetration_mm): no T-shirt vertex over the skirt
// lies inside the skirt's shell; draped each on the body alone (--no-layers) the T-shirt's hem
// passes through the skirt's waistband, so the check can fail. Reports keep the order given.
TEST(DrapeCli, TshirtIsLayeredOverTheSkirt) {
  const auto dir = scratchDir("drape_layers");
  const auto fig = dir / "female38.glb";
  const CliResult b = runFigurine({"build", "--sex", "female", "--size", "38", "--out", fig.string(), "--quiet"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  auto run = [&](bool layers, const char* edge = "3") {
    const auto rep = dir / "fit.json";
    std::vector<std::string> args = {"drape", fig.string(), "--garment", "tshirt:38", "--garment", "skirt:38",
                                     "--edge-cm", edge, "--report", rep.string(), "--quiet"};
    if (!layers) args.push_back("--no-layers");
    const CliResult r = runFigurine(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::ifstream f(rep);
    std::stringstream ss;
    ss << f.rdbuf();
    return nlohmann::json::parse(ss.str());
  };
  const nlohmann::json layered = run(true), separate = run(false);
  for (const nlohmann::json* j : {&layered, &separate}) {
    ASSERT_EQ(j->size(), 2u);
    EXPECT_EQ((*j)[0]["garment"], "tshirt");
    EXPECT_EQ((*j)[1]["garment"], "skirt");
    EXPECT_FALSE((*j)[1].contains("under_penetration_mm")) << "the skirt is the inner layer";
    ASSERT_TRUE((*j)[0].contains("under_penetration_mm")) << j->dump(1);
    for (const auto& g : *j) EXPECT_LE(g["max_penetration_mm"].get<double>(), 3.0) << g["garment"];
  }
  EXPECT_EQ(layered[0]["under_penetration_mm"].get<double>(), 0.0) << "T-shirt vertices inside the skirt";
  EXPECT_GT(separate[0]["under_penetration_mm"].get<double>(), 1.0)
      << "unlayered, the T-shirt hem should pass through the skirt (else this test cannot fail)";
  // The inner garment is draped exactly as alone: layering changes only the garments over it.
  EXPECT_EQ(layered[1]["regions"].dump(), separate[1]["regions"].dump());
  // At the drape's default 2 cm edges too. With the seams as free hinges (before
  // DrapeOptions::seam_bending) the skirt's side seams stood out as ridges and the T-shirt's hem
  // corners caught on them: dragged 19-28 mm into the skirt, or held out with the T-shirt's hip
  // stretched 9 % (too_tight).
  const nlohmann::json fine = run(true, "2");
  ASSERT_EQ(fine.size(), 2u);
  EXPECT_EQ(fine[0]["under_penetration_mm"].get<double>(), 0.0) << "T-shirt vertices inside the skirt at 2 cm";
  for (const auto& g : fine) {
    EXPECT_LE(g["max_penetration_mm"].get<double>(), 3.0) << g["garment"];
    for (const auto& reg : g["regions"]) EXPECT_EQ(reg["verdict"], "fits") << g["garment"] << " at 2 cm: " << reg.dump();
  }
}

}  // namespace
