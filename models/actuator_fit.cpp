#include "models/actuator_fit.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <Eigen/Dense>
#include <map>
#include <memory>
#include <numeric>

#include "models/error.hpp"

namespace aakd {

namespace {

constexpr int kChunk = 256;              ///< samples per residual block (one robust residual per sample)
constexpr size_t kCoarseStageSamples = 10000;  ///< about this many samples, evenly strided, in the soft-L1 stage
constexpr long kMinSamples = 50;
constexpr long kMinQuadrantSamples = 50; ///< motoring and braking samples needed to tell η from k_t
constexpr double kActiveCurrentFraction = 0.1;  ///< |i_q| above this × max |i_q| counts as loaded
constexpr double kMovingSpeedFraction = 0.1;    ///< |ω| above this × max |ω| counts as moving
constexpr double kSegmentGapFactor = 20;        ///< a time step this many × the median step starts a new segment
constexpr double kFirstStageScale = 0.05;       ///< soft-L1 scale, × the channel full scale
constexpr double kCauchyScaleSigmas = 3;        ///< Cauchy scale in robust σ (1.4826 MAD)
constexpr double kOutlierSigmas = 5;
constexpr double kMadToSigma = 1.4826;
/// Saturation is identified when the fitted curve falls at least this fraction short of the linear torque at the
/// log's peak current (a knee beyond the data bends nothing) and its relative standard deviation is below the
/// second figure.
constexpr double kMinSaturationDroop = 0.02;
constexpr double kMaxSaturationRelStd = 0.2;
constexpr double kMinEfficiency = 0.3;
constexpr double kMinSharpness = 1.0, kMaxSharpness = 20.0;
constexpr double kMinReciprocalCondition = 1e-14;  ///< eigenvalue ratio of JᵀJ below which it is rank-deficient
constexpr size_t kNoiseBins = 20;                  ///< |prediction| bins of the noise-model fit
constexpr size_t kMinSamplesPerNoiseBin = 200;
constexpr double kMinNoiseFloorFraction = 0.01;    ///< σ₀ ≥ this × the noisiest bin's σ: weights within 100:1

enum class LossKind { kSoftL1, kCauchy };
struct Loss {
  LossKind kind = LossKind::kSoftL1;
  std::array<double, 3> scale{};  ///< per channel: torque, power, bus voltage (normalised units)
};

/// Robust residual r̃ with r̃² = 2ρ(r²/2)-style shape: minimising Σ r̃² minimises Σ ρ. Keeps one residual per sample
/// inside a chunked cost function, where ceres::LossFunction would act on the whole chunk.
template <class T>
T robust(const T& r, double c, LossKind kind) {
  using std::abs;
  using std::log;
  using std::sqrt;
  // Below this |r|/c, ρ = x²(1 + O(x²)) to 1e-12 while 1 + x² would cancel and the Jet derivative 1/√ρ blow up.
  constexpr double kQuadraticRegion = 1e-6;
  if (abs(r) < T(kQuadraticRegion * c)) return r;
  const T x = r / c;
  const T rho = kind == LossKind::kCauchy ? log(T(1) + x * x) : T(2) * (sqrt(T(1) + x * x) - T(1));
  return (r < T(0) ? T(-c) : T(c)) * sqrt(rho);
}

/// Columns the residuals read, plus fixed constants.
struct FitData {
  const DynoLog* log = nullptr;
  double ratio = 1;
  double reluctance = 0;  ///< 3/2·p·(L_d − L_q) from the prior (N·m/A²)
  double max_gear_torque = 0;
  double torque_scale = 1, power_scale = 1, voltage_scale = 1;
  std::vector<int> segment;  ///< per sample
  /// Per channel and sample: 1/σ of the channel's noise model (empty: unweighted).
  std::array<std::vector<double>, 3> weight;
  const Loss* loss = nullptr;

