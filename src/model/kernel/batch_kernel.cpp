// The lane-wise kernel of batch_kernel.hpp, compiled once per instruction set by Highway's foreach_target and
// dispatched at run time (HWY_DYNAMIC_DISPATCH). Each function mirrors the scalar model operation for
// operation (geometry.hpp, steady_state.hpp, stress.hpp, Eigen's computeDirect, payload.cpp) so that a lane
// agrees with the scalar reference to rounding; this file is compiled without FMA contraction for the same
// reason. A lane whose answer could differ from the scalar one (a domain edge, a sign within rounding of
// zero, a non-finite value, a non-convex margin) is marked undecided and the scalar path takes the design.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "model/kernel/batch_kernel.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/contrib/math/math-inl.h>
#include <hwy/highway.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "model/kernel/batch_kernel.hpp"

HWY_BEFORE_NAMESPACE();
namespace screwprop::kernel {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;
using M = hn::Mask<D>;

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.81;  // kGravity (parameters.hpp)
constexpr double kInf = std::numeric_limits<double>::infinity();
// payload.cpp: the root tolerance's floor [kg], the iteration cap and the bracket's "unbounded" top.
constexpr double kFloor = 1e-12;
constexpr int kCap = 400;
// Relative bands inside which a sign or a domain test could round the other way in the scalar code.
constexpr double kSignBand = 1e-11;
// Rounding error of a margin evaluation, in units of its terms (8 ulps).
constexpr double kNoise = 8 * 2.220446049250313e-16;

HWY_INLINE M Finite(D d, V x) { return hn::Lt(hn::Abs(x), hn::Set(d, kInf)); }

// atan2(y, x) for y >= 0, as Eigen's computeRoots calls it (theta in [0, pi]).
HWY_INLINE V Atan2Upper(D d, V y, V x) {
  const V ax = hn::Abs(x);
  const M y_small = hn::Le(y, ax);
  const V num = hn::IfThenElse(y_small, y, ax), den = hn::IfThenElse(y_small, ax, y);
  // num / den is in [0, 1]: Atan's polynomial itself (Atan adds a reciprocal for |x| > 1, a division)
  const V t = hn::impl::AtanImpl<double>().AtanPoly(
      d, hn::IfThenElse(hn::Gt(den, hn::Zero(d)), hn::Div(num, den), hn::Zero(d)));
  V a = hn::IfThenElse(y_small, t, hn::Sub(hn::Set(d, kPi / 2), t));
  a = hn::IfThenElse(hn::Lt(x, hn::Zero(d)), hn::Sub(hn::Set(d, kPi), a), a);
  return a;
}

struct Segment {
  V area, alpha, terms;  // terms: |R^2 alpha| + |d half_chord|, the size of the cancellation
};

// segment_area of geometry.hpp.
HWY_INLINE Segment SegmentArea(D d, V R, V depth) {
  const V ratio = hn::Div(depth, R);
  const V one = hn::Set(d, 1.0);
  V alpha = hn::Acos(d, hn::Min(hn::Max(ratio, hn::Neg(one)), one));
  alpha = hn::IfThenElse(hn::Ge(ratio, one), hn::Zero(d), alpha);
  alpha = hn::IfThenElse(hn::Le(ratio, hn::Neg(one)), hn::Set(d, kPi), alpha);
  const V RR = hn::Mul(R, R);
  const V chord2 = hn::Sub(RR, hn::Mul(depth, depth));
  const V half_chord = hn::IfThenElseZero(hn::Gt(chord2, hn::Zero(d)), hn::Sqrt(hn::Max(chord2, hn::Zero(d))));
  const V first = hn::Mul(RR, alpha), second = hn::Mul(depth, half_chord);
  return {hn::Sub(first, second), alpha, hn::Add(hn::Abs(first), hn::Abs(second))};
}

// The lowest and highest eigenvalue of the symmetric tensor
//   [m00 0 m02; 0 0 m12; m02 m12 m22]  (eq 60's pattern)
// by Eigen's computeDirect (SelfAdjointEigenSolver.h), operation for operation; the terms in m(1,0) = 0 that
// it adds are exact zeros and left out.
// What the eigenvalues' sensitivity (`spread` below) is made of, kept so that it can be worked out later
// for the one point where it is read.
struct EigenAux {
  V q, a_over_3, rho, scale;
};

// The closed form loses digits as two eigenvalues meet: q = a^3 - b^2 cancels, and theta moves by about
// eps a^1.5 / sqrt(q). The spread is that sensitivity in units of eps (of the unscaled tensor).
HWY_INLINE V SpreadOf(D d, const EigenAux& x) {
  const V sq = hn::Sqrt(x.q);
  const V a15 = hn::Mul(x.a_over_3, x.rho);
  return hn::Mul(x.scale, hn::Add(hn::Set(d, 4.0), hn::IfThenElse(hn::Gt(sq, hn::Zero(d)), hn::Div(a15, sq),
                                                                  hn::Set(d, kInf))));
}

// cos and sin of theta / 3 (`x` in [0, pi / 3]: theta = atan2(.) is in [0, pi]) as Highway's Cos and Sin
// give them, bit for bit, without the range reduction that an argument in [0, pi / 2) does not need: there
// Sin's quadrant q is 0 (its reduction adds 0 q pi and flips no sign) and Cos's is 1 (its reduction adds the
// four parts of -pi / 2 once each, MulAdd(1, part, x) being x + part, and flips the sign). What is left is
// the shared polynomial, called as Cos and Sin call it.
HWY_INLINE void CosSinThird(D d, V x, V& cos_x, V& sin_x) {
  hn::impl::CosSinImpl<double> impl;
  V r = hn::Add(x, hn::Set(d, -0.5 * 3.1415926218032836914));  // CosReduce's kHalfPiPart0d..3d
  r = hn::Add(r, hn::Set(d, -0.5 * 3.1786509424591713469e-8));
  r = hn::Add(r, hn::Set(d, -0.5 * 1.2246467864107188502e-16));
  r = hn::Add(r, hn::Set(d, -0.5 * 1.2736634327021899816e-24));
  cos_x = impl.Poly(d, hn::Xor(r, hn::Set(d, -0.0)));  // CosSignFromQuadrant(1): -0.0
  sin_x = impl.Poly(d, x);
}

HWY_INLINE void Eigen3(D d, V m00, V m02, V m12, V m22, V& lmin, V& lmax, V* spread = nullptr,
                       EigenAux* aux = nullptr) {
  const V zero = hn::Zero(d);
  const V shift = hn::Mul(hn::Add(m00, m22), hn::Set(d, 1.0 / 3.0));  // trace / 3 (m11 = 0), an ulp apart
  V a00 = hn::Sub(m00, shift), a11 = hn::Neg(shift), a22 = hn::Sub(m22, shift), a20 = m02, a21 = m12;
  const V scale = hn::Max(hn::Max(hn::Max(hn::Abs(a00), hn::Abs(a11)), hn::Max(hn::Abs(a22), hn::Abs(a20))),
                          hn::Abs(a21));
  // Eigen divides by the largest entry; the kernel scales by the power of two at or below it instead, which
  // is exact (no division, and the scale and its inverse multiply without rounding). Entries then lie
  // within [-2, 2] rather than [-1, 1]: the same rounding in relative terms, an ulp or so from Eigen's.
  // Scaling by a power of two is exact, and so is every operation below on the scaled entries: each sum
  // adds terms of one degree in the entries, and sqrt halves an even power. Without over- or underflow the
  // scaled form thus gives the unscaled form's bits (times that power). With every lane's scale in
  // [1, 2^160] the unscaled form cannot overflow (q ~ scale^6 < 2^970), and it underflows only where the
  // scaled one does too (a cancellation to below 2^-1022 of the scaled terms: a lane the noise bands leave
  // to the scalar path). Such a vector skips the scaling: the same bits, fewer operations.
  const bool scaled = !hn::AllTrue(d, hn::And(hn::Ge(scale, hn::Set(d, 1.0)), hn::Le(scale, hn::Set(d, 0x1p160))));
  V pow2 = hn::Set(d, 1.0);
  if (scaled) {
    const hn::RebindToUnsigned<D> du;
    const auto kExponent = hn::Set(du, 0x7FF0000000000000ull);
    const auto e = hn::And(hn::BitCast(du, scale), kExponent);
    // normal scales whose inverse power of two is normal too; any other (0, subnormal, huge, inf, NaN) divides
    const M normal = hn::And(hn::Gt(scale, zero), hn::RebindMask(d, hn::And(hn::Ne(e, hn::Zero(du)),
                                                                             hn::Lt(e, hn::Set(du, 0x7FD0000000000000ull)))));
    pow2 = hn::BitCast(d, e);
    V inv = hn::BitCast(d, hn::Sub(hn::Set(du, 0x7FE0000000000000ull), e));  // 2^-k for scale's 2^k
    if (!hn::AllTrue(d, normal)) {
      const M positive = hn::Gt(scale, zero);
      pow2 = hn::IfThenElse(normal, pow2, hn::IfThenElse(positive, scale, hn::Set(d, 1.0)));
      inv = hn::IfThenElse(normal, inv, hn::Div(hn::Set(d, 1.0), pow2));
    }
    a00 = hn::Mul(a00, inv);
    a11 = hn::Mul(a11, inv);
    a22 = hn::Mul(a22, inv);
    a20 = hn::Mul(a20, inv);
    a21 = hn::Mul(a21, inv);
  }
  // computeRoots
  const V inv3 = hn::Set(d, 1.0 / 3.0);
  const V sqrt3 = hn::Set(d, std::sqrt(3.0));
  const V c0 = hn::Sub(hn::Sub(hn::Mul(hn::Mul(a00, a11), a22), hn::Mul(hn::Mul(a00, a21), a21)),
                       hn::Mul(hn::Mul(a11, a20), a20));
  const V c1 = hn::Sub(hn::Add(hn::Sub(hn::Add(hn::Mul(a00, a11), hn::Mul(a00, a22)), hn::Mul(a20, a20)),
                               hn::Mul(a11, a22)),
                       hn::Mul(a21, a21));
  const V c2 = hn::Add(hn::Add(a00, a11), a22);
  const V c2_over_3 = hn::Mul(c2, inv3);
  V a_over_3 = hn::Mul(hn::Sub(hn::Mul(c2, c2_over_3), c1), inv3);
  a_over_3 = hn::IfThenElse(hn::Lt(a_over_3, zero), zero, a_over_3);
  const V half_b = hn::Mul(
      hn::Set(d, 0.5),
      hn::Add(c0, hn::Mul(c2_over_3, hn::Sub(hn::Mul(hn::Mul(hn::Set(d, 2.0), c2_over_3), c2_over_3), c1))));
  V q = hn::Sub(hn::Mul(hn::Mul(a_over_3, a_over_3), a_over_3), hn::Mul(half_b, half_b));
  q = hn::IfThenElse(hn::Lt(q, zero), zero, q);
  const V rho = hn::Sqrt(a_over_3);
  const V theta = hn::Mul(Atan2Upper(d, hn::Sqrt(q), half_b), inv3);
  V cos_theta, sin_theta;
  CosSinThird(d, theta, cos_theta, sin_theta);
  const V r0 = hn::Sub(c2_over_3, hn::Mul(rho, hn::Add(cos_theta, hn::Mul(sqrt3, sin_theta))));
  const V r2 = hn::Add(c2_over_3, hn::Mul(hn::Mul(hn::Set(d, 2.0), rho), cos_theta));
  lmin = hn::Add(scaled ? hn::Mul(r0, pow2) : r0, shift);
  lmax = hn::Add(scaled ? hn::Mul(r2, pow2) : r2, shift);
  if (aux) *aux = {q, a_over_3, rho, scale};
  if (spread) *spread = SpreadOf(d, {q, a_over_3, rho, scale});
}

// Input k at designs [i, i + lanes): an input that holds one value for the call (Options::uniform) is read
// once, from element 0 (design_batch.cpp writes only that one).
HWY_INLINE V Load(D d, const Options& opt, const double* const* in, int k, std::size_t i) {
  return (opt.uniform >> k & 1u) ? hn::Set(d, in[k][0]) : hn::LoadU(d, in[k] + i);
}

// Everything of one design that does not depend on the payload, and whether the lane may be decided here.
struct Design {
  M ok;  // false: the scalar path decides this lane
  V mass_drive, sin_phi, cos_phi, share_blade, share_top, elements, area_wall, element_mass;
  V normal_per_load;  // eq 51's N / W = mu1 sin(phi) / (cos(phi) - mu1 sin(phi))
  V mu1, mu2, intercept, slope, radius;
  V inv_share_blade, inv_share_top, inv_elements, inv_area_wall;
};

// Terms of inputs that hold one value for the whole call (Options::uniform), worked out once per call by the
// same operations a lane would do, so the lanes' values are the same bits: a sweep over D and h has one pitch
// angle and one friction angle, and their sines, cosines and tangents are not recomputed per lane.
struct Uniform {
  bool pitch = false;     // fixed_angle with one pitch angle
  bool friction = false;  // one friction angle
  bool normal = false;     // and one mu1: eq 51's N / W is one number too
  V sin_phi, cos_phi, tan_phi, sin_f, cos_f, tan_f, normal_per_load;
};

HWY_INLINE Uniform MakeUniform(D d, const Options& opt, const double* const* in) {
  Uniform u;
  u.pitch = opt.fixed_angle && (opt.uniform >> kPitch & 1u);
  u.friction = (opt.uniform >> kFrictionAngle & 1u) != 0;
  if (u.pitch) {
    const V pitch = hn::Set(d, in[kPitch][0]);
    u.sin_phi = hn::Sin(d, pitch);
    u.cos_phi = hn::Cos(d, pitch);
    u.tan_phi = hn::Div(u.sin_phi, u.cos_phi);
    u.normal = (opt.uniform >> kMuDrive & 1u) != 0;
    if (u.normal) {
      const V mu1 = hn::Set(d, in[kMuDrive][0]);
      u.normal_per_load = hn::Div(hn::Mul(mu1, u.sin_phi), hn::Sub(u.cos_phi, hn::Mul(mu1, u.sin_phi)));
    }
  }
  if (u.friction) {
    const V phi_f = hn::Set(d, in[kFrictionAngle][0]);
    u.sin_f = hn::Sin(d, phi_f);
    u.cos_f = hn::Cos(d, phi_f);
    u.tan_f = hn::Div(u.sin_f, u.cos_f);
  }
  return u;
}

HWY_INLINE Design Prepare(D d, const Options& opt, const Uniform& u, const double* const* in, std::size_t i) {
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), two = hn::Set(d, 2.0);
  const V D_ = Load(d, opt, in, kBallastDiameter, i), h = Load(d, opt, in, kBladeHeight, i), pitch = Load(d, opt, in, kPitch, i);
  const V L = Load(d, opt, in, kLength, i), s = Load(d, opt, in, kSinkage, i);
  Design g;
  g.mu1 = Load(d, opt, in, kMuDrive, i);
  g.mu2 = Load(d, opt, in, kMuSubstrate, i);
  // geometry_problem (geometry.cpp): any lane outside the domain goes to the scalar path for its message.
  auto positive = [&](V x) { return hn::And(hn::Gt(x, zero), Finite(d, x)); };
  M ok = hn::And(hn::And(positive(D_), positive(h)), hn::And(positive(L), positive(s)));
  if (opt.fixed_angle)
    ok = hn::And(ok, hn::And(hn::Gt(pitch, zero), hn::Lt(pitch, hn::Set(d, kPi / 2))));
  else
    ok = hn::And(ok, positive(pitch));
  const V Rb = hn::Mul(D_, hn::Set(d, 0.5));  // D / 2 exactly
  const V r = hn::Add(Rb, h);  // tip_radius: D / 2 + h
  if (!opt.ballast_reference) ok = hn::And(ok, hn::Lt(h, s));
  const V depth = hn::Sub(opt.ballast_reference ? Rb : r, s);
  ok = hn::And(ok, hn::Gt(depth, hn::Neg(Rb)));
  // compute_geometry (geometry.hpp)
  const V two_pi_r = hn::Mul(hn::Set(d, 2.0 * kPi), r);
  V phi, P, tan_phi;
  if (opt.fixed_angle) {
    phi = pitch;
    if (u.pitch) {
      g.sin_phi = u.sin_phi;
      g.cos_phi = u.cos_phi;
      tan_phi = u.tan_phi;
    } else {
      g.sin_phi = hn::Sin(d, phi);
      g.cos_phi = hn::Cos(d, phi);
      tan_phi = hn::Div(g.sin_phi, g.cos_phi);
    }
    P = hn::Mul(two_pi_r, tan_phi);  // 2 pi r tan(phi)
  } else {
    P = pitch;
    phi = hn::Atan(d, hn::Div(pitch, two_pi_r));  // atan2(P, 2 pi r), both positive
    // checked_geometry's (0, 90) deg test, with a band for the two atans' rounding
    ok = hn::And(ok, hn::And(hn::Gt(phi, hn::Set(d, 1e-9)), hn::Lt(phi, hn::Set(d, kPi / 2 - 1e-9))));
    g.sin_phi = hn::Sin(d, phi);
    g.cos_phi = hn::Cos(d, phi);
    tan_phi = hn::Div(g.sin_phi, g.cos_phi);
  }
  g.radius = r;
  // self_locking: mu1 tan(phi) >= 1, decided here only away from 1
  const V lock = hn::Mul(g.mu1, tan_phi);
  ok = hn::And(ok, hn::Lt(lock, hn::Set(d, 1.0 - 1e-9)));
  const Segment tip = SegmentArea(d, r, depth), ballast = SegmentArea(d, Rb, depth);
  const V area_blade = hn::Sub(tip.area, ballast.area);
  const V area_ballast = hn::Mul(hn::Mul(hn::Mul(two, ballast.alpha), Rb), P);
  g.area_wall = hn::Mul(hn::Mul(hn::Mul(two, tip.alpha), r), P);
  const V volume = hn::Mul(area_blade, P);
  g.elements = opt.distributed ? hn::Div(L, P) : one;
  // "no substrate element": decided here only when the blade area is not a cancellation of its terms
  const V terms = hn::Add(tip.terms, ballast.terms);
  ok = hn::And(ok, hn::Gt(area_blade, hn::Mul(hn::Set(d, 1e-3), terms)));
  ok = hn::And(ok, hn::And(hn::Gt(area_ballast, zero), hn::Gt(g.area_wall, zero)));
  ok = hn::And(ok, hn::Gt(g.elements, zero));
  // drive_mass (geometry.hpp)
  if (opt.shell_mass) {
    const V two_pi_rb = hn::Mul(hn::Set(d, 2.0 * kPi), Rb);
    const V shell = hn::Mul(hn::Add(hn::Mul(two_pi_rb, L), hn::Mul(two_pi_rb, Rb)), Load(d, opt, in, kShellThickness, i));
    const V c = hn::Div(P, hn::Set(d, 2.0 * kPi));
    const V cc = hn::Mul(c, c);
    auto F = [&](V rho) {
      const V q = hn::Sqrt(hn::Add(hn::Mul(rho, rho), cc));
      return hn::Add(hn::Mul(rho, q), hn::Mul(cc, hn::Log(d, hn::Add(rho, q))));
    };
    const V turn = hn::Mul(hn::Set(d, kPi), hn::Sub(F(r), F(Rb)));
    const V blade = hn::Mul(hn::Mul(hn::Div(L, P), turn), Load(d, opt, in, kBladeThickness, i));
    g.mass_drive = hn::Add(Load(d, opt, in, kFittingsMass, i), hn::Mul(Load(d, opt, in, kMaterialDensity, i), hn::Add(shell, blade)));
  } else {
    g.mass_drive = Load(d, opt, in, kDriveMass, i);
  }
  g.normal_per_load = u.normal ? u.normal_per_load
                               : hn::Div(hn::Mul(g.mu1, g.sin_phi), hn::Sub(g.cos_phi, hn::Mul(g.mu1, g.sin_phi)));
  g.share_blade = hn::Mul(g.elements, area_blade);
  g.share_top = hn::Mul(g.elements, area_ballast);
  g.element_mass = hn::Mul(Load(d, opt, in, kDensity, i), volume);
  // Two divisions for four reciprocals: 1 / (x y) times y is 1 / x (an ulp or two from the scalar's
  // division). A product outside [1e-280, 1e280] could over- or underflow: the scalar path takes the lane.
  const V pair_a = hn::Mul(g.share_blade, g.share_top), pair_b = hn::Mul(g.elements, g.area_wall);
  const V lo_pair = hn::Set(d, 1e-280), hi_pair = hn::Set(d, 1e280);
  ok = hn::And(ok, hn::And(hn::And(hn::Gt(pair_a, lo_pair), hn::Lt(pair_a, hi_pair)),
                           hn::And(hn::Gt(pair_b, lo_pair), hn::Lt(pair_b, hi_pair))));
  const V inv_a = hn::Div(one, pair_a), inv_b = hn::Div(one, pair_b);
  g.inv_share_blade = hn::Mul(g.share_top, inv_a);
  g.inv_share_top = hn::Mul(g.share_blade, inv_a);
  g.inv_elements = hn::Mul(g.area_wall, inv_b);
  g.inv_area_wall = hn::Mul(g.elements, inv_b);
  // strength_line (stress.hpp)
  const V c = Load(d, opt, in, kCohesion, i);
  V sin_f, cos_f;
  if (u.friction) {
    sin_f = u.sin_f;
    cos_f = u.cos_f;
  } else {
    const V phi_f = Load(d, opt, in, kFrictionAngle, i);
    sin_f = hn::Sin(d, phi_f);
    cos_f = hn::Cos(d, phi_f);
  }
  if (opt.paper_criterion) {
    g.intercept = c;
    g.slope = u.friction ? u.tan_f : hn::Div(sin_f, cos_f);
    // convexity (payload.cpp margin_form): b = (1 - k) / 2 >= 0, decided here only away from 45 deg
    ok = hn::And(ok, hn::Lt(g.slope, hn::Set(d, 1.0 - 1e-9)));
  } else {
    g.intercept = hn::Mul(c, cos_f);
    g.slope = sin_f;
  }
  ok = hn::And(ok, Finite(d, g.mass_drive));
  g.ok = ok;
  return g;
}

