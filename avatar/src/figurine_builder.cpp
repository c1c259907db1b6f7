// Computing the individual figurine: Grabbe 2003 §4 (vertical §4.1, horizontal §4.2). See the
// header for the stages; the comments here say why each step is done the way it is.
#include "avatar/figurine_builder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

namespace figurine::avatar {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string cm1(double v_cm) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v_cm);
  return buf;
}

// How far past the first/last member the correction passes may extrapolate (in chain units).
// The input check (§4.2.5) uses the members' range itself; the margin only absorbs the small
// girth changes that the bone scaling causes at joints (stage 4).
constexpr double kChainMargin = 0.25;
// Stop criteria (metres).
constexpr double kHorizontalTolM = 2e-5;
constexpr double kVerticalTolM = 2e-5;
constexpr int kMaxCorrectionPasses = 6;
constexpr int kMaxVerticalIterations = 16;
// Blend weights per vertex: at most this many planes; smoothing iterations across area borders.
constexpr int kBlendPlanes = 4;
constexpr int kBlendSmoothingIterations = 40;
constexpr double kPinDistanceM = 0.01;
// Allowed bone scale (new length / pool length): outside this the figurine stops looking human.
constexpr double kMinBoneScale = 0.5;
constexpr double kMaxBoneScale = 2.0;
// Elbow flexion of the rest pose that lets arm_length, upper_arm_length and forearm_length hold
// at once. Beyond 30 degrees the arm no longer reads as hanging (ANSUR II measures the sleeve
// outseam with the arm hanging straight, Gordon et al. 2014); below 0 the elbow is
// hyperextended, of which a few degrees are within the normal range of motion, more often in
// women (Soucie et al. 2011, normal joint range of motion). Outside the range forearm_length is
// left off.
constexpr double kMinElbowFlexionDeg = -10.0;
constexpr double kMaxElbowFlexionDeg = 30.0;
// Where the Jacobian's flexion column is taken and where a build starts the flexion.
constexpr double kRefElbowFlexionDeg = 10.0;
// An update re-skins the vertices of a bone whose transform moved a point within
// kBodyExtentM of its origin by more than kReskinTolM: 2 µm, a thousandth of the accuracy the
// builder promises, and above the noise (~0.2 µm) of a Gauss-Newton restart that changes nothing.
constexpr double kBodyExtentM = 2.5;
constexpr double kReskinTolM = 2e-6;

/// Andrew's monotone chain (Andrew 1979) perimeter of `pts` (reordered in place); `hull` is
/// scratch. Own implementation so the solver's inner loop does not allocate.
double hullPerimeter(std::vector<glm::dvec2>& pts, std::vector<glm::dvec2>& hull) {
  const std::size_t n = pts.size();
  if (n < 3) return 0.0;
  std::sort(pts.begin(), pts.end(),
            [](const glm::dvec2& a, const glm::dvec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  hull.resize(2 * n);
  auto cross = [](const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  for (std::size_t i = n - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  double per = 0.0;
  for (std::size_t i = 0; i + 1 < k; ++i) per += glm::length(hull[i + 1] - hull[i]);
  return per;
}

/// Hull vertex indices of `pts` (same algorithm, keeping indices) for the candidate sets.
std::vector<std::uint32_t> hullIndices(const std::vector<glm::dvec2>& pts) {
  std::vector<std::uint32_t> order(pts.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return pts[a].x < pts[b].x || (pts[a].x == pts[b].x && pts[a].y < pts[b].y);
  });
  auto cross = [&](std::uint32_t o, std::uint32_t a, std::uint32_t b) {
    return (pts[a].x - pts[o].x) * (pts[b].y - pts[o].y) - (pts[a].y - pts[o].y) * (pts[b].x - pts[o].x);
  };
  std::vector<std::uint32_t> h(2 * pts.size() + 1);
  std::size_t k = 0;
  for (std::uint32_t i : order) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], i) <= 0.0) --k;
    h[k++] = i;
  }
  for (std::size_t j = order.size() - 1, t = k + 1; j-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], order[j]) <= 0.0) --k;
    h[k++] = order[j];
  }
  h.resize(k);
  return h;
}

/// Segment and fraction of chain factor r on a chain of `m` members (eq. 17 per segment).
inline void chainSegment(double r, int m, int& seg, double& f) {
  seg = std::clamp(static_cast<int>(std::floor(r)), 0, m - 2);
  f = r - seg;
}

/// Bracketing root finder (Illinois variant of regula falsi, Dowell & Jarratt 1971) for the
/// monotone f(r) = target on [lo, hi]; superlinear where bisection halves the bracket per step.
template <class F>
double solveIllinois(F&& f, double target, double lo, double hi, double tol) {
  double a = lo, b = hi;
  double fa = f(a) - target, fb = f(b) - target;
  if (fa == 0.0) return a;
  if (fb == 0.0) return b;
  if ((fa > 0) == (fb > 0)) return std::abs(fa) < std::abs(fb) ? a : b;  // caller checked range
  int side = 0;
  double c = a;
  for (int it = 0; it < 60; ++it) {
    c = (a * fb - b * fa) / (fb - fa);
    const double fc = f(c) - target;
    if (std::abs(fc) < tol || std::abs(b - a) < 1e-12) break;
    if ((fc > 0) == (fb > 0)) {
      b = c;
      fb = fc;
      if (side == -1) fa *= 0.5;
      side = -1;
    } else {
      a = c;
      fa = fc;
      if (side == 1) fb *= 0.5;
      side = 1;
    }
  }
  return c;
}

/// Solves the symmetric system A x = b (n x n, row-major) by Gaussian elimination with partial
/// pivoting; A is regularised by the caller so it is never singular.
std::vector<double> solveDense(std::vector<double> A, std::vector<double> b, int n) {
  for (int c = 0; c < n; ++c) {
    int piv = c;
    for (int r = c + 1; r < n; ++r)
      if (std::abs(A[r * n + c]) > std::abs(A[piv * n + c])) piv = r;
    if (piv != c) {
      for (int k = 0; k < n; ++k) std::swap(A[c * n + k], A[piv * n + k]);
      std::swap(b[c], b[piv]);
    }
    const double d = A[c * n + c];
    if (std::abs(d) < 1e-300) continue;
    for (int r = c + 1; r < n; ++r) {
      const double m = A[r * n + c] / d;
      if (m == 0.0) continue;
      for (int k = c; k < n; ++k) A[r * n + k] -= m * A[c * n + k];
      b[r] -= m * b[c];
    }
  }
  std::vector<double> x(n, 0.0);
  for (int r = n - 1; r >= 0; --r) {
    double s = b[r];
    for (int k = r + 1; k < n; ++k) s -= A[r * n + k] * x[k];
    x[r] = std::abs(A[r * n + r]) < 1e-300 ? 0.0 : s / A[r * n + r];
  }
  return x;
}

/// What one plane imposes (the paper's consistency rule, §4.2.1.2).
struct PlanePre {
  int plane = -1;                 // index into Pool::planes
  PlaneFrame frame;               // rest frame (eqs. 8-9)
  int girth = -1;                 // measurement index imposed as girth, or -1
  int width = -1;                 // measurement index imposed as width (extent along u)
  int depth = -1;                 // measurement index imposed as depth (extent along v)
  // Projected near points per chain member (metres, plane coordinates).
  std::vector<std::vector<double>> pu, pv;
  std::vector<std::uint32_t> cand;  // hull candidates (indices into near)
  std::vector<std::uint32_t> affected;  // vertices whose blend reads this plane
  bool by_width() const { return width >= 0; }
  /// The axis of its length (u for a width, v for a depth), rest pose.
  glm::vec3 lengthAxis() const { return width >= 0 ? frame.u : frame.v; }
};

/// A vertical parameter of a group of bones: the log of their length scale; a lift of their
/// heads along the parent bone (metres); the log of a height scale across the bone, along the
/// direction of the first ancestor outside the group (the foot's height below the ankle); or an
/// elbow flexion θ (radians) of the bone and everything below it about its head, bringing it
/// forward (+z); or a shear k of the bone's vertices along the bone in proportion to how far in
/// front of it they lie (x' = x + k (f·(x − head)) d, f the forward direction across the bone):
/// the front of the belly slides up against the flanks (see the "lumbar_shear" parameter).
enum class VKind { kScale, kLift, kHeight, kBend, kShear };
struct VParam {
  std::string name;
  std::vector<int> bones;
  VKind kind = VKind::kScale;
};

}  // namespace

struct FigurineBuilder::Impl {
  Pool pool;
  FigurineBuilderOptions options;
  int m = 0;                       // members in the chain
  std::vector<int> chain;          // member indices, ascending girth
  std::size_t nv = 0;
  // Member positions in chain order, SoA.
  std::vector<std::vector<float>> mx, my, mz;
  std::vector<PlanePre> planes;
  std::array<std::vector<int>, kMeasurementCount> planes_of;  // planes imposing each measurement
  std::array<std::string, kMeasurementCount> not_imposed_note;
  // Per vertex blend (eq. 21): plane pre indices and q.
  std::vector<std::array<int, kBlendPlanes>> vp;    // planes each vertex blends
  std::vector<std::array<float, kBlendPlanes>> vw;  // their weights (sum 1)
  std::vector<glm::vec3> vaxis;    // the area's width axis u (rest)
  // Skin: 4 influences.
  std::vector<glm::u16vec4> joints;
  std::vector<glm::vec4> weights;
  std::vector<std::vector<std::uint32_t>> bone_verts;  // vertices with a weight on each bone
  std::vector<std::uint32_t> vf_begin, vf;             // vertex → triangles (CSR)
  // Vertical.
  std::vector<BoneLengthRule> table;
  std::vector<int> rule_group;     // table row -> parameter index
  std::vector<VParam> params;
  std::vector<int> vert_meas;      // pool.vertical indices that are imposed
  /// The linearised vertical system: the imposed verticals except forearm_length, the
  /// regularised least-squares gain K = (JᵀJ + λI)⁻¹ Jᵀ (params x measurements, the elbow
  /// flexion held) and N = I − K J (the directions no vertical measurement fixes).
  struct VSystem {
    std::vector<int> meas;
    std::vector<double> K, N;
  };
  VSystem vsys;
  // The elbow flexion θ is solved by a 1-D Newton step on the forearm_length residual with
  // the other verticals held (the Schur complement of the full Jacobian; its flexion column is
  // taken afresh each step, as the law of cosines makes it vary with θ), clamped to
  // [kMinElbowFlexionDeg, kMaxElbowFlexionDeg] (see Runner::gaussNewton). forearm_row: d forearm_length / d p.
  int bend_param = -1;              // index into params of the elbow flexion, or -1
  int forearm_meas = -1;            // pool.vertical index of forearm_length when imposed, or -1
  std::vector<double> forearm_row;
  std::array<int, kMeasurementCount> vertical_of{};  // pool.vertical index per id or -1
  std::vector<std::uint32_t> probe;   // landmark + floor-candidate vertices
  std::vector<int> probe_of_landmark; // landmark -> index into probe
  std::size_t floor_begin = 0;        // probe[floor_begin..] are floor candidates