  double weight_of(int channel, size_t k) const { return weight[channel].empty() ? 1.0 : weight[channel][k]; }
};

template <class T>
T em_torque(const FitData& d, size_t k, const T* kt, const T* sat) {
  const double id = d.log->has_id() ? d.log->id_A[k] : 0.0;
  const T tau_lin = (kt[0] + T(d.reluctance * id)) * d.log->iq_A[k];
  return saturate_torque(tau_lin, sat[0], sat[1]);
}

struct TorqueResiduals {
  const FitData* d;
  size_t begin, end;
  template <class T>
  bool operator()(const T* kt, const T* sat, const T* eta, const T* fric, T* r) const {
    for (size_t k = begin; k < begin + kChunk; ++k) {
      T& out = r[k - begin];
      if (k >= end) { out = T(0); continue; }
      const double w = d->log->speed_rad_s[k];
      T g = gearbox_output_torque(em_torque(*d, k, kt, sat), w, T(d->ratio), eta[0]);
      if (g > T(d->max_gear_torque)) g = T(d->max_gear_torque);
      if (g < T(-d->max_gear_torque)) g = T(-d->max_gear_torque);
      const T model = g - friction_torque(w, fric[1], fric[0]);
      out = robust(d->weight_of(0, k) * (T(d->log->torque_Nm[k]) - model) / d->torque_scale, d->loss->scale[0], d->loss->kind);
    }
    return true;
  }
};

struct PowerResiduals {
  const FitData* d;
  size_t begin, end;
  template <class T>
  bool operator()(const T* kt, const T* sat, const T* rs, T* r) const {
    for (size_t k = begin; k < begin + kChunk; ++k) {
      T& out = r[k - begin];
      if (k >= end) { out = T(0); continue; }
      const double iq = d->log->iq_A[k], id = d->log->has_id() ? d->log->id_A[k] : 0.0;
      const double w_motor = d->log->speed_rad_s[k] * d->ratio;
      const T model = T(1.5) * rs[0] * (iq * iq + id * id) + w_motor * em_torque(*d, k, kt, sat);
      const double measured = d->log->bus_V[k] * d->log->bus_A[k];
      out = robust(d->weight_of(1, k) * (T(measured) - model) / d->power_scale, d->loss->scale[1], d->loss->kind);
    }
    return true;
  }
};

struct BusResiduals {
  const FitData* d;
  size_t begin, end;
  template <class T>
  bool operator()(const T* v_oc, const T* rb, T* r) const {
    for (size_t k = begin; k < begin + kChunk; ++k) {
      T& out = r[k - begin];
      if (k >= end) { out = T(0); continue; }
      const T model = v_oc[0] - rb[0] * d->log->bus_A[k];
      out = robust(d->weight_of(2, k) * (T(d->log->bus_V[k]) - model) / d->voltage_scale, d->loss->scale[2], d->loss->kind);
    }
    return true;
  }
};

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

/// Robust σ of a residual channel (normalised units): 1.4826 × median |r|.
double robust_sigma(std::vector<double> abs_residuals) { return kMadToSigma * median(std::move(abs_residuals)); }

struct Blocks {
  double kt[1], sat[2], eta[1], fric[2], rs[1], rb[1];
  std::vector<double> v_oc;
};

constexpr std::array<const char*, 3> kChannelNames = {"torque", "bus power", "bus voltage"};

/// A channel's noise, σ(|y|) = σ₀ + σ₁·|y| in normalised units: transducers are specified in % of full scale
/// (σ₁ ≈ 0), in % of reading (σ₀ ≈ 0), or both.
struct NoiseModel {
  double sigma0 = 1, sigma1 = 0;
  double sigma(double abs_value) const { return sigma0 + sigma1 * abs_value; }
};

/// Fits σ₀, σ₁ ≥ 0 to residuals: samples in equal-count bins of |prediction|, each bin's robust σ (1.4826 MAD),
/// then a line through (median |prediction|, σ) by least squares. σ₀ is kept above a floor so weights stay bounded.
NoiseModel fit_noise_model(const std::vector<double>& abs_residual, const std::vector<double>& abs_prediction) {
  const size_t n = abs_residual.size();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return abs_prediction[a] < abs_prediction[b]; });
  const size_t bins = std::clamp<size_t>(n / kMinSamplesPerNoiseBin, 1, kNoiseBins);
  std::vector<double> x(bins), y(bins);
  for (size_t b = 0; b < bins; ++b) {
    std::vector<double> r, p;
    for (size_t i = b * n / bins; i < (b + 1) * n / bins; ++i) {
      r.push_back(abs_residual[order[i]]);
      p.push_back(abs_prediction[order[i]]);
    }
    x[b] = median(std::move(p));
    y[b] = robust_sigma(std::move(r));
  }
  const double x_mean = std::accumulate(x.begin(), x.end(), 0.0) / bins;
  const double y_mean = std::accumulate(y.begin(), y.end(), 0.0) / bins;
  double sxy = 0, sxx = 0;
  for (size_t b = 0; b < bins; ++b) {
    sxy += (x[b] - x_mean) * (y[b] - y_mean);
    sxx += (x[b] - x_mean) * (x[b] - x_mean);
  }
  NoiseModel model;
  model.sigma1 = sxx > 0 ? std::max(0.0, sxy / sxx) : 0.0;
  const double largest = *std::max_element(y.begin(), y.end());
  model.sigma0 = std::max({y_mean - model.sigma1 * x_mean, kMinNoiseFloorFraction * largest, 1e-12});
  return model;
}

