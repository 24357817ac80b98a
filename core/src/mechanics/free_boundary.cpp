#include "knitsim/mechanics/free_boundary.hpp"

#include <LBFGS.h>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <thread>
#include <tuple>

#include "knitsim/errors.hpp"
#include "knitsim/geometry/interpolation.hpp"
#include "knitsim/geometry/loop_length.hpp"
#include "knitsim/mechanics/relax_progress.hpp"

namespace knitsim {

namespace {

using VecX = Eigen::VectorXd;
using V3 = Eigen::Vector3d;
constexpr double kInf = std::numeric_limits<double>::infinity();

size_t idx(long i) { return static_cast<size_t>(i); }

// Gauss-Legendre nodes and weights on [0, 1]: Newton on P_n from Chebyshev-like guesses.
void gaussNodes(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(idx(n), 0.0);
  w.assign(idx(n), 0.0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
    double slope = 1.0;
    for (int it = 0; it < 100; ++it) {
      double pn = 1.0, pm = 0.0;  // P_k, P_{k-1}
      for (int k = 1; k <= n; ++k) {
        const double next = ((2.0 * k - 1.0) * z * pn - (k - 1.0) * pm) / k;
        pm = pn;
        pn = next;
      }
      slope = n * (z * pn - pm) / (z * z - 1.0);
      const double step = pn / slope;
      z -= step;
      if (std::abs(step) < 1e-15) break;
    }
    x[idx(i)] = 0.5 * (1.0 - z);
    w[idx(i)] = 1.0 / ((1.0 - z * z) * slope * slope);
  }
}

// The four cubic B-spline functions non-zero on span s (U(s) <= u < U(s+1)), those of control
// points s-3 .. s, and their first two derivatives, by the recursion on the degree:
// N_{i,d} = (u - U_i)/(U_{i+d} - U_i) N_{i,d-1} + (U_{i+d+1} - u)/(U_{i+d+1} - U_{i+1}) N_{i+1,d-1}
// and D^k N_{i,d} = d (D^{k-1} N_{i,d-1}/(U_{i+d} - U_i) - D^{k-1} N_{i+1,d-1}/(U_{i+d+1} - U_{i+1})).
template <class Knot>
void splineBasis(const Knot& U, long s, double u, std::array<std::array<double, 4>, 3>& out) {
  // table[k][d][r]: the k-th derivative of N_{s-d+r, d}, r = 0..d.
  double table[3][4][4] = {};
  table[0][0][0] = 1.0;
  for (int d = 1; d <= 3; ++d)
    for (int r = 0; r <= d; ++r) {
      const long i = s - d + r;
      const double a = U(i + d) - U(i), b = U(i + d + 1) - U(i + 1);
      double v = 0.0;
      if (r > 0 && a > 0.0) v += (u - U(i)) / a * table[0][d - 1][r - 1];
      if (r < d && b > 0.0) v += (U(i + d + 1) - u) / b * table[0][d - 1][r];
      table[0][d][r] = v;
      for (int k = 1; k <= 2; ++k) {
        double dv = 0.0;
        if (r > 0 && a > 0.0) dv += table[k - 1][d - 1][r - 1] / a;
        if (r < d && b > 0.0) dv -= table[k - 1][d - 1][r] / b;
        table[k][d][r] = d * dv;
      }
    }
  for (int k = 0; k < 3; ++k)
    for (int r = 0; r < 4; ++r) out[idx(k)][idx(r)] = table[k][3][r];
}

// Runs f(0) and f(1), on two threads when asked: the work is split in two fixed halves whatever
// the thread count, so the sums (reduced in chunk order) do not depend on it.
template <class F>
void twoChunks(int threads, const F& f) {
  if (threads >= 2) {
    std::thread other([&] { f(1); });
    f(0);
    other.join();
  } else {
    f(0);
    f(1);
  }
}

// The free fabric's energy over the control points of every course's open yarn (in units of L).
class FreeEnergy {
 public:
  struct Yarn {
    int course = 0, slot = 0, offset = 0, controls = 0, first = 0, count = 0, firstCell = 0, cells = 0;
    bool holding = false;       // the cast-on or bind-off yarn, not a course's
    int partner = -1;           // a holding yarn's course yarn (its ends tied to that one's)
    int chain = -1;             // the continuous yarn it is part of (a course, its selvedge turns)
    int turnFrom = -1;          // a selvedge turn: from this course yarn's end (fromEnd) to
    bool fromEnd = true, toEnd = true;  // partner's end (toEnd); true: the yarn's end, false: start
    bool closing = false;       // a turn from a holding yarn's far end into its course's end there
    std::vector<double> knots;  // knots[k + 3] = U(k), k = -3 .. spans + 3
  };
  struct Sample {
    int yarn = 0, cell = 0, base = 0;  // base: the variable index of its first control point
    int chain = 0;                     // its yarn's chain; arc is along the chain
    std::array<double, 4> b0{}, b1{}, b2{};
    double weight = 0.0, u = 0.0, arc = 0.0;
    double speed = 0.0;  // |C'(u)| at the start
    // A sample near a course end where three yarns meet (a course, its selvedge turn and a
    // holding yarn's closing turn; see markJunctions): that end's id and the arc to it.
    int junction = -1;
    double junctionArc = 0.0;
  };
  struct Tie {
    int a = 0, b = 0;  // variable indices of the two end control points' ... see endPoint
    int yarnA = 0, yarnB = 0;
    bool endA = true, endB = true;  // true: the yarn's end (u max), false: its start
    bool weld = false;  // the two ends are one point of one yarn (a selvedge turn's joint)
    double rest = 0.0;
    double multiplier = 0.0;
  };
  struct Terms {
    double bending = 0.0, contact = 0.0, length = 0.0, selvedge = 0.0, friction = 0.0;
  };

  // Friction (FreeRelaxOptions::friction): a contact pair of the start, its separation d0 and
  // normal n0 there and μ times its normal force there (lagged).
  struct Stick {
    int a = 0, b = 0;
    V3 d0, n0;
    double muN = 0.0;
  };
  std::vector<Yarn> yarns;
  std::vector<Sample> samples;
  std::vector<Tie> ties;
  std::vector<Stick> sticks;
  double slipScale = 0.0;  // ε of the friction's regularisation, units of L
  bool slipAcrossCurrentNormal = false;  // FreeRelaxOptions::frictionAcrossCurrentNormal
  VecX targets;  // per cell
  double selfExclusion = 0.0;
  int threads = 1;
  int variables = 0;
  double skin = 0.0;  // of the contact's candidate list (contactCandidates), units of L

  // Parameters of the current objective.
  double floor = 0.0, activation = 0.0, stiffness = 0.0, penalty = 0.0, speedStiffness = 0.0;
  VecX multipliers;

  void positions(const VecX& x) {
    P_.resize(samples.size());
    A_.resize(samples.size());
    B_.resize(samples.size());
    const size_t half = samples.size() / 2;
    twoChunks(threads, [&](int c) {
      const size_t lo = c == 0 ? 0 : half, hi = c == 0 ? half : samples.size();
      for (size_t i = lo; i < hi; ++i) {
        const Sample& s = samples[i];
        V3 p = V3::Zero(), a = V3::Zero(), b = V3::Zero();
        for (int k = 0; k < 4; ++k) {
          const auto q = x.segment<3>(s.base + 3 * k);
          p += s.b0[idx(k)] * q, a += s.b1[idx(k)] * q, b += s.b2[idx(k)] * q;
        }
        P_[i] = p, A_[i] = a, B_[i] = b;
      }
    });
  }

  // The course end of a yarn: the curve at its first (start) or last (end) parameter.
  [[nodiscard]] V3 endPoint(const VecX& x, int yarn, bool end, std::array<double, 4>* w = nullptr,
                            int* base = nullptr) const {
    const Yarn& y = yarns[idx(yarn)];
    const int spans = y.controls - 3;
    const long s = end ? spans - 1 : 0;
    const double u = end ? y.knots[idx(spans + 3)] : y.knots[3];
    std::array<std::array<double, 4>, 3> d{};
    splineBasis([&](long k) { return y.knots[idx(k + 3)]; }, s, u, d);
    V3 p = V3::Zero();
    const int b = y.offset + 3 * static_cast<int>(s);
    for (int k = 0; k < 4; ++k) p += d[0][idx(k)] * x.segment<3>(b + 3 * k);
    if (w) *w = d[0];
    if (base) *base = b;
    return p;
  }

  [[nodiscard]] double tieLength(const VecX& x, const Tie& tie) const {
    return (endPoint(x, tie.yarnA, tie.endA) - endPoint(x, tie.yarnB, tie.endB)).norm();
  }

  [[nodiscard]] std::array<V3, 3> curvePoint(const VecX& x, int yarn, double u) const {
    const Yarn& y = yarns[idx(yarn)];
    const int spans = y.controls - 3;
    const auto first = y.knots.begin() + 3, last = y.knots.begin() + 3 + spans;
    long s = static_cast<long>(std::upper_bound(first, last, u) - first) - 1;
    s = std::clamp<long>(s, 0, spans - 1);
    std::array<std::array<double, 4>, 3> d{};
    splineBasis([&](long k) { return y.knots[idx(k + 3)]; }, s, u, d);
    std::array<V3, 3> out{V3::Zero(), V3::Zero(), V3::Zero()};
    const int b = y.offset + 3 * static_cast<int>(s);
    for (int k = 0; k < 4; ++k)
      for (int o = 0; o < 3; ++o) out[idx(o)] += d[idx(o)][idx(k)] * x.segment<3>(b + 3 * k);
    return out;
  }

  // Cell lengths ℓ_c from A_.
  [[nodiscard]] VecX cellLengths() const {
    VecX ell = VecX::Zero(targets.size());
    for (size_t i = 0; i < samples.size(); ++i) ell[samples[i].cell] += samples[i].weight * A_[i].norm();
    return ell;
  }

  [[nodiscard]] VecX stretch(const VecX& x) {
    positions(x);
    return (cellLengths() - targets).cwiseQuotient(targets);
  }

  // Sample pairs closer than `cutoff` (i < j; one yarn's own pairs only when far apart along it),
  // in two fixed halves of i.
  void pairs(double cutoff, std::array<std::vector<std::array<int, 2>>, 2>& out) {
    out[0].clear(), out[1].clear();
    V3 lo = V3::Constant(kInf), hi = V3::Constant(-kInf);
    for (const V3& p : P_) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    double h = cutoff;
    const auto count = [&](double cell) {
      return ((hi - lo) / cell).array().floor().cast<long>() + 1;
    };
    Eigen::Array<long, 3, 1> n = count(h);
    while (n.prod() > 4'000'000) h *= 1.5, n = count(h);
    const size_t cells = idx(n.prod());
    head_.assign(cells + 1, 0);
    cellOf_.resize(P_.size());
    order_.resize(P_.size());
    for (size_t i = 0; i < P_.size(); ++i) {
      const Eigen::Array<long, 3, 1> c = ((P_[i] - lo) / h).array().floor().cast<long>().min(n - 1);
      cellOf_[i] = static_cast<int>((c[0] * n[1] + c[1]) * n[2] + c[2]);
      ++head_[idx(cellOf_[i]) + 1];
    }
    for (size_t c = 0; c < cells; ++c) head_[c + 1] += head_[c];
    fill_.assign(head_.begin(), head_.end() - 1);
    for (size_t i = 0; i < P_.size(); ++i) order_[idx(fill_[idx(cellOf_[i])]++)] = static_cast<int>(i);
    const double cut2 = cutoff * cutoff;
    const size_t half = P_.size() / 2;
    twoChunks(threads, [&](int part) {
      auto& mine = out[idx(part)];
      const size_t from = part == 0 ? 0 : half, to = part == 0 ? half : P_.size();
      for (size_t i = from; i < to; ++i) {
        const long c = cellOf_[i];
        const long cz = c % n[2], cy = (c / n[2]) % n[1], cx = c / (n[2] * n[1]);
        const Sample& si = samples[i];
        for (long dx = -1; dx <= 1; ++dx) {
          const long gx = cx + dx;
          if (gx < 0 || gx >= n[0]) continue;
          for (long dy = -1; dy <= 1; ++dy) {
            const long gy = cy + dy;
            if (gy < 0 || gy >= n[1]) continue;
            for (long dz = -1; dz <= 1; ++dz) {
              const long gz = cz + dz;
              if (gz < 0 || gz >= n[2]) continue;
              const long g = (gx * n[1] + gy) * n[2] + gz;
              for (int k = head_[idx(g)]; k < head_[idx(g) + 1]; ++k) {
                const int j = order_[idx(k)];
                if (idx(j) <= i) continue;
                if ((P_[i] - P_[idx(j)]).squaredNorm() >= cut2) continue;
                const Sample& sj = samples[idx(j)];
                if (si.chain == sj.chain && std::abs(si.arc - sj.arc) < selfExclusion) continue;
                if (si.junction >= 0 && si.junction == sj.junction && si.junctionArc + sj.junctionArc < 2.0 * selfExclusion)
                  continue;
                mine.push_back({static_cast<int>(i), j});
              }
            }
          }
        }
      }
      // Cell order within a half depends on the grid only: sort for a fixed summation order.
      std::sort(mine.begin(), mine.end());
    });
  }

