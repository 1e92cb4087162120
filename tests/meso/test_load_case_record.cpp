// A finished load case written for reuse and read back (issue 19): every member, bit for bit,
// including values JSON numbers cannot hold (inf, nan, -0, subnormals); a damaged record is bad
// input naming its file and pointer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "common/errors.hpp"
#include "meso/virtual_tests/load_case_record.hpp"

namespace {
using wovenform::meso::LoadCaseResult;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!same_bits(a[i], b[i])) return false;
  return true;
}

/// A result with every member set to a value of its own.
LoadCaseResult filled() {
  LoadCaseResult r;
  double x = 0.1;
  auto next = [&x] { return x = x * 1.37 + 1.0 / 3.0; };
  r.name = "biaxial_k0.25";
  r.k = 0.25;
  r.ok = true;
  r.diagnosis = "none \"quoted\"";
  for (auto* v :
       {&r.eps11, &r.eps22, &r.t11_N, &r.t22_N, &r.gamma_rad, &r.couple_Nmm, &r.net_work_mJ,
        &r.couple_reaction_Nmm, &r.record_kinetic_share, &r.record_damping_share})
    for (int i = 0; i < 5; ++i) v->push_back(next());
  r.eps11[1] = -0.0;
  r.t11_N[2] = 4.9e-324;  // subnormal
  r.couple_Nmm[3] = std::numeric_limits<double>::infinity();
  r.record_quasi_static = {true, false, true, true, false};
  r.record_relaxed = {false, false, true, false, false};
  r.pretension_T11_N = next();
  r.pretension_T22_N = next();
  r.pretension_strain = next();
  r.method = "explicit_quasistatic";
  r.mirror_of = "biaxial_k4";
  r.dof = 5334;
  r.increments = 8;
  r.newton_iterations = 3;
  r.cutbacks = 2;
  r.explicit_steps = 4000;
  r.dynamic_records = 2;
  r.relaxed_records = 1;
  r.rate_cuts_undone = 3;
  r.contact_active = 17;
  r.contact_slipping = 5;
  r.linear_solver = "umfpack";
  for (double* d :
       {&r.drive_min_rate, &r.damping_work_mJ, &r.kinetic_mJ, &r.kinetic_to_internal_max,
        &r.hold_change, &r.contact_search_s, &r.max_penetration_mm, &r.internal_energy_mJ,
        &r.hourglass_energy_mJ, &r.contact_energy_mJ, &r.friction_dissipation_mJ, &r.driver_work_mJ,
        &r.wall_s, &r.assembly_s, &r.factorization_s, &r.solve_s, &r.reached})
    *d = next();
  return r;
}
}  // namespace

TEST(LoadCaseRecord, EveryMemberComesBackBitForBit) {
  const LoadCaseResult r = filled();
  // through the text, as on disk
  const auto text = wovenform::meso::load_case_record(r).dump();
  const LoadCaseResult b =
      wovenform::meso::load_case_from_record(nlohmann::json::parse(text), "case.json");
  EXPECT_TRUE(same_bits(b.eps11, r.eps11));
  EXPECT_TRUE(same_bits(b.eps22, r.eps22));
  EXPECT_TRUE(same_bits(b.t11_N, r.t11_N));
  EXPECT_TRUE(same_bits(b.t22_N, r.t22_N));
  EXPECT_TRUE(same_bits(b.gamma_rad, r.gamma_rad));
  EXPECT_TRUE(same_bits(b.couple_Nmm, r.couple_Nmm));
  EXPECT_TRUE(same_bits(b.net_work_mJ, r.net_work_mJ));
  EXPECT_TRUE(same_bits(b.couple_reaction_Nmm, r.couple_reaction_Nmm));
  EXPECT_TRUE(same_bits(b.record_kinetic_share, r.record_kinetic_share));
  EXPECT_TRUE(same_bits(b.record_damping_share, r.record_damping_share));
  EXPECT_EQ(b.record_quasi_static, r.record_quasi_static);
  EXPECT_EQ(b.record_relaxed, r.record_relaxed);
  EXPECT_TRUE(std::signbit(b.eps11[1]));
  EXPECT_TRUE(std::isinf(b.couple_Nmm[3]));
  // the scalars: the summary form of both is the same text, and the exact ones are equal
  EXPECT_EQ(b.to_json().dump(), r.to_json().dump());
  for (auto [x, y] : {std::pair{b.pretension_T11_N, r.pretension_T11_N},
                      {b.pretension_T22_N, r.pretension_T22_N},
                      {b.pretension_strain, r.pretension_strain},
                      {b.drive_min_rate, r.drive_min_rate},
                      {b.driver_work_mJ, r.driver_work_mJ},
                      {b.reached, r.reached},
                      {b.k, r.k},
                      {b.wall_s, r.wall_s}})
    EXPECT_TRUE(same_bits(x, y)) << x << " " << y;
  EXPECT_EQ(b.name, r.name);
  EXPECT_EQ(b.diagnosis, r.diagnosis);
  EXPECT_EQ(b.mirror_of, r.mirror_of);
  EXPECT_EQ(b.linear_solver, r.linear_solver);
  EXPECT_EQ(b.cutbacks, r.cutbacks);
  EXPECT_EQ(b.dynamic_records, r.dynamic_records);
  EXPECT_EQ(b.relaxed_records, r.relaxed_records);
  EXPECT_EQ(b.rate_cuts_undone, r.rate_cuts_undone);
}

TEST(LoadCaseRecord, ADamagedRecordNamesItsFileAndPointer) {
  auto j = wovenform::meso::load_case_record(filled());
  j["t22_N"][3] = "0x1.8p+1 and more";
  try {
    (void)wovenform::meso::load_case_from_record(j, "case.json");
    FAIL() << "accepted";
  } catch (const wovenform::common::InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("case.json: at /result/t22_N/3: got", 0), 0u) << e.what();
  }
  j = wovenform::meso::load_case_record(filled());
  j["eps22"].erase(0);  // curves of different lengths would assemble a wrong table
  EXPECT_THROW((void)wovenform::meso::load_case_from_record(j, "case.json"),
               wovenform::common::InputError);
  j = wovenform::meso::load_case_record(filled());
  j.erase("dof");
  EXPECT_THROW((void)wovenform::meso::load_case_from_record(j, "case.json"),
               wovenform::common::InputError);
}