/// Which parameter blocks the log can move.
struct Freedom {
  bool efficiency = false, friction = false, electrical = false;
};

/// The robust least-squares problem over the samples of `d`; the parameter blocks live in `x`, which outlives it.
std::unique_ptr<ceres::Problem> make_problem(const FitData& d, Blocks& x, const Freedom& freedom) {
  auto problem = std::make_unique<ceres::Problem>();
  const size_t n = d.log->size();
  for (size_t b = 0; b < n; b += kChunk) {
    auto* f = new ceres::AutoDiffCostFunction<TorqueResiduals, kChunk, 1, 2, 1, 2>(
        new TorqueResiduals{&d, b, std::min(n, b + kChunk)});
    problem->AddResidualBlock(f, nullptr, x.kt, x.sat, x.eta, x.fric);
  }
  if (freedom.electrical) {
    for (size_t b = 0; b < n; b += kChunk) {
      auto* f = new ceres::AutoDiffCostFunction<PowerResiduals, kChunk, 1, 2, 1>(
          new PowerResiduals{&d, b, std::min(n, b + kChunk)});
      problem->AddResidualBlock(f, nullptr, x.kt, x.sat, x.rs);
    }
    // Bus voltage: chunks stay inside one segment so each sees one open-circuit voltage.
    size_t b = 0;
    while (b < n) {
      size_t e = b;
      while (e < n && e - b < kChunk && d.segment[e] == d.segment[b]) ++e;
      auto* f = new ceres::AutoDiffCostFunction<BusResiduals, kChunk, 1, 1>(new BusResiduals{&d, b, e});
      problem->AddResidualBlock(f, nullptr, &x.v_oc[d.segment[b]], x.rb);
      b = e;
    }
    problem->SetParameterLowerBound(x.rs, 0, 0.0);
    problem->SetParameterLowerBound(x.rb, 0, 0.0);
  }
  problem->SetParameterLowerBound(x.kt, 0, 1e-9);
  problem->SetParameterLowerBound(x.sat, 0, 1e-9);
  problem->SetParameterLowerBound(x.sat, 1, kMinSharpness);
  problem->SetParameterUpperBound(x.sat, 1, kMaxSharpness);
  problem->SetParameterLowerBound(x.eta, 0, kMinEfficiency);
  problem->SetParameterUpperBound(x.eta, 0, 1.0);
  if (!freedom.efficiency) problem->SetParameterBlockConstant(x.eta);
  if (!freedom.friction) problem->SetParameterBlockConstant(x.fric);
  return problem;
}