  // ---- horizontal -----------------------------------------------------------------------
  double chainAt(const std::vector<std::vector<double>>& a, std::size_t k, double r) const {
    int seg;
    double f;
    chainSegment(r, m, seg, f);
    return a[seg][k] + f * (a[seg + 1][k] - a[seg][k]);
  }
  /// Figures of plane `pp` at factors (ru, rv) on the candidate set (fast) or all near points.
  /// `su`, `sv`: scales of the hull along u and v about the plane's origin (the length scale).
  HullFigures figures(const PlanePre& pp, double ru, double rv, bool all,
                      std::vector<glm::dvec2>& pts, std::vector<glm::dvec2>& scratch,
                      double su = 1.0, double sv = 1.0) const {
    pts.clear();
    double ulo = 1e30, uhi = -1e30, vlo = 1e30, vhi = -1e30;
    auto add = [&](std::size_t k) {
      const glm::dvec2 p{su * chainAt(pp.pu, k, ru), sv * chainAt(pp.pv, k, rv)};
      ulo = std::min(ulo, p.x), uhi = std::max(uhi, p.x);
      vlo = std::min(vlo, p.y), vhi = std::max(vhi, p.y);
      pts.push_back(p);
    };
    if (all) {
      for (std::size_t k = 0; k < pp.pu[0].size(); ++k) add(k);
    } else {
      for (std::uint32_t k : pp.cand) add(k);
    }
    HullFigures f;
    f.width_m = uhi - ulo;
    f.depth_m = vhi - vlo;
    f.girth_m = hullPerimeter(pts, scratch);
    return f;
  }

  // ---- vertical -------------------------------------------------------------------------
  struct BoneXf {
    glm::dmat3 A{1.0};
    glm::dvec3 c{0.0};
  };
  /// Bone transforms rest -> new rest for parameters p: scale along each bone (its cross-section
  /// kept), children's heads carried by their parent's transform, plus lifts.
  std::vector<BoneXf> boneTransforms(const std::vector<double>& p, std::vector<Bone>* out) const {
    const auto& bones = pool.skeleton.bones;
    std::vector<double> scale(bones.size(), 1.0), lift(bones.size(), 0.0), height(bones.size(), 1.0);
    std::vector<double> bend(bones.size(), 0.0), shear(bones.size(), 0.0);
    std::vector<glm::dvec3> height_axis(bones.size(), glm::dvec3(0.0));
    for (std::size_t j = 0; j < params.size(); ++j)
      for (int b : params[j].bones) {
        if (params[j].kind == VKind::kLift) lift[b] = p[j];
        else if (params[j].kind == VKind::kScale) scale[b] = std::exp(p[j]);
        else if (params[j].kind == VKind::kBend) bend[b] = flexionAngle(p[j]);
        else if (params[j].kind == VKind::kShear) shear[b] = p[j];
        else height[b] = std::exp(p[j]), height_axis[b] = heightAxis(j, b);
      }
    std::vector<BoneXf> xf(bones.size());
    std::vector<glm::dmat3> rot(bones.size(), glm::dmat3(1.0));  // accumulated flexion
    if (out) *out = bones;
    for (std::size_t b = 0; b < bones.size(); ++b) {
      const glm::dvec3 head(bones[b].head_m), tail(bones[b].tail_m);
      glm::dvec3 d = tail - head;
      const double len = glm::length(d);
      d = len > 0 ? d / len : glm::dvec3(0, 1, 0);
      glm::dvec3 new_head = head;
      const int par = bones[b].parent;
      if (par >= 0) {
        new_head = xf[par].A * head + xf[par].c;
        rot[b] = rot[par];
        const glm::dvec3 pd = glm::dvec3(bones[par].tail_m) - glm::dvec3(bones[par].head_m);
        const double pl = glm::length(pd);
        if (pl > 0) new_head += lift[b] * (rot[par] * (pd / pl));
        if (bend[b] != 0.0 && pl > 0) {
          // Elbow flexion: a hinge about the axis across the parent (upper arm) and the body's
          // forward direction +z, turning this bone forward by θ (Rodrigues' formula).
          glm::dvec3 axis = glm::cross(pd / pl, glm::dvec3(0.0, 0.0, 1.0));
          const double al = glm::length(axis);
          if (al > 1e-9) rot[b] = rot[b] * rodrigues(axis / al, bend[b]);
        }
      }
      const double s = scale[b];
      // S = I + (s - 1) d dᵀ + (h - 1) c cᵀ: scale along the bone, and across it along c ⟂ d.
      glm::dmat3 S(1.0);
      const glm::dvec3 cax = height_axis[b];
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) S[k][i] += (s - 1.0) * d[i] * d[k] + (height[b] - 1.0) * cax[i] * cax[k];
      if (shear[b] != 0.0) {  // + k d fᵀ, f the forward direction +z made orthogonal to d
        glm::dvec3 f = glm::dvec3(0.0, 0.0, 1.0) - d.z * d;
        const double fl = glm::length(f);
        if (fl > 1e-9) {
          f /= fl;
          for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k) S[k][i] += shear[b] * d[i] * f[k];
        }
      }
      xf[b].A = rot[b] * S;
      xf[b].c = new_head - xf[b].A * head;
      if (out) {
        (*out)[b].head_m = glm::vec3(new_head);
        (*out)[b].tail_m = glm::vec3(new_head + xf[b].A * (tail - head));
      }
    }
    return xf;
  }
  /// Flexion angle (radians) of a kBend parameter, within [kMinElbowFlexionDeg, kMaxElbowFlexionDeg].
  static double flexionAngle(double p) {
    return std::clamp(p, glm::radians(kMinElbowFlexionDeg), glm::radians(kMaxElbowFlexionDeg));
  }
  static glm::dmat3 rodrigues(const glm::dvec3& k, double theta) {
    const double c = std::cos(theta), s = std::sin(theta);
    glm::dmat3 R(c);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R[j][i] += (1.0 - c) * k[i] * k[j];
    // + s [k]x (column-major: R[col][row])
    R[1][0] -= s * k[2], R[2][0] += s * k[1];
    R[0][1] += s * k[2], R[2][1] -= s * k[0];
    R[0][2] -= s * k[1], R[1][2] += s * k[0];
    return R;
  }
  /// Unit axis of a height parameter for bone b: the direction of its first ancestor outside
  /// the parameter's group, made orthogonal to b.
  glm::dvec3 heightAxis(std::size_t j, int b) const {
    const auto& bones = pool.skeleton.bones;
    int a = bones[b].parent;
    while (a >= 0 && std::find(params[j].bones.begin(), params[j].bones.end(), a) != params[j].bones.end())
      a = bones[a].parent;
    if (a < 0) return glm::dvec3(0.0);
    glm::dvec3 d = glm::dvec3(bones[b].direction());
    d = glm::length(d) > 0 ? glm::normalize(d) : d;
    glm::dvec3 c = glm::dvec3(bones[a].direction());
    c -= glm::dot(c, d) * d;
    return glm::length(c) > 1e-9 ? glm::normalize(c) : glm::dvec3(0.0);
  }
  glm::dvec3 skinOne(const std::vector<BoneXf>& xf, std::size_t i, const glm::vec3& x) const {
    glm::dvec3 r(0.0);
    const glm::dvec3 xd(x);
    double wsum = 0.0;
    for (int k = 0; k < 4; ++k) {
      const double w = weights[i][k];
      if (w <= 0.0) continue;
      const BoneXf& t = xf[joints[i][k]];
      r += w * (t.A * xd + t.c);
      wsum += w;
    }
    return wsum > 0 ? r / wsum : xd;
  }
  /// Vertical values (metres) of the imposed verticals for rest positions `rest`.
  std::vector<double> verticalValues(const std::vector<double>& p, const std::vector<glm::vec3>& rest,
                                     const std::vector<int>& meas) const {
    const std::vector<BoneXf> xf = boneTransforms(p, nullptr);
    std::vector<glm::dvec3> q(probe.size());
    for (std::size_t k = 0; k < probe.size(); ++k) q[k] = skinOne(xf, probe[k], rest[probe[k]]);
    double floor_y = 1e30;
    for (std::size_t k = floor_begin; k < probe.size(); ++k) floor_y = std::min(floor_y, q[k].y);
    std::vector<double> out;
    for (int vi : meas) {
      const VerticalMeasure& v = pool.vertical[vi];
      const glm::dvec3 a = q[probe_of_landmark[v.from]];
      if (v.to < 0) out.push_back(a.y - floor_y);
      else out.push_back(glm::length(q[probe_of_landmark[v.to]] - a));
    }
    return out;
  }
};

struct Figurine::State {
  std::vector<double> target_girth, target_width, target_depth;  // rest targets per PlanePre
  std::vector<char> len_on;               // the plane's width/depth is imposed
  std::array<std::string, kMeasurementCount> dropped;  // why a length was left off (build-time)
  std::vector<double> ru, rv;
  std::vector<double> s_len;             // hull scale along the length axis (E_ul planes), else 1
  std::vector<double> p;                 // vertical parameters
  std::vector<glm::vec3> rest;           // blended rest positions
  // What the output mesh was skinned with, so that an update re-skins only what changed.
  std::vector<FigurineBuilder::Impl::BoneXf> xf;  // per bone, as used for its vertices
  float floor_y = 0.0f;                  // lowest skinned point before the shift to y = 0
  std::vector<glm::vec3> face_n;         // per triangle: cross product (twice the area)
  std::vector<char> moved;               // vertices the last run moved (unless moved_all)
  bool moved_all = true;
};

