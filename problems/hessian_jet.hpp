#pragma once
/// A second-order forward-mode scalar for exact Hessians: the value, its derivatives along two chunks of directions
/// (A and B, kJetChunk each) and the mixed second derivatives ∂²/∂A∂B. One evaluation of a function gives one
/// kJetChunk × kJetChunk block of its Hessian; jet_weighted_hessian (jet_jacobian.hpp) runs the pairs of chunks.
///
/// Why not ceres::Jet<ceres::Jet>: nesting works but spends most of its time copying inner Jets (a KD lateral-jump
/// solve took 41 s of CPU with it, 18 s with this flat layout); here each product is one fused loop.
#include <cmath>

#include <Eigen/Core>

namespace aakd {

template <int N>
struct SecondOrderJet {
  using Grad = Eigen::Matrix<double, N, 1>;
  using Mixed = Eigen::Matrix<double, N, N>;
  double a;
  Grad ga;    ///< ∂/∂A
  Grad gb;    ///< ∂/∂B
  Mixed hab;  ///< ∂²/∂A∂B (row: A direction, column: B direction)

  /// Uninitialised, like double (Eigen default-constructs every temporary; zeroing 81 doubles each time showed up at
  /// 11 % of a Hessian evaluation).
  SecondOrderJet() {}  // NOLINT(modernize-use-equals-default): members stay uninitialised on purpose
  explicit SecondOrderJet(double value) : a(value), ga(Grad::Zero()), gb(Grad::Zero()), hab(Mixed::Zero()) {}

  SecondOrderJet& operator+=(const SecondOrderJet& y) {
    a += y.a;
    ga += y.ga;
    gb += y.gb;
    hab += y.hab;
    return *this;
  }
  SecondOrderJet& operator-=(const SecondOrderJet& y) {
    a -= y.a;
    ga -= y.ga;
    gb -= y.gb;
    hab -= y.hab;
    return *this;
  }
  SecondOrderJet& operator*=(const SecondOrderJet& y) { return *this = *this * y; }
  SecondOrderJet& operator/=(const SecondOrderJet& y) { return *this = *this / y; }
  SecondOrderJet& operator+=(double s) {
    a += s;
    return *this;
  }
  SecondOrderJet& operator-=(double s) {
    a -= s;
    return *this;
  }
  SecondOrderJet& operator*=(double s) {
    a *= s;
    ga *= s;
    gb *= s;
    hab *= s;
    return *this;
  }
  SecondOrderJet& operator/=(double s) { return *this *= 1.0 / s; }

  /// f(x) for a smooth scalar f with f(x.a) = f0, f'(x.a) = f1, f''(x.a) = f2.
  static SecondOrderJet chain(const SecondOrderJet& x, double f0, double f1, double f2) {
    SecondOrderJet c;
    c.a = f0;
    c.ga = f1 * x.ga;
    c.gb = f1 * x.gb;
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i) c.hab(i, j) = f1 * x.hab(i, j) + f2 * x.ga[i] * x.gb[j];
    return c;
  }