struct Tensor {
  V m00, m02, m12, m22;
  V normal_force;  // eq 51's N
};

// element_stresses (stress.hpp) at drive load W with N from eq 51 (steady_normal_force).
HWY_INLINE Tensor TensorAtLoad(D d, const Design& g, V W) {
  const V half = hn::Set(d, 0.5);
  // The divisions by per-design areas are products with their reciprocals (an ulp from the scalar's).
  // N = W mu1 sin(phi) / den: the per-design factor once (a few ulps from the scalar's order)
  const V N = hn::Mul(W, g.normal_per_load);
  const V sigma_blade = hn::Mul(N, g.inv_share_blade);
  const V tau_blade = hn::Mul(hn::Mul(g.mu1, N), g.inv_share_blade);
  const V sigma_ballast = hn::Mul(W, g.inv_share_top);
  const V tau_ballast = hn::Mul(hn::Mul(g.mu1, W), g.inv_share_top);
  const V wall_force = hn::Add(hn::Mul(W, g.inv_elements), hn::Mul(g.element_mass, hn::Set(d, kG)));
  const V sigma_wall = hn::Mul(wall_force, g.inv_area_wall);
  const V tau_wall = hn::Mul(g.mu2, sigma_wall);
  const V sigma_gw = hn::Mul(hn::Add(sigma_ballast, sigma_wall), half);  // (a + b) / 2 exactly
  const V tau_1w = hn::Mul(hn::Add(tau_ballast, tau_wall), half);
  return {hn::Neg(sigma_blade), tau_1w, tau_blade, hn::Neg(sigma_gw), N};
}