  // The contact's candidate pairs at positions(): every pair within activation + skin of the
  // positions the list was built at, kept while no sample has moved half the skin from there (a
  // pair within the activation now was within activation + skin then), in pairs()'s order, so
  // that the pairs within the activation, taken from it in order, are pairs()'s. A step moves
  // no control point further than 0.3 of the floor (the step guard), so the list lasts several
  // iterations far from rest and most of them near it, saving the grid's rebuild.
  const std::array<std::vector<std::array<int, 2>>, 2>& contactCandidates() {
    bool rebuild = listCutoff_ != activation || listAt_.size() != P_.size();
    const double limit = 0.25 * skin * skin;  // (skin / 2)²
    for (size_t i = 0; i < P_.size() && !rebuild; ++i) rebuild = (P_[i] - listAt_[i]).squaredNorm() > limit;
    if (rebuild) {
      pairs(activation + skin, listed_);
      listAt_ = P_;
      listCutoff_ = activation;
    }
    return listed_;
  }

  // E and its gradient g; +infinity when a contact pair is at or inside the floor.
  double evaluate(const VecX& x, VecX& g, Terms* terms = nullptr) {
    g.setZero(x.size());
    positions(x);
    const size_t n = samples.size();
    F0_.assign(n, V3::Zero());
    F1_.assign(n, V3::Zero());
    F2_.assign(n, V3::Zero());
    Terms t;
    // Contact.
    static const std::array<std::vector<std::array<int, 2>>, 2> none;
    const auto& found = activation > 0.0 ? contactCandidates() : none;
    const double width = activation - floor, cut2 = activation * activation;
    std::array<double, 2> ec{0.0, 0.0};
    std::array<bool, 2> inside{false, false};
    std::array<std::vector<V3>, 2> force;
    twoChunks(threads, [&](int part) {
      auto& f = force[idx(part)];
      f.assign(n, V3::Zero());
      double e = 0.0;
      for (const auto& q : found[idx(part)]) {
        const V3 d = P_[idx(q[0])] - P_[idx(q[1])];
        if (d.squaredNorm() >= cut2) continue;  // a candidate out of reach (as pairs() leaves it)
        const double r = d.norm();
        const double s = (r - floor) / width;
        if (!(s > 0.0)) {
          inside[idx(part)] = true;
          return;
        }
        if (s >= 1.0) continue;
        e += -stiffness * (1.0 - s) * (1.0 - s) * std::log(s);
        const double dr = stiffness / width * (2.0 * (1.0 - s) * std::log(s) - (1.0 - s) * (1.0 - s) / s);
        const V3 v = d / r * dr;
        f[idx(q[0])] += v;
        f[idx(q[1])] -= v;
      }
      ec[idx(part)] = e;
    });
    if (inside[0] || inside[1]) {
      g.setZero();
      return kInf;
    }
    t.contact = ec[0] + ec[1];
    // Length: cell lengths first.
    const VecX ell = cellLengths();
    VecX dEdl(ell.size());
    for (Eigen::Index c = 0; c < ell.size(); ++c) {
      const double gc = (ell[c] - targets[c]) / targets[c];
      t.length += multipliers[c] * gc + 0.5 * penalty * gc * gc;
      dEdl[c] = (multipliers[c] + penalty * gc) / targets[c];
    }
    // Bending and the length forces, per sample.
    std::array<double, 2> eb{0.0, 0.0};
    const size_t half = n / 2;
    twoChunks(threads, [&](int part) {
      const size_t lo = part == 0 ? 0 : half, hi = part == 0 ? half : n;
      double e = 0.0;
      for (size_t i = lo; i < hi; ++i) {
        const V3& a = A_[i];
        const V3& b = B_[i];
        const double aa = a.squaredNorm(), bb = b.squaredNorm(), ab = a.dot(b);
        const double n5 = aa * aa * std::sqrt(aa);
        const double c2 = aa * bb - ab * ab;  // |a × b|²: κ² |C'| = |a × b|² / |a|⁵
        const double w = samples[i].weight;
        e += w * c2 / n5;
        // The yarn's speed along its parameter held near the start's: zero at the start, it keeps
        // a free end from folding its control points into a cusp (where κ² |C'| blows up).
        const double speed = std::sqrt(aa), s0 = samples[i].speed, ds = (speed - s0) / s0;
        e += 0.5 * speedStiffness * w * ds * ds;
        F1_[i] = w * ((2.0 * bb * a - 2.0 * ab * b) / n5 - 5.0 * c2 * a / (n5 * aa)) +
                 (dEdl[samples[i].cell] * w + speedStiffness * w * ds / s0) * a / speed;
        F2_[i] = w * (2.0 * aa * b - 2.0 * ab * a) / n5;
        F0_[i] = force[0][i] + force[1][i];
      }
      eb[idx(part)] = e;
    });
    t.bending = eb[0] + eb[1];
    // Scatter onto the control points, yarn by yarn (a sample touches its own yarn's only).
    const size_t yhalf = yarns.size() / 2;
    twoChunks(threads, [&](int part) {
      const size_t lo = part == 0 ? 0 : yhalf, hi = part == 0 ? yhalf : yarns.size();
      for (size_t y = lo; y < hi; ++y)
        for (int i = yarns[y].first; i < yarns[y].first + yarns[y].count; ++i) {
          const Sample& s = samples[idx(i)];
          for (int k = 0; k < 4; ++k)
            g.segment<3>(s.base + 3 * k) +=
                s.b0[idx(k)] * F0_[idx(i)] + s.b1[idx(k)] * F1_[idx(i)] + s.b2[idx(k)] * F2_[idx(i)];
        }
    });
    // Selvedge ties.
    for (const Tie& tie : ties) {
      std::array<double, 4> wa{}, wb{};
      int ba = 0, bb = 0;
      const V3 pa = endPoint(x, tie.yarnA, tie.endA, &wa, &ba);
      const V3 pb = endPoint(x, tie.yarnB, tie.endB, &wb, &bb);
      const V3 d = pa - pb;
      if (tie.weld) {
        // One point of the yarn: a stiff spring on the gap, in units of the yarn diameter.
        const double k = penalty / (selfExclusion * selfExclusion);
        t.selvedge += 0.5 * k * d.squaredNorm();
        for (int q = 0; q < 4; ++q) {
          g.segment<3>(ba + 3 * q) += wa[idx(q)] * k * d;
          g.segment<3>(bb + 3 * q) -= wb[idx(q)] * k * d;
        }
        continue;
      }
      const double r = d.norm();
      // An inextensible rope between the two ends, by the same augmented Lagrangian as a cell:
      // it carries the yarn's tension round the selvedge.
      const double gt = (r - tie.rest) / tie.rest;
      t.selvedge += tie.multiplier * gt + 0.5 * penalty * gt * gt;
      const V3 f = r > 0.0 ? V3((tie.multiplier + penalty * gt) / tie.rest * d / r) : V3::Zero();
      for (int k = 0; k < 4; ++k) {
        g.segment<3>(ba + 3 * k) += wa[idx(k)] * f;
        g.segment<3>(bb + 3 * k) -= wb[idx(k)] * f;
      }
    }
    t.friction = friction(&g);
    if (terms) *terms = t;
    return t.bending + t.contact + t.length + t.selvedge + t.friction;
  }

  // Friction at positions(): every contact pair of the start pays μN (√(|t|² + ε²) - ε) for its
  // slip t, the change of its separation across the start's normal: about μN |t| once it slips
  // by more than ε (Coulomb's force μN against the slip), elastic below. Its gradient is added
  // into g; with `hessian`, its (positive semi-definite) blocks into that.
  double friction(VecX* g, std::vector<Eigen::Triplet<double>>* hessian = nullptr, bool project = false) const {
    double e = 0.0;
    const double eps2 = slipScale * slipScale;
    for (const Stick& q : sticks) {
      const V3 sep = P_[idx(q.a)] - P_[idx(q.b)];
      const V3 delta = sep - q.d0;
      // Across the start's normal n0, or across the pair's normal now, n = sep/|sep|: then
      // t = -(d0 - (d0·n) n), the part of d0 across n, which only the pair's turning changes, and
      // ∂E/∂sep = μN (n·d0) / (|sep| r) t (t is across n).
      V3 n = q.n0;
      double scale = 1.0;
      if (slipAcrossCurrentNormal) {
        const double len = sep.norm();
        n = sep / len;
        scale = n.dot(q.d0) / len;
      }
      const V3 t = delta - delta.dot(n) * n;
      const double r = std::sqrt(t.squaredNorm() + eps2);
      e += q.muN * (r - slipScale);
      const Sample& sa = samples[idx(q.a)];
      const Sample& sb = samples[idx(q.b)];
      if (g) {
        const V3 f = q.muN * scale / r * t;  // t is across n already
        for (int k = 0; k < 4; ++k) {
          g->segment<3>(sa.base + 3 * k) += sa.b0[idx(k)] * f;
          g->segment<3>(sb.base + 3 * k) -= sb.b0[idx(k)] * f;
        }
      }
      if (hessian) {
        // μN / r (P - t tᵀ / r²), P the projection across n: positive semi-definite (|t| < r).
        // Across the current normal, with c = scale and ℓ = |sep|,
        // μN / r (c² (P - t tᵀ / r²) - t tᵀ / ℓ² - c (t nᵀ + n tᵀ) / ℓ), indefinite: projected
        // (its negative eigenvalues zeroed) when asked.
        Eigen::Matrix3d m = Eigen::Matrix3d::Identity() - n * n.transpose() - t * t.transpose() / (r * r);
        if (slipAcrossCurrentNormal) {
          const double len = sep.norm();
          m = scale * scale * m - t * t.transpose() / (len * len) -
              scale / len * (t * n.transpose() + n * t.transpose());
        }
        m *= q.muN / r;
        if (project && slipAcrossCurrentNormal) {
          const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
          if (eig.eigenvalues().minCoeff() < 0.0)
            m = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).asDiagonal() * eig.eigenvectors().transpose();
        }
        for (int k = 0; k < 4; ++k)
          for (int l = 0; l < 4; ++l)
            for (int i = 0; i < 3; ++i)
              for (int j = 0; j < 3; ++j) {
                const double v = m(i, j);
                if (v == 0.0) continue;
                hessian->emplace_back(sa.base + 3 * k + i, sa.base + 3 * l + j, v * sa.b0[idx(k)] * sa.b0[idx(l)]);
                hessian->emplace_back(sb.base + 3 * k + i, sb.base + 3 * l + j, v * sb.b0[idx(k)] * sb.b0[idx(l)]);
                hessian->emplace_back(sa.base + 3 * k + i, sb.base + 3 * l + j, -v * sa.b0[idx(k)] * sb.b0[idx(l)]);
                hessian->emplace_back(sb.base + 3 * l + j, sa.base + 3 * k + i, -v * sa.b0[idx(k)] * sb.b0[idx(l)]);
              }
      }
    }
    return e;
  }

  // The friction's pairs: every contact pair at x (within the activation), μ times its normal
  // force there; ε = slip.
  void stickContacts(const VecX& x, double mu, double slip) {
    sticks.clear();
    slipScale = slip;
    if (!(mu > 0.0)) return;
    positions(x);
    std::array<std::vector<std::array<int, 2>>, 2> found;
    pairs(activation, found);
    const double width = activation - floor;
    for (const auto& half : found)
      for (const auto& q : half) {
        const V3 d = P_[idx(q[0])] - P_[idx(q[1])];
        const double r = d.norm(), s = (r - floor) / width;
        if (!(s > 0.0) || s >= 1.0) continue;
        const double dr = stiffness / width * (2.0 * (1.0 - s) * std::log(s) - (1.0 - s) * (1.0 - s) / s);
        sticks.push_back({q[0], q[1], d, d / r, mu * std::abs(dr)});
      }
  }

  // The per-sample part of E as a function of the sample's C'(u) = a and C''(u) = b: bending,
  // speed and the length term's first-order part (dE/dℓ_c · w|a|, with dE/dℓ_c held), as
  // evaluate has them; its gradient (∂/∂a, ∂/∂b) into fa, fb.
  void sampleForce(const Sample& s, double dEdl, const V3& a, const V3& b, V3& fa, V3& fb) const {
    const double aa = a.squaredNorm(), bb = b.squaredNorm(), ab = a.dot(b);
    const double n5 = aa * aa * std::sqrt(aa), c2 = aa * bb - ab * ab, w = s.weight;
    const double speed = std::sqrt(aa), ds = (speed - s.speed) / s.speed;
    fa = w * ((2.0 * bb * a - 2.0 * ab * b) / n5 - 5.0 * c2 * a / (n5 * aa)) +
         (dEdl * w + speedStiffness * w * ds / s.speed) * a / speed;
    fb = w * (2.0 * aa * b - 2.0 * ab * a) / n5;
  }

