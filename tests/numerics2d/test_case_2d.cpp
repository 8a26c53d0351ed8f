// The 2D case (numerics2d/case_2d.hpp): its parser reads exactly the 2D table's keys on top of
// the shared ones, with the table's defaults; the [solver] keys reach the integrator options;
// with numerics.dimension = 1 every 2D key is an error naming it.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../support/key_tables.hpp"
#include "segmix/numerics2d/case_2d.hpp"
#include "segmix/numerics2d/continuum_2d.hpp"
#include "support_2d.hpp"

using namespace segmix;

TEST(Case2DKeys, ParserReadsThe2DTableWithItsDefaults) {
  const auto c = test2d::make_case_2d({});
  const auto resolved = nlohmann::json::parse(c.resolved_json);
  test_support::expect_table_matches_resolved(numerics2d::keys_2d(), resolved);
  test_support::expect_resolved_keys_declared(resolved,
                                              {&config::shared_keys(), &numerics2d::keys_2d()});
  EXPECT_EQ(resolved["numerics"]["cells_x"], 8);
  EXPECT_EQ(resolved["solver"]["max_order"], 2);
}

TEST(Case2DKeys, SolverKeysBecomeTheIntegratorOptions) {
  const auto c = test2d::make_case_2d(
      {"solver.precondition=false", "solver.krylov_dim=12", "solver.eps_lin=0.1",
       "solver.gram_schmidt=classical", "solver.max_order=4",
       "solver.stability_limit_detection=false", "numerics.rtol=1e-7"});
  const auto o = numerics2d::cvode_options_of(c);
  EXPECT_FALSE(o.solver.precondition);
  EXPECT_EQ(o.solver.krylov_dim, 12);
  EXPECT_EQ(o.solver.eps_lin, 0.1);
  EXPECT_EQ(o.solver.gram_schmidt, numerics2d::GramSchmidt::Classical);
  EXPECT_EQ(o.solver.max_order, 4);
  EXPECT_FALSE(o.solver.stability_limit_detection);
  EXPECT_EQ(o.rtol, 1e-7);
  EXPECT_EQ(o.atol, c.numerics.atol);
}

TEST(Case2DKeys, EveryTwoDKeyIsAnErrorIn1D) {
  for (const auto& k : numerics2d::keys_2d().keys) {
    const std::string value = k.type == config::KeyType::Boolean ? "true"
                              : k.type == config::KeyType::Choice || k.type == config::KeyType::Path
                                  ? "\"x\""
                                  : "1";
    auto r = config::open_case(std::nullopt, {{std::string(k.name) + "=" + value}});
    const auto shared = config::read_case(r);
    try {
      numerics2d::reject_2d_keys(r, shared);
      ADD_FAILURE() << k.name << " accepted in 1D";
    } catch (const config::InputError& e) {
      EXPECT_EQ(std::string(e.what()),
                "<built-in default case>: " + std::string(k.name) +
                    " (from --set): is only used with numerics.dimension = 2");
    }
  }
}

// The walls' damping of D (docs/model.md section 7.3) is 1D only: a 2D case with it is refused
// by name.
TEST(Case2DKeys, WallDampedDiffusivityIsRefusedIn2D) {
  try {
    (void)test2d::make_case_2d({"model.D_wall_ratio=0.5"});
    ADD_FAILURE() << "model.D_wall_ratio = 0.5 accepted in 2D";
  } catch (const config::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "<built-in default case>: model.D_wall_ratio (from --set): the walls' damping of D "
              "is 1D only (keep 1 in 2D)");
  }
}