FigurineBuilder::FigurineBuilder(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
FigurineBuilder::FigurineBuilder(FigurineBuilder&&) noexcept = default;
FigurineBuilder& FigurineBuilder::operator=(FigurineBuilder&&) noexcept = default;
FigurineBuilder::~FigurineBuilder() = default;
const Pool& FigurineBuilder::pool() const { return m_impl->pool; }
const std::vector<BoneLengthRule>& FigurineBuilder::boneLengthTable() const { return m_impl->table; }

std::vector<std::string> FigurineBuilder::memberChain() const {
  std::vector<std::string> names;
  for (int c : m_impl->chain) names.push_back(m_impl->pool.members[c].name);
  return names;
}

core::Result<FigurineBuilder> FigurineBuilder::create(const Pool& pool) {
  return create(pool, FigurineBuilderOptions{});
}

core::Result<FigurineBuilder> FigurineBuilder::create(const Pool& pool, const FigurineBuilderOptions& options) {
  using core::Status;
  FIG_RETURN_IF_ERROR(pool.validate());
  if (pool.members.size() < 2)
    return Status::invalidArgument("pool has " + std::to_string(pool.members.size()) +
                                   " member(s): interpolation (Grabbe 2003 eq. 17) needs at least 2");
  if (pool.planes.empty()) return Status::invalidArgument("pool has no cutting planes");
  auto impl = std::make_unique<Impl>();
  Impl& I = *impl;
  I.pool = pool;
  I.options = options;
  I.nv = pool.mesh.vertexCount();
  I.m = static_cast<int>(pool.members.size());

  // Member chain: ascending total girth over the planes. This generalises the paper's mesh
  // selection (eqs. 15-16, "over all measurements together"): instead of one (low, high) pair for
  // the whole body, every plane moves along the same ordered chain thin → average → thick, so
  // neighbouring planes that fall into different segments still blend continuously (a vertex's
  // position is continuous in its factor), which keeps the transitions smooth.
  std::vector<double> total(pool.members.size(), 0.0);
  for (std::size_t k = 0; k < pool.members.size(); ++k)
    for (const CuttingPlane& p : pool.planes) total[k] += pool.measurePlane(p, pool.members[k].positions).girth_m;
  I.chain.resize(pool.members.size());
  std::iota(I.chain.begin(), I.chain.end(), 0);
  std::stable_sort(I.chain.begin(), I.chain.end(), [&](int a, int b) { return total[a] < total[b]; });
  I.mx.resize(I.m), I.my.resize(I.m), I.mz.resize(I.m);
  for (int c = 0; c < I.m; ++c) {
    const auto& P = pool.members[I.chain[c]].positions;
    I.mx[c].resize(I.nv), I.my[c].resize(I.nv), I.mz[c].resize(I.nv);
    for (std::size_t i = 0; i < I.nv; ++i) I.mx[c][i] = P[i].x, I.my[c][i] = P[i].y, I.mz[c][i] = P[i].z;
  }

  // Planes: what each imposes (one girth + one length at most, §4.2.1.2), projections, candidates.
  for (std::size_t pi = 0; pi < pool.planes.size(); ++pi) {
    const CuttingPlane& cp = pool.planes[pi];
    PlanePre pp;
    pp.plane = static_cast<int>(pi);
    pp.frame = pool.planeFrame(cp);
    for (const PlaneMeasurement& pm : cp.measurements) {
      const std::optional<MeasurementId> id = findMeasurement(pm.name);
      if (!id) continue;
      const int mi = index(*id);
      const bool has_len = pp.width >= 0 || pp.depth >= 0;
      bool taken = false;
      if (pm.quantity == PlaneQuantity::kGirth && pp.girth < 0) {
        if (!(has_len && pp.width >= 0 && pp.depth >= 0)) pp.girth = mi, taken = true;
      } else if (pm.quantity == PlaneQuantity::kWidth && pp.width < 0 &&
                 !(pp.girth >= 0 && pp.depth >= 0)) {
        pp.width = mi, taken = true;
      } else if (pm.quantity == PlaneQuantity::kDepth && pp.depth < 0 &&
                 !(pp.girth >= 0 && pp.width >= 0)) {
        pp.depth = mi, taken = true;
      }
      if (taken) {
        I.planes_of[mi].push_back(static_cast<int>(I.planes.size()));
      } else {
        I.not_imposed_note[mi] = "a further measurement on plane '" + cp.name +
                                 "' (Grabbe 2003 §4.2.1.2 imposes one girth and one length)";
      }
    }
    pp.pu.resize(I.m), pp.pv.resize(I.m);
    for (int c = 0; c < I.m; ++c) {
      const auto& P = pool.members[I.chain[c]].positions;
      for (std::uint32_t v : cp.near) {
        const glm::vec2 q = pp.frame.project(P[v]);
        pp.pu[c].push_back(q.x);
        pp.pv[c].push_back(q.y);
      }
    }
    // Hull candidates: the union of the hull vertices over a grid of factors. The solver works
    // on these few points; the correction passes measure all near points (stage 4), so a point
    // missed here cannot bias the result, only cost a pass.
    std::vector<char> is_cand(cp.near.size(), 0);
    std::vector<glm::dvec2> pts(cp.near.size());
    const int steps = 8 * (I.m - 1);
    for (int a = -2; a <= steps + 2; ++a)
      for (int b = -2; b <= steps + 2; ++b) {
        const double ru = double(a) / 8.0, rv = double(b) / 8.0;
        for (std::size_t k = 0; k < cp.near.size(); ++k) pts[k] = {I.chainAt(pp.pu, k, ru), I.chainAt(pp.pv, k, rv)};
        for (std::uint32_t h : hullIndices(pts)) is_cand[h] = 1;
      }
    for (std::size_t k = 0; k < cp.near.size(); ++k)
      if (is_cand[k]) pp.cand.push_back(static_cast<std::uint32_t>(k));
    I.planes.push_back(std::move(pp));
  }
  for (int mi = 0; mi < kMeasurementCount; ++mi)
    if (I.planes_of[mi].empty() && I.not_imposed_note[mi].empty() && !isVertical(measurementAt(mi)))
      I.not_imposed_note[mi] = "no cutting plane of this pool carries it";

  // Per-vertex blend (eq. 21): r_v = r_a + q (r_b - r_a), q = d_a / (d_a + d_b) with d the
  // distances to the area's two planes (rest pose, base member); one-plane areas take r_a.
  std::vector<int> pre_of_plane(pool.planes.size(), -1);
  for (std::size_t k = 0; k < I.planes.size(); ++k) pre_of_plane[I.planes[k].plane] = static_cast<int>(k);
  // Eq. 21 alone is discontinuous where two areas meet side by side rather than at a shared
  // plane (the armpit: shoulder_arm next to chest_shoulder), which folds the skin. So the eq. 21
  // weights (linear in the plane factors) are then smoothed over the mesh by Jacobi iterations
  // of the umbrella Laplacian, with the vertices lying on a plane's cut pinned to that plane:
  // a discrete harmonic interpolation between the planes that equals eq. 21 along a limb.
  const std::size_t P = I.planes.size();
  I.vaxis.resize(I.nv);
  const auto& base = pool.members[pool.base_member].positions;
  std::vector<float> W(I.nv * P, 0.0f);
  std::vector<char> pinned(I.nv, 0);
  for (std::size_t i = 0; i < I.nv; ++i) {
    const BodyArea& a = pool.areas[pool.vertex_area[i]];
    const int pa = pre_of_plane[a.planes[0]];
    I.vaxis[i] = I.planes[pa].frame.u;
    if (a.planes.size() == 2) {
      const int pb = pre_of_plane[a.planes[1]];
      const double da = std::abs(I.planes[pa].frame.signedDistance(base[i]));
      const double db = std::abs(I.planes[pb].frame.signedDistance(base[i]));
      const double q = da + db > 0 ? da / (da + db) : 0.0;
      W[i * P + pa] += static_cast<float>(1.0 - q);
      W[i * P + pb] += static_cast<float>(q);
    } else {
      W[i * P + pa] = 1.0f;
    }
  }
  for (std::size_t k = 0; k < P; ++k)
    for (std::uint32_t v : pool.planes[I.planes[k].plane].near)
      if (std::abs(I.planes[k].frame.signedDistance(base[v])) < kPinDistanceM && !pinned[v]) {
        pinned[v] = 1;
        std::fill(W.begin() + v * P, W.begin() + (v + 1) * P, 0.0f);
        W[v * P + k] = 1.0f;
      }
  {
    std::vector<std::vector<std::uint32_t>> adj(I.nv);
    const auto& ix = pool.mesh.indices;
    for (std::size_t t = 0; t + 2 < ix.size(); t += 3)
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t a = ix[t + e], b = ix[t + (e + 1) % 3];
        adj[a].push_back(b), adj[b].push_back(a);
      }
    for (auto& l : adj) {
      std::sort(l.begin(), l.end());
      l.erase(std::unique(l.begin(), l.end()), l.end());
    }
    std::vector<float> next(W.size());
    for (int it = 0; it < kBlendSmoothingIterations; ++it) {
      for (std::size_t i = 0; i < I.nv; ++i) {
        float* out = &next[i * P];
        if (pinned[i] || adj[i].empty()) {
          std::copy(W.begin() + i * P, W.begin() + (i + 1) * P, out);
          continue;
        }
        std::fill(out, out + P, 0.0f);
        for (std::uint32_t j : adj[i])
          for (std::size_t k = 0; k < P; ++k) out[k] += W[j * P + k];
        const float inv = 1.0f / static_cast<float>(adj[i].size());
        for (std::size_t k = 0; k < P; ++k) out[k] *= inv;
      }
      W.swap(next);
    }
  }
  // The weights above are linear in the distance to the planes (eq. 21, and the harmonic
  // smoothing is linear along a limb), so r has a kink at every plane whose neighbours' r differ
  // from its own: a crease along the plane's ring (the hip ring at crotch height, where r_hip
  // differs most from r_waist and r_thigh). Each weight goes through the quintic smootherstep
  // s(w) = 6w⁵ − 15w⁴ + 10w³ (Perlin 2002, "Improving noise") before normalising: s(1) = 1 with
  // s'(1) = s''(1) = 0, so r is flat across each pinned ring and the measured rings keep their
  // plane's factor, and s(w) + s(1 − w) = 1 keeps two-plane blends normalised. The cubic
  // 3w² − 2w³ (C¹ only) left a visible line; size 38's worst front edge at the hip ring went
  // from 24° (linear) to 10° (cubic) and 8° (quintic) against 1-3° in the pool members.
  auto smoothstep = [](float w) { return w * w * w * (w * (6.0f * w - 15.0f) + 10.0f); };
  I.vp.resize(I.nv), I.vw.resize(I.nv);
  for (std::size_t i = 0; i < I.nv; ++i) {
    std::vector<std::pair<float, int>> ws;
    for (std::size_t k = 0; k < P; ++k)
      if (W[i * P + k] > 1e-4f) ws.push_back({smoothstep(std::min(W[i * P + k], 1.0f)), static_cast<int>(k)});
    std::sort(ws.begin(), ws.end(), [](auto& a, auto& b) { return a.first > b.first; });
    if (ws.size() > kBlendPlanes) ws.resize(kBlendPlanes);
    float sum = 0.0f;
    for (auto& w : ws) sum += w.first;
    for (int k = 0; k < kBlendPlanes; ++k) {
      const bool has = k < static_cast<int>(ws.size());
      I.vp[i][k] = has ? ws[k].second : ws[0].second;
      I.vw[i][k] = has ? ws[k].first / sum : 0.0f;
      if (has) I.planes[ws[k].second].affected.push_back(static_cast<std::uint32_t>(i));
    }
  }
  I.joints = pool.mesh.joints;
  I.weights = pool.mesh.weights;
  I.bone_verts.resize(pool.skeleton.bones.size());
  for (std::size_t i = 0; i < I.nv; ++i)
    for (int k = 0; k < 4; ++k)
      if (I.weights[i][k] > 0.0f && I.joints[i][k] < I.bone_verts.size()) {
        auto& list = I.bone_verts[I.joints[i][k]];
        if (list.empty() || list.back() != i) list.push_back(static_cast<std::uint32_t>(i));
      }
  {
    const auto& ix = pool.mesh.indices;
    I.vf_begin.assign(I.nv + 1, 0);
    for (std::uint32_t v : ix) ++I.vf_begin[v + 1];
    for (std::size_t i = 0; i < I.nv; ++i) I.vf_begin[i + 1] += I.vf_begin[i];
    I.vf.resize(ix.size());
    std::vector<std::uint32_t> fill(I.vf_begin.begin(), I.vf_begin.end() - 1);
    for (std::size_t t = 0; t < ix.size(); ++t) I.vf[fill[ix[t]]++] = static_cast<std::uint32_t>(t / 3);
  }

  // ---- vertical (§4.1) --------------------------------------------------------------------
  I.vertical_of.fill(-1);
  for (std::size_t k = 0; k < pool.vertical.size(); ++k) {
    const std::optional<MeasurementId> id = findMeasurement(pool.vertical[k].measurement);
    if (id && I.vertical_of[index(*id)] < 0) I.vertical_of[index(*id)] = static_cast<int>(k);
  }
  using MI = MeasurementId;
  // arm_length, upper_arm_length and forearm_length are three distances between the acromion,
  // elbow and wrist landmarks; on a straight arm only two are independent, and the survey's
  // sleeve outseam is not the sum of the other two (ANSUR II: 9-10 mm shorter at the median).
  // All three are imposed through an elbow flexion of the rest pose (the "elbow_flexion"
  // parameter below: law of cosines), within [kMinElbowFlexionDeg, kMaxElbowFlexionDeg].
  for (int mi = 0; mi < kMeasurementCount; ++mi) {
    const int vi = I.vertical_of[mi];
    if (vi < 0) {
      if (isVertical(measurementAt(mi))) I.not_imposed_note[mi] = "no landmarks for it in this pool";
      continue;
    }
    // Two heights whose landmarks lie at the same height in every member (e.g. omphalion and
    // iliac crest on one ring) move together under any bone scaling: only the first is imposed.
    const VerticalMeasure& v = pool.vertical[vi];
    bool twin = false;
    if (v.to < 0)
      for (int other : I.vert_meas) {
        const VerticalMeasure& o = pool.vertical[other];
        if (o.to >= 0) continue;
        bool same = true;
        for (const PoolMember& mem : pool.members)
          same = same && std::abs(mem.positions[pool.landmarks[v.from].vertex].y -
                                  mem.positions[pool.landmarks[o.from].vertex].y) < 0.005f;
        if (same) {
          I.not_imposed_note[mi] = "its landmark '" + pool.landmarks[v.from].name +
                                   "' lies at the height of '" + pool.landmarks[o.from].name +
                                   "' in every member of this pool, so it follows " + o.measurement;
          twin = true;
          break;
        }
      }
    if (twin) continue;
    I.vert_meas.push_back(vi);
  }
  // Parameters: a log scale per bone group (left and right together) and two lifts.
  auto bonesOf = [&](std::initializer_list<const char*> names) {
    std::vector<int> b;
    for (const char* n : names) {
      const int k = pool.skeleton.find(n);
      if (k >= 0) b.push_back(k);
    }
    return b;
  };
  auto addParam = [&](const std::string& name, std::vector<int> bones, VKind kind) {
    if (!bones.empty()) I.params.push_back({name, std::move(bones), kind});
  };
  addParam("pelvis", bonesOf({"pelvis"}), VKind::kScale);
  addParam("spine_01", bonesOf({"spine_01"}), VKind::kScale);
  addParam("spine_02", bonesOf({"spine_02"}), VKind::kScale);
  addParam("spine_03", bonesOf({"spine_03"}), VKind::kScale);
  addParam("neck_01", bonesOf({"neck_01"}), VKind::kScale);
  addParam("head", bonesOf({"head"}), VKind::kScale);
  addParam("upperarm", bonesOf({"upperarm_l", "upperarm_r"}), VKind::kScale);
  addParam("lowerarm", bonesOf({"lowerarm_l", "lowerarm_r"}), VKind::kScale);
  addParam("hand", bonesOf({"hand_l", "hand_r", "thumb_01_l", "thumb_01_r"}), VKind::kScale);
  addParam("thigh", bonesOf({"thigh_l", "thigh_r"}), VKind::kScale);
  addParam("calf", bonesOf({"calf_l", "calf_r"}), VKind::kScale);
  // Foot and toes scale apart: the default pools' ankle landmark sits 1-2 cm above the survey's
  // (7.8 cm vs 6.4 cm for women's size 38), and the minimum-norm step lowers it by shortening the
  // sloping foot bone while the toes keep foot_length (×0.82 and ×1.5 for size 38); tying them
  // (or the height scale alone) cannot reach the survey's ankle heights with these pools.
  addParam("foot", bonesOf({"foot_l", "foot_r"}), VKind::kScale);
  addParam("ball", bonesOf({"ball_l", "ball_r"}), VKind::kScale);
  // A lift moves the hip joint
  // along the pelvis (trochanter vs crotch height). The ankle
  // height above the sole is a height scale of the foot (its bone runs nearly horizontally; a
  // lift of the ankle joint instead folds the skin between calf and foot).
  addParam("thigh_lift", bonesOf({"thigh_l", "thigh_r"}), VKind::kLift);
  addParam("foot_height", bonesOf({"foot_l", "foot_r", "ball_l", "ball_r"}), VKind::kHeight);
  // shoulder_height − cervicale_height is the slope from the neck to the acromion (30-110 mm in
  // ANSUR II). The acromion hangs on the nearly horizontal clavicle, so no bone scaling moves it
  // relative to the cervicale: the shoulders (clavicle heads, the arms follow) and the neck base
  // are lifted along spine_03 instead. With both lifts the minimum-norm Gauss-Newton step splits
  // the change between a shrug and a longer neck, which keeps either stretch small.
  addParam("clavicle_lift", bonesOf({"clavicle_l", "clavicle_r"}), VKind::kLift);
  addParam("neck_lift", bonesOf({"neck_01"}), VKind::kLift);
  // iliac_crest_height − waist_height: the iliac crest (at the flank) and the omphalion (at the
  // front) both hang on spine_01 a few centimetres apart in height, and the survey's difference
  // ranges from −2.5 to +6 cm (ANSUR II women, 1st-99th percentile) while the pool's is one
  // value: a bone scale changes it only in proportion to that small gap (the ill-conditioned
  // split that made the Gauss-Newton oscillate). A shear of the lumbar region (its front
  // slides along the bone against its flanks, about 0.1 m lever) moves the two apart directly;
  // on the nearly vertical belly and back the surface slides along itself. Only when both are
  // imposed.
  if (I.vertical_of[index(MI::kIliacCrestHeight)] >= 0 &&
      std::find(I.vert_meas.begin(), I.vert_meas.end(), I.vertical_of[index(MI::kIliacCrestHeight)]) != I.vert_meas.end() &&
      std::find(I.vert_meas.begin(), I.vert_meas.end(), I.vertical_of[index(MI::kWaistHeight)]) != I.vert_meas.end())
    addParam("lumbar_shear", bonesOf({"spine_01"}), VKind::kShear);
  // Elbow flexion (both sides together), only when the three arm lengths are all measured.
  for (int vi : I.vert_meas)
    if (I.pool.vertical[vi].measurement == measurementName(MI::kForearmLength)) I.forearm_meas = vi;
  if (I.forearm_meas >= 0 && I.vertical_of[index(MI::kArmLength)] >= 0 &&
      I.vertical_of[index(MI::kUpperArmLength)] >= 0) {
    const std::size_t before = I.params.size();
    addParam("elbow_flexion", bonesOf({"lowerarm_l", "lowerarm_r"}), VKind::kBend);
    if (I.params.size() > before) I.bend_param = static_cast<int>(before);
  }
  if (I.bend_param < 0 && I.forearm_meas >= 0) {  // no elbow to bend: a straight chain
    I.not_imposed_note[index(MI::kForearmLength)] =
        "follows from arm_length and upper_arm_length (one straight chain)";
    I.vert_meas.erase(std::find(I.vert_meas.begin(), I.vert_meas.end(), I.forearm_meas));
    I.forearm_meas = -1;
  }

  // Eq. 7 table: each bone's length from the vertical measurements spanning it; a_sjk is taken
  // from the base member so that the pool's own measurements reproduce its own bones.
  struct RowSpec { const char* bone; MI upper; std::optional<MI> lower; };
  const RowSpec rows[] = {
      {"pelvis", MI::kIliacCrestHeight, MI::kHipHeight},
      {"spine_01", MI::kWaistHeight, MI::kIliacCrestHeight},
      {"spine_01", MI::kWaistHeight, MI::kHipHeight},  // when the first spans under 2 cm
      {"spine_02", MI::kChestHeight, MI::kWaistHeight},
      {"spine_03", MI::kCervicaleHeight, MI::kChestHeight},
      {"neck_01", MI::kBodyHeight, MI::kCervicaleHeight},
      {"head", MI::kBodyHeight, MI::kCervicaleHeight},
      {"upperarm", MI::kUpperArmLength, std::nullopt},
      {"lowerarm", MI::kArmLength, MI::kUpperArmLength},
      {"hand", MI::kHandLength, std::nullopt},
      {"thigh", MI::kHipHeight, MI::kKneeHeight},
      {"calf", MI::kKneeHeight, MI::kAnkleHeight},
      {"foot", MI::kFootLength, std::nullopt},
      {"ball", MI::kFootLength, std::nullopt},
  };
  auto baseValue = [&](MI id) -> std::optional<double> {
    const int vi = I.vertical_of[index(id)];
    if (vi < 0) return std::nullopt;
    return pool.verticalValue(pool.vertical[vi], base);
  };
  std::vector<std::string> done;
  for (const RowSpec& r : rows) {
    if (std::find(done.begin(), done.end(), r.bone) != done.end()) continue;
    int param = -1;
    for (std::size_t j = 0; j < I.params.size(); ++j)
      if (I.params[j].name == r.bone) param = static_cast<int>(j);
    if (param < 0) continue;
    BoneLengthRule rule;
    rule.bone = pool.skeleton.bones[I.params[param].bones[0]].name;
    const std::optional<double> up = baseValue(r.upper);
    const std::optional<double> lo = r.lower ? baseValue(*r.lower) : std::optional<double>(0.0);
    const double len = glm::length(pool.skeleton.bones[I.params[param].bones[0]].direction());
    const bool has_fallback = std::string(r.bone) == "spine_01" && r.lower == MI::kIliacCrestHeight;
    if (up && lo && *up - *lo > (has_fallback ? 0.02 : 1e-4)) rule.terms.push_back({r.upper, r.lower, len / (*up - *lo)});
    if (rule.terms.empty() && has_fallback) continue;
    done.push_back(r.bone);
    I.table.push_back(rule);
    I.rule_group.push_back(param);
  }

  // Probes: landmarks + floor candidates (vertices within 3 cm of the floor in any member).
  I.probe_of_landmark.assign(pool.landmarks.size(), -1);
  for (std::size_t l = 0; l < pool.landmarks.size(); ++l) {
    I.probe_of_landmark[l] = static_cast<int>(I.probe.size());
    I.probe.push_back(pool.landmarks[l].vertex);
  }
  I.floor_begin = I.probe.size();
  std::vector<char> fl(I.nv, 0);
  for (const PoolMember& mem : pool.members) {
    float lo = 1e30f;
    for (const glm::vec3& p : mem.positions) lo = std::min(lo, p.y);
    for (std::size_t i = 0; i < I.nv; ++i)
      if (mem.positions[i].y < lo + 0.03f) fl[i] = 1;
  }
  for (std::size_t i = 0; i < I.nv; ++i)
    if (fl[i]) I.probe.push_back(static_cast<std::uint32_t>(i));

  // Jacobian of the imposed verticals w.r.t. the parameters at the base member (central
  // differences; the elbow at kRefElbowFlexionDeg), and the regularised least-squares gains of
  // the Gauss-Newton correction of eq. 7 (fixed J: the map is close to linear).
  const int np = static_cast<int>(I.params.size());
  std::vector<double> ref(np, 0.0);
  if (I.bend_param >= 0) ref[I.bend_param] = glm::radians(kRefElbowFlexionDeg);
  I.vsys.meas = I.vert_meas;
  if (I.forearm_meas >= 0) I.vsys.meas.erase(std::find(I.vsys.meas.begin(), I.vsys.meas.end(), I.forearm_meas));
  const int nm = static_cast<int>(I.vsys.meas.size());
  if (np > 0 && nm > 0) {
    std::vector<int> vrows = I.vsys.meas;  // + forearm_length last when the elbow bends
    if (I.bend_param >= 0) vrows.push_back(I.forearm_meas);
    const int nr = static_cast<int>(vrows.size());
    std::vector<double> J(static_cast<std::size_t>(nr) * np, 0.0);
    const double h = 1e-3;
    for (int j = 0; j < np; ++j) {
      std::vector<double> pp = j == I.bend_param ? ref : std::vector<double>(np, 0.0), pm = pp;
      pp[j] += h, pm[j] -= h;
      const std::vector<double> a = I.verticalValues(pp, base, vrows), b = I.verticalValues(pm, base, vrows);
      for (int k = 0; k < nr; ++k) J[k * np + j] = (a[k] - b[k]) / (2 * h);
    }
    // The gain of the held-flexion system: its column is left out (zero).
    auto jAt = [&](int k, int a) { return a == I.bend_param ? 0.0 : J[k * np + a]; };
    const double lambda = 1e-7;
    std::vector<double> JtJ(static_cast<std::size_t>(np) * np, 0.0);
    for (int a = 0; a < np; ++a)
      for (int b = 0; b < np; ++b) {
        double sum = 0.0;
        for (int k = 0; k < nm; ++k) sum += jAt(k, a) * jAt(k, b);
        JtJ[a * np + b] = sum + (a == b ? lambda : 0.0);
      }
    auto& K = I.vsys.K;
    K.assign(static_cast<std::size_t>(np) * nm, 0.0);
    for (int k = 0; k < nm; ++k) {
      std::vector<double> rhs(np);
      for (int a = 0; a < np; ++a) rhs[a] = jAt(k, a);
      const std::vector<double> col = solveDense(JtJ, rhs, np);
      for (int a = 0; a < np; ++a) K[a * nm + k] = col[a];
    }
    auto& N = I.vsys.N;
    N.assign(static_cast<std::size_t>(np) * np, 0.0);
    for (int a = 0; a < np; ++a)
      for (int b = 0; b < np; ++b) {
        double sum = a == b ? 1.0 : 0.0;
        for (int k = 0; k < nm; ++k) sum -= K[a * nm + k] * jAt(k, b);
        N[a * np + b] = sum;
      }
    if (I.bend_param >= 0) {
      const int b = I.bend_param;
      I.forearm_row.assign(J.begin() + nm * np, J.begin() + (nm + 1) * np);
      // Schur complement at the reference flexion: the held measurements move by J_ob dθ, the
      // other parameters undo it by dx = −K J_ob dθ, and forearm_length moves by J_fb + J_fx dx.
      double slope = J[nm * np + b];
      for (int a = 0; a < np; ++a) {
        if (a == b) continue;
        double d = 0.0;
        for (int k = 0; k < nm; ++k) d += K[a * nm + k] * J[k * np + b];
        slope -= J[nm * np + a] * d;
      }
      if (!(std::abs(slope) > 1e-6)) {  // the flexion does not reach forearm_length here
        I.not_imposed_note[index(MI::kForearmLength)] =
            "follows from arm_length and upper_arm_length (one straight chain)";
        I.bend_param = -1;
      }
    }
  }
  return FigurineBuilder(std::move(impl));
}

