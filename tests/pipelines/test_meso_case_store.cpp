// What a kept load case of `meso` is reused for (issue 19): the inputs of each case, so that a
// changed input invalidates exactly the cases that read it; a kept case found again, a changed
// or damaged one not, saying why.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "pipelines/meso_case_store.hpp"
#include "pipelines/meso_output.hpp"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using wovenform::pipelines::load_case_inputs;

json shipped_plain() {
  return wovenform::pipelines::meso_weave_document(
      std::string(WOVENFORM_SOURCE_DIR) + "/data/weaves/plain_glass.json", {});
}

/// Which of the cases shear, k = 0, k = 0.5 an edit of the weave changes the inputs of.
std::string changed_by(const std::function<void(json&)>& edit,
                       const std::string& density = "default") {
  const json a = shipped_plain();
  json b = a;
  edit(b);
  std::string out;
  for (const auto& [name, k] :
       {std::pair{"shear", 0.0}, {"biaxial_k0", 0.0}, {"biaxial_k0.5", 0.5}})
    if (load_case_inputs(a, "default", name, k) != load_case_inputs(b, density, name, k))
      out += std::string(out.empty() ? "" : " ") + name;
  return out;
}
}  // namespace

TEST(MesoCaseStore, AChangedInputInvalidatesExactlyTheCasesThatReadIt) {
  EXPECT_EQ(changed_by([](json& w) { w["virtual_tests"]["shear_max_deg"] = 30; }), "shear");
  EXPECT_EQ(changed_by([](json& w) { w["virtual_tests"]["explicit_shear_when_dynamic"] = "flag"; }),
            "shear");
  EXPECT_EQ(changed_by([](json& w) { w["virtual_tests"]["increments_biaxial"] = 5; }),
            "biaxial_k0 biaxial_k0.5");
  // the settling step runs at the rays' rate up to max_strain: with one, the shear reads both
  EXPECT_GT(shipped_plain()["virtual_tests"]["shear_pretension_N_mm"].get<double>(), 0);
  EXPECT_EQ(changed_by([](json& w) { w["virtual_tests"]["max_strain"] = 0.015; }),
            "shear biaxial_k0 biaxial_k0.5");
  EXPECT_EQ(changed_by([](json& w) {
              w["virtual_tests"]["shear_pretension_N_mm"] = 0;
              w["virtual_tests"]["max_strain"] = 0.015;
            }),
            "shear biaxial_k0 biaxial_k0.5");  // the pretension itself is the shear's
  EXPECT_EQ(changed_by([](json& w) { w["contact"]["friction"] = 0.3; }),
            "shear biaxial_k0 biaxial_k0.5");
  EXPECT_EQ(changed_by([](json& w) { w["warp"]["spacing_mm"] = 5.1; }),
            "shear biaxial_k0 biaxial_k0.5");
  EXPECT_EQ(changed_by([](json&) {}, "coarse"), "shear biaxial_k0 biaxial_k0.5");
  // what no computed case reads: which cases exist, the tables' assembly, the text
  EXPECT_EQ(changed_by([](json& w) { w["virtual_tests"]["k_values"] = {0, 0.5, 2, "inf"}; }), "");
  EXPECT_EQ(changed_by([](json& w) { w["virtual_tests"]["grid_points"] = 7; }), "");
  EXPECT_EQ(changed_by([](json& w) { w["virtual_tests"]["mirror_balanced"] = false; }), "");
  EXPECT_EQ(changed_by([](json& w) { w["description"] = "another text"; }), "");
  // without a settling step the shear reads neither max_strain nor the rays' ramp
  const json a = [] {
    json w = shipped_plain();
    w["virtual_tests"]["shear_pretension_N_mm"] = 0;
    return w;
  }();
  json b = a;
  b["virtual_tests"]["max_strain"] = 0.02;
  b["virtual_tests"]["explicit_steps_biaxial"] = 999;
  EXPECT_EQ(load_case_inputs(a, "default", "shear", 0), load_case_inputs(b, "default", "shear", 0));
  // two rays whose names round k alike are told apart
  EXPECT_NE(load_case_inputs(a, "default", "biaxial_k0.333333", 1.0 / 3),
            load_case_inputs(a, "default", "biaxial_k0.333333", 0.333333));
}

TEST(MesoCaseStore, AKeptCaseIsFoundAgainAChangedOrDamagedOneIsNot) {
  const fs::path dir =
      fs::temp_directory_path() / ("wovenform_test_case_store_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const json w = shipped_plain();
  wovenform::meso::LoadCaseResult r;
  r.name = "shear";
  r.ok = true;
  r.gamma_rad = {0, 0.1, 0.2};
  r.couple_Nmm = {0, 1.0 / 3, 2.0 / 3};
  const wovenform::pipelines::MesoCaseStore store((dir / "cases").string(), w, "coarse");
  std::string note;
  EXPECT_FALSE(store.find("shear", 0, &note).has_value());
  EXPECT_EQ(note, "");  // nothing kept: nothing to say
  store.keep(r);
  const auto back = store.find("shear", 0, &note);
  ASSERT_TRUE(back.has_value()) << note;
  EXPECT_EQ(back->couple_Nmm, r.couple_Nmm);
  // another mesh preset, another shear setting: not the same case
  EXPECT_FALSE(wovenform::pipelines::MesoCaseStore((dir / "cases").string(), w, "default")
                   .find("shear", 0, &note));
  EXPECT_NE(note.find("its inputs changed (density)"), std::string::npos) << note;
  json w2 = w;
  w2["virtual_tests"]["shear_max_deg"] = 30;
  EXPECT_FALSE(wovenform::pipelines::MesoCaseStore((dir / "cases").string(), w2, "coarse")
                   .find("shear", 0, &note));
  EXPECT_NE(note.find("weave/virtual_tests/shear_max_deg"), std::string::npos) << note;
  // a damaged file is computed again, with the reason
  {
    std::ofstream out(store.path("shear"), std::ios::trunc);
    out << "{\"format\": \"wovenform meso load case 1\", \"inputs\": ";
  }
  EXPECT_FALSE(store.find("shear", 0, &note));
  EXPECT_NE(note.find("not usable"), std::string::npos) << note;
  EXPECT_NE(note.find(store.path("shear") + ": line 1"), std::string::npos) << note;
  fs::remove_all(dir);
}