// drive_load(rover_mass(payload, m_HD)) = (m_cc + 2 m_HD) g / 2
HWY_INLINE V DriveLoad(D d, const Design& g, V payload) {
  // (x / 2 and x * 0.5 round alike)
  return hn::Mul(hn::Mul(hn::Add(payload, hn::Mul(hn::Set(d, 2.0), g.mass_drive)), hn::Set(d, kG)), hn::Set(d, 0.5));
}

struct Margin {
  V value, tau_max, sigma_ms, strength, terms;
  V noise;  // the rounding error the margin may carry [Pa]
};

// safety_margin with SF = 1 (stress.hpp): (l3 - l1)/2 - (intercept - slope (l3 + l1)/2).
HWY_INLINE Margin MarginOf(D d, const Design& g, V lmin, V lmax, V spread) {
  const V half = hn::Set(d, 0.5);  // x / 2 and x * 0.5 round alike
  Margin m;
  m.tau_max = hn::Mul(hn::Sub(lmax, lmin), half);
  m.sigma_ms = hn::Mul(hn::Add(lmax, lmin), half);
  const V lost = hn::Mul(m.sigma_ms, g.slope);
  m.strength = hn::Sub(g.intercept, lost);
  m.value = hn::Sub(hn::Mul(hn::Set(d, 1.0), m.tau_max), m.strength);
  // The size of what the margin is a difference of: its rounding error is a few ulps of this.
  m.terms = hn::Add(hn::Add(hn::Add(hn::Abs(m.tau_max), hn::Abs(g.intercept)), hn::Abs(lost)),
                    hn::Add(hn::Abs(lmin), hn::Abs(lmax)));
  m.noise = hn::Mul(hn::Set(d, kNoise), hn::Add(m.terms, hn::Mul(hn::Add(hn::Set(d, 1.0), hn::Abs(g.slope)), spread)));
  return m;
}