/// Every `stride`-th sample of a log, all present columns.
DynoLog every_nth_sample(const DynoLog& log, size_t stride) {
  DynoLog out;
  auto take = [&](const std::vector<double>& from, std::vector<double>& to) {
    for (size_t k = 0; k < from.size(); k += stride) to.push_back(from[k]);
  };
  take(log.time_s, out.time_s);
  take(log.iq_A, out.iq_A);
  take(log.speed_rad_s, out.speed_rad_s);
  take(log.torque_Nm, out.torque_Nm);
  take(log.bus_V, out.bus_V);
  take(log.id_A, out.id_A);
  take(log.temperature_C, out.temperature_C);
  take(log.bus_A, out.bus_A);
  return out;
}

struct ParameterBlock {
  double* values;
  int size;
};

/// Standard deviation of each entry of each reported block (0 for blocks the problem holds constant or lacks).
struct StdDevs {
  bool ok = false;  ///< false: the Jacobian is rank-deficient at the optimum
  std::map<const double*, std::vector<double>> sd;
};

/// Parameter standard deviations at the optimum: the covariance (JᵀJ)⁻¹ of every free block (the per-segment
/// open-circuit voltages included, so the reported blocks' marginals are right), scaled by the residual variance
/// 2·cost/(m − p) since the residuals are normalised, not whitened.
StdDevs parameter_std_devs(ceres::Problem& problem, const std::vector<ParameterBlock>& reported,
                           std::vector<double>& open_circuit_V, CovarianceMethod method, int threads) {
  auto is_free = [&](const double* b) {
    return problem.HasParameterBlock(b) && !problem.IsParameterBlockConstant(const_cast<double*>(b));
  };
  std::vector<ParameterBlock> free_blocks;
  for (const ParameterBlock& b : reported) {
    if (is_free(b.values)) free_blocks.push_back(b);
  }
  for (double& v : open_circuit_V) {
    if (is_free(&v)) free_blocks.push_back({&v, 1});
  }
  ceres::Problem::EvaluateOptions eval;
  for (const ParameterBlock& b : free_blocks) eval.parameter_blocks.push_back(b.values);
  eval.num_threads = threads;
  double cost = 0;
  ceres::CRSMatrix jacobian;
  problem.Evaluate(eval, &cost, nullptr, nullptr, method == CovarianceMethod::kNormalEquations ? &jacobian : nullptr);
  const double dof = std::max<double>(1, static_cast<double>(problem.NumResiduals() - problem.NumParameters()));
  const double variance = 2 * cost / dof;

  StdDevs out;
  std::map<const double*, std::vector<double>> variances;
  if (method == CovarianceMethod::kNormalEquations) {
    // p × p normal matrix (p ≤ 12 + segments) instead of a QR of the m-row Jacobian: the same estimate.
    const int p = jacobian.num_cols;
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(p, p);
    for (int r = 0; r < jacobian.num_rows; ++r) {
      for (int i = jacobian.rows[r]; i < jacobian.rows[r + 1]; ++i) {
        for (int j = jacobian.rows[r]; j < jacobian.rows[r + 1]; ++j) {
          normal(jacobian.cols[i], jacobian.cols[j]) += jacobian.values[i] * jacobian.values[j];
        }
      }
    }
    // Rank test on the Jacobi-scaled matrix, so parameter units do not decide it; Ceres' default threshold.
    const Eigen::VectorXd scale = normal.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scale.asDiagonal() * normal * scale.asDiagonal());
    out.ok = eig.info() == Eigen::Success && eig.eigenvalues().minCoeff() > kMinReciprocalCondition *
                                                                             eig.eigenvalues().maxCoeff();
    if (out.ok) {
      const Eigen::MatrixXd cov = scale.asDiagonal() *
                                  (eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
                                   eig.eigenvectors().transpose()) *
                                  scale.asDiagonal();
      int col = 0;
      for (const ParameterBlock& b : free_blocks) {
        for (int j = 0; j < b.size; ++j, ++col) variances[b.values].push_back(cov(col, col));
      }
    }
  } else {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::SPARSE_QR;
    co.num_threads = threads;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> pairs;
    for (const ParameterBlock& b : free_blocks) pairs.emplace_back(b.values, b.values);
    out.ok = cov.Compute(pairs, &problem);
    for (const ParameterBlock& b : out.ok ? free_blocks : std::vector<ParameterBlock>{}) {
      std::vector<double> m(b.size * b.size);
      cov.GetCovarianceBlock(b.values, b.values, m.data());
      for (int j = 0; j < b.size; ++j) variances[b.values].push_back(m[j * b.size + j]);
    }
  }
  for (const ParameterBlock& b : reported) {
    std::vector<double>& sd = out.sd[b.values];
    sd.assign(b.size, 0.0);
    const auto it = variances.find(b.values);
    if (it == variances.end()) continue;
    for (int j = 0; j < b.size; ++j) sd[j] = std::sqrt(std::max(0.0, it->second[j] * variance));
  }
  return out;
}

}  // namespace