std::optional<std::array<double, 2>> FigurineBuilder::reachableRange(MeasurementId id) const {
  const Impl& I = *m_impl;
  const auto& list = I.planes_of[index(id)];
  if (list.empty()) return std::nullopt;
  const PlanePre& pp = I.planes[list[0]];
  std::vector<glm::dvec2> pts, scratch;
  double lo = 1e30, hi = -1e30;
  for (int c = 0; c < I.m; ++c) {
    const HullFigures f = I.figures(pp, c, c, true, pts, scratch);
    const int mi = index(id);
    const double v = mi == pp.girth ? f.girth_m : mi == pp.width ? f.width_m : f.depth_m;
    lo = std::min(lo, v * 100.0), hi = std::max(hi, v * 100.0);
  }
  return std::array<double, 2>{lo, hi};
}

core::Result<HullFigures> FigurineBuilder::planeFiguresAt(const std::string& plane, double r_u,
                                                          double r_v) const {
  const Impl& I = *m_impl;
  for (const PlanePre& pp : I.planes)
    if (I.pool.planes[pp.plane].name == plane) {
      std::vector<glm::dvec2> pts, scratch;
      HullFigures f = I.figures(pp, r_u, r_v, true, pts, scratch);
      f.girth_m *= 100.0, f.width_m *= 100.0, f.depth_m *= 100.0;
      return f;
    }
  return core::Status::notFound("plane '" + plane + "' is not in this pool");
}