// The margin at a payload and what its spread is made of (the noise itself is left out: see Held).
HWY_INLINE Margin MarginAtPayload(D d, const Design& g, V payload, EigenAux& aux) {
  const Tensor t = TensorAtLoad(d, g, DriveLoad(d, g, payload));
  V lmin, lmax;
  Eigen3(d, t.m00, t.m02, t.m12, t.m22, lmin, lmax, nullptr, &aux);
  return MarginOf(d, g, lmin, lmax, hn::Zero(d));
}

// The search's holding end as evaluated, so that the answer's U and noise need no evaluation more: they
// are the same bits MarginAtPayload<true> gives at that payload.
struct Held {
  V tau_max, strength, sigma_ms, terms;
  EigenAux aux;
};
HWY_INLINE Held HeldOf(const Margin& m, const EigenAux& aux) { return {m.tau_max, m.strength, m.sigma_ms, m.terms, aux}; }
HWY_INLINE EigenAux Select(M take, const EigenAux& x, const EigenAux& y) {
  return {hn::IfThenElse(take, x.q, y.q), hn::IfThenElse(take, x.a_over_3, y.a_over_3),
          hn::IfThenElse(take, x.rho, y.rho), hn::IfThenElse(take, x.scale, y.scale)};
}
HWY_INLINE Held Select(M take, const Held& x, const Held& y) {
  return {hn::IfThenElse(take, x.tau_max, y.tau_max), hn::IfThenElse(take, x.strength, y.strength),
          hn::IfThenElse(take, x.sigma_ms, y.sigma_ms), hn::IfThenElse(take, x.terms, y.terms),
          Select(take, x.aux, y.aux)};
}