  // The Hessian of E at x (both triangles) as triplets: the per-sample terms by central
  // differences of their analytic (a, b) gradient, mapped onto the span's four control points;
  // the length term's rank-one part per cell, the contact pairs, welds and ropes analytically.
  // project: each term's block made positive semi-definite (its negative eigenvalues zeroed), so
  // that their sum is and Newton's steps descend.
  //
  // augment: the rank-one parts as a bordered system instead (the factorisation's form), one
  // more variable a cell, variables + c for cell c: [H, ∇ℓ_c; ∇ℓ_cᵀ, -L_c²/μ], whose Schur
  // complement on the control points is the Hessian and whose LDLᵀ has as little fill as the
  // Hessian without them (their dense 57 × 57 blocks doubled the fill and the AMD analysis);
  // and an explicit zero on every control point's diagonal, for the shift.
  void hessian(const VecX& x, std::vector<Eigen::Triplet<double>>& out, bool project = false, bool augment = false) {
    out.clear();
    positions(x);
    const size_t n = samples.size();
    const VecX ell = cellLengths();
    VecX dEdl(ell.size());
    for (Eigen::Index c = 0; c < ell.size(); ++c) {
      const double gc = (ell[c] - targets[c]) / targets[c];
      dEdl[c] = (multipliers[c] + penalty * gc) / targets[c];
    }
    const auto block = [&](int r, int c, const Eigen::Matrix3d& m) {
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          if (m(i, j) != 0.0) out.emplace_back(r + i, c + j, m(i, j));
    };
    // Per span: the 12 × 12 block of its samples' terms.
    Eigen::Matrix<double, 12, 12> span = Eigen::Matrix<double, 12, 12>::Zero();
    int spanBase = -1;
    const auto flush = [&] {
      if (spanBase < 0) return;
      for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 12; ++j)
          if (span(i, j) != 0.0) out.emplace_back(spanBase + i, spanBase + j, span(i, j));
      span.setZero();
    };
    for (size_t i = 0; i < n; ++i) {
      const Sample& s = samples[i];
      if (s.base != spanBase) flush(), spanBase = s.base;
      const V3 a = A_[i], b = B_[i];
      Eigen::Matrix<double, 6, 6> h;
      const double ha = 1e-6 * a.norm(), hb = 1e-6 * (a.norm() + b.norm());
      for (int k = 0; k < 6; ++k) {
        const double step = k < 3 ? ha : hb;
        V3 ap = a, bp = b, am = a, bm = b;
        (k < 3 ? ap[k] : bp[k - 3]) += step;
        (k < 3 ? am[k] : bm[k - 3]) -= step;
        V3 fap, fbp, fam, fbm;
        sampleForce(s, dEdl[s.cell], ap, bp, fap, fbp);
        sampleForce(s, dEdl[s.cell], am, bm, fam, fbm);
        h.col(k).head<3>() = (fap - fam) / (2.0 * step);
        h.col(k).tail<3>() = (fbp - fbm) / (2.0 * step);
      }
      h = (0.5 * (h + h.transpose())).eval();
      if (project) {
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(h);
        if (eig.eigenvalues().minCoeff() < 0.0)
          h = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).asDiagonal() * eig.eigenvectors().transpose();
      }
      for (int k = 0; k < 4; ++k)
        for (int l = 0; l < 4; ++l)
          span.block<3, 3>(3 * k, 3 * l) +=
              s.b1[idx(k)] * s.b1[idx(l)] * h.block<3, 3>(0, 0) + s.b1[idx(k)] * s.b2[idx(l)] * h.block<3, 3>(0, 3) +
              s.b2[idx(k)] * s.b1[idx(l)] * h.block<3, 3>(3, 0) + s.b2[idx(k)] * s.b2[idx(l)] * h.block<3, 3>(3, 3);
    }
    flush();
    if (augment)
      for (int i = 0; i < variables; ++i) out.emplace_back(i, i, 0.0);
    // The length term's rank-one part: μ / L_c² ∇ℓ_c ∇ℓ_cᵀ (a cell's control points are a run).
    {
      std::vector<int> lo(idx(targets.size()), std::numeric_limits<int>::max()), hi(idx(targets.size()), -1);
      for (const Sample& s : samples)
        lo[idx(s.cell)] = std::min(lo[idx(s.cell)], s.base), hi[idx(s.cell)] = std::max(hi[idx(s.cell)], s.base + 12);
      std::vector<VecX> grad(idx(targets.size()));
      for (size_t c = 0; c < grad.size(); ++c)
        if (hi[c] > lo[c]) grad[c] = VecX::Zero(hi[c] - lo[c]);
      for (size_t i = 0; i < n; ++i) {
        const Sample& s = samples[i];
        const V3 t = s.weight * A_[i] / A_[i].norm();
        for (int k = 0; k < 4; ++k) grad[idx(s.cell)].segment<3>(s.base - lo[idx(s.cell)] + 3 * k) += s.b1[idx(k)] * t;
      }
      for (size_t c = 0; c < grad.size(); ++c) {
        const double k = penalty / (targets[static_cast<Eigen::Index>(c)] * targets[static_cast<Eigen::Index>(c)]);
        if (augment) {
          const int a = variables + static_cast<int>(c);
          out.emplace_back(a, a, -1.0 / k);
          for (Eigen::Index i = 0; i < grad[c].size(); ++i) {
            out.emplace_back(lo[c] + static_cast<int>(i), a, grad[c][i]);
            out.emplace_back(a, lo[c] + static_cast<int>(i), grad[c][i]);
          }
          continue;
        }
        if (grad[c].size() == 0) continue;
        for (Eigen::Index i = 0; i < grad[c].size(); ++i)
          for (Eigen::Index j = 0; j < grad[c].size(); ++j) {
            const double v = k * grad[c][i] * grad[c][j];
            if (v != 0.0) out.emplace_back(lo[c] + static_cast<int>(i), lo[c] + static_cast<int>(j), v);
          }
      }
    }
    // A function φ(r) of a distance between two weighted point sets: φ'' d̂d̂ᵀ + φ'/r (I - d̂d̂ᵀ).
    const auto pairBlocks = [&](const V3& d, double d1, double d2, int ba, const std::array<double, 4>& wa, int bb,
                                const std::array<double, 4>& wb) {
      const double r = d.norm();
      if (!(r > 0.0)) return;
      const V3 u = d / r;
      const double across = project ? std::max(0.0, d1 / r) : d1 / r;
      const Eigen::Matrix3d m = (project ? std::max(0.0, d2) : d2) * u * u.transpose() +
                                across * (Eigen::Matrix3d::Identity() - u * u.transpose());
      for (int k = 0; k < 4; ++k)
        for (int l = 0; l < 4; ++l) {
          block(ba + 3 * k, ba + 3 * l, wa[idx(k)] * wa[idx(l)] * m);
          block(bb + 3 * k, bb + 3 * l, wb[idx(k)] * wb[idx(l)] * m);
          block(ba + 3 * k, bb + 3 * l, -wa[idx(k)] * wb[idx(l)] * m);
          block(bb + 3 * l, ba + 3 * k, -wa[idx(k)] * wb[idx(l)] * m);
        }
    };
    if (activation > 0.0) {
      const auto& found = contactCandidates();
      const double width = activation - floor, cut2 = activation * activation;
      for (const auto& half : found)
        for (const auto& q : half) {
          const V3 d = P_[idx(q[0])] - P_[idx(q[1])];
          if (d.squaredNorm() >= cut2) continue;
          const double r = d.norm(), s = (r - floor) / width;
          if (!(s > 0.0) || s >= 1.0) continue;
          const double d1 = stiffness / width * (2.0 * (1.0 - s) * std::log(s) - (1.0 - s) * (1.0 - s) / s);
          const double d2 = stiffness / (width * width) *
                            (-2.0 * std::log(s) + 4.0 * (1.0 - s) / s + (1.0 - s) * (1.0 - s) / (s * s));
          const Sample& si = samples[idx(q[0])];
          const Sample& sj = samples[idx(q[1])];
          pairBlocks(d, d1, d2, si.base, si.b0, sj.base, sj.b0);
        }
    }
    for (const Tie& tie : ties) {
      std::array<double, 4> wa{}, wb{};
      int ba = 0, bb = 0;
      const V3 pa = endPoint(x, tie.yarnA, tie.endA, &wa, &ba);
      const V3 pb = endPoint(x, tie.yarnB, tie.endB, &wb, &bb);
      const V3 d = pa - pb;
      if (tie.weld) {
        const double k = penalty / (selfExclusion * selfExclusion);
        for (int q = 0; q < 4; ++q)
          for (int r = 0; r < 4; ++r) {
            const Eigen::Matrix3d m = k * Eigen::Matrix3d::Identity();
            block(ba + 3 * q, ba + 3 * r, wa[idx(q)] * wa[idx(r)] * m);
            block(bb + 3 * q, bb + 3 * r, wb[idx(q)] * wb[idx(r)] * m);
            block(ba + 3 * q, bb + 3 * r, -wa[idx(q)] * wb[idx(r)] * m);
            block(bb + 3 * r, ba + 3 * q, -wa[idx(q)] * wb[idx(r)] * m);
          }
        continue;
      }
      const double r = d.norm(), gt = (r - tie.rest) / tie.rest;
      pairBlocks(d, (tie.multiplier + penalty * gt) / tie.rest, penalty / (tie.rest * tie.rest), ba, wa, bb, wb);
    }
    (void)friction(nullptr, &out, project);
  }

  // The bending energy of the first `yarnCount` yarns.
  [[nodiscard]] double bendingOf(const VecX& x, int yarnCount) {
    positions(x);
    double e = 0.0;
    for (size_t i = 0; i < samples.size(); ++i) {
      if (samples[i].yarn >= yarnCount) continue;
      const double aa = A_[i].squaredNorm(), bb = B_[i].squaredNorm(), ab = A_[i].dot(B_[i]);
      e += samples[i].weight * (aa * bb - ab * ab) / (aa * aa * std::sqrt(aa));
    }
    return e;
  }

  // ∇ℓ_c for every cell, as (variable, value) lists, at x.
  void lengthGradients(const VecX& x, std::vector<std::vector<std::pair<int, V3>>>& out) {
    positions(x);
    out.assign(idx(targets.size()), {});
    for (size_t i = 0; i < samples.size(); ++i) {
      const Sample& s = samples[i];
      const V3 t = s.weight * A_[i] / A_[i].norm();
      for (int k = 0; k < 4; ++k) out[idx(s.cell)].push_back({s.base + 3 * k, s.b1[idx(k)] * t});
    }
  }

  [[nodiscard]] double sampledClearance(const VecX& x, double cutoff) {
    positions(x);
    std::array<std::vector<std::array<int, 2>>, 2> found;
    pairs(cutoff, found);
    return nearest(found, cutoff);
  }

  // The least distance of the sampled pairs `found` (at positions()), at most cutoff.
  [[nodiscard]] double nearest(const std::array<std::vector<std::array<int, 2>>, 2>& found, double cutoff) const {
    double best = cutoff;
    for (const auto& half : found)
      for (const auto& q : half) best = std::min(best, (P_[idx(q[0])] - P_[idx(q[1])]).norm());
    return best;
  }

  // The sampled clearance refined on the curves: Newton on |A(u) - B(v)|² from every pair within
  // 1.2 times the sampled minimum.
  [[nodiscard]] double clearance(const VecX& x, double cutoff) {
    positions(x);
    std::array<std::vector<std::array<int, 2>>, 2> found;
    pairs(cutoff, found);
    const double sampled = nearest(found, cutoff);
    double best = sampled;
    for (const auto& half : found)
      for (const auto& q : half) {
        if ((P_[idx(q[0])] - P_[idx(q[1])]).norm() > sampled * 1.2 + 1e-12) continue;
        const Sample& si = samples[idx(q[0])];
        const Sample& sj = samples[idx(q[1])];
        const Yarn& yi = yarns[idx(si.yarn)];
        const Yarn& yj = yarns[idx(sj.yarn)];
        const double ui0 = yi.knots[3], ui1 = yi.knots[idx(yi.controls)];
        const double uj0 = yj.knots[3], uj1 = yj.knots[idx(yj.controls)];
        double u = si.u, v = sj.u;
        const double step = 2.0 * (ui1 - ui0) / yi.count;
        double dist = kInf;
        for (int it = 0; it < 20; ++it) {
          const auto A = curvePoint(x, si.yarn, u);
          const auto B = curvePoint(x, sj.yarn, v);
          const V3 d = A[0] - B[0];
          dist = std::min(dist, d.norm());
          const double gu = d.dot(A[1]), gv = -d.dot(B[1]);
          Eigen::Matrix2d hm;
          hm << A[1].dot(A[1]) + d.dot(A[2]), -A[1].dot(B[1]), -A[1].dot(B[1]), B[1].dot(B[1]) - d.dot(B[2]);
          Eigen::Vector2d delta = -hm.ldlt().solve(Eigen::Vector2d(gu, gv));
          if (!delta.allFinite() || hm.determinant() <= 0.0)
            delta = -Eigen::Vector2d(gu, gv) / (A[1].squaredNorm() + B[1].squaredNorm());
          delta = delta.cwiseMax(-step).cwiseMin(step);
          u = std::clamp(u + delta[0], ui0, ui1);
          v = std::clamp(v + delta[1], uj0, uj1);
          if (delta.norm() < 1e-14) break;
        }
        const double d = (curvePoint(x, si.yarn, u)[0] - curvePoint(x, sj.yarn, v)[0]).norm();
        // One yarn's pair that slid together along it is no contact.
        if (si.junction >= 0 && si.junction == sj.junction &&
            si.junctionArc + sj.junctionArc < 3.0 * selfExclusion)
          continue;
        if (si.chain == sj.chain && si.yarn != sj.yarn && std::abs(si.arc - sj.arc) < 2.0 * selfExclusion)
          continue;
        if (si.yarn == sj.yarn) {
          const double arcPerU = std::abs(si.arc - sj.arc) / std::max(1e-12, std::abs(si.u - sj.u));
          if (std::abs(u - v) * arcPerU < selfExclusion) continue;
        }
        best = std::min({best, d, dist});
      }
    return best;
  }

 private:
  std::vector<V3> P_, A_, B_, F0_, F1_, F2_;
  std::vector<int> head_, cellOf_, order_, fill_;
  std::array<std::vector<std::array<int, 2>>, 2> listed_;  // contactCandidates()'s
  std::vector<V3> listAt_;                                  // the positions it was built at
  double listCutoff_ = -1.0;                                // the activation it was built for
};