namespace {

/// The pipeline shared by build() and update().
struct Runner {
  const FigurineBuilder::Impl& I;
  Figurine& fig;
  Figurine::State& st;
  std::vector<glm::dvec2> pts, scratch;
  bool whole_mesh = false;  // FigurineUpdateOptions::whole_mesh

  /// Solves plane k for its current targets (eqs. 17-19).
  void solvePlane(std::size_t k) {
    const PlanePre& pp = I.planes[k];
    const double lo = -kChainMargin, hi = I.m - 1 + kChainMargin;
    const double tol = 2e-6;
    auto fig_at = [&](double ru, double rv) { return I.figures(pp, ru, rv, false, pts, scratch); };
    double ru = st.ru[k], rv = st.rv[k];
    st.s_len[k] = 1.0;
    const int width = st.len_on[k] ? pp.width : -1, depth = st.len_on[k] ? pp.depth : -1;
    if (pp.girth >= 0 && (width >= 0 || depth >= 0) && I.options.length_by_scale) {
      // E_ul as one factor plus a scale: the hull interpolated with r (eq. 17) is scaled along
      // the length axis to the wanted length, s(r) = L / length(r), and r solves
      // girth(r, s(r)) = G (monotone: at a fixed length a fuller shape has the larger girth).
      // The mesh then takes one member blend per vertex plus a smooth affine scale instead of
      // eq. 19's different factors per axis, which mixes members vertex by vertex. Measured on
      // the default female pool (sizes 34/38/46) it is no smoother: the worst edge, at the
      // gluteal cleft, turns 34-37 degrees more than in the members against 32-34 with eq. 19,
      // so eq. 19 stays the default and this is the comparison the issue asks for.
      const bool by_w = width >= 0;
      const double L = by_w ? st.target_width[k] : st.target_depth[k];
      auto len_at = [&](double r) {
        const HullFigures f = fig_at(r, r);
        return by_w ? f.width_m : f.depth_m;
      };
      auto girth_at = [&](double r) {
        const double sc = L / len_at(r);
        return I.figures(pp, r, r, false, pts, scratch, by_w ? sc : 1.0, by_w ? 1.0 : sc).girth_m;
      };
      ru = rv = solveIllinois(girth_at, st.target_girth[k], lo, hi, tol);
      st.s_len[k] = L / len_at(ru);
      st.ru[k] = ru, st.rv[k] = rv;
      return;
    }
    if (width >= 0) {  // the width depends on u only: r_u first (eq. 19, r_l)
      ru = solveIllinois([&](double r) { return fig_at(r, r).width_m; }, st.target_width[k], lo, hi, tol);
    }
    if (depth >= 0) {
      rv = solveIllinois([&](double r) { return fig_at(r, r).depth_m; }, st.target_depth[k], lo, hi, tol);
    }
    if (pp.girth >= 0) {
      if (width >= 0) {  // then r_u (here the remaining factor) for the girth
        rv = solveIllinois([&](double r) { return fig_at(ru, r).girth_m; }, st.target_girth[k], lo, hi, tol);
      } else if (depth >= 0) {
        ru = solveIllinois([&](double r) { return fig_at(r, rv).girth_m; }, st.target_girth[k], lo, hi, tol);
      } else {  // E_u: one factor (eq. 17)
        ru = rv = solveIllinois([&](double r) { return fig_at(r, r).girth_m; }, st.target_girth[k], lo, hi, tol);
      }
    } else if (width >= 0 && depth < 0) {
      rv = ru;  // one length alone (E_l, eq. 18): the shape follows uniformly
    } else if (depth >= 0 && width < 0) {
      ru = rv;
    }
    st.ru[k] = ru, st.rv[k] = rv;
  }

  /// Eq. 21 blend + member interpolation (eq. 17 per vertex) for the vertices in `verts` (or all).
  void blend(const std::vector<std::uint32_t>* verts) {
    auto one = [&](std::size_t i) {
      double ru = 0.0, rv = 0.0;
      for (int k = 0; k < kBlendPlanes; ++k) {
        ru += I.vw[i][k] * st.ru[I.vp[i][k]];
        rv += I.vw[i][k] * st.rv[I.vp[i][k]];
      }
      int seg;
      double f;
      chainSegment(rv, I.m, seg, f);
      glm::vec3 p(I.mx[seg][i] + f * (I.mx[seg + 1][i] - I.mx[seg][i]),
                  I.my[seg][i] + f * (I.my[seg + 1][i] - I.my[seg][i]),
                  I.mz[seg][i] + f * (I.mz[seg + 1][i] - I.mz[seg][i]));
      if (ru != rv) {  // the width axis takes r_u (eq. 19)
        chainSegment(ru, I.m, seg, f);
        const glm::vec3 pu(I.mx[seg][i] + f * (I.mx[seg + 1][i] - I.mx[seg][i]),
                           I.my[seg][i] + f * (I.my[seg + 1][i] - I.my[seg][i]),
                           I.mz[seg][i] + f * (I.mz[seg + 1][i] - I.mz[seg][i]));
        const glm::vec3 u = I.vaxis[i];
        p += glm::dot(pu - p, u) * u;
      }
      // The length scales of the E_ul planes, blended with the same eq. 21 weights: each scales
      // the offset from its plane's bone axis along its length axis.
      glm::vec3 d(0.0f);
      for (int k = 0; k < kBlendPlanes; ++k) {
        const int q = I.vp[i][k];
        const double sc = st.s_len[q];
        if (sc == 1.0 || I.vw[i][k] == 0.0f) continue;
        const PlanePre& pq = I.planes[q];
        const glm::vec3 a = pq.lengthAxis();
        d += static_cast<float>(I.vw[i][k] * (sc - 1.0)) * glm::dot(p - pq.frame.origin, a) * a;
      }
      st.rest[i] = p + d;
    };
    if (verts) {
      for (std::uint32_t i : *verts) one(i);
    } else {
      for (std::size_t i = 0; i < I.nv; ++i) one(i);
    }
  }