// utilization (stress.cpp): tau_max / strength, +inf when the strength is not positive.
HWY_INLINE V Utilization(D d, const Margin& m) {
  return hn::IfThenElse(hn::Le(m.strength, hn::Zero(d)), hn::Set(d, kInf), hn::Div(m.tau_max, m.strength));
}

// The strength is a difference: U is decided here only when it does not cancel.
HWY_INLINE M StrengthWellConditioned(D d, const Design& g, const Margin& m) {
  const V size = hn::Add(hn::Abs(g.intercept), hn::Abs(hn::Mul(m.sigma_ms, g.slope)));
  return hn::Gt(hn::Abs(m.strength), hn::Mul(hn::Set(d, 1e-3), size));
}

void PayloadKernel(const Options& opt, const double* const* in, std::size_t n, const PayloadLanes& out) {
  const D d;
  const std::size_t N = hn::Lanes(d);
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), half = hn::Set(d, 0.5);
  const V band = hn::Set(d, kSignBand);
  const Uniform uni = MakeUniform(d, opt, in);
  for (std::size_t i = 0; i < n; i += N) {
    const Design g = Prepare(d, opt, uni, in, i);
    M undecided = hn::Not(g.ok);
    V evaluations = hn::Set(d, 3.0);
    // element_payload_limit (payload.cpp): the margin along the payload, its asymptotic slope from the
    // tensor's slope per kg, infeasible when it fails empty.
    const V W0 = DriveLoad(d, g, zero), W1 = DriveLoad(d, g, one);
    const Tensor t0 = TensorAtLoad(d, g, W0), t1 = TensorAtLoad(d, g, W1);
    V smin, smax;
    Eigen3(d, hn::Sub(t1.m00, t0.m00), hn::Sub(t1.m02, t0.m02), hn::Sub(t1.m12, t0.m12), hn::Sub(t1.m22, t0.m22), smin,
           smax);
    const V form_a = hn::Mul(hn::Add(one, g.slope), half);  // (1 + k) / 2 exactly
    const V form_b = hn::Mul(hn::Sub(one, g.slope), half);
    const V slope_margin = hn::Sub(hn::Mul(form_a, smax), hn::Mul(form_b, smin));
    const V slope_size = hn::Add(hn::Abs(hn::Mul(form_a, smax)), hn::Abs(hn::Mul(form_b, smin)));
    V l0min, l0max, spread0;
    EigenAux aux0;
    Eigen3(d, t0.m00, t0.m02, t0.m12, t0.m22, l0min, l0max, &spread0, &aux0);
    const Margin f0 = MarginOf(d, g, l0min, l0max, spread0);
    undecided = hn::Or(undecided, hn::Not(Finite(d, f0.value)));
    undecided = hn::Or(undecided, hn::Le(hn::Abs(f0.value), hn::Max(hn::Mul(band, f0.terms), hn::Mul(hn::Set(d, 4.0), f0.noise))));
    const M infeasible = hn::AndNot(undecided, hn::Ge(f0.value, zero));
    undecided = hn::Or(undecided, hn::AndNot(infeasible, hn::Not(Finite(d, slope_margin))));
    undecided = hn::Or(undecided, hn::AndNot(infeasible, hn::Le(hn::Abs(slope_margin), hn::Mul(band, slope_size))));
    M unbounded = hn::AndNot(hn::Or(undecided, infeasible), hn::Le(slope_margin, zero));
    // Lanes still searching: bracket by x4 from 1 kg (payload.cpp first_failure).
    M active = hn::Not(hn::Or(hn::Or(undecided, infeasible), unbounded));
    // The scalar search starts from 1 kg; any bracket gives the same root to the tolerance, so the kernel
    // starts from a lower bound: a convex margin rises no faster than its asymptotic slope s, so
    // f(m) <= f(0) + s m < 0 below m0 = -f(0) / s. Just under m0 (0.999 m0) the margin holds; 1.25 x that is
    // the first trial for the failing end. If rounding made f(0.999 m0) fail, [0, 0.999 m0] is the bracket.
    const V m0 = hn::Mul(hn::Set(d, 0.999), hn::Div(hn::Neg(f0.value), hn::IfThenElse(active, slope_margin, one)));
    const V start = hn::IfThenElse(hn::And(active, hn::And(Finite(d, m0), hn::Gt(m0, zero))), m0, zero);
    EigenAux aux_s, aux_h;
    const Margin fs = MarginAtPayload(d, g, start, aux_s);
    const M start_holds = hn::And(hn::Gt(start, zero), hn::Lt(fs.value, zero));
    V lo = hn::IfThenElse(start_holds, start, zero);
    V flo = hn::IfThenElse(start_holds, fs.value, f0.value);
    V hi = hn::IfThenElse(start_holds, hn::Mul(start, hn::Set(d, 1.25)), hn::IfThenElse(hn::Gt(start, zero), start, one));
    Held held = Select(start_holds, HeldOf(fs, aux_s), HeldOf(f0, aux0));
    Margin fh = MarginAtPayload(d, g, hi, aux_h);
    fh.value = hn::IfThenElse(hn::AndNot(start_holds, hn::Gt(start, zero)), fs.value, fh.value);
    evaluations = hn::Add(evaluations, hn::IfThenElseZero(active, hn::Set(d, 2.0)));
    undecided = hn::Or(undecided, hn::And(active, hn::Not(Finite(d, fs.value))));
    // Near 1e15 kg the scalar search says unbounded: the scalar path decides there.
    undecided = hn::Or(undecided, hn::And(active, hn::Gt(hi, hn::Set(d, 1e14))));
    active = hn::AndNot(undecided, active);
    for (int it = 0;; ++it) {
      undecided = hn::Or(undecided, hn::And(active, hn::Not(Finite(d, fh.value))));
      active = hn::AndNot(undecided, active);
      const M grow = hn::And(active, hn::Lt(fh.value, zero));
      if (hn::AllFalse(d, grow)) break;
      lo = hn::IfThenElse(grow, hi, lo);
      flo = hn::IfThenElse(grow, fh.value, flo);
      held = Select(grow, HeldOf(fh, aux_h), held);
      hi = hn::IfThenElse(grow, hn::Mul(hi, hn::Set(d, 4.0)), hi);
      // Above 1e15 kg the scalar search says unbounded; near it, the scalar path decides.
      const M top = hn::And(grow, hn::Gt(hi, hn::Set(d, 1e14)));
      undecided = hn::Or(undecided, top);
      active = hn::AndNot(top, active);
      EigenAux aux_f;
      const Margin f = MarginAtPayload(d, g, hi, aux_f);
      const M grown = hn::AndNot(top, grow);
      evaluations = hn::Add(evaluations, hn::IfThenElseZero(grown, one));
      fh.value = hn::IfThenElse(grown, f.value, fh.value);
      fh.tau_max = hn::IfThenElse(grown, f.tau_max, fh.tau_max);
      fh.strength = hn::IfThenElse(grown, f.strength, fh.strength);
      fh.sigma_ms = hn::IfThenElse(grown, f.sigma_ms, fh.sigma_ms);
      fh.terms = hn::IfThenElse(grown, f.terms, fh.terms);
      aux_h = Select(grown, aux_f, aux_h);
      if (it > kCap) {
        undecided = hn::Or(undecided, active);
        active = hn::And(active, hn::Not(active));
      }
    }
    // Root of the margin in [lo, hi], flo < 0 <= fhi: Anderson-Bjorck regula falsi, a bisection whenever
    // the bracket has not halved in three steps, and steps pushed half a tolerance inside the ends so the
    // bracket closes to TOMS 748's tolerance |hi - lo| <= max(1e-12 kg, 4e-16 hi). lo always fails-free
    // (f < 0), so it is the answer, like the scalar search's step back to the failing-free side.
    V a = lo, fa = flo, b = hi, fb = fh.value;
    V side = zero;  // +1: the last step moved b, -1: it moved a
    V width_ref = hn::Sub(b, a);
    const V floor = hn::Set(d, kFloor), rel = hn::Set(d, 4e-16);
    for (int it = 0;; ++it) {
      const V tol = hn::Max(floor, hn::Mul(rel, hn::Abs(b)));
      active = hn::AndNot(hn::Le(hn::Sub(b, a), tol), active);
      if (hn::AllFalse(d, active)) break;
      if (it >= kCap) {
        undecided = hn::Or(undecided, active);
        break;
      }
      const V w = hn::Sub(b, a);
      V x = hn::Sub(a, hn::Mul(fa, hn::Div(w, hn::Sub(fb, fa))));
      const bool check_width = it % 3 == 2;
      M bisect = hn::Not(hn::And(hn::Gt(x, a), hn::Lt(x, b)));
      if (check_width) {
        bisect = hn::Or(bisect, hn::Gt(w, hn::Mul(half, width_ref)));
        width_ref = w;
      }
      x = hn::IfThenElse(bisect, hn::Add(a, hn::Mul(half, w)), x);
      // When the estimate lands within 16 tol of the end that moved last, regula falsi creeps: step 0.45 tol
      // past the estimate instead, so that the next step from the other side closes the bracket to 0.9 tol
      // (the margin's rounding noise keeps plain regula falsi from closing it).
      const V near = hn::Mul(hn::Set(d, 16.0), tol), step = hn::Mul(hn::Set(d, 0.45), tol);
      const M near_a = hn::And(hn::Lt(side, zero), hn::Lt(hn::Sub(x, a), near));
      const M near_b = hn::And(hn::Gt(side, zero), hn::Lt(hn::Sub(b, x), near));
      x = hn::IfThenElse(near_a, hn::Add(x, step), x);
      x = hn::IfThenElse(near_b, hn::Sub(x, step), x);
      const V nudge = hn::Mul(half, tol);
      x = hn::Max(x, hn::Add(a, nudge));
      x = hn::Min(x, hn::Sub(b, nudge));
      EigenAux aux_f;
      const Margin f = MarginAtPayload(d, g, x, aux_f);
      evaluations = hn::Add(evaluations, hn::IfThenElseZero(active, one));
      undecided = hn::Or(undecided, hn::And(active, hn::Not(Finite(d, f.value))));
      active = hn::AndNot(undecided, active);
      const M fails = hn::And(active, hn::Ge(f.value, zero));
      const M holds = hn::AndNot(fails, active);
      // Anderson-Bjorck: when the same end moves twice, scale the other end's value down.
      const M again_b = hn::And(fails, hn::Gt(side, zero));
      const M again_a = hn::And(holds, hn::Lt(side, zero));
      // (one division: a lane scales at most one end, by 1 - f / f_end of the end that moved)
      V m = hn::Sub(one, hn::Div(f.value, hn::IfThenElse(fails, fb, fa)));
      m = hn::IfThenElse(hn::Gt(m, zero), m, half);
      fa = hn::IfThenElse(again_b, hn::Mul(fa, m), fa);
      fb = hn::IfThenElse(again_a, hn::Mul(fb, m), fb);
      b = hn::IfThenElse(fails, x, b);
      fb = hn::IfThenElse(fails, f.value, fb);
      a = hn::IfThenElse(holds, x, a);
      fa = hn::IfThenElse(holds, f.value, fa);
      held = Select(holds, HeldOf(f, aux_f), held);
      side = hn::IfThenElse(fails, one, hn::IfThenElse(holds, hn::Neg(one), side));
    }
    const M found = hn::Not(hn::Or(hn::Or(undecided, infeasible), unbounded));
    const V m_star = hn::IfThenElseZero(found, a);
    // The margin at m* = a as evaluated when a moved there, its noise worked out now (MarginOf's formula).
    Margin at;
    at.value = zero;
    at.tau_max = held.tau_max;
    at.strength = held.strength;
    at.sigma_ms = held.sigma_ms;
    at.terms = held.terms;
    at.noise = hn::Mul(hn::Set(d, kNoise),
                       hn::Add(held.terms, hn::Mul(hn::Add(hn::Set(d, 1.0), hn::Abs(g.slope)), SpreadOf(d, held.aux))));
    const V u = Utilization(d, at);
    undecided = hn::Or(undecided, hn::And(found, hn::Not(StrengthWellConditioned(d, g, at))));
    // Where rounding moves the root: a margin that rounds by kNoise ulps of its terms, over its slope at the
    // root (at least the secant slope -f(0) / m* of a convex margin). Roots that rounding could move by
    // more than a quarter of the agreement asked (1e-12 relative) are the scalar path's, and so are
    // utilisations whose strength is too small beside those terms.
    const V noise = at.noise;
    const V secant = hn::Div(hn::Neg(f0.value), hn::Max(m_star, hn::Set(d, 1e-300)));
    const V spread = hn::Div(noise, secant);
    const M root_ill = hn::Gt(spread, hn::Add(hn::Mul(hn::Set(d, 2.5e-13), m_star), hn::Set(d, 2.5e-13)));
    const M u_ill = hn::Gt(noise, hn::Mul(hn::Set(d, 2.5e-13), hn::Abs(at.strength)));
    undecided = hn::Or(undecided, hn::And(found, hn::Or(root_ill, u_ill)));
    V code = hn::IfThenElse(infeasible, hn::Set(d, kInfeasible), hn::Set(d, kOk));
    code = hn::IfThenElse(unbounded, hn::Set(d, kUnbounded), code);
    code = hn::IfThenElse(undecided, hn::Set(d, kUndecided), code);
    hn::StoreU(code, d, out.code + i);
    hn::StoreU(hn::IfThenElse(unbounded, hn::Set(d, kInf), m_star), d, out.max_payload + i);
    hn::StoreU(hn::IfThenElseZero(found, u), d, out.utilization + i);
    hn::StoreU(evaluations, d, out.evaluations + i);
  }
}