// A holding yarn (see the header comment): an open yarn through the edge loops of `course`, the
// bind-off drawthread under the heads (top) or the cast-on yarn over the sinker loops (bottom).
// Its path at the start: a line inside each head (sinker loop), passing each leg it crosses in
// front or behind, along the leg's normal, the sides chosen so that the two legs of every head
// (sinker loop) lie on opposite sides of it, so the loop encloses it, and so that it changes side
// only where there is room for it: inside those loops, not between the legs of neighbouring
// loops. The loops may face either way (a rib's knit and purl loops, a layer apart in z and
// overlapping in x): the sides are those of jersey where they clear the course, otherwise
// searched (below). Between those crossings it runs on a half-cosine in y and z; its control
// points are that path at their Greville abscissae, 16 a loop, its cells one a loop (held at
// their start length: inextensible).
void addHoldingYarn(FreeEnergy& energy, const VecX& x, int course, bool top, double d, int columns,
                    std::vector<V3>& controls, std::vector<double>& targets, double L) {
  int yarn = -1;
  for (size_t yi = 0; yi < energy.yarns.size() && yarn < 0; ++yi)
    if (!energy.yarns[yi].holding && energy.yarns[yi].course == course) yarn = static_cast<int>(yi);
  if (yarn < 0) return;
  const FreeEnergy::Yarn& y = energy.yarns[idx(yarn)];
  const int wales = y.cells;
  const auto U = [&](long k) { return y.knots[idx(k + 3)]; };
  constexpr int kSteps = 240;
  // Sampled points of each cell.
  std::vector<std::vector<std::array<V3, 3>>> cell(idx(wales));
  std::vector<std::vector<double>> cellU(idx(wales));
  double lowest = kInf;
  for (int j = 0; j < wales; ++j)
    for (int k = 0; k <= kSteps; ++k) {
      const double u = U(kCellDataPoints * j) + (U(kCellDataPoints * (j + 1)) - U(kCellDataPoints * j)) * k / kSteps;
      cell[idx(j)].push_back(energy.curvePoint(x, yarn, u));
      cellU[idx(j)].push_back(u);
      lowest = std::min(lowest, cell[idx(j)].back()[0].y());
    }
  struct Node {
    double x = 0.0, y = 0.0, z = 0.0;
  };
  // Each loop's two leg crossings of its line: the point and the unit normal, in the plane
  // across the holding yarn (x = const), of the leg's tangent there, pointing to +z.
  struct Leg {
    V3 p;
    Eigen::Vector2d normal;
  };
  std::vector<std::array<Leg, 2>> legs(idx(wales));
  std::vector<double> lines(idx(wales));
  const auto findLegs = [&](double depth) {
    for (int j = 0; j < wales; ++j) {
      const auto& pts = cell[idx(j)];
      double highest = -kInf, low = kInf;
      for (const auto& p : pts) highest = std::max(highest, p[0].y()), low = std::min(low, p[0].y());
      // Bottom: above the fabric's lowest point, or this loop's where it sits higher (a rib-2x2's
      // loops do not all reach as low).
      const double line = top ? highest - depth * d : (low - lowest < 0.1 * d ? lowest : low) + depth * d;
      lines[idx(j)] = line;
      // The first crossing upwards (the left leg) and the last downwards (the right leg).
      int up = -1, down = -1;
      for (int k = 0; k < kSteps; ++k) {
        const double a = pts[idx(k)][0].y(), b = pts[idx(k + 1)][0].y();
        if (up < 0 && a < line && b >= line) up = k;
        if (a >= line && b < line) down = k;
      }
      if (up < 0 || down < 0 || down <= up)
        throw NumericalError("the holding yarn finds no loop to pass through in course " + std::to_string(course));
      for (int side = 0; side < 2; ++side) {
        const int k = side == 0 ? up : down;
        const auto& a = pts[idx(k)];
        const auto& b = pts[idx(k + 1)];
        const double t = (line - a[0].y()) / (b[0].y() - a[0].y());
        const V3 tangent = a[1] + t * (b[1] - a[1]);
        Eigen::Vector2d normal(-tangent.z(), tangent.y());
        normal.normalize();
        if (normal.y() < 0.0) normal = -normal;  // pointing to +z
        legs[idx(j)][idx(side)] = {a[0] + t * (b[0] - a[0]), normal};
      }
    }
  };
  // The sides, from b_j = ±1 a loop: the yarn passes 1.12 d off each leg's centreline along
  // its normal, to +z or -z, b_j at loop j's left leg; at its right leg -b_j (top: so that the
  // head encloses it) or -b_{j+1} (bottom: the sinker loop between loops j and j + 1 does).
  // Nodes in x order (a rib's knit and purl loops overlap in x, a layer apart in z); a run of
  // nodes on one side within 2 d of each other in x is taken at its outermost z, so that the
  // yarn passes a cluster of legs of both layers (a rib's knit right leg between the purl's and
  // the next knit's left legs) together rather than weaving between them, where there is no room.
  std::vector<Node> nodes;
  double delta = 1.12 * d;
  const auto build = [&](const std::vector<double>& sides, bool runs) {
    const auto b = [&](int j) { return sides[idx(j % static_cast<int>(sides.size()))]; };
    std::vector<std::pair<Node, double>> placed;
    for (int j = 0; j < wales; ++j)
      for (int leg = 0; leg < 2; ++leg) {
        const double side = leg == 0 ? b(j) : top ? -b(j) : -b(j + 1);
        const Leg& l = legs[idx(j)][idx(leg)];
        placed.push_back({{l.p.x(), l.p.y() + side * delta * l.normal.x(), l.p.z() + side * delta * l.normal.y()}, side});
      }
    std::stable_sort(placed.begin(), placed.end(),
                     [](const auto& a, const auto& c) { return a.first.x < c.first.x; });
    for (size_t r = 0; runs && r < placed.size();) {
      size_t e = r + 1;
      while (e < placed.size() && placed[e].second == placed[r].second &&
             placed[e].first.x - placed[e - 1].first.x < 2.0 * d)
        ++e;
      size_t outer = r;
      for (size_t k = r; k < e; ++k)
        if ((placed[k].first.z - placed[outer].first.z) * placed[r].second > 0.0) outer = k;
      for (size_t k = r; k < e; ++k) placed[k].first.y = placed[outer].first.y, placed[k].first.z = placed[outer].first.z;
      r = e;
    }
    nodes.clear();
    for (const auto& q : placed) nodes.push_back(q.first);
  };
  const double x0 = energy.curvePoint(x, yarn, U(0))[0].x();
  const double x1 = energy.curvePoint(x, yarn, U(kCellDataPoints * wales))[0].x();
  const auto path = [&](double px) {
    if (px <= nodes.front().x) return V3(px, nodes.front().y, nodes.front().z);
    if (px >= nodes.back().x) return V3(px, nodes.back().y, nodes.back().z);
    size_t k = 0;
    while (k + 2 < nodes.size() && nodes[k + 1].x < px) ++k;
    const Node& a = nodes[k];
    const Node& b = nodes[k + 1];
    const double t = (px - a.x) / std::max(1e-12, b.x - a.x);
    const double w = 0.5 * (1.0 - std::cos(std::numbers::pi * std::clamp(t, 0.0, 1.0)));
    return V3(px, a.y + w * (b.y - a.y), a.z + w * (b.z - a.z));
  };
  // How close the path comes to its course's yarn (its points within 5 d of the lines).
  std::vector<V3> near;
  std::vector<V3> beside;  // the next course's (below the top, above the bottom)
  for (size_t yi = 0; yi < energy.yarns.size(); ++yi) {
    const FreeEnergy::Yarn& other = energy.yarns[yi];
    if (other.holding || other.course != course + (top ? -1 : 1)) continue;
    for (int k = 0; k <= kSteps * wales; ++k)
      beside.push_back(energy.curvePoint(x, static_cast<int>(yi), U(0) + (U(kCellDataPoints * wales) - U(0)) * k / (kSteps * wales))[0]);
  }
  const auto nearPoints = [&] {
    near.clear();
    double lo = kInf, hi = -kInf;
    for (int j = 0; j < wales; ++j) {
      lo = std::min(lo, lines[idx(j)]), hi = std::max(hi, lines[idx(j)]);
      for (const auto& p : cell[idx(j)])
        if (std::abs(p[0].y() - lines[idx(j)]) < 5.0 * d) near.push_back(p[0]);
    }
    for (const V3& p : beside)
      if (p.y() > lo - 5.0 * d && p.y() < hi + 5.0 * d) near.push_back(p);
  };
  const auto clearance = [&] {
    double best = kInf;
    const double lo = std::min(x0, nodes.front().x), hi = std::max(x1, nodes.back().x);
    const int steps = 32 * wales;
    for (int k = 0; k <= steps; ++k) {
      const V3 q = path(lo + (hi - lo) * k / steps);
      for (const V3& p : near) best = std::min(best, (p - q).squaredNorm());
    }
    return std::sqrt(best);
  };
  // Jersey's sides (b_j = -1 for even j: the yarn weaves with a period of two wales) on a line
  // 1.33 d inside the loops, where they clear the course (and the next) by a diameter; otherwise
  // the best clearing of the side choices periodic over two repeats of the pattern's columns
  // (b_0 = -1, at most 2^11), of the offsets 1.12 to 1.4 d, on the shallowest line, from 1.33 to
  // 2.66 d inside, where one clears: a rib's yarn, changing layers inside a knit and a purl
  // head, passes under both heads' crowns, deeper than jersey's.
  std::vector<double> sides{-1.0, 1.0};
  findLegs(1.33);
  nearPoints();
  build(sides, false);  // jersey's path exactly (its runs' nodes agree to rounding)
  if (clearance() < d) {
    const int period = std::min(2 * columns, 12);
    std::vector<double> best = sides, trial(idx(period));
    double bestClearance = clearance(), bestDepth = 1.33;
    double bestDelta = delta;
    for (const double depth : {1.33, 1.66, 2.0, 2.33, 2.66}) {
      findLegs(depth);
      nearPoints();
      for (long bits = 0; bits < (1L << period); bits += 2)  // b_0 = -1: the tail turns clear
        for (const double off : {1.12, 1.25, 1.4}) {
          delta = off * d;
          for (int j = 0; j < period; ++j) trial[idx(j)] = (bits >> j) & 1 ? 1.0 : -1.0;
          build(trial, true);
          const double c = clearance();
          if (c > bestClearance) bestClearance = c, best = trial, bestDepth = depth, bestDelta = delta;
        }
      if (bestClearance >= d) break;  // the shallowest line that clears
    }
    findLegs(bestDepth);
    nearPoints();
    delta = bestDelta;
    build(best, true);
  }
  // From the course's ends, or from outside its outermost legs where its loops reach beyond
  // its ends (a rib's), so that the turns into it start clear of the loops.
  const double from = nodes.front().x < x0 ? nodes.front().x - d : x0;
  const double to = nodes.back().x > x1 ? nodes.back().x + d : x1;
  FreeEnergy::Yarn h;
  h.course = course;
  h.slot = -1;
  h.holding = true;
  h.partner = yarn;
  h.offset = static_cast<int>(3 * controls.size());
  const int spans = kCellDataPoints * wales;
  h.controls = spans + 3;
  h.firstCell = static_cast<int>(targets.size());
  h.cells = wales;
  for (long k = -3; k <= spans + 3; ++k) h.knots.push_back(static_cast<double>(k) / kCellDataPoints);
  for (long k = -3; k < spans; ++k) {
    const double u = static_cast<double>(k + 2) / kCellDataPoints;  // Greville abscissa
    controls.push_back(path(from + (to - from) * u / wales) * L);
  }
  for (int j = 0; j < wales; ++j) targets.push_back(0.0);  // its start length, set with the samples
  energy.yarns.push_back(std::move(h));
}