  friend SecondOrderJet operator-(const SecondOrderJet& x) {
    SecondOrderJet c;
    c.a = -x.a;
    c.ga = -x.ga;
    c.gb = -x.gb;
    c.hab = -x.hab;
    return c;
  }
  friend SecondOrderJet operator+(SecondOrderJet x, const SecondOrderJet& y) { return x += y; }
  friend SecondOrderJet operator-(SecondOrderJet x, const SecondOrderJet& y) { return x -= y; }
  friend SecondOrderJet operator*(const SecondOrderJet& x, const SecondOrderJet& y) {
    SecondOrderJet c;
    c.a = x.a * y.a;
    c.ga = x.a * y.ga + y.a * x.ga;
    c.gb = x.a * y.gb + y.a * x.gb;
    // One fused loop: Eigen evaluates outer products into temporaries.
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i)
        c.hab(i, j) = x.a * y.hab(i, j) + y.a * x.hab(i, j) + x.ga[i] * y.gb[j] + y.ga[i] * x.gb[j];
    return c;
  }
  friend SecondOrderJet operator/(const SecondOrderJet& x, const SecondOrderJet& y) {
    const double inv = 1.0 / y.a;
    return x * chain(y, inv, -inv * inv, 2 * inv * inv * inv);
  }
  friend SecondOrderJet operator+(SecondOrderJet x, double s) { return x += s; }
  friend SecondOrderJet operator+(double s, SecondOrderJet x) { return x += s; }
  friend SecondOrderJet operator-(SecondOrderJet x, double s) { return x -= s; }
  friend SecondOrderJet operator-(double s, const SecondOrderJet& x) { return -x + s; }
  friend SecondOrderJet operator*(SecondOrderJet x, double s) { return x *= s; }
  friend SecondOrderJet operator*(double s, SecondOrderJet x) { return x *= s; }
  friend SecondOrderJet operator/(SecondOrderJet x, double s) { return x /= s; }
  friend SecondOrderJet operator/(double s, const SecondOrderJet& x) {
    const double inv = 1.0 / x.a;
    return chain(x, s * inv, -s * inv * inv, 2 * s * inv * inv * inv);
  }

  friend SecondOrderJet sin(const SecondOrderJet& x) {
    const double s = std::sin(x.a);
    return chain(x, s, std::cos(x.a), -s);
  }
  friend SecondOrderJet cos(const SecondOrderJet& x) {
    const double c = std::cos(x.a);
    return chain(x, c, -std::sin(x.a), -c);
  }
  friend SecondOrderJet sqrt(const SecondOrderJet& x) {
    const double s = std::sqrt(x.a);
    return chain(x, s, 0.5 / s, -0.25 / (s * x.a));
  }
  /// atan2(y, x) with its partials: ∂/∂y = x/r², ∂/∂x = −y/r², ∂²/∂y² = −2xy/r⁴ = −∂²/∂x², ∂²/∂x∂y = (y² − x²)/r⁴.
  friend SecondOrderJet atan2(const SecondOrderJet& y, const SecondOrderJet& x) {
    const double r2 = x.a * x.a + y.a * y.a, r4 = r2 * r2;
    const double fy = x.a / r2, fx = -y.a / r2;
    const double fyy = -2 * x.a * y.a / r4, fxy = (y.a * y.a - x.a * x.a) / r4;
    SecondOrderJet c;
    c.a = std::atan2(y.a, x.a);
    c.ga = fy * y.ga + fx * x.ga;
    c.gb = fy * y.gb + fx * x.gb;
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i)
        c.hab(i, j) = fy * y.hab(i, j) + fx * x.hab(i, j) + fyy * (y.ga[i] * y.gb[j] - x.ga[i] * x.gb[j]) +
                      fxy * (x.ga[i] * y.gb[j] + y.ga[i] * x.gb[j]);
    return c;
  }

  // Comparisons by value, as for ceres::Jet (branches follow the primal).
  friend bool operator<(const SecondOrderJet& x, const SecondOrderJet& y) { return x.a < y.a; }
  friend bool operator>(const SecondOrderJet& x, const SecondOrderJet& y) { return x.a > y.a; }
  friend bool operator<=(const SecondOrderJet& x, const SecondOrderJet& y) { return x.a <= y.a; }
  friend bool operator>=(const SecondOrderJet& x, const SecondOrderJet& y) { return x.a >= y.a; }
  friend bool operator<(const SecondOrderJet& x, double s) { return x.a < s; }
  friend bool operator>(const SecondOrderJet& x, double s) { return x.a > s; }
};

}  // namespace aakd

namespace Eigen {
template <int N>
struct NumTraits<aakd::SecondOrderJet<N>> : GenericNumTraits<double> {
  using Real = aakd::SecondOrderJet<N>;
  using NonInteger = aakd::SecondOrderJet<N>;
  using Nested = aakd::SecondOrderJet<N>;
  using Literal = aakd::SecondOrderJet<N>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1 + 2 * N + N * N,
    AddCost = 1 + 2 * N + N * N,
    MulCost = 3 * (1 + 2 * N + N * N),
  };
  static inline Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static inline Real dummy_precision() { return Real(1e-12); }
  static inline Real highest() { return Real(std::numeric_limits<double>::max()); }
  static inline Real lowest() { return Real(std::numeric_limits<double>::lowest()); }
  static inline int digits10() { return std::numeric_limits<double>::digits10; }
};
}  // namespace Eigen