  /// Gauss-Newton (fixed gain) on the imposed verticals from st.p; each step also pulls the
  /// directions no measurement fixes back to `prior`. The elbow flexion takes a Newton step on
  /// the forearm_length residual (law of cosines through the Schur complement, see Impl),
  /// clamped to its range; returns the forearm_length residual (metres) left at the end.
  double gaussNewton(const std::vector<double>& prior) {
    const auto& sys = I.vsys;
    const int np = static_cast<int>(I.params.size());
    const int nm = static_cast<int>(sys.meas.size());
    const int b = I.bend_param;
    std::vector<double> want(nm), r(nm), step(np);
    for (int k = 0; k < nm; ++k)
      want[k] = fig.wanted_cm[index(*findMeasurement(I.pool.vertical[sys.meas[k]].measurement))] / 100.0;
    std::vector<int> rows = sys.meas;
    double want_f = 0.0, e = 0.0;
    if (b >= 0) {
      rows.push_back(I.forearm_meas);
      want_f = fig.wanted_cm[index(MeasurementId::kForearmLength)] / 100.0;
    }
    const double pmin = glm::radians(kMinElbowFlexionDeg), pmax = glm::radians(kMaxElbowFlexionDeg);
    for (int it = 0; it < kMaxVerticalIterations; ++it) {
      const std::vector<double> have = I.verticalValues(st.p, st.rest, rows);
      double worst = 0.0;
      for (int k = 0; k < nm; ++k) {
        r[k] = want[k] - have[k];
        worst = std::max(worst, std::abs(r[k]));
      }
      for (int a = 0; a < np; ++a) {
        double d = 0.0;
        for (int k = 0; k < nm; ++k) d += sys.K[a * nm + k] * r[k];
        for (int c = 0; c < np; ++c) d += sys.N[a * np + c] * (prior[c] - st.p[c]);
        step[a] = d;
      }
      if (b >= 0) {
        step[b] = 0.0;
        e = want_f - have[nm];
        if (std::abs(e) > 0.1 * kVerticalTolM) {
          // Newton on the Schur complement (see Impl): the flexion column by a forward
          // difference at the current parameters, away from the nearer limit.
          std::vector<double> q = st.p;
          const double h = st.p[b] > 0.5 * (pmin + pmax) ? -1e-3 : 1e-3;
          q[b] += h;
          const std::vector<double> moved = I.verticalValues(q, st.rest, rows);
          std::vector<double> dx(np, 0.0);
          for (int a = 0; a < np; ++a) {
            if (a == b) continue;
            for (int k = 0; k < nm; ++k) dx[a] -= sys.K[a * nm + k] * (moved[k] - have[k]) / h;
          }
          double slope = (moved[nm] - have[nm]) / h;
          for (int a = 0; a < np; ++a) slope += I.forearm_row[a] * dx[a];
          const double pb = std::abs(slope) > 1e-9 ? std::clamp(st.p[b] + e / slope, pmin, pmax) : st.p[b];
          const double db = pb - st.p[b];
          step[b] = db;
          for (int a = 0; a < np; ++a) step[a] += dx[a] * db;
          // Held at a limit: forearm_length cannot be met, the rest still converges.
          if (std::abs(db) < 1e-12) e = std::min(std::abs(e), kVerticalTolM * 0.5);
        }
        worst = std::max(worst, std::abs(e));
      }
      double size = 0.0;
      for (double d : step) size = std::max(size, std::abs(d));
      if (worst < kVerticalTolM && size < 1e-6) break;
      for (int a = 0; a < np; ++a) st.p[a] += step[a];
    }
    if (b < 0) return 0.0;
    const std::vector<int> fa{I.forearm_meas};
    return want_f - I.verticalValues(st.p, st.rest, fa)[0];
  }

  /// Eq. 7 start (when `fresh`) + Gauss-Newton on the imposed verticals.
  core::Status solveVertical(bool fresh) {
    const int np = static_cast<int>(I.params.size());
    // The eq. 7 start. It also fixes the directions that no vertical measurement determines
    // (e.g. how body height splits between neck and head): each Gauss-Newton step pulls them
    // back to it, so the result does not depend on the path (a slider gives what a build gives).
    std::vector<double> prior(np, 0.0);
    {
      for (std::size_t r = 0; r < I.table.size(); ++r) {
        const BoneLengthRule& rule = I.table[r];
        if (rule.terms.empty()) continue;
        const BoneLengthTerm& t = rule.terms[0];
        const double want = (fig.wanted_cm[index(t.upper)] - (t.lower ? fig.wanted_cm[index(*t.lower)] : 0.0)) / 100.0;
        const double len = glm::length(I.pool.skeleton.bones[I.params[I.rule_group[r]].bones[0]].direction());
        const double new_len = t.a * want;  // eq. 7
        if (new_len > 0 && len > 0) prior[I.rule_group[r]] = std::log(new_len / len);
      }
    }
    if (I.bend_param >= 0) prior[I.bend_param] = glm::radians(kRefElbowFlexionDeg);
    if (fresh || st.p.size() != prior.size()) st.p = prior;
    fig.elbow_flexion_deg = 0.0;
    if (np == 0 || I.vsys.meas.empty()) return core::Status::ok();
    const FigurineBuilder::Impl::VSystem* sys = &I.vsys;
    const double e = gaussNewton(prior);
    if (I.bend_param >= 0) {
      // arm_length, upper_arm_length and forearm_length with the elbow flexion (law of cosines).
      // When they need more hyperextension or flexion than the range allows, the flexion is
      // held at the limit and forearm_length follows, with a note.
      std::string& note = st.dropped[index(MeasurementId::kForearmLength)];
      note.clear();
      if (std::abs(e) > kVerticalTolM) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "not reachable together with arm_length and upper_arm_length within %.0f to %.0f degrees "
                      "of elbow flexion (%s); it follows",
                      kMinElbowFlexionDeg, kMaxElbowFlexionDeg,
                      e > 0.0 ? "it needs more flexion" : "it needs a longer, straighter arm");
        note = buf;
      }
      fig.elbow_flexion_deg = glm::degrees(FigurineBuilder::Impl::flexionAngle(st.p[I.bend_param]));
    }
    const int nm = static_cast<int>(sys->meas.size());
    // Not converged: the wanted proportions are beyond what bone scaling of this pool reaches.
    {
      std::vector<double> want(nm);
      for (int k = 0; k < nm; ++k)
        want[k] = fig.wanted_cm[index(*findMeasurement(I.pool.vertical[sys->meas[k]].measurement))] / 100.0;
      const std::vector<double> have = I.verticalValues(st.p, st.rest, sys->meas);
      int worst = -1;
      double worst_err = 1e-3;  // 1 mm
      for (int k = 0; k < nm; ++k)
        if (std::abs(want[k] - have[k]) > worst_err) worst_err = std::abs(want[k] - have[k]), worst = k;
      if (worst >= 0) {
        const std::string& mname = I.pool.vertical[sys->meas[worst]].measurement;
        return core::Status::outOfRange(mname + " = " + cm1(want[worst] * 100.0) +
                                        " cm: the skeleton of this pool does not reach it by bone scaling (" +
                                        cm1(have[worst] * 100.0) + " cm with the other vertical measurements kept)");
      }
    }
    for (int a = 0; a < np; ++a) {
      if (I.params[a].kind == VKind::kLift || I.params[a].kind == VKind::kBend || I.params[a].kind == VKind::kShear) continue;
      const double s = std::exp(st.p[a]);
      if (!(s >= kMinBoneScale && s <= kMaxBoneScale)) {
        // Name the vertical measurement that drives this bone most.
        int best = 0;
        for (int k = 1; k < nm; ++k)
          if (std::abs(sys->K[a * nm + k]) > std::abs(sys->K[a * nm + best])) best = k;
        const std::string& mname = I.pool.vertical[sys->meas[best]].measurement;
        const double v = fig.wanted_cm[index(*findMeasurement(mname))];
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.2f", s);
        return core::Status::outOfRange(mname + " = " + cm1(v) + " cm: bone '" + I.params[a].name +
                                        "' would need " + buf + " times its pool length, this pool allows " +
                                        cm1(kMinBoneScale).substr(0, 3) + "–" + cm1(kMaxBoneScale).substr(0, 3));
      }
    }
    return core::Status::ok();
  }

  /// Bone-length pass (LBS with scale) into the output mesh, then its vertex normals.
  /// `verts`: the vertices whose rest position changed (nullptr: all). A slider changes a few
  /// planes and, through the landmarks, a few bones: only the vertices that moved or that hang
  /// on a bone whose transform moved by more than kReskinTolM are skinned again, and only the
  /// normals of their triangles recomputed (normals()). Marks every vertex that moved in
  /// `moved` and appends it to `list` (returns true instead when all were skinned).
  bool skin(const std::vector<std::uint32_t>* verts, std::vector<char>& moved, std::vector<std::uint32_t>& list) {
    std::vector<Bone> bones;
    const auto xf = I.boneTransforms(st.p, &bones);
    std::vector<glm::vec3>& out = fig.pool.mesh.positions;
    auto skinVertex = [&](std::size_t i) {
      const glm::dvec3 x(st.rest[i]);
      glm::dvec3 r(0.0);
      const glm::vec4 w = I.weights[i];
      const glm::u16vec4 j = I.joints[i];
      for (int k = 0; k < 4; ++k)
        if (w[k] > 0.0f) r += double(w[k]) * (xf[j[k]].A * x + xf[j[k]].c);
      return r;
    };
    // The floor (the lowest point) is found among the floor candidates: vertices within 3 cm of
    // the floor in some member; the mesh then stands on y = 0, as the pool does.
    double floor_d = 1e30;
    for (std::size_t k = I.floor_begin; k < I.probe.size(); ++k) floor_d = std::min(floor_d, skinVertex(I.probe[k]).y);
    bool full = verts == nullptr || st.xf.size() != xf.size() || out.size() != I.nv ||
                std::abs(floor_d - st.floor_y) > kReskinTolM;
    const float floor_y = full ? static_cast<float>(floor_d) : st.floor_y;
    if (!full) {
      for (std::uint32_t v : *verts)
        if (!moved[v]) moved[v] = 1, list.push_back(v);
      for (std::size_t b = 0; b < xf.size() && !full; ++b) {
        double d = glm::length(xf[b].c - st.xf[b].c);
        for (int c = 0; c < 3; ++c) d += kBodyExtentM * glm::length(xf[b].A[c] - st.xf[b].A[c]);
        if (d <= kReskinTolM) continue;
        st.xf[b] = xf[b];
        for (std::uint32_t v : I.bone_verts[b])
          if (!moved[v]) moved[v] = 1, list.push_back(v);
        full = list.size() > I.nv * 4 / 5;
      }
    }
    if (full) {
      out.resize(I.nv);
      for (std::size_t i = 0; i < I.nv; ++i) {
        glm::vec3 q(skinVertex(i));
        q.y -= floor_y;
        out[i] = q;
      }
      st.xf = xf;
      st.floor_y = floor_y;
    } else {
      for (std::uint32_t i : list) {
        glm::vec3 q(skinVertex(i));
        q.y -= floor_y;
        out[i] = q;
      }
    }
    for (Bone& b : bones) b.head_m.y -= floor_y, b.tail_m.y -= floor_y;
    fig.pool.skeleton.bones = std::move(bones);
    fig.bone_scale.resize(fig.pool.skeleton.bones.size());
    for (std::size_t b = 0; b < fig.bone_scale.size(); ++b)
      fig.bone_scale[b] = glm::length(fig.pool.skeleton.bones[b].direction()) /
                          glm::length(I.pool.skeleton.bones[b].direction());
    return full;
  }

  /// Area-weighted vertex normals (as core::computeVertexNormals) of all vertices, or of those
  /// sharing a triangle with `verts` (then from the stored triangle normals of the rest).
  void normals(const std::vector<std::uint32_t>* verts) {
    const auto& ix = fig.pool.mesh.indices;
    const auto& P = fig.pool.mesh.positions;
    auto& N = fig.pool.mesh.normals;
    auto face = [&](std::uint32_t t) {
      const glm::vec3 a = P[ix[3 * t]], b = P[ix[3 * t + 1]], c = P[ix[3 * t + 2]];
      st.face_n[t] = glm::cross(b - a, c - a);
    };
    auto unit = [](const glm::vec3& n) {
      const float len = glm::length(n);
      return len > 0.0f ? n / len : glm::vec3(0.0f, 1.0f, 0.0f);
    };
    const std::size_t nt = ix.size() / 3;
    if (!verts || st.face_n.size() != nt || N.size() != I.nv) {
      st.face_n.resize(nt);
      N.assign(I.nv, glm::vec3(0.0f));
      for (std::uint32_t t = 0; t < nt; ++t) {
        face(t);
        for (int e = 0; e < 3; ++e) N[ix[3 * t + e]] += st.face_n[t];
      }
      for (glm::vec3& n : N) n = unit(n);
      fig.pool.members[0].positions = P;
      fig.pool.members[0].normals = N;
      return;
    }
    // Triangles with a moved corner get new normals; every corner of those triangles is summed
    // again over its triangles (vertex → triangle lists).
    std::vector<char> face_mark(nt, 0), vert_mark(I.nv, 0);
    std::vector<std::uint32_t> touched;
    for (std::uint32_t v : *verts)
      for (std::uint32_t k = I.vf_begin[v]; k < I.vf_begin[v + 1]; ++k) {
        const std::uint32_t t = I.vf[k];
        if (face_mark[t]) continue;
        face_mark[t] = 1;
        face(t);
        for (int e = 0; e < 3; ++e) {
          const std::uint32_t c = ix[3 * t + e];
          if (!vert_mark[c]) vert_mark[c] = 1, touched.push_back(c);
        }
      }
    auto& MP = fig.pool.members[0].positions;
    auto& MN = fig.pool.members[0].normals;
    MP.resize(I.nv), MN.resize(I.nv);
    for (std::uint32_t v : *verts) MP[v] = P[v];
    for (std::uint32_t v : touched) {
      glm::vec3 n(0.0f);
      for (std::uint32_t k = I.vf_begin[v]; k < I.vf_begin[v + 1]; ++k) n += st.face_n[I.vf[k]];
      N[v] = MN[v] = unit(n);
    }
  }

  /// Measures the imposed plane quantities on the finished mesh and corrects the targets
  /// (fixed point t ← t · wanted / measured). Only planes with a near vertex marked in
  /// `moved` are measured (the others were met before). Returns the planes that changed.
  std::vector<std::size_t> correct(double& worst, const std::vector<char>* moved) {
    worst = 0.0;
    std::vector<std::size_t> dirty;
    const auto& P = fig.pool.mesh.positions;
    for (std::size_t k = 0; k < I.planes.size(); ++k) {
      const PlanePre& pp = I.planes[k];
      const auto& near = fig.pool.planes[pp.plane].near;
      if (moved && std::none_of(near.begin(), near.end(), [&](std::uint32_t v) { return (*moved)[v] != 0; }))
        continue;
      const HullFigures f = fig.pool.measurePlane(fig.pool.planes[pp.plane], P);
      bool changed = false;
      auto fix = [&](int mi, double measured, double& target) {
        if (mi < 0 || measured <= 0) return;
        const double want = fig.wanted_cm[mi] / 100.0;
        const double err = std::abs(want - measured);
        worst = std::max(worst, err);
        if (err > kHorizontalTolM * 0.5) {
          target *= want / measured;
          changed = true;
        }
      };
      fix(pp.girth, f.girth_m, st.target_girth[k]);
      if (st.len_on[k]) {
        fix(pp.width, f.width_m, st.target_width[k]);
        fix(pp.depth, f.depth_m, st.target_depth[k]);
      }
      if (changed) dirty.push_back(k);
    }
    return dirty;
  }

  /// Stage 1-4 loop starting from `dirty` planes.
  core::Status run(std::vector<std::size_t> dirty, bool full_blend, bool fresh_vertical) {
    FigurineTimings& t = fig.timings;
    t = FigurineTimings{};
    const auto t_all = Clock::now();
    std::vector<char> mark(I.nv, 0), moved(I.nv, 0), ever(I.nv, 0);
    std::vector<std::uint32_t> moved_list, ever_list;
    bool all_moved = false;
    for (int pass = 0;; ++pass) {
      auto t0 = Clock::now();
      for (std::size_t k : dirty) solvePlane(k);
      t.solve_planes_ms += msSince(t0);
      t0 = Clock::now();
      std::vector<std::uint32_t> verts;
      const bool blend_all = full_blend || (pass == 0 && dirty.size() == I.planes.size());
      if (blend_all) {
        blend(nullptr);
      } else {
        for (std::size_t k : dirty)
          for (std::uint32_t v : I.planes[k].affected)
            if (!mark[v]) mark[v] = 1, verts.push_back(v);
        for (std::uint32_t v : verts) mark[v] = 0;
        blend(&verts);
      }
      full_blend = false;
      t.blend_ms += msSince(t0);
      t0 = Clock::now();
      FIG_RETURN_IF_ERROR(solveVertical(fresh_vertical && pass == 0));
      t.skeleton_ms += msSince(t0);
      t0 = Clock::now();
      for (std::uint32_t v : moved_list) moved[v] = 0;
      moved_list.clear();
      const bool skinned_all = skin(blend_all || whole_mesh ? nullptr : &verts, moved, moved_list);
      if (skinned_all) {
        all_moved = true;
      } else {
        for (std::uint32_t v : moved_list)
          if (!ever[v]) ever[v] = 1, ever_list.push_back(v);
      }
      t.skin_ms += msSince(t0);
      t0 = Clock::now();
      double worst = 0.0;
      dirty = correct(worst, skinned_all ? nullptr : &moved);
      t.measure_ms += msSince(t0);
      t.correction_passes = pass;
      if (dirty.empty() || pass + 1 >= kMaxCorrectionPasses) break;
    }
    st.moved = std::move(ever);
    st.moved_all = all_moved;
    const auto t0 = Clock::now();
    normals(all_moved ? nullptr : &ever_list);
    t.normals_ms = msSince(t0);
    t.total_ms = msSince(t_all);
    return core::Status::ok();
  }
};