// The selvedge turns: knitted flat, course i's yarn runs on, at the side where course i ends,
// into course i + 1's (the same slot's). Each turn is an open yarn of its own (16 spans, one
// cell held at its start length), welded to the two course ends, its start a cubic Bézier that
// leaves course i along its end tangent and enters course i + 1 along its end tangent reversed
// (a U of the course spacing's width outside the fabric). As yarn it bends and has contact, so
// that no other yarn can pass between the two courses there (a rope, which has none, lets the
// courses' ends slip out of their loops).
void addTurn(FreeEnergy& energy, const VecX& x, int a, bool endA, int b, bool endB, std::vector<V3>& controls,
             std::vector<double>& targets, double L) {
  const auto at = [&](int yi, bool end) {
    const FreeEnergy::Yarn& y = energy.yarns[idx(yi)];
    const double u = end ? y.knots[idx(y.controls)] : y.knots[3];
    const auto p = energy.curvePoint(x, yi, u);
    return std::pair{p[0], V3((end ? 1.0 : -1.0) * p[1].normalized())};  // outward tangent
  };
  const auto [pa, ta] = at(a, endA);
  const auto [pb, tb] = at(b, endB);
  const double h = 0.67 * (pb - pa).norm();
  const std::array<V3, 4> bez{pa, pa + h * ta, pb + h * tb, pb};
  const auto curve = [&](double u) {
    const double t = std::clamp(u, 0.0, 1.0), s1 = 1.0 - t;
    V3 p = s1 * s1 * s1 * bez[0] + 3.0 * s1 * s1 * t * bez[1] + 3.0 * s1 * t * t * bez[2] + t * t * t * bez[3];
    const V3 dp = 3.0 * (s1 * s1 * (bez[1] - bez[0]) + 2.0 * s1 * t * (bez[2] - bez[1]) + t * t * (bez[3] - bez[2]));
    return V3(p + (u - t) * dp);
  };
  const FreeEnergy::Yarn& ya = energy.yarns[idx(a)];
  FreeEnergy::Yarn turn;
  turn.course = ya.course;
  turn.slot = ya.slot;
  turn.holding = true;
  turn.turnFrom = a;
  turn.fromEnd = endA;
  turn.partner = b;
  turn.toEnd = endB;
  turn.offset = static_cast<int>(3 * controls.size());
  const int spans = kCellDataPoints;
  turn.controls = spans + 3;
  turn.firstCell = static_cast<int>(targets.size());
  turn.cells = 1;
  for (long k = -3; k <= spans + 3; ++k) turn.knots.push_back(static_cast<double>(k) / spans);
  const size_t first = controls.size();
  for (long k = -3; k < spans; ++k) controls.push_back(curve(static_cast<double>(k + 2) / spans) * L);
  // The curve's ends exactly on the two course ends (an unclamped cubic's end is
  // (P_0 + 4 P_1 + P_2) / 6 of its three end control points): the welds start closed.
  controls[first + 1] = (6.0 * pa * L - controls[first] - controls[first + 2]) / 4.0;
  const size_t last = controls.size() - 1;
  controls[last - 1] = (6.0 * pb * L - controls[last] - controls[last - 2]) / 4.0;
  targets.push_back(0.0);  // its start length, set with the samples
  energy.yarns.push_back(std::move(turn));
}

void addSelvedgeTurns(FreeEnergy& energy, const VecX& x, std::vector<V3>& controls,
                      std::vector<double>& targets, double L) {
  const size_t count = energy.yarns.size();
  for (size_t a = 0; a < count; ++a)
    for (size_t b = 0; b < count; ++b) {
      const FreeEnergy::Yarn& ya = energy.yarns[a];
      const FreeEnergy::Yarn& yb = energy.yarns[b];
      if (ya.holding || yb.holding || yb.course != ya.course + 1 || yb.slot != ya.slot) continue;
      const bool end = ya.course % 2 == 0;  // even courses end on the right (their u max)
      addTurn(energy, x, static_cast<int>(a), end, static_cast<int>(b), end, controls, targets, L);
    }
  // The yarn's two tails: the first course's start runs on into the cast-on yarn's start (both at
  // the left), the last course's end (left or right as its course's parity says) into the bind-off
  // yarn's end on that side: knotted into them, so that no course has a free end to pull out by.
  for (size_t h = 0; h < count; ++h) {
    const FreeEnergy::Yarn& thread = energy.yarns[h];
    if (!thread.holding || thread.partner < 0) continue;
    const int partner = thread.partner;  // addTurn adds yarns: no references across it
    const int course = energy.yarns[idx(partner)].course;
    const bool side = course == 0 ? false : course % 2 == 0;
    addTurn(energy, x, partner, side, static_cast<int>(h), side, controls, targets, L);
    // Its far end closed into its course's end there, so that no yarn has a free end for the
    // edge loops to slide off (a rope there, without contact, let them).
    addTurn(energy, x, static_cast<int>(h), !side, partner, !side, controls, targets, L);
    energy.yarns.back().closing = true;
  }
}

// The samples within three self-exclusions of arc (9 d) of a course end where a closing turn
// meets the course and its selvedge turn: the contact leaves their pairs alone when the two arcs
// to that joint add up to less than two (the refined clearance, three), as one yarn's near a joint.
void markJunctions(FreeEnergy& energy) {
  const size_t n = energy.yarns.size();
  std::vector<double> length(n, 0.0);
  std::vector<std::vector<double>> local(n);  // per yarn: each sample's arc from its start
  for (size_t y = 0; y < n; ++y) {
    const FreeEnergy::Yarn& yarn = energy.yarns[y];
    for (int i = yarn.first; i < yarn.first + yarn.count; ++i) {
      const FreeEnergy::Sample& s = energy.samples[idx(i)];
      local[y].push_back(length[y] + 0.5 * s.weight * s.speed);
      length[y] += s.weight * s.speed;
    }
  }
  const auto mark = [&](int yarn, bool end, int id) {
    const FreeEnergy::Yarn& y = energy.yarns[idx(yarn)];
    for (int i = y.first; i < y.first + y.count; ++i) {
      const double arc = local[idx(yarn)][idx(i - y.first)];
      const double to = end ? length[idx(yarn)] - arc : arc;
      FreeEnergy::Sample& s = energy.samples[idx(i)];
      if (to < 3.0 * energy.selfExclusion && (s.junction < 0 || to < s.junctionArc)) s.junction = id, s.junctionArc = to;
    }
  };
  for (size_t t = 0; t < n; ++t) {
    const FreeEnergy::Yarn& turn = energy.yarns[t];
    if (!turn.closing) continue;
    const int id = 2 * turn.partner + (turn.toEnd ? 1 : 0);
    mark(static_cast<int>(t), true, id);
    mark(turn.partner, turn.toEnd, id);
    for (const FreeEnergy::Tie& w : energy.ties)
      if (w.weld && w.yarnB == turn.partner && w.endB == turn.toEnd && w.yarnA != static_cast<int>(t))
        mark(w.yarnA, w.endA, id);
  }
}

// The arc of every sample along its chain: the yarns joined by welds (a course's yarn, its
// turns, the next course's yarn backwards, ...), walked from an end that no weld holds; a yarn
// in no chain keeps its own arc.
void chainArcs(FreeEnergy& energy) {
  const size_t n = energy.yarns.size();
  std::vector<double> length(n, 0.0);
  for (const FreeEnergy::Sample& s : energy.samples) length[idx(s.yarn)] += s.weight * s.speed;
  // link[2·yarn + end]: the (yarn, end) welded to it, or -1.
  std::vector<int> link(2 * n, -1);
  for (const FreeEnergy::Tie& t : energy.ties)
    if (t.weld && !(energy.yarns[idx(t.yarnA)].closing && t.endA)) {
      link[2 * idx(t.yarnA) + (t.endA ? 1 : 0)] = 2 * t.yarnB + (t.endB ? 1 : 0);
      link[2 * idx(t.yarnB) + (t.endB ? 1 : 0)] = 2 * t.yarnA + (t.endA ? 1 : 0);
    }
  std::vector<bool> done(n, false);
  for (size_t start = 0; start < 2 * n; ++start) {
    const size_t y0 = start / 2;
    if (done[y0] || link[start] >= 0 || link[start ^ 1] < 0) continue;  // a chain's free end
    const int chain = static_cast<int>(y0);
    double arc = 0.0;
    int entry = static_cast<int>(start);  // 2·yarn + the end the chain enters it by
    while (entry >= 0 && !done[idx(entry / 2)]) {
      const int yarn = entry / 2;
      const bool reversed = entry % 2 == 1;  // entered at its end: runs backwards
      FreeEnergy::Yarn& y = energy.yarns[idx(yarn)];
      y.chain = chain;
      for (int i = y.first; i < y.first + y.count; ++i) {
        FreeEnergy::Sample& s = energy.samples[idx(i)];
        s.chain = chain;
        s.arc = arc + (reversed ? length[idx(yarn)] - s.arc : s.arc);
      }
      arc += length[idx(yarn)];
      done[idx(yarn)] = true;
      entry = link[idx(entry ^ 1)];
    }
  }
}

// The objective for LBFGS++, with the step guard (a trial further than maxMove from the last
// point that lowered the energy is refused) and the best point seen.
struct Objective {
  FreeEnergy& energy;
  double maxMove = 0.0;
  VecX reference;
  double referenceEnergy = kInf;
  VecX best;
  double bestEnergy = kInf;

  double operator()(const VecX& x, VecX& g) {
    if (reference.size() == x.size() && (x - reference).cwiseAbs().maxCoeff() > maxMove) {
      g.setZero(x.size());
      return kInf;
    }
    const double e = energy.evaluate(x, g);
    if (!std::isfinite(e)) return kInf;
    if (e < referenceEnergy) reference = x, referenceEnergy = e;
    if (e < bestEnergy) best = x, bestEnergy = e;
    return e;
  }
};

double rms(const VecX& g) { return g.size() ? g.norm() / std::sqrt(static_cast<double>(g.size())) : 0.0; }

// Steepest descent, each step moving no variable further than half the step guard and halved
// until the energy falls: for a start whose stiffest pair makes LBFGS's first line search fail.
int descend(Objective& f, VecX& x, int steps) {
  VecX g;
  f.reference.resize(0);
  double e = f(x, g);
  int taken = 0;
  for (; taken < steps && std::isfinite(e); ++taken) {
    const double gmax = g.cwiseAbs().maxCoeff();
    if (!(gmax > 0.0) || !std::isfinite(gmax)) break;
    double t = 0.5 * f.maxMove / gmax;
    bool lowered = false;
    VecX gt;
    for (int h = 0; h < 40 && !lowered; ++h, t *= 0.5) {
      const VecX trial = x - t * g;
      f.reference.resize(0);
      const double et = f(trial, gt);
      if (et < e) x = trial, e = et, g = gt, lowered = true;
    }
    if (!lowered) break;
  }
  f.reference.resize(0);
  return taken;
}

// LBFGS from x for at most `iterations`, restarted from the best point when a line search fails
// or a step is refused. Returns the iterations taken; x is left at the best point.
int minimize(Objective& f, VecX& x, int iterations, double tolerance) {
  LBFGSpp::LBFGSParam<double> param;
  param.m = 20;
  param.epsilon = tolerance;
  param.epsilon_rel = 0.0;
  param.past = 0;
  param.delta = 0.0;
  param.max_iterations = iterations;
  param.max_linesearch = 60;
  param.linesearch = LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_ARMIJO;
  int taken = 0;
  for (int restart = 0; restart < 40 && taken < iterations; ++restart) {
    param.max_iterations = iterations - taken;
    LBFGSpp::LBFGSSolver<double, LBFGSpp::LineSearchBacktracking> solver(param);
    const VecX start = x;
    f.reference = x;
    f.referenceEnergy = kInf;
    f.best.resize(0);
    f.bestEnergy = kInf;
    double fx = 0.0;
    bool failed = false;
    int k = 0;
    try {
      k = solver.minimize(f, x, fx);
    } catch (const std::exception&) {
      failed = true;
      k = 1;
    }
    taken += std::max(1, k);
    x = f.best.size() == x.size() ? f.best : start;
    VecX g;
    f.reference.resize(0);
    const double e = f(x, g);
    if (!std::isfinite(e)) {
      x = start;
      break;
    }
    if (!failed || g.norm() <= tolerance) break;
    // A line search that fails at once: guarded steepest-descent steps, then LBFGS again.
    const int steps = descend(f, x, 20);
    taken += steps;
    if (steps == 0 && x == start) break;  // no progress at all: more restarts would repeat it
  }
  f.reference.resize(0);
  return taken;
}

