// segmix-bench: the continuum solver's speed goals, as benchmarks.
//
// Default case (size mixture d = 2/4 mm, P = rho_B g h), N = 400 cells:
//   BM_Steady400     Newton steady solve, goal < 0.2 ms;
//   BM_Transient400  CVODE BDF transient 0-50 s from the mixed state (outputs every 0.5 s),
//                    goal >= 20x faster than scipy BDF with a banded sparsity (~48 ms here),
//                    i.e. < 2.4 ms. The CVODE statistics are reported as counters.
// Operator construction (face Peclet numbers and coefficients) is included in both timings.

#include <benchmark/benchmark.h>

#include "segmix/config/case.hpp"
#include "segmix/numerics/continuum_1d.hpp"

using namespace segmix;

namespace {
config::Case default_case_400(std::vector<std::string> extra = {}) {
  extra.push_back("numerics.cells=400");
  return config::load_case(std::nullopt, extra);
}
}  // namespace

static void BM_Steady400(benchmark::State& state) {
  const auto c = default_case_400();
  int iterations = 0;
  for (auto _ : state) {
    auto s = numerics::solve_steady_case(c);
    iterations = s.newton_iterations;
    benchmark::DoNotOptimize(s.c.data());
  }
  state.counters["newton_iterations"] = iterations;
}
BENCHMARK(BM_Steady400)->Unit(benchmark::kMicrosecond);

// One 0-50 s transient per iteration at the given tolerances; CVODE statistics as counters.
static void transient_400(benchmark::State& state, std::vector<std::string> tolerances) {
  const auto c = default_case_400(std::move(tolerances));
  numerics::CvodeStats stats;
  for (auto _ : state) {
    auto r = numerics::run_transient_case(c);
    stats = r.stats;
    benchmark::DoNotOptimize(r.yR.data());
  }
  state.counters["cvode_steps"] = static_cast<double>(stats.steps);
  state.counters["rhs_evals"] = static_cast<double>(stats.rhs_evals);
  state.counters["jac_evals"] = static_cast<double>(stats.jac_evals);
  state.counters["lin_setups"] = static_cast<double>(stats.lin_setups);
}

// The default case's tolerances (rtol 1e-6, atol 1e-9): yR within 5e-7 of a 1e-10 reference,
// far below the spatial error at this N. This is the benchmark the goal applies to.
BENCHMARK_CAPTURE(transient_400, default_tolerances, {})->Unit(benchmark::kMillisecond);
// The previous default (rtol 1e-8, atol 1e-10), for the record.
BENCHMARK_CAPTURE(transient_400, rtol_1e_minus_8, {"numerics.rtol=1e-8", "numerics.atol=1e-10"})
    ->Unit(benchmark::kMillisecond);
// scipy's solve_ivp defaults (rtol 1e-3, atol 1e-6): the like-for-like comparison with the
// ~48 ms scipy BDF reference if that reference ran at its defaults (reported, not a goal).
BENCHMARK_CAPTURE(transient_400, scipy_tolerances, {"numerics.rtol=1e-3", "numerics.atol=1e-6"})
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
