// Cost of one derivative evaluation of the planner's NLP (problems/kd_problem.hpp) for the shipped front flip, KD
// and AAKD: the Jacobian Ipopt asks for every iteration and the exact Hessian of the Lagrangian.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "models/io.hpp"
#include "models/urdf_loader.hpp"
#include "problems/kd_problem.hpp"

namespace aakd {
namespace {

const std::filesystem::path kSource(AAKD_SOURCE_DIR);

struct Fixture {
  Model model = load_model(kSource / "models/robots/mit_humanoid.urdf");
  ActuatorSet set = load_actuator_file(default_actuator_file(kSource / "models/robots/mit_humanoid.urdf"));
  JointActuatorModel actuators{set};
  MotionSpec spec;
  std::unique_ptr<KdProblem> problem;
  explicit Fixture(bool aakd) {
    spec = load_motion_spec(kSource / "problems/motions/frontflip.yaml");
    spec.planner = aakd ? PlannerKind::AAKD : PlannerKind::KD;
    problem = std::make_unique<KdProblem>(model, spec, aakd ? &actuators : nullptr,
                                          set.battery.open_circuit_voltage_V);
  }
};

void BM_Jacobian(benchmark::State& state) {
  Fixture f(state.range(0) != 0);
  Problem& nlp = f.problem->nlp();
  const Eigen::VectorXd x = nlp.initial_point();
  Eigen::VectorXd values(static_cast<Eigen::Index>(nlp.jacobian_rows().size()));
  for (auto _ : state) {
    nlp.jacobian_values(x.data(), values);
    benchmark::DoNotOptimize(values.data());
  }
  state.counters["nonzeros"] = static_cast<double>(values.size());
}
BENCHMARK(BM_Jacobian)->ArgName("aakd")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Hessian(benchmark::State& state) {
  Fixture f(state.range(0) != 0);
  Problem& nlp = f.problem->nlp();
  const Eigen::VectorXd x = nlp.initial_point();
  const Eigen::VectorXd multipliers = Eigen::VectorXd::Ones(nlp.num_constraints());
  Eigen::VectorXd values(static_cast<Eigen::Index>(nlp.hessian_rows().size()));
  for (auto _ : state) {
    nlp.hessian_values(x.data(), 1.0, multipliers.data(), values);
    benchmark::DoNotOptimize(values.data());
  }
  state.counters["nonzeros"] = static_cast<double>(values.size());
}
BENCHMARK(BM_Hessian)->ArgName("aakd")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// One term's share of BM_Hessian (AAKD front flip): which constraint set the time goes to.
void BM_TermHessian(benchmark::State& state) {
  Fixture f(true);
  Problem& nlp = f.problem->nlp();
  const Eigen::VectorXd x = nlp.initial_point();
  const Eigen::VectorXd multipliers = Eigen::VectorXd::Ones(nlp.num_constraints());
  const auto c = static_cast<std::size_t>(state.range(0));
  ConstraintSet& term = *nlp.constraints()[c];
  state.SetLabel(term.name());
  const Eigen::Map<const Eigen::VectorXd> lambda(multipliers.data() + nlp.row_offset(static_cast<int>(c)),
                                                 term.num_rows());
  for (auto _ : state) {
    term.hessian_blocks().set_zero();
    term.hessian(nlp.view(x.data()), lambda, term.hessian_blocks());
  }
}
BENCHMARK(BM_TermHessian)->ArgName("term")->DenseRange(0, 5)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace aakd

BENCHMARK_MAIN();