// Newton's method on the sparse Hessian, each term's block made positive semi-definite (the
// exact Hessian is indefinite even near the rest state: bent rods, the contact's sideways part)
// and damped (Levenberg-Marquardt: H + λI, which also takes the free fabric's six rigid motions;
// λ raised until the LDLᵀ factorisation is positive definite and a step lowers the energy,
// lowered after full steps). Each step is cut to the step guard and backtracked until the energy
// falls enough (Armijo). Returns the iterations taken; x is left at the last accepted point.
//
// The factorisation is kept for `refresh` iterations (1: a new one every iteration, plain damped
// Newton) and the steps between are quasi-Newton: LBFGS's two-loop recursion on the last
// `memory` steps with the factorised H + λI as its initial inverse Hessian. The projected
// Hessian converges only linearly near rest (it is not the exact one), so an iteration on a kept
// factorisation, a solve and an energy evaluation or two, gets about as far as a fresh one at a
// tenth or less of the cost; the secant pairs add the curvature the projection dropped. λ is
// judged by the Newton steps only (the first on each factorisation). H is factorised in its
// bordered form (FreeEnergy::hessian's augment), the cells' rank-one blocks as one more row a
// cell: H + λI is positive definite when the LDLᵀ has a positive pivot per control-point
// variable and a negative one per cell (Sylvester's law of inertia on the bordered matrix, whose
// Schur complement it is).
int newton(Objective& f, VecX& x, int iterations, double tolerance, double& damping, int refresh = 1,
           int memory = 0) {
  damping = std::max(damping, 1e-8);
  refresh = std::max(refresh, 1);
  memory = std::max(memory, 0);
  FreeEnergy& energy = f.energy;
  VecX g;
  f.reference.resize(0);
  double e = f(x, g);
  if (!std::isfinite(e)) return 0;
  std::vector<Eigen::Triplet<double>> triplets;
  const Eigen::Index n = x.size(), cells = energy.targets.size(), size = n + cells;
  Eigen::SparseMatrix<double> H(size, size);
  std::vector<double*> diagonal;  // the control points' diagonal entries in H
  VecX diagonal0;                 // their values without the shift
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  std::vector<VecX> S, Y;  // the quasi-Newton pairs on this factorisation, oldest first
  std::vector<double> rho;
  int age = refresh;       // iterations on the current factorisation
  int assembledAt = -1;    // the iteration whose x H was assembled at
  int taken = 0;
  const auto forget = [&] { S.clear(), Y.clear(), rho.clear(); };
  while (taken < iterations && g.norm() > tolerance) {
    ++taken;
    bool stepped = false;
    for (int attempt = 0; attempt < 30 && !stepped; ++attempt) {
      if (age >= refresh) {
        if (assembledAt != taken) {
          energy.hessian(x, triplets, true, true);
          H.setFromTriplets(triplets.begin(), triplets.end());
          // The pattern (the contact pairs') analysed once an assembly, factorised for each λ.
          solver.analyzePattern(H);
          diagonal.resize(idx(n));
          diagonal0.resize(n);
          for (Eigen::Index i = 0; i < n; ++i) diagonal[idx(i)] = &H.coeffRef(i, i), diagonal0[i] = H.coeff(i, i);
          assembledAt = taken;
        }
        for (Eigen::Index i = 0; i < n; ++i) *diagonal[idx(i)] = diagonal0[i] + damping;
        solver.factorize(H);
        forget();
        const VecX D = solver.vectorD();
        if (solver.info() != Eigen::Success || !D.allFinite() || (D.array() > 0.0).count() != n ||
            (D.array() < 0.0).count() != cells) {
          damping *= 10.0;
          continue;
        }
        age = 0;
      }
      // The two-loop recursion, the factorisation as the initial inverse Hessian.
      VecX q = g;
      std::vector<double> alpha(S.size());
      for (size_t i = S.size(); i-- > 0;) alpha[i] = rho[i] * S[i].dot(q), q -= alpha[i] * Y[i];
      VecX rhs = VecX::Zero(size);
      rhs.head(n) = q;
      VecX p = solver.solve(rhs).head(n);
      for (size_t i = 0; i < S.size(); ++i) p += (alpha[i] - rho[i] * Y[i].dot(p)) * S[i];
      p = -p;
      const bool fresh = age == 0 && S.empty();  // the factorisation's own Newton step
      const double slope = g.dot(p);
      if (!p.allFinite() || !(slope < 0.0)) {
        // Not a descent direction: a fresh factorisation, at a larger shift if this was one.
        if (fresh) damping *= 10.0;
        age = refresh;
        continue;
      }
      double t = std::min(1.0, 0.95 * f.maxMove / p.cwiseAbs().maxCoeff());
      const double guarded = t;
      VecX gt;
      const VecX x0 = x, g0 = g;
      for (int h = 0; h < 12 && !stepped; ++h, t *= 0.5) {
        const VecX trial = x + t * p;
        f.reference.resize(0);
        const double et = f(trial, gt);
        if (std::isfinite(et) && et <= e + 1e-4 * t * slope) x = trial, e = et, g = gt, stepped = true;
      }
      if (!stepped) {
        // A kept factorisation (or its pairs) that failed: a fresh one at the same shift first.
        if (fresh) damping *= 10.0;
        age = refresh;
        continue;
      }
      t *= 2.0;  // the step taken
      // A full Newton step: trust the model more; one the line search cut: less.
      if (fresh) damping = t == 1.0 ? std::max(damping / 4.0, 1e-8) : t == guarded ? damping : damping * 2.0;
      ++age;
      if (memory > 0) {
        VecX sk = x - x0, yk = g - g0;
        const double sy = sk.dot(yk);
        if (sy > 1e-12 * sk.norm() * yk.norm()) {  // a pair of positive curvature only
          if (static_cast<int>(S.size()) == memory) S.erase(S.begin()), Y.erase(Y.begin()), rho.erase(rho.begin());
          S.push_back(std::move(sk)), Y.push_back(std::move(yk)), rho.push_back(1.0 / sy);
        }
      }
    }
    if (!stepped) break;
  }
  f.reference.resize(0);
  return taken;
}

// The yarn each cell of the repeat holds, in units of L, as relaxPhysical sets it: the geometry
// stage's cell length over the Table I loop's length (a knit cell's is about 1).
std::vector<std::vector<double>> cellTargets(const StitchPattern& pattern, const LoopParameters& loop,
                                             double yarnDiameter) {
  LoopParameters start = loop;
  start.yarnDiameter = yarnDiameter;
  const double table = loopLength(loop);
  std::vector<double> gx, gw;
  gaussNodes(8, gx, gw);
  std::vector<std::vector<double>> out;
  for (const auto& row : coursePaths(pattern, start))
    for (const CoursePath& path : row) {
      std::vector<double> cells(idx(path.columns()), 0.0);
      const int n = path.curve.periodSize();
      const int spans = n / path.columns();
      for (int s = 0; s < n; ++s) {
        const double u0 = path.curve.periodKnots()[idx(s)];
        const double u1 = s + 1 < n ? path.curve.periodKnots()[idx(s + 1)] : 1.0 + path.curve.periodKnots()[0];
        for (size_t q = 0; q < gx.size(); ++q)
          cells[idx(s / spans)] += (u1 - u0) * gw[q] * path.curve.derivatives(u0 + (u1 - u0) * gx[q], 1)[1].norm();
      }
      for (double& c : cells) c /= table;
      out.push_back(std::move(cells));
    }
  return out;
}

}  // namespace

FreeCurl measureCurl(const std::vector<std::vector<CoursePath>>& paths, double spacing, double width) {
  FreeCurl curl;
  const int m = static_cast<int>(paths.size());
  if (m == 0 || paths[0].empty()) return curl;
  const int n = paths[0][0].columns();
  std::vector<double> col(idx(n), 0.0), row(idx(m), 0.0);
  std::vector<int> colCount(idx(n), 0), rowCount(idx(m), 0);
  double mid = 0.0;
  int midCount = 0;
  for (int i = 0; i < m; ++i)
    for (const CoursePath& p : paths[idx(i)])
      for (int j = 0; j < p.columns(); ++j)
        for (int k = 0; k < kCellDataPoints; ++k) {
          const double z = p.dataPoints[idx(j) * kCellDataPoints + idx(k)].z();
          col[idx(j)] += z, ++colCount[idx(j)];
          row[idx(i)] += z, ++rowCount[idx(i)];
          if (4 * i >= m && 4 * i < 3 * m && 4 * j >= n && 4 * j < 3 * n) mid += z, ++midCount;
        }
  for (int j = 0; j < n; ++j) col[idx(j)] /= std::max(1, colCount[idx(j)]);
  for (int i = 0; i < m; ++i) row[idx(i)] /= std::max(1, rowCount[idx(i)]);
  mid /= std::max(1, midCount);
  curl.side = 0.5 * (col[0] + col[idx(n - 1)]) - mid;
  curl.top = row[idx(m - 1)] - mid;
  curl.bottom = row[0] - mid;
  const auto second = [](const std::vector<double>& v, size_t a, size_t b, size_t c, double h) {
    return (v[a] - 2.0 * v[b] + v[c]) / (h * h);
  };
  if (n >= 3)
    curl.sideCurvature = 0.5 * (second(col, 0, 1, 2, width) +
                                second(col, idx(n - 1), idx(n - 2), idx(n - 3), width));
  if (m >= 3) {
    curl.topCurvature = second(row, idx(m - 1), idx(m - 2), idx(m - 3), spacing);
    curl.bottomCurvature = second(row, 0, 1, 2, spacing);
  }
  // The profiles' curvature: sign so that an edge bending towards +z is positive, as z'' of the
  // profile is (the second difference) whatever side it is on.
  return curl;
}