void CheckKernel(const Options& opt, const double* const* in, std::size_t n, const CheckLanes& out) {
  const D d;
  const std::size_t N = hn::Lanes(d);
  const Uniform uni = MakeUniform(d, opt, in);
  const V inv_sin_uniform = uni.pitch ? hn::Div(hn::Set(d, 1.0), uni.sin_phi) : hn::Zero(d);
  for (std::size_t i = 0; i < n; i += N) {
    const Design g = Prepare(d, opt, uni, in, i);
    M undecided = hn::Not(g.ok);
    const V W = DriveLoad(d, g, Load(d, opt, in, kPayload, i));
    const Tensor t = TensorAtLoad(d, g, W);
    V lmin, lmax, spread;
    Eigen3(d, t.m00, t.m02, t.m12, t.m22, lmin, lmax, &spread);
    const Margin m = MarginOf(d, g, lmin, lmax, spread);
    const V N_ = t.normal_force;
    const V inv_sin = uni.pitch ? inv_sin_uniform : hn::Div(hn::Set(d, 1.0), g.sin_phi);
    const V torque = hn::Mul(hn::Mul(g.radius, N_), inv_sin);  // eq 50: r N / sin(phi), an ulp apart
    undecided = hn::Or(undecided, hn::Not(hn::And(Finite(d, m.value), hn::And(Finite(d, torque), Finite(d, W)))));
    undecided = hn::Or(undecided, hn::Le(hn::Abs(m.value), hn::Max(hn::Mul(hn::Set(d, kSignBand), m.terms),
                                                                    hn::Mul(hn::Set(d, 4.0), m.noise))));
    undecided = hn::Or(undecided, hn::Not(StrengthWellConditioned(d, g, m)));
    // U = tau_max / strength to 1e-12: not where the strength is small beside the margin's rounding (the
    // strength carries the eigenvalues' rounding through sigma_ms; the payload search has the same rule)
    undecided = hn::Or(undecided, hn::Gt(m.noise, hn::Mul(hn::Set(d, 2.5e-13), hn::Abs(m.strength))));
    // the check's stresses to 1e-12 of their size: not where the eigenvalues' closed form loses digits
    undecided = hn::Or(undecided, hn::Gt(m.noise, hn::Mul(hn::Set(d, 2.5e-13), m.terms)));
    hn::StoreU(hn::IfThenElse(undecided, hn::Set(d, kUndecided), hn::Zero(d)), d, out.code + i);
    hn::StoreU(hn::IfThenElseZero(hn::Ge(m.value, hn::Zero(d)), hn::Set(d, 1.0)), d, out.fails + i);
    // (a null column is not asked for; the branches go the same way for the whole call)
    if (out.utilization) hn::StoreU(Utilization(d, m), d, out.utilization + i);
    if (out.tau_max) hn::StoreU(m.tau_max, d, out.tau_max + i);
    if (out.strength) hn::StoreU(m.strength, d, out.strength + i);
    if (out.sigma_at_max_shear) hn::StoreU(m.sigma_ms, d, out.sigma_at_max_shear + i);
    if (out.drive_mass) hn::StoreU(g.mass_drive, d, out.drive_mass + i);
    if (out.normal_force) hn::StoreU(N_, d, out.normal_force + i);
    if (out.motor_torque) hn::StoreU(torque, d, out.motor_torque + i);
  }
}

int64_t ThisTarget() { return HWY_TARGET; }

}  // namespace HWY_NAMESPACE
}  // namespace screwprop::kernel
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace screwprop::kernel {

HWY_EXPORT(PayloadKernel);
HWY_EXPORT(CheckKernel);
HWY_EXPORT(ThisTarget);

void payload_lanes(const Options& opt, const double* const* in, std::size_t n, const PayloadLanes& out) {
  HWY_DYNAMIC_DISPATCH(PayloadKernel)(opt, in, n, out);
}

void check_lanes(const Options& opt, const double* const* in, std::size_t n, const CheckLanes& out) {
  HWY_DYNAMIC_DISPATCH(CheckKernel)(opt, in, n, out);
}

const char* dispatch_target_name() { return hwy::TargetName(HWY_DYNAMIC_DISPATCH(ThisTarget)()); }

}  // namespace screwprop::kernel
#endif