const std::vector<std::string>& fitted_parameter_names() {
  static const std::vector<std::string> names = {
      "torque_constant_NmA", "flux_linkage_Wb",      "saturation_torque_Nm", "saturation_sharpness",
      "gearbox_efficiency",  "viscous_Nms",          "coulomb_Nm",           "phase_resistance_ohm",
      "d_inductance_H",      "q_inductance_H",       "battery_resistance_ohm"};
  return names;
}

ActuatorFit fit_motor_module(const DynoLog& log, const FitOptions& opt) {
  const size_t n = log.size();
  if (static_cast<long>(n) < kMinSamples) {
    throw InputError(fmt::format("dyno log: {} samples; a fit needs at least {}", n, kMinSamples));
  }
  auto progress = [&](const std::string& msg) {
    if (opt.progress) opt.progress(msg);
  };
  const MotorModule& prior = opt.prior;
  const bool has_power = log.has_bus_current();

  Loss loss;
  FitData d;
  d.log = &log;
  d.loss = &loss;
  d.ratio = prior.gearbox.ratio;
  d.reluctance = 1.5 * prior.motor.pole_pairs * (prior.motor.d_inductance_H - prior.motor.q_inductance_H);
  d.max_gear_torque = prior.gearbox.max_torque_Nm;
  d.torque_scale = std::max(max_abs(log.torque_Nm), 1e-9);
  d.voltage_scale = std::max(max_abs(log.bus_V), 1e-9);
  if (has_power) {
    std::vector<double> p(n);
    for (size_t k = 0; k < n; ++k) p[k] = log.bus_V[k] * log.bus_A[k];
    d.power_scale = std::max(median([&] { for (double& x : p) x = std::abs(x); return p; }()) * 4, 1e-9);
  }

  // Segments: experiments separated by pauses in time.
  d.segment.assign(n, 0);
  {
    std::vector<double> steps;
    steps.reserve(n);
    for (size_t k = 1; k < n; ++k) steps.push_back(log.time_s[k] - log.time_s[k - 1]);
    const double step = median(steps);
    for (size_t k = 1; k < n; ++k) {
      d.segment[k] = d.segment[k - 1] + (log.time_s[k] - log.time_s[k - 1] > kSegmentGapFactor * step && step > 0);
    }
  }
  const int segments = d.segment.back() + 1;

  // What the log can identify.
  const double i_peak = max_abs(log.iq_A), w_peak = max_abs(log.speed_rad_s);
  long motoring = 0, braking = 0, forward = 0, backward = 0;
  for (size_t k = 0; k < n; ++k) {
    const double iq = log.iq_A[k], w = log.speed_rad_s[k];
    const bool loaded = std::abs(iq) > kActiveCurrentFraction * i_peak;
    const bool moving = std::abs(w) > kMovingSpeedFraction * w_peak;
    if (loaded && moving) (iq * w > 0 ? motoring : braking)++;
    if (moving) (w > 0 ? forward : backward)++;
  }
  const bool eta_identifiable = motoring >= kMinQuadrantSamples && braking >= kMinQuadrantSamples;
  const bool friction_identifiable = forward >= kMinQuadrantSamples && backward >= kMinQuadrantSamples;
  bool battery_identifiable = has_power;

  Blocks x;
  x.kt[0] = prior.motor.torque_constant();
  const bool prior_saturates = std::isfinite(prior.motor.saturation_torque_Nm);
  x.sat[0] = prior_saturates ? prior.motor.saturation_torque_Nm : 10 * x.kt[0] * i_peak;
  x.sat[1] = prior.motor.saturation_sharpness;
  x.eta[0] = prior.gearbox.efficiency;
  x.fric[0] = prior.friction.viscous_Nms;
  x.fric[1] = prior.friction.coulomb_Nm;
  x.rs[0] = prior.motor.phase_resistance_ohm;
  x.rb[0] = 0.05;
  x.v_oc.assign(segments, 0);
  for (int s = 0; s < segments; ++s) {
    double vmax = 0;
    for (size_t k = 0; k < n; ++k) {
      if (d.segment[k] == s) vmax = std::max(vmax, log.bus_V[k]);
    }
    x.v_oc[s] = vmax;
  }

  const Freedom freedom{eta_identifiable, friction_identifiable, has_power};
  // The soft-L1 stage gets near the optimum on an evenly strided subset; the Cauchy stages refine on every sample.
  const size_t stride = std::max<size_t>(1, n / kCoarseStageSamples);
  const DynoLog coarse_log = every_nth_sample(log, stride);
  FitData coarse = d;
  coarse.log = &coarse_log;
  coarse.segment.clear();
  for (size_t k = 0; k < n; k += stride) coarse.segment.push_back(d.segment[k]);
  const std::unique_ptr<ceres::Problem> full_problem = make_problem(d, x, freedom);
  ceres::Problem& problem = *full_problem;
  // A short log has no subset: the early stages run on the full problem.
  const std::unique_ptr<ceres::Problem> subset_problem = stride > 1 ? make_problem(coarse, x, freedom) : nullptr;
  ceres::Problem& coarse_problem = stride > 1 ? *subset_problem : problem;

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = opt.max_iterations;
  so.num_threads = std::max(1, opt.threads);
  so.function_tolerance = 1e-7;
  so.parameter_tolerance = 1e-8;
  so.logging_type = ceres::SILENT;
  int iterations = 0;
  auto solve = [&](ceres::Problem& stage_problem, const std::string& what) {
    ceres::Solver::Summary summary;
    ceres::Solve(so, &stage_problem, &summary);
    iterations += static_cast<int>(summary.iterations.size());
    progress(fmt::format("fit: {}: {} iterations, cost {:.6g}, {}", what, summary.iterations.size(),
                         summary.final_cost, summary.termination_type == ceres::CONVERGENCE ? "converged" : "stopped"));
  };

  // Residuals and predictions (normalised, not robustified, not weighted) at the current point, per channel.
  struct ChannelResiduals {
    std::vector<double> abs_residual, abs_prediction;
  };
  auto channel_residuals = [&](int channel) {
    ChannelResiduals out;
    out.abs_residual.reserve(n);
    out.abs_prediction.reserve(n);
    for (size_t k = 0; k < n; ++k) {
      const double iq = log.iq_A[k], id = log.has_id() ? log.id_A[k] : 0.0, w = log.speed_rad_s[k];
      const double tau_em = em_torque(d, k, x.kt, x.sat);
      double measured = 0, model = 0, scale = 1;
      if (channel == 0) {
        const double g = std::clamp(gearbox_output_torque(tau_em, w, d.ratio, x.eta[0]), -d.max_gear_torque,
                                    d.max_gear_torque);
        measured = log.torque_Nm[k], model = g - friction_torque(w, x.fric[1], x.fric[0]), scale = d.torque_scale;
      } else if (channel == 1) {
        measured = log.bus_V[k] * log.bus_A[k];
        model = 1.5 * x.rs[0] * (iq * iq + id * id) + w * d.ratio * tau_em, scale = d.power_scale;
      } else {
        measured = log.bus_V[k], model = x.v_oc[d.segment[k]] - x.rb[0] * log.bus_A[k], scale = d.voltage_scale;
      }
      out.abs_residual.push_back(std::abs(measured - model) / scale);
      out.abs_prediction.push_back(std::abs(model) / scale);
    }
    return out;
  };
  const int channels = has_power ? 3 : 1;
  // Whitens each channel by a noise model fitted to the current residuals (feasible weighted least squares).
  auto reweight = [&] {
    for (int c = 0; c < channels; ++c) {
      const ChannelResiduals r = channel_residuals(c);
      const NoiseModel noise = fit_noise_model(r.abs_residual, r.abs_prediction);
      d.weight[c].resize(n);
      coarse.weight[c].clear();
      for (size_t k = 0; k < n; ++k) {
        d.weight[c][k] = 1.0 / noise.sigma(r.abs_prediction[k]);
        if (stride > 1 && k % stride == 0) coarse.weight[c].push_back(d.weight[c][k]);
      }
      progress(fmt::format("fit: {} noise σ = {:.3g} + {:.3g} × |value| (normalised)", kChannelNames[c],
                           noise.sigma0, noise.sigma1));
    }
  };
  // Robust stage: Cauchy scale from the current (weighted) residuals.
  auto cauchy_stage = [&](ceres::Problem& stage_problem, const std::string& what) {
    loss.kind = LossKind::kCauchy;
    for (int c = 0; c < channels; ++c) {
      ChannelResiduals r = channel_residuals(c);
      for (size_t k = 0; k < n; ++k) r.abs_residual[k] *= d.weight_of(c, k);
      loss.scale[c] = std::max(kCauchyScaleSigmas * robust_sigma(std::move(r.abs_residual)), 1e-9);
    }
    solve(stage_problem, what);
  };

  loss.kind = LossKind::kSoftL1;
  loss.scale = {kFirstStageScale, kFirstStageScale, kFirstStageScale};
  progress(fmt::format("fit: {} samples, {} segment(s){}", n, segments, has_power ? ", bus power logged" : ""));
  const std::string subset = stride > 1 ? fmt::format(" on every {}th sample", stride) : "";
  solve(coarse_problem, "soft-L1 stage" + subset);
  cauchy_stage(coarse_problem, "Cauchy stage" + subset);
  reweight();
  if (stride > 1) cauchy_stage(coarse_problem, "weighted Cauchy stage" + subset);
  cauchy_stage(problem, "weighted Cauchy stage");

  const std::vector<ParameterBlock> reported = {{x.kt, 1}, {x.sat, 2}, {x.eta, 1}, {x.fric, 2}, {x.rs, 1}, {x.rb, 1}};
  auto covariance = [&](bool* ok) {
    StdDevs out = parameter_std_devs(problem, reported, x.v_oc, opt.covariance, so.num_threads);
    *ok = out.ok;
    return out.sd;
  };
  bool cov_ok = false;
  auto sd = covariance(&cov_ok);

  // Saturation: identified only if the log bends the current-torque curve measurably.
  const double max_linear = x.kt[0] * i_peak;
  const double droop_at_peak = 1 - saturate_torque(max_linear, x.sat[0], x.sat[1]) / max_linear;
  bool sat_identifiable = cov_ok && droop_at_peak > kMinSaturationDroop &&
                          sd[x.sat][0] < kMaxSaturationRelStd * x.sat[0];
  if (!sat_identifiable) {
    x.sat[0] = prior_saturates ? prior.motor.saturation_torque_Nm : 1e6 * max_linear;
    x.sat[1] = prior.motor.saturation_sharpness;
    problem.SetParameterBlockConstant(x.sat);
    cauchy_stage(problem, "refit with saturation held at the prior");
    sd = covariance(&cov_ok);
  }

  ActuatorFit out;
  out.iterations = iterations;
  MotorModule fitted = prior;
  fitted.motor.flux_linkage_Wb = x.kt[0] / (1.5 * prior.motor.pole_pairs);
  if (sat_identifiable) {
    fitted.motor.saturation_torque_Nm = x.sat[0];
    fitted.motor.saturation_sharpness = x.sat[1];
  }
  fitted.gearbox.efficiency = x.eta[0];
  fitted.friction.viscous_Nms = x.fric[0];
  fitted.friction.coulomb_Nm = x.fric[1];
  if (has_power) fitted.motor.phase_resistance_ohm = x.rs[0];

  FitRecord rec;
  rec.samples = static_cast<long>(n);
  auto put = [&](const std::string& name, double value, double std_dev, bool ok, const std::string& note) {
    rec.parameters[name] = FittedParameter{value, ok ? std_dev : 0.0, ok, ok ? "" : note};
  };
  const std::string no_cov = cov_ok ? "" : "covariance rank-deficient; ";
  put("torque_constant_NmA", x.kt[0], sd[x.kt][0], cov_ok, no_cov);
  put("flux_linkage_Wb", fitted.motor.flux_linkage_Wb, sd[x.kt][0] / (1.5 * prior.motor.pole_pairs), cov_ok,
      no_cov + "derived from k_t with the prior pole_pairs");
  put("saturation_torque_Nm", fitted.motor.saturation_torque_Nm, sd[x.sat][0], sat_identifiable,
      "the current sweep does not reach saturation; prior kept");
  put("saturation_sharpness", fitted.motor.saturation_sharpness, sd[x.sat][1], sat_identifiable,
      "the current sweep does not reach saturation; prior kept");
  put("gearbox_efficiency", x.eta[0], sd[x.eta][0], eta_identifiable && cov_ok,
      "needs both motoring and braking samples; prior kept");
  put("viscous_Nms", x.fric[0], sd[x.fric][0], friction_identifiable && cov_ok,
      "needs samples moving in both directions; prior kept");
  put("coulomb_Nm", x.fric[1], sd[x.fric][1], friction_identifiable && cov_ok,
      "needs samples moving in both directions; prior kept");
  put("phase_resistance_ohm", fitted.motor.phase_resistance_ohm, sd[x.rs][0], has_power && cov_ok,
      "needs bus_A (electrical power); prior kept");
  put("d_inductance_H", prior.motor.d_inductance_H, 0, false,
      "torque, current and bus power do not depend on L_d with i_d = 0; needs phase voltages; prior kept");
  put("q_inductance_H", prior.motor.q_inductance_H, 0, false,
      "torque, current and bus power do not depend on L_q; needs phase voltages; prior kept");
  battery_identifiable = battery_identifiable && cov_ok;
  put("battery_resistance_ohm", x.rb[0], sd[x.rb][0], battery_identifiable, "needs bus_V and bus_A");
  out.battery_resistance_ohm = rec.parameters["battery_resistance_ohm"];
  out.segment_open_circuit_V = x.v_oc;

  // Per-sample fitted torque, outliers, inlier RMS.
  out.fitted_torque_Nm.resize(n);
  out.outlier.assign(n, false);
  std::vector<double> abs_r(n);
  for (size_t k = 0; k < n; ++k) {
    const double id = log.has_id() ? log.id_A[k] : 0.0;
    out.fitted_torque_Nm[k] = module_output_torque(fitted, log.iq_A[k], id, log.speed_rad_s[k]);
    abs_r[k] = std::abs(log.torque_Nm[k] - out.fitted_torque_Nm[k]);
  }
  const double sigma = robust_sigma(abs_r);
  double sum = 0;
  long inliers = 0;
  for (size_t k = 0; k < n; ++k) {
    out.outlier[k] = abs_r[k] > kOutlierSigmas * sigma;
    if (!out.outlier[k]) { sum += abs_r[k] * abs_r[k]; ++inliers; }
  }
  out.residual_rms_Nm = std::sqrt(sum / std::max<long>(inliers, 1));
  rec.residual_rms_Nm = out.residual_rms_Nm;
  out.motor.module = fitted;
  out.motor.fit = rec;
  progress(fmt::format("fit: residual RMS {:.4g} N·m over {} inliers ({} outliers)", out.residual_rms_Nm, inliers,
                       static_cast<long>(n) - inliers));
  return out;
}

}  // namespace aakd