namespace mechanics {

struct FreeFabricEnergy::State {
  PhysicalRelaxation repeat;
  FreeEnergy energy;
  VecX start;
  std::vector<const CoursePath*> source;  // per open yarn: its path of the repeat
  double L = 0.0, d = 0.0, C = 0.0, bendPerCell = 0.0;
  int courses = 0, wales = 0, cols = 1;
  int courseYarns = 0;  // the yarns before the holding ones
  std::vector<Eigen::Triplet<double>> triplets;  // the Hessian's, kept for their capacity
};

FreeFabricEnergy::FreeFabricEnergy(const StitchPattern& pattern, const LoopParameters& loop,
                                   double yarnDiameter, const PhysicalRelaxation& repeat, int courses,
                                   int wales, int samplesPerSpan, double clearanceMargin,
                                   double activation, int threads, bool holding)
    : state_(std::make_unique<State>()) {
  if (samplesPerSpan < 1 || samplesPerSpan > 16)
    throw InvalidInputError("samples per span must be from 1 to 16");
  if (courses < 1 || wales < 1) throw InvalidInputError("a free fabric has at least one loop");
  State& st = *state_;
  st.repeat = repeat;
  const PhysicalRelaxation& rep = st.repeat;
  const double L = rep.stitchLength;
  const double d = yarnDiameter / L;
  const int rows = pattern.rows(), cols = pattern.columns();
  const double C = rep.courseSpacing;
  if (static_cast<int>(rep.paths.size()) != rows)
    throw InvalidInputError("the relaxed repeat is not this pattern's");
  st.L = L, st.d = d, st.C = C, st.courses = courses, st.wales = wales, st.cols = cols;
  struct {
    int samplesPerSpan;
    double clearanceMargin, activation;
    int threads;
    bool holding;
  } const options{samplesPerSpan, clearanceMargin, activation, threads, holding};
  FreeEnergy& energy = st.energy;
  std::vector<const CoursePath*>& source = st.source;
  // The open yarns: course i's yarn of each slot is its repeat row's periodic curve on
  // [0, wales / cols], moved up by i·C: control points -3 .. 16·wales - 1 of the periodic one.
  energy.threads = std::clamp(options.threads, 1, 2);
  std::vector<double> gx, gw;
  gaussNodes(options.samplesPerSpan, gx, gw);
  std::vector<V3> startControls;
  std::vector<double> targets;
  std::vector<int> repeatYarn;  // per open yarn: its yarn of the repeat (row by row, slot order)
  std::vector<int> firstYarnOfRow;
  for (int r = 0, k = 0; r < rows; k += static_cast<int>(rep.paths[idx(r)].size()), ++r) firstYarnOfRow.push_back(k);
  const auto repeatTargets = cellTargets(pattern, loop, yarnDiameter);
  const int spans = kCellDataPoints * wales;
  for (int i = 0; i < courses; ++i) {
    const auto& row = rep.paths[idx(i % rows)];
    for (const CoursePath& path : row) {
      FreeEnergy::Yarn y;
      y.course = i;
      y.slot = path.slot;
      y.offset = static_cast<int>(3 * startControls.size());
      y.controls = spans + 3;
      y.firstCell = static_cast<int>(targets.size());
      y.cells = wales;
      const PeriodicCurve& curve = path.curve;
      const long perPeriod = curve.periodSize();
      if (perPeriod != long{kCellDataPoints} * cols || curve.degree() != 3)
        throw InvalidInputError("the free relaxation takes cubic yarn paths with a knot per data point");
      for (long k = -3; k <= spans + 3; ++k) y.knots.push_back(curve.knot(k));
      for (long k = -3; k < spans; ++k) startControls.push_back(curve.controlPoint(k) + V3(0.0, i * C, 0.0));
      for (int j = 0; j < wales; ++j) targets.push_back(0.0);  // set below
      energy.yarns.push_back(std::move(y));
      source.push_back(&path);
      repeatYarn.push_back(static_cast<int>(&path - row.data()) + firstYarnOfRow[idx(i % rows)]);
    }
  }
  energy.variables = static_cast<int>(3 * startControls.size());
  VecX x(energy.variables);
  for (size_t k = 0; k < startControls.size(); ++k) x.segment<3>(static_cast<Eigen::Index>(3 * k)) = startControls[k] / L;
  st.courseYarns = static_cast<int>(energy.yarns.size());
  if (options.holding && courses >= 2) {
    addHoldingYarn(energy, x, courses - 1, true, d, cols, startControls, targets, L);
    addHoldingYarn(energy, x, 0, false, d, cols, startControls, targets, L);
    const auto rebuild = [&] {
      energy.variables = static_cast<int>(3 * startControls.size());
      x.resize(energy.variables);
      for (size_t k = 0; k < startControls.size(); ++k)
        x.segment<3>(static_cast<Eigen::Index>(3 * k)) = startControls[k] / L;
    };
    rebuild();  // the turns into the holding yarns start from their curves
    addSelvedgeTurns(energy, x, startControls, targets, L);
    rebuild();
  }
  // Samples, and the start's cell lengths and arc lengths.
  for (size_t yi = 0; yi < energy.yarns.size(); ++yi) {
    FreeEnergy::Yarn& y = energy.yarns[yi];
    y.first = static_cast<int>(energy.samples.size());
    const auto U = [&](long k) { return y.knots[idx(k + 3)]; };
    double arc = 0.0;
    for (long s = 0; s < y.controls - 3; ++s) {
      const double u0 = U(s), u1 = U(s + 1);
      for (int q = 0; q < options.samplesPerSpan; ++q) {
        FreeEnergy::Sample smp;
        smp.yarn = static_cast<int>(yi);
        smp.chain = y.chain >= 0 ? y.chain : static_cast<int>(yi);
        smp.cell = y.firstCell + static_cast<int>(s / kCellDataPoints);
        smp.base = y.offset + 3 * static_cast<int>(s);
        smp.u = u0 + (u1 - u0) * gx[idx(q)];
        std::array<std::array<double, 4>, 3> ders{};
        splineBasis(U, s, smp.u, ders);
        smp.b0 = ders[0], smp.b1 = ders[1], smp.b2 = ders[2];
        smp.weight = (u1 - u0) * gw[idx(q)];
        V3 a = V3::Zero();
        for (int k = 0; k < 4; ++k) a += smp.b1[idx(k)] * x.segment<3>(smp.base + 3 * k);
        smp.speed = a.norm();
        smp.arc = arc + 0.5 * smp.weight * a.norm();
        arc += smp.weight * a.norm();
        targets[idx(smp.cell)] += smp.weight * a.norm();
        energy.samples.push_back(smp);
      }
    }
    y.count = static_cast<int>(energy.samples.size()) - y.first;
  }
  // Every cell holds what its cell of the repeat holds there.
  for (const FreeEnergy::Yarn& y : energy.yarns)
    for (int j = 0; j < wales && !y.holding; ++j)
      targets[idx(y.firstCell + j)] = repeatTargets[idx(repeatYarn[idx(&y - energy.yarns.data())])][idx(j % cols)];
  energy.targets = Eigen::Map<const VecX>(targets.data(), static_cast<Eigen::Index>(targets.size()));
  energy.selfExclusion = 3.0 * d;
  energy.skin = 0.5 * d;
  // Selvedges: course i's yarn ends on the right for even i, on the left for odd i, and turns
  // there into course i + 1's yarn of the same slot.
  for (size_t a = 0; a < energy.yarns.size(); ++a)
    for (size_t b = 0; b < energy.yarns.size(); ++b) {
      const auto& ya = energy.yarns[a];
      const auto& yb = energy.yarns[b];
      if (ya.holding || yb.holding || yb.course != ya.course + 1 || yb.slot != ya.slot) continue;
      if (options.holding) continue;  // the selvedge turns join them
      FreeEnergy::Tie tie;
      tie.yarnA = static_cast<int>(a), tie.yarnB = static_cast<int>(b);
      tie.endA = tie.endB = ya.course % 2 == 0;
      tie.rest = (energy.endPoint(x, tie.yarnA, tie.endA) - energy.endPoint(x, tie.yarnB, tie.endB)).norm();
      energy.ties.push_back(tie);
    }
  // A selvedge turn's ends are welded to the two courses' ends it joins.
  for (size_t a = 0; a < energy.yarns.size(); ++a) {
    const FreeEnergy::Yarn& t = energy.yarns[a];
    if (t.turnFrom < 0) continue;
    for (const auto& [yarn, courseEnd, turnEnd] :
         {std::tuple{t.turnFrom, t.fromEnd, false}, std::tuple{t.partner, t.toEnd, true}}) {
      FreeEnergy::Tie tie;
      tie.yarnA = static_cast<int>(a), tie.yarnB = yarn;
      tie.endA = turnEnd, tie.endB = courseEnd;
      tie.weld = true;
      energy.ties.push_back(tie);
    }
  }
  // Chain arcs: a course's yarn and its turns are one yarn, its arc running on through them.
  chainArcs(energy);
  markJunctions(energy);
  // The contact as the repeat's final stage has it. Its stiffness and the yarn tension (the
  // multipliers) are what hold the relaxed repeat in equilibrium: the least-squares fit of
  // bending + κ·contact + Σ λ_c ∇ℓ_c / L_c = 0 on the repeat (relaxPhysical does not return them,
  // and its contact stiffness depends on its stages), so that the tiled interior starts at rest.
  VecX g = VecX::Zero(x.size());
  FreeEnergy::Terms terms;
  energy.multipliers = VecX::Zero(energy.targets.size());
  energy.positions(x);
  double& bendPerCell = st.bendPerCell;
  {
    VecX gb = VecX::Zero(x.size());
    // Per cell of the courses (the holding yarns' bending and cells left out).
    (void)energy.evaluate(x, gb, &terms);
    int cells = 0;
    for (int yi = 0; yi < st.courseYarns; ++yi) cells += energy.yarns[idx(yi)].cells;
    bendPerCell = energy.bendingOf(x, st.courseYarns) / std::max(1, cells);
  }
  mechanics::RepeatEnergy periodic(rep.paths, L, repeatTargets, d, options.samplesPerSpan);
  VecX xr = periodic.startVariables();
  xr[xr.size() - 1] = C / L;
  const double sampledRepeat = periodic.sampledClearance(xr, 2.0 * d);
  const double sampled = std::min(energy.sampledClearance(x, 2.0 * d), sampledRepeat);
  // The holding yarns must start clear of the fabric: a start inside it would lower the contact
  // floor for everything (and means the path missed the loops it was to pass through). Let 5 %
  // inside, a rib-1x1 of 3 wales mod 4 (0.967·d) relaxes, but its side wale wraps round its
  // selvedge turn (side curvature 6.6 /mm at 8 × 7, against 0.8 at 8 × 8): refused.
  if (options.holding && sampled < std::min(d * (1.0 - options.clearanceMargin), sampledRepeat))
    throw NumericalError("the cast-on, bind-off or selvedge yarns cannot start clear of this fabric: "
                         "clearance " + std::to_string(sampled * L) + " mm, d = " + std::to_string(d * L) +
                         " mm (no path found through this pattern's edge loops clears them and "
                         "the selvedge turns; jersey, garter and rib-1x1 of 0 to 2 wales mod 4 "
                         "start clear, docs/validation.md section 7)");
  energy.floor = std::min(d * (1.0 - 0.5 * options.clearanceMargin), 0.999 * sampled);
  energy.activation = d * (1.0 + options.activation);
  energy.penalty = 1e4;
  energy.speedStiffness = energy.penalty;
  std::vector<double> tension;  // per repeat cell, yarn by yarn: λ_c + μ g_c
  {
    const Eigen::Index nv = xr.size();
    const int cells = periodic.cellCount();
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(nv, cells + 1);
    VecX gb = VecX::Zero(nv), gc = VecX::Zero(nv);
    (void)periodic.bending(xr, gb);
    (void)periodic.contact(xr, gc, energy.floor, energy.activation, 1.0);
    M.col(0) = gc;
    for (int c = 0; c < cells; ++c) {
      VecX unit = VecX::Zero(cells), gl = VecX::Zero(nv);
      unit[c] = 1.0;
      (void)periodic.length(xr, gl, unit, 0.0);
      M.col(c + 1) = gl;
    }
    const VecX fit = M.colPivHouseholderQr().solve(-gb);
    energy.stiffness = fit[0] > 0.0 && std::isfinite(fit[0]) ? fit[0] : 1e-3 * bendPerCell;
    for (int c = 0; c < cells; ++c) tension.push_back(fit[c + 1]);
  }
  {
    const VecX stretchStart = energy.stretch(x);
    std::vector<int> firstCellOfYarn;
    for (int y = 0, k = 0; y < periodic.yarnCount(); k += static_cast<int>(repeatTargets[idx(y)].size()), ++y)
      firstCellOfYarn.push_back(k);
    for (size_t yi = 0; yi < energy.yarns.size(); ++yi) {
      const FreeEnergy::Yarn& y = energy.yarns[yi];
      for (int j = 0; j < wales && !y.holding; ++j) {
        const int k = y.firstCell + j;
        energy.multipliers[k] = tension[idx(firstCellOfYarn[idx(repeatYarn[yi])] + j % cols)] -
                                energy.penalty * stretchStart[k];
      }
    }
    // A selvedge rope starts with the tension of the cells it joins (their mean).
    for (FreeEnergy::Tie& tie : energy.ties) {
      // A holding yarn's ties start slack: it carries what the edge loops put on it.
      if (tie.weld || energy.yarns[idx(tie.yarnA)].holding || energy.yarns[idx(tie.yarnB)].holding) continue;
      const auto endCell = [&](int yarn, bool end) {
        const FreeEnergy::Yarn& y = energy.yarns[idx(yarn)];
        const int j = end ? wales - 1 : 0;
        return tension[idx(firstCellOfYarn[idx(repeatYarn[idx(yarn)])] + j % cols)] /
               energy.targets[y.firstCell + j];
      };
      tie.multiplier = 0.5 * (endCell(tie.yarnA, tie.endA) + endCell(tie.yarnB, tie.endB)) * tie.rest;
    }
  }
  st.start = x;
}

FreeFabricEnergy::~FreeFabricEnergy() = default;

Eigen::VectorXd FreeFabricEnergy::startVariables() const { return state_->start; }
int FreeFabricEnergy::variables() const noexcept { return state_->energy.variables; }
int FreeFabricEnergy::yarnCount() const noexcept { return state_->courseYarns; }
int FreeFabricEnergy::holdingYarnCount() const noexcept {
  return static_cast<int>(state_->energy.yarns.size()) - state_->courseYarns;
}
int FreeFabricEnergy::controlsPerYarn() const noexcept { return kCellDataPoints * state_->wales + 3; }
double FreeFabricEnergy::bendingPerCell() const noexcept { return state_->bendPerCell; }
void FreeFabricEnergy::setThreads(int threads) { state_->energy.threads = std::clamp(threads, 1, 2); }
void FreeFabricEnergy::setFriction(double mu, bool acrossCurrentNormal) {
  if (!(mu >= 0.0) || !std::isfinite(mu)) throw InvalidInputError("the friction coefficient must be finite and >= 0");
  state_->energy.stickContacts(state_->start, mu, 0.05 * state_->d);
  state_->energy.slipAcrossCurrentNormal = acrossCurrentNormal;
}
int FreeFabricEnergy::frictionPairCount() const noexcept { return static_cast<int>(state_->energy.sticks.size()); }
double FreeFabricEnergy::evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& g) {
  return state_->energy.evaluate(x, g);
}
Eigen::SparseMatrix<double> FreeFabricEnergy::hessian(const Eigen::VectorXd& x, bool projected) {
  state_->energy.hessian(x, state_->triplets, projected);
  Eigen::SparseMatrix<double> h(x.size(), x.size());
  h.setFromTriplets(state_->triplets.begin(), state_->triplets.end());
  return h;
}
Eigen::SparseMatrix<double> FreeFabricEnergy::borderedHessian(const Eigen::VectorXd& x) {
  state_->energy.hessian(x, state_->triplets, true, true);
  const Eigen::Index size = x.size() + state_->energy.targets.size();
  Eigen::SparseMatrix<double> h(size, size);
  h.setFromTriplets(state_->triplets.begin(), state_->triplets.end());
  return h;
}
int FreeFabricEnergy::cellCount() const noexcept { return static_cast<int>(state_->energy.targets.size()); }
Eigen::VectorXd FreeFabricEnergy::stretch(const Eigen::VectorXd& x) { return state_->energy.stretch(x); }
double FreeFabricEnergy::clearance(const Eigen::VectorXd& x) { return state_->energy.clearance(x, 2.0 * state_->d); }

}  // namespace mechanics