core::Status checkValue(MeasurementId id, double v) {
  if (!std::isfinite(v) || v <= 0.0)
    return core::Status::invalidArgument(std::string(measurementName(id)) + " = " + std::to_string(v) +
                                         " cm: must be a finite positive value");
  return core::Status::ok();
}

}  // namespace

/// Input check of §4.2.5 for plane k: each value within the pool's range, and an E_ul girth
/// within eq. 20's bounds once its length fixes r_l.
static core::Status checkPlane(const FigurineBuilder::Impl& I, const PlanePre& pp,
                               const MeasurementValues& want, bool use_len) {
  std::vector<glm::dvec2> pts, scratch;
  auto range = [&](int mi, auto&& value) -> core::Status {
    double lo = 1e30, hi = -1e30;
    for (int c = 0; c < I.m; ++c) {
      const double v = value(double(c)) * 100.0;
      lo = std::min(lo, v), hi = std::max(hi, v);
    }
    const double w = want[mi];
    if (w < lo - 0.05 || w > hi + 0.05)
      return core::Status::outOfRange(std::string(measurementName(measurementAt(mi))) + " = " + cm1(w) +
                                      " cm: this pool reaches " + cm1(lo) + "–" + cm1(hi) + " cm");
    return core::Status::ok();
  };
  if (pp.girth >= 0)
    FIG_RETURN_IF_ERROR(range(pp.girth, [&](double r) { return I.figures(pp, r, r, true, pts, scratch).girth_m; }));
  if (pp.width >= 0 && use_len)
    FIG_RETURN_IF_ERROR(range(pp.width, [&](double r) { return I.figures(pp, r, r, true, pts, scratch).width_m; }));
  if (pp.depth >= 0 && use_len)
    FIG_RETURN_IF_ERROR(range(pp.depth, [&](double r) { return I.figures(pp, r, r, true, pts, scratch).depth_m; }));
  if (pp.girth < 0) return core::Status::ok();
  if ((pp.width < 0 && pp.depth < 0) || !use_len) return core::Status::ok();
  // Eq. 20: with the length fixed (its factor r_l), the girth can only move between the hulls
  // interpolated with r_u = 0 and r_u = members-1 along the other axis.
  const bool by_width = pp.width >= 0;
  const int len_id = by_width ? pp.width : pp.depth;
  const double target = want[len_id] / 100.0;
  if (I.options.length_by_scale) {
    // The scale form of E_ul (see Runner::solvePlane): with the length fixed the girth runs from
    // the first member's hull scaled to that length to the last member's.
    double lo = 1e30, hi = -1e30;
    for (int c = 0; c < I.m; ++c) {
      const HullFigures f = I.figures(pp, c, c, true, pts, scratch);
      const double sc = target / (by_width ? f.width_m : f.depth_m);
      const double g = I.figures(pp, c, c, true, pts, scratch, by_width ? sc : 1.0, by_width ? 1.0 : sc).girth_m;
      lo = std::min(lo, g * 100.0), hi = std::max(hi, g * 100.0);
    }
    const double w = want[pp.girth];
    if (w < lo - 0.05 || w > hi + 0.05)
      return core::Status::outOfRange(std::string(measurementName(measurementAt(pp.girth))) + " = " + cm1(w) +
                                      " cm: with " + measurementName(measurementAt(len_id)) + " = " +
                                      cm1(want[len_id]) + " cm this pool reaches " + cm1(lo) + "–" + cm1(hi) +
                                      " cm (Grabbe 2003 eq. 20)");
    return core::Status::ok();
  }
  const double rl = solveIllinois(
      [&](double r) {
        const HullFigures f = I.figures(pp, r, r, true, pts, scratch);
        return by_width ? f.width_m : f.depth_m;
      },
      target, 0.0, I.m - 1.0, 1e-7);
  double lo = 1e30, hi = -1e30;
  for (int c = 0; c < I.m; ++c) {
    const HullFigures f = by_width ? I.figures(pp, rl, c, true, pts, scratch) : I.figures(pp, c, rl, true, pts, scratch);
    lo = std::min(lo, f.girth_m * 100.0), hi = std::max(hi, f.girth_m * 100.0);
  }
  const double w = want[pp.girth];
  if (w < lo - 0.05 || w > hi + 0.05)
    return core::Status::outOfRange(std::string(measurementName(measurementAt(pp.girth))) + " = " + cm1(w) +
                                    " cm: with " + measurementName(measurementAt(len_id)) + " = " +
                                    cm1(want[len_id]) + " cm this pool reaches " + cm1(lo) + "–" + cm1(hi) +
                                    " cm (Grabbe 2003 eq. 20)");
  return core::Status::ok();
}

