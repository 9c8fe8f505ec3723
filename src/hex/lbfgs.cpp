#include "hex/lbfgs.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace hexcycle::hex {

const char* to_string(LbfgsStatus s) {
  switch (s) {
    case LbfgsStatus::gradient_small: return "gradient_small";
    case LbfgsStatus::decrease_small: return "decrease_small";
    case LbfgsStatus::max_iterations: return "max_iterations";
    case LbfgsStatus::line_search_failed: return "line_search_failed";
    case LbfgsStatus::non_finite_start: return "non_finite_start";
  }
  return "unknown";
}

namespace {

double dotv(std::span<const double> a, std::span<const double> b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

double inf_norm(std::span<const double> a) {
  double m = 0;
  for (double v : a) m = std::max(m, std::abs(v));
  return m;
}

bool all_finite(std::span<const double> a) {
  for (double v : a) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// Minimiser of the cubic through (a, fa, ga) and (b, fb, gb), kept inside the safeguarded
// interval; bisection when the cubic is not usable.
double cubic_step(double a, double fa, double ga, double b, double fb, double gb) {
  const double lo = std::min(a, b), hi = std::max(a, b);
  const double margin = 0.1 * (hi - lo);
  const double mid = 0.5 * (a + b);
  if (!std::isfinite(fa) || !std::isfinite(fb) || !std::isfinite(ga) || !std::isfinite(gb)) return mid;
  const double d1 = ga + gb - 3 * (fa - fb) / (a - b);
  const double disc = d1 * d1 - ga * gb;
  if (!(disc >= 0)) return mid;
  const double d2 = std::copysign(std::sqrt(disc), b - a);
  const double den = gb - ga + 2 * d2;
  if (den == 0) return mid;
  const double t = b - (b - a) * (gb + d2 - d1) / den;
  if (!std::isfinite(t) || t < lo + margin || t > hi - margin) return mid;
  return t;
}

// Work state of one minimisation; every array has its final size before the first step.
struct Solver {
  const LbfgsObjective& f;
  const LbfgsOptions& opt;
  std::span<double> x;
  std::size_t n;
  std::vector<double> g, d, xt, gt;  // gradient, direction, trial point and its gradient
  std::vector<double> S, Y, rho, alpha;
  int stored = 0, head = 0;  // ring buffer of (s, y) pairs; head = next slot
  LbfgsResult result;

  Solver(const LbfgsObjective& fn, std::span<double> xx, const LbfgsOptions& o)
      : f(fn),
        opt(o),
        x(xx),
        n(xx.size()),
        g(n),
        d(n),
        xt(n),
        gt(n),
        S(static_cast<std::size_t>(o.memory) * n),
        Y(static_cast<std::size_t>(o.memory) * n),
        rho(static_cast<std::size_t>(o.memory)),
        alpha(static_cast<std::size_t>(o.memory)) {}

  std::span<double> s_of(int k) { return {S.data() + static_cast<std::size_t>(k) * n, n}; }
  std::span<double> y_of(int k) { return {Y.data() + static_cast<std::size_t>(k) * n, n}; }

  // φ(a) = f(x + a d) into xt/gt; returns φ and writes φ'(a) into dphi.
  double phi(double a, double& dphi) {
    for (std::size_t i = 0; i < n; ++i) xt[i] = x[i] + a * d[i];
    ++result.evaluations;
    const double v = f(xt, gt);
    dphi = dotv(gt, d);
    if (!std::isfinite(v) || !std::isfinite(dphi)) {
      dphi = std::numeric_limits<double>::quiet_NaN();
      return std::numeric_limits<double>::infinity();
    }
    return v;
  }

  // d = -H g by the two-loop recursion with H0 = γ I, γ = s·y / y·y of the newest pair.
  void direction() {
    for (std::size_t i = 0; i < n; ++i) d[i] = -g[i];
    if (stored == 0) return;
    const int m = opt.memory;
    for (int j = 0; j < stored; ++j) {
      const int k = (head - 1 - j + m) % m;
      const double a = rho[static_cast<std::size_t>(k)] * dotv(s_of(k), d);
      alpha[static_cast<std::size_t>(k)] = a;
      const auto y = y_of(k);
      for (std::size_t i = 0; i < n; ++i) d[i] -= a * y[i];
    }
    const int newest = (head - 1 + m) % m;
    const auto yn = y_of(newest);
    const double gamma = 1.0 / (rho[static_cast<std::size_t>(newest)] * dotv(yn, yn));
    for (std::size_t i = 0; i < n; ++i) d[i] *= gamma;
    for (int j = stored - 1; j >= 0; --j) {
      const int k = (head - 1 - j + m) % m;
      const double b = rho[static_cast<std::size_t>(k)] * dotv(y_of(k), d);
      const double c = alpha[static_cast<std::size_t>(k)] - b;
      const auto s = s_of(k);
      for (std::size_t i = 0; i < n; ++i) d[i] += c * s[i];
    }
  }

  // Sufficient decrease (Armijo), or Hager and Zhang's approximate Wolfe condition when the
  // decrease is below the resolution of f: f(a) <= f0 + ε|f0| and φ'(a) <= (2 c1 - 1) φ'(0).
  bool sufficient(double f0, double dphi0, double a, double fa, double ga) const {
    if (!std::isfinite(fa)) return false;
    if (fa <= f0 + opt.wolfe_c1 * a * dphi0) return true;
    return fa <= f0 + 1e-12 * std::abs(f0) && ga <= (2 * opt.wolfe_c1 - 1) * dphi0;
  }

  // Strong-Wolfe line search along d from (f0, dphi0 < 0). On success xt/gt hold the accepted
  // point and the return value is its f; on failure returns NaN.
  double line_search(double f0, double dphi0, double a1) {
    const double c2 = opt.wolfe_c2;
    int budget = opt.max_evaluations_per_search;
    double a_prev = 0, f_prev = f0, g_prev = dphi0;
    double a = a1;
    for (bool first = true; budget > 0; first = false) {
      double ga = 0;
      const double fa = phi(a, ga);
      --budget;
      if (!sufficient(f0, dphi0, a, fa, ga) || (!first && fa > f_prev)) {
        return zoom(f0, dphi0, a_prev, f_prev, g_prev, a, fa, ga, budget);
      }
      if (std::abs(ga) <= -c2 * dphi0) return fa;
      if (ga >= 0) return zoom(f0, dphi0, a, fa, ga, a_prev, f_prev, g_prev, budget);
      a_prev = a;
      f_prev = fa;
      g_prev = ga;
      a *= 4;
    }
    // Budget used while still extrapolating: the last point has sufficient decrease.
    if (a_prev > 0) {
      double g2 = 0;
      const double v = phi(a_prev, g2);
      if (sufficient(f0, dphi0, a_prev, v, g2)) return v;
    }
    return std::numeric_limits<double>::quiet_NaN();
  }

  // Alg. 3.6: lo satisfies sufficient decrease and has the lowest f so far.
  double zoom(double f0, double dphi0, double lo, double flo, double glo, double hi, double fhi, double ghi, int budget) {
    const double c2 = opt.wolfe_c2;
    while (budget-- > 0) {
      const double a = cubic_step(lo, flo, glo, hi, fhi, ghi);
      if (a == lo || a == hi) break;  // interval below floating-point resolution
      double ga = 0;
      const double fa = phi(a, ga);
      if (!sufficient(f0, dphi0, a, fa, ga) || fa > flo) {
        hi = a;
        fhi = fa;
        ghi = ga;
      } else {
        if (std::abs(ga) <= -c2 * dphi0) return fa;
        if (ga * (hi - lo) >= 0) {
          hi = lo;
          fhi = flo;
          ghi = glo;
        }
        lo = a;
        flo = fa;
        glo = ga;
      }
    }
    // Budget used: accept the best point with sufficient decrease, if it is a real step.
    if (lo > 0) {
      double glo2 = 0;
      const double v = phi(lo, glo2);
      if (sufficient(f0, dphi0, lo, v, glo2)) return v;
    }
    return std::numeric_limits<double>::quiet_NaN();
  }

  void reset_memory() {
    stored = 0;
    head = 0;
  }

  LbfgsResult run() {
    ++result.evaluations;
    double fx = f(std::span<const double>(x.data(), n), g);
    result.f = fx;
    if (!std::isfinite(fx) || !all_finite(g)) {
      result.status = LbfgsStatus::non_finite_start;
      result.gradient_inf_norm = std::numeric_limits<double>::infinity();
      return result;
    }
    const int m = opt.memory;
    while (true) {
      result.gradient_inf_norm = inf_norm(g);
      if (result.gradient_inf_norm <= opt.gradient_tolerance) {
        result.status = LbfgsStatus::gradient_small;
        break;
      }
      if (result.iterations >= opt.max_iterations) {
        result.status = LbfgsStatus::max_iterations;
        break;
      }
      direction();
      double dphi0 = dotv(g, d);
      if (!(dphi0 < 0) || !std::isfinite(dphi0)) {  // not a descent direction: steepest descent
        reset_memory();
        ++result.restarts;
        direction();
        dphi0 = dotv(g, d);
      }
      // Without curvature pairs the first trial step has length min(1, 1/|g|) along -g.
      double a1 = 1.0;
      if (stored == 0) a1 = std::min(1.0, 1.0 / std::sqrt(dotv(g, g)));
      double fn = line_search(fx, dphi0, a1);
      if (!std::isfinite(fn)) {
        if (stored == 0) {
          result.status = LbfgsStatus::line_search_failed;
          break;
        }
        reset_memory();
        ++result.restarts;
        direction();
        dphi0 = dotv(g, d);
        fn = line_search(fx, dphi0, std::min(1.0, 1.0 / std::sqrt(dotv(g, g))));
        if (!std::isfinite(fn)) {
          result.status = LbfgsStatus::line_search_failed;
          break;
        }
      }
      // Accept xt: s = xt - x, y = gt - g.
      const auto s = s_of(head);
      const auto y = y_of(head);
      for (std::size_t i = 0; i < n; ++i) {
        s[i] = xt[i] - x[i];
        y[i] = gt[i] - g[i];
        x[i] = xt[i];
        g[i] = gt[i];
      }
      const double sy = dotv(s, y);
      const double yy = dotv(y, y);
      if (sy > std::numeric_limits<double>::epsilon() * std::sqrt(dotv(s, s) * yy) && yy > 0) {
        rho[static_cast<std::size_t>(head)] = 1.0 / sy;
        head = (head + 1) % m;
        stored = std::min(stored + 1, m);
      }
      ++result.iterations;
      const double decrease = fx - fn;
      fx = fn;
      result.f = fx;
      if (opt.relative_decrease > 0 && decrease <= opt.relative_decrease * std::max(1.0, std::abs(fx))) {
        result.gradient_inf_norm = inf_norm(g);
        result.status = LbfgsStatus::decrease_small;
        break;
      }
    }
    return result;
  }
};

}  // namespace

LbfgsResult minimize_lbfgs(const LbfgsObjective& f, std::span<double> x, const LbfgsOptions& options) {
  if (options.memory < 1) throw std::invalid_argument("L-BFGS memory must be at least 1");
  Solver solver(f, x, options);
  return solver.run();
}

}  // namespace hexcycle::hex