FreeRelaxation relaxFree(const StitchPattern& pattern, const LoopParameters& loop, double yarnDiameter,
                         std::optional<double> stitchLength, int courses, int wales,
                         const FreeRelaxOptions& given) {
  // One sampling for the repeat and the free fabric: the start's contact stiffness and tension,
  // and so the friction's normal forces, are fitted on the repeat with the free energy's samples,
  // and a repeat relaxed at another sampling is no equilibrium of it (a 4 x 4 rib-1x1 relaxed at
  // 4 samples a span and held at 8 fitted a contact stiffness of 0.0034 against 1.54, and
  // friction 1 let its courses drift by a course spacing; both at 8 it keeps them in rows).
  FreeRelaxOptions options = given;
  options.samplesPerSpan = std::max(given.samplesPerSpan, given.repeat.samplesPerSpan);
  options.repeat.samplesPerSpan = options.samplesPerSpan;
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [t0] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  if (courses < 2 || wales < 2 || long{courses} * wales > kMaxFreeLoops) {
    const bool few = courses < 2 || wales < 2;
    throw InvalidParameterError(courses < 2 || (!few && courses >= wales) ? "courses" : "wales",
                                "free edges take a fabric of 2 × 2 to " + std::to_string(kMaxFreeLoops) +
                                    " loops (courses × wales), got " + std::to_string(courses) + " × " +
                                    std::to_string(wales));
  }
  FreeRelaxation report;
  report.repeat = relaxPhysical(pattern, loop, yarnDiameter, stitchLength, options.repeat);
  const PhysicalRelaxation& rep = report.repeat;
  const double L = rep.stitchLength;
  const double d = yarnDiameter / L;
  const int cols = pattern.columns();
  const double C = rep.courseSpacing;
  report.courses = courses;
  report.wales = wales;
  report.courseSpacing = C;
  report.loopWidth = rep.repeatWidth / cols;
  report.yarnDiameter = yarnDiameter;
  report.stitchLength = L;
  report.friction = options.friction;

  mechanics::FreeFabricEnergy fabric(pattern, loop, yarnDiameter, report.repeat, courses, wales,
                                     options.samplesPerSpan, options.clearanceMargin, options.activation,
                                     options.threads, options.holding);
  mechanics::FreeFabricEnergy::State& st = *fabric.state_;
  FreeEnergy& energy = st.energy;
  const std::vector<const CoursePath*>& source = st.source;
  const double bendPerCell = st.bendPerCell;
  VecX x = st.start;
  VecX g = VecX::Zero(x.size());
  FreeEnergy::Terms terms;
  energy.speedStiffness = options.speedStiffness;
  if (options.friction != 0.0) {  // a negative or NaN one throws
    fabric.setFriction(options.friction, options.frictionAcrossCurrentNormal);
    report.frictionPairs = static_cast<int>(energy.sticks.size());
  }
  const double accept = options.gradientTolerance * (1.0 + bendPerCell);
  report.gradientTolerance = accept;
  report.variables = energy.variables;
  double lastEnergy = energy.evaluate(x, g);
  report.gradientRmsBefore = rms(g);
  const double need = d * (1.0 - options.clearanceTolerance);

  Objective f{energy, 0.3 * energy.floor, {}, kInf, {}, kInf};
  int iterations = 0;
  double gradientRms = report.gradientRmsBefore;
  VecX stretch = energy.stretch(x);
  double lastStretch = kInf;
  int stalled = 0;
  const double sqrtN = std::sqrt(static_cast<double>(x.size()));
  double damping = 1.0;  // Newton's Levenberg-Marquardt shift, carried over the rounds
  // LBFGS first: far from rest its iterations cost a thirtieth of Newton's and get about as far
  // each; Newton then settles the state, which LBFGS does not.
  int lbfgsIterations = 0;
  while (iterations < options.maxIterations) {
    const bool useNewton = options.newton && lbfgsIterations >= options.lbfgsFirst;
    int budget = std::min(options.maxIterations - iterations, 2000);
    // LBFGS hands over after lbfgsFirst iterations exactly, not at the end of a round.
    if (!useNewton && options.newton) budget = std::min(budget, options.lbfgsFirst - lbfgsIterations);
    const int done = useNewton ? newton(f, x, budget, 0.5 * accept * sqrtN, damping, options.newtonRefresh,
                                        options.newtonMemory)
                               : minimize(f, x, budget, 0.5 * accept * sqrtN);
    iterations += done;
    if (!useNewton) lbfgsIterations += done;
    else report.newtonIterations += done;
    ++report.rounds;
    const double before = lastEnergy;
    const double e = energy.evaluate(x, g);
    gradientRms = rms(g);
    // Rounds that no longer lower the energy (the line searches fail at once) end the search.
    stalled = e < lastEnergy - 1e-12 * std::abs(lastEnergy) ? 0 : stalled + 1;
    lastEnergy = e;
    stretch = energy.stretch(x);
    const double worst = stretch.cwiseAbs().maxCoeff();
    reportRelaxProgress({.method = "physical-free", .stage = report.rounds, .finalStage = true,
                         .radiusFraction = energy.floor / d, .iterations = iterations,
                         .maxIterations = options.maxIterations, .energy = f.bestEnergy,
                         .gradientNorm = gradientRms, .gradientTolerance = accept,
                         .maxStretch = worst, .seconds = elapsed()});
    // LBFGS that no longer lowers the energy hands over to Newton at once, and so does LBFGS
    // whose round lowered it by less than lbfgsHandover of it: far from rest its iterations are
    // a twentieth of a quasi-Newton one's and get about as far, near rest it crawls.
    if (!useNewton && options.newton &&
        (stalled > 0 || (done == budget && before - e < options.lbfgsHandover * std::abs(before))))
      lbfgsIterations = options.lbfgsFirst, stalled = 0;
    if (stalled >= 3) break;
    if (gradientRms > accept) continue;  // the round ran out of iterations: go on
    if (worst < options.maxStretch) break;
    // Stationary but not holding the lengths: the multipliers take the tension the penalty
    // carried (augmented Lagrangian), and the penalty grows when that did not cut the stretch.
    energy.multipliers += energy.penalty * stretch;
    for (FreeEnergy::Tie& tie : energy.ties)
      if (!tie.weld) tie.multiplier += energy.penalty * (energy.tieLength(x, tie) - tie.rest) / tie.rest;
    if (worst > 0.25 * lastStretch) energy.penalty = std::min(energy.penalty * 4.0, 1e7);
    lastStretch = worst;
  }
  report.iterations = iterations;
  report.gradientRms = gradientRms;
  report.maxStretch = stretch.cwiseAbs().maxCoeff();
  energy.evaluate(x, g, &terms);
  report.bendingEnergy = terms.bending;
  report.contactEnergy = terms.contact;
  report.lengthEnergy = terms.length;
  report.selvedgeEnergy = terms.selvedge;
  report.frictionEnergy = terms.friction;
  report.clearance = energy.clearance(x, 2.0 * d) * L;
  report.converged = gradientRms <= accept && report.maxStretch < options.maxStretch &&
                     report.clearance >= need * L;
  report.seconds = elapsed();
  // The relaxed paths: data points of course i at its parameters, in course coordinates, and a
  // periodic curve through them with the course's own span as drift.
  for (int i = 0; i < courses; ++i) report.paths.emplace_back();
  for (size_t yi = 0; yi < energy.yarns.size(); ++yi) {
    const FreeEnergy::Yarn& y = energy.yarns[yi];
    if (y.holding) continue;
    const CoursePath& rp = *source[yi];
    std::vector<StitchType> cells;
    std::vector<Vec3> points;
    std::vector<double> parameters;
    const V3 shift(0.0, y.course * C, 0.0);
    for (int j = 0; j < wales; ++j) {
      const int c = j % cols;
      const double period = static_cast<double>(j / cols);
      cells.push_back(rp.cells[idx(c)]);
      for (int k = 0; k < kCellDataPoints; ++k) {
        const double u = rp.parameters[idx(c * kCellDataPoints + k)];
        points.push_back(energy.curvePoint(x, static_cast<int>(yi), u + period)[0] * L - shift);
        parameters.push_back((j + u * cols - c) / wales);
      }
    }
    const double uEnd = y.knots[idx(y.controls)];
    const V3 drift = energy.curvePoint(x, static_cast<int>(yi), uEnd)[0] * L - shift - points.front();
    PeriodicCurve curve = interpolatePeriodic(points, drift, parameters, 3).curve;
    CoursePath path{rp.slot, rp.color, std::move(cells), std::move(points), std::move(parameters),
                    std::move(curve)};
    report.paths[idx(y.course)].push_back(std::move(path));
  }
  report.curl = measureCurl(report.paths, C, report.loopWidth);
  for (size_t yi = idx(st.courseYarns); yi < energy.yarns.size(); ++yi) {
    const FreeEnergy::Yarn& y = energy.yarns[yi];
    std::vector<Vec3> points;
    const int spans = y.controls - 3;
    for (int k = 0; k <= 4 * spans; ++k) {
      const double u = y.knots[idx(k / 4 + 3)] +
                       (k < 4 * spans ? (y.knots[idx(k / 4 + 4)] - y.knots[idx(k / 4 + 3)]) * (k % 4) / 4.0 : 0.0);
      points.push_back(energy.curvePoint(x, static_cast<int>(yi), u)[0] * L);
    }
    report.holdingYarns.push_back(std::move(points));
  }
  // The fabric's extent in x and y (mm), to tell a fabric that comes apart from one that curls.
  const auto extent = [&](const VecX& at, int axis) {
    double lo = kInf, hi = -kInf;
    for (int yi = 0; yi < st.courseYarns; ++yi) {
      const FreeEnergy::Yarn& y = energy.yarns[idx(yi)];
      for (int k = 0; k <= kCellDataPoints * wales; k += 4) {
        const double v = energy.curvePoint(at, yi, y.knots[idx(k + 3)])[0][axis] * L;
        lo = std::min(lo, v), hi = std::max(hi, v);
      }
    }
    return hi - lo;
  };
  const double width = extent(x, 0), height = extent(x, 1);
  const double startWidth = extent(st.start, 0), startHeight = extent(st.start, 1);
  report.width = width, report.height = height;
  // Stationary with the lengths held but the yarns closer than the tolerance between the samples
  // (an 8 x 8 rib-1x1 stops 2.2 % inside d at 4 samples a span): once more at 8, which resolves
  // the curves between them (the same rib converges there, clearance 0.1625 mm).
  if (!report.converged && options.samplesPerSpan < 8 && gradientRms <= accept &&
      report.maxStretch < options.maxStretch) {
    FreeRelaxOptions finer = options;
    finer.samplesPerSpan = finer.repeat.samplesPerSpan = 8;
    const double before = elapsed();
    FreeRelaxation again = relaxFree(pattern, loop, yarnDiameter, stitchLength, courses, wales, finer);
    again.seconds += before;
    return again;
  }
  if (!report.converged && options.throwOnFailure) {
    std::ostringstream msg;
    msg << "the free-edge relaxation of " << courses << " × " << wales << " did not converge after "
        << iterations << " iterations (" << report.seconds << " s" << (stalled >= 3 ? ", stalled" : "")
        << "): RMS gradient " << gradientRms
        << " per variable (tolerance " << accept << ", " << report.gradientRmsBefore
        << " at the start), stretch " << report.maxStretch << " (at most " << options.maxStretch
        << "), clearance " << report.clearance << " mm (at least " << need * L << ", d = " << yarnDiameter
        << " mm); the fabric "
        << width << " × " << height << " mm (" << startWidth << " × " << startHeight
        << " at the start), curl side " << report.curl.side << ", top " << report.curl.top << ", bottom "
        << report.curl.bottom << " mm";
    throw NumericalError(msg.str());
  }

  report.seconds = elapsed();
  return report;
}

nlohmann::json freeRelaxationToJson(const FreeRelaxation& r) {
  return nlohmann::json{
      {"method", "physical"},
      {"boundary", "free"},
      {"courses", r.courses},
      {"wales", r.wales},
      {"bending_energy", r.bendingEnergy},
      {"contact_energy", r.contactEnergy},
      {"length_energy", r.lengthEnergy},
      {"selvedge_energy", r.selvedgeEnergy},
      {"friction", r.friction},
      {"friction_energy", r.frictionEnergy},
      {"friction_pairs", r.frictionPairs},
      {"gradient_rms", r.gradientRms},
      {"gradient_rms_before", r.gradientRmsBefore},
      {"gradient_tolerance", r.gradientTolerance},
      {"stopping_rule", "RMS gradient per variable at most gradient_tolerance, every cell within 0.2 % "
                        "of its length, the clearance within 2 % of the yarn diameter"},
      {"variables", r.variables},
      {"iterations", r.iterations},
      {"newton_iterations", r.newtonIterations},
      {"rounds", r.rounds},
      {"seconds", r.seconds},
      {"converged", r.converged},
      {"clearance_mm", r.clearance},
      {"max_stretch", r.maxStretch},
      {"stitch_length_mm", r.stitchLength},
      {"yarn_diameter_mm", r.yarnDiameter},
      {"course_spacing_mm", r.courseSpacing},
      {"loop_width_mm", r.loopWidth},
      {"width_mm", r.width},
      {"height_mm", r.height},
      {"curl",
       {{"side_mm", r.curl.side},
        {"top_mm", r.curl.top},
        {"bottom_mm", r.curl.bottom},
        {"side_curvature_per_mm", r.curl.sideCurvature},
        {"top_curvature_per_mm", r.curl.topCurvature},
        {"bottom_curvature_per_mm", r.curl.bottomCurvature}}},
      {"repeat", physicalRelaxationToJson(r.repeat)}};
}

}  // namespace knitsim