/// Pool::verticalValue of `v` with the floor (the lowest vertex, found once per figurine instead
/// of once per height) given: the same value, without a pass over the mesh per measurement.
static double verticalValueOnFloor(const Pool& pool, const VerticalMeasure& v,
                                   const std::vector<glm::vec3>& positions, float floor_y) {
  const glm::vec3 a = positions[pool.landmarks[v.from].vertex];
  if (v.to < 0) return double(a.y) - floor_y;
  return glm::length(positions[pool.landmarks[v.to].vertex] - a);
}
static float lowestY(const std::vector<glm::vec3>& positions) {
  float floor_y = positions.empty() ? 0.0f : positions[0].y;
  for (const glm::vec3& p : positions) floor_y = std::min(floor_y, p.y);
  return floor_y;
}

/// The report rows. After an update only the planes with a moved near vertex are measured again
/// (the others keep their values); each measurement is taken on the first plane carrying it, as
/// measureFigurine() does, so both paths report the same numbers.
static void fillOutcomes(const FigurineBuilder::Impl& I, Figurine& fig) {
  std::array<std::optional<double>, kMeasurementCount> measured{};
  const Figurine::State& st = *fig.state;
  const bool partial = !st.moved_all && st.moved.size() == I.nv &&
                       fig.outcomes.size() == static_cast<std::size_t>(kMeasurementCount);
  if (!partial) {
    measured = measureFigurine(fig.pool, 0);
  } else {
    for (int mi = 0; mi < kMeasurementCount; ++mi)
      if (!isVertical(measurementAt(mi))) measured[mi] = fig.outcomes[mi].measured_cm;
    std::array<bool, kMeasurementCount> seen{};
    const auto& P = fig.pool.mesh.positions;
    for (const CuttingPlane& cp : fig.pool.planes) {
      const bool moved = std::any_of(cp.near.begin(), cp.near.end(), [&](std::uint32_t v) { return st.moved[v] != 0; });
      std::optional<HullFigures> f;
      for (const PlaneMeasurement& pm : cp.measurements) {
        const auto id = findMeasurement(pm.name);
        if (!id || seen[index(*id)]) continue;
        seen[index(*id)] = true;
        if (!moved) continue;
        if (!f) f = fig.pool.measurePlane(cp, P);
        const double v = pm.quantity == PlaneQuantity::kGirth ? f->girth_m
                         : pm.quantity == PlaneQuantity::kWidth ? f->width_m
                                                                : f->depth_m;
        measured[index(*id)] = v * 100.0;
      }
    }
    const float floor_y = lowestY(P);
    for (const VerticalMeasure& v : fig.pool.vertical) {
      const auto id = findMeasurement(v.measurement);
      if (!id || seen[index(*id)]) continue;
      seen[index(*id)] = true;
      measured[index(*id)] = verticalValueOnFloor(fig.pool, v, P, floor_y) * 100.0;
    }
  }
  fig.outcomes.clear();
  for (int mi = 0; mi < kMeasurementCount; ++mi) {
    MeasurementOutcome o;
    o.id = measurementAt(mi);
    o.wanted_cm = fig.wanted_cm[mi];
    o.measured_cm = measured[mi];
    o.note = I.not_imposed_note[mi].empty() ? fig.state->dropped[mi] : I.not_imposed_note[mi];
    o.imposed = o.note.empty();
    fig.outcomes.push_back(o);
  }
  fig.planes.clear();
  for (std::size_t k = 0; k < I.planes.size(); ++k) {
    PlaneSolution ps;
    ps.plane = I.pool.planes[I.planes[k].plane].name;
    ps.r_u = fig.state->ru[k];
    ps.r_v = fig.state->rv[k];
    ps.length_scale = fig.state->s_len[k];
    fig.planes.push_back(ps);
  }
}

core::Result<Figurine> FigurineBuilder::build(const MeasurementValues& person_cm) const {
  std::array<bool, kMeasurementCount> required;
  required.fill(true);
  return build(person_cm, required);
}

core::Result<Figurine> FigurineBuilder::build(const MeasurementValues& person_cm,
                                              const std::array<bool, kMeasurementCount>& required) const {
  const Impl& I = *m_impl;
  for (int mi = 0; mi < kMeasurementCount; ++mi) FIG_RETURN_IF_ERROR(checkValue(measurementAt(mi), person_cm[mi]));
  std::vector<char> len_on(I.planes.size(), 1);
  std::array<std::string, kMeasurementCount> dropped;
  for (std::size_t k = 0; k < I.planes.size(); ++k) {
    const PlanePre& pp = I.planes[k];
    const core::Status s = checkPlane(I, pp, person_cm, true);
    if (s) continue;
    // A length that the user did not give (predicted) and that the pool cannot reach together
    // with the girth is left off: the plane falls back to E_u and the report says why.
    const int len_id = pp.width >= 0 ? pp.width : pp.depth;
    if (pp.girth >= 0 && len_id >= 0 && !required[len_id] && checkPlane(I, pp, person_cm, false)) {
      len_on[k] = 0;
      dropped[len_id] = "not reachable with this pool (" + s.message() + "); the girth is imposed alone";
      continue;
    }
    return s;
  }
  Figurine fig;
  fig.wanted_cm = person_cm;
  fig.pool = I.pool;
  fig.pool.members.resize(1);
  fig.pool.members[0].name = "individual";
  fig.pool.base_member = 0;
  fig.pool.description = "Figurine individual figurine (Grabbe 2003 §4) built from: " + I.pool.description;
  fig.state = std::make_shared<Figurine::State>();
  Figurine::State& st = *fig.state;
  const std::size_t np = I.planes.size();
  st.target_girth.assign(np, 0.0), st.target_width.assign(np, 0.0), st.target_depth.assign(np, 0.0);
  st.ru.assign(np, (I.m - 1) / 2.0), st.rv.assign(np, (I.m - 1) / 2.0);
  st.s_len.assign(np, 1.0);
  for (std::size_t k = 0; k < np; ++k) {
    const PlanePre& pp = I.planes[k];
    if (pp.girth >= 0) st.target_girth[k] = person_cm[pp.girth] / 100.0;
    if (pp.width >= 0) st.target_width[k] = person_cm[pp.width] / 100.0;
    if (pp.depth >= 0) st.target_depth[k] = person_cm[pp.depth] / 100.0;
  }
  st.rest.resize(I.nv);
  st.len_on = std::move(len_on);
  st.dropped = std::move(dropped);
  std::vector<std::size_t> all(np);
  std::iota(all.begin(), all.end(), 0);
  Runner run{I, fig, st, {}, {}, false};
  FIG_RETURN_IF_ERROR(run.run(all, true, true));
  fillOutcomes(I, fig);
  return fig;
}

core::Status FigurineBuilder::update(Figurine& figurine, MeasurementId id, double value_cm) const {
  return update(figurine, id, value_cm, FigurineUpdateOptions{});
}

core::Status FigurineBuilder::update(Figurine& figurine, MeasurementId id, double value_cm,
                                     const FigurineUpdateOptions& options) const {
  const Impl& I = *m_impl;
  if (!figurine.state) return core::Status::invalidArgument("figurine was not built by a FigurineBuilder");
  FIG_RETURN_IF_ERROR(checkValue(id, value_cm));
  const int mi = index(id);
  MeasurementValues want = figurine.wanted_cm;
  want[mi] = value_cm;
  // A slider value is the user's: a length it moves is imposed from now on.
  std::vector<char> len_on = figurine.state->len_on;
  for (int k : I.planes_of[mi]) {
    const PlanePre& pp = I.planes[k];
    if (pp.width == mi || pp.depth == mi) len_on[k] = 1;
    FIG_RETURN_IF_ERROR(checkPlane(I, pp, want, len_on[k] != 0));
  }
  // Work on a copy of the state so a failure leaves the figurine unchanged.
  Figurine next;
  next.pool = std::move(figurine.pool);
  next.wanted_cm = want;
  next.state = std::make_shared<Figurine::State>(*figurine.state);
  next.bone_scale = figurine.bone_scale;
  next.outcomes = figurine.outcomes;
  Figurine::State& st = *next.state;
  st.len_on = std::move(len_on);
  st.dropped[mi].clear();
  std::vector<std::size_t> dirty;
  for (int k : I.planes_of[mi]) {
    const PlanePre& pp = I.planes[k];
    // Keep the correction ratio of the previous solution as the warm start.
    auto retarget = [&](int id_slot, double& t) {
      if (id_slot == mi) t *= value_cm / figurine.wanted_cm[mi];
    };
    retarget(pp.girth, st.target_girth[k]);
    retarget(pp.width, st.target_width[k]);
    retarget(pp.depth, st.target_depth[k]);
    dirty.push_back(static_cast<std::size_t>(k));
  }
  const std::vector<glm::vec3> old_positions = next.pool.mesh.positions;
  const std::vector<Bone> old_bones = next.pool.skeleton.bones;
  Runner run{I, next, st, {}, {}, options.whole_mesh};
  const core::Status s = run.run(dirty, false, false);
  if (!s) {
    figurine.pool = std::move(next.pool);
    figurine.pool.mesh.positions = old_positions;
    figurine.pool.skeleton.bones = old_bones;
    return s;
  }
  fillOutcomes(I, next);
  figurine = std::move(next);
  return core::Status::ok();
}

std::array<std::optional<double>, kMeasurementCount> measureFigurine(const Pool& pool, int member) {
  std::array<std::optional<double>, kMeasurementCount> out{};
  if (member < 0 || member >= static_cast<int>(pool.members.size())) return out;
  const auto& P = pool.members[member].positions;
  for (const CuttingPlane& cp : pool.planes) {
    bool any = false;
    for (const PlaneMeasurement& pm : cp.measurements) {
      const auto id = findMeasurement(pm.name);
      if (id && !out[index(*id)]) any = true;
    }
    if (!any) continue;
    const HullFigures f = pool.measurePlane(cp, P);
    for (const PlaneMeasurement& pm : cp.measurements) {
      const auto id = findMeasurement(pm.name);
      if (!id || out[index(*id)]) continue;
      const double v = pm.quantity == PlaneQuantity::kGirth ? f.girth_m
                       : pm.quantity == PlaneQuantity::kWidth ? f.width_m
                                                              : f.depth_m;
      out[index(*id)] = v * 100.0;
    }
  }
  const float floor_y = lowestY(P);
  for (const VerticalMeasure& v : pool.vertical) {
    const auto id = findMeasurement(v.measurement);
    if (!id || out[index(*id)]) continue;
    if (v.from < 0 || v.from >= static_cast<int>(pool.landmarks.size()) ||
        v.to >= static_cast<int>(pool.landmarks.size()) ||
        pool.landmarks[v.from].vertex >= P.size() || (v.to >= 0 && pool.landmarks[v.to].vertex >= P.size()))
      continue;  // a broken pool carries no value for it (validate() names the fault)
    out[index(*id)] = verticalValueOnFloor(pool, v, P, floor_y) * 100.0;
  }
  return out;
}

}  // namespace figurine::avatar
