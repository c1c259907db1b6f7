#include "garment/mesher.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include <glm/geometric.hpp>

namespace figurine::garment {
namespace {

using core::Status;

// Seam samples closer than this fraction of the edge length to a panel corner are that corner,
// and seam breakpoints (corners of either side) closer than it are merged (see sideSamples).
constexpr float kCornerSnapEdges = 0.3f;

// A sample on a panel outline: polygon edge `edge`, parameter t in [0, 1) along it.
struct EdgeParam {
  int edge;
  float t;
};

bool insidePolygon(const std::vector<glm::vec2>& p, glm::vec2 q) {
  // Even-odd crossing test (Shimrat 1962, "Algorithm 112: position of point relative to polygon").
  bool in = false;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) {
    if ((p[i].y > q.y) != (p[j].y > q.y) &&
        q.x < (p[j].x - p[i].x) * (q.y - p[i].y) / (p[j].y - p[i].y) + p[i].x)
      in = !in;
  }
  return in;
}

float distanceToOutline(const std::vector<glm::vec2>& p, glm::vec2 q) {
  float best = 1e30f;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const glm::vec2 a = p[i], b = p[(i + 1) % p.size()];
    const glm::vec2 ab = b - a;
    const float l2 = glm::dot(ab, ab);
    const float t = l2 > 0 ? std::clamp(glm::dot(q - a, ab) / l2, 0.0f, 1.0f) : 0.0f;
    best = std::min(best, glm::length(q - (a + ab * t)));
  }
  return best;
}

// Maps arc-length fractions along a seam side to polygon edge parameters. A fraction within
// `snap_cm` of arc length of one of the side's corners is that corner: both sides of a seam are
// sampled at the same fractions, and a corner of one side (the shorts' outseam at the hip on the
// front) lies a few millimetres from the other side's corner in fraction; sampling both left a
// corner and a near-duplicate beside it on each side, joined by a 0.2 mm edge that the drape
// stretched by 125 % (and a hair-off duplicate that Delaunay dropped took its seam pair with it:
// a hole at the shorts' centre back). The caller merges breakpoints closer than snap_cm first.
std::vector<EdgeParam> sideSamples(const SeamSide& side, const Panel& panel,
                                   const std::vector<float>& fractions, float snap_cm) {
  const int n = static_cast<int>(panel.points_cm.size());
  const std::vector<int> idx = seamSidePoints(side, n);
  std::vector<float> cum{0.0f};
  for (std::size_t k = 0; k + 1 < idx.size(); ++k)
    cum.push_back(cum.back() + glm::length(panel.points_cm[static_cast<std::size_t>(idx[k + 1])] -
                                           panel.points_cm[static_cast<std::size_t>(idx[k])]));
  const float total = cum.back();
  std::vector<EdgeParam> out;
  for (float f : fractions) {
    const float s = f * total;
    // The nearest corner of the path (a polygon point is the start, t = 0, of its polygon edge).
    std::size_t corner = 0;
    for (std::size_t j = 1; j < cum.size(); ++j)
      if (std::abs(cum[j] - s) < std::abs(cum[corner] - s)) corner = j;
    if (std::abs(cum[corner] - s) < snap_cm) {
      out.push_back({idx[corner], 0.0f});
      continue;
    }
    std::size_t k = 0;
    while (k + 2 < cum.size() && s > cum[k + 1]) ++k;
    const float seg = cum[k + 1] - cum[k];
    const float local = std::clamp(seg > 0 ? (s - cum[k]) / seg : 0.0f, 0.0f, 1.0f);
    // Walking backward, path segment idx[k] → idx[k+1] is polygon edge idx[k+1] run in reverse.
    out.push_back(side.reversed ? EdgeParam{idx[k + 1], 1.0f - local} : EdgeParam{idx[k], local});
  }
  return out;
}

std::vector<float> cornerFractions(const SeamSide& side, const Panel& panel) {
  const int n = static_cast<int>(panel.points_cm.size());
  const std::vector<int> idx = seamSidePoints(side, n);
  std::vector<float> cum{0.0f};
  for (std::size_t k = 0; k + 1 < idx.size(); ++k)
    cum.push_back(cum.back() + glm::length(panel.points_cm[static_cast<std::size_t>(idx[k + 1])] -
                                           panel.points_cm[static_cast<std::size_t>(idx[k])]));
  for (float& c : cum) c /= cum.back();
  return cum;
}

struct Tri {
  std::uint32_t v[3];
  glm::dvec2 cc;
  double r2;
};

glm::dvec2 dv(glm::vec2 v) { return {v.x, v.y}; }

Tri makeTri(const std::vector<glm::dvec2>& pts, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  const glm::dvec2 A = pts[a], B = pts[b], C = pts[c];
  const double d = 2.0 * (A.x * (B.y - C.y) + B.x * (C.y - A.y) + C.x * (A.y - B.y));
  Tri t{{a, b, c}, {0, 0}, 1e300};
  if (std::abs(d) < 1e-300) return t;
  const double a2 = glm::dot(A, A), b2 = glm::dot(B, B), c2 = glm::dot(C, C);
  t.cc = {(a2 * (B.y - C.y) + b2 * (C.y - A.y) + c2 * (A.y - B.y)) / d,
          (a2 * (C.x - B.x) + b2 * (A.x - C.x) + c2 * (B.x - A.x)) / d};
  const glm::dvec2 r = A - t.cc;
  t.r2 = glm::dot(r, r);
  return t;
}

// Bowyer-Watson incremental Delaunay triangulation (Bowyer 1981, Watson 1981): each new point
// removes the triangles whose circumcircle contains it and re-triangulates the cavity as a fan.
std::vector<std::array<std::uint32_t, 3>> delaunay(const std::vector<glm::vec2>& input) {
  std::vector<glm::dvec2> pts;
  pts.reserve(input.size() + 3);
  glm::dvec2 lo(1e300), hi(-1e300);
  for (glm::vec2 p : input) {
    pts.push_back(dv(p));
    lo = glm::min(lo, pts.back());
    hi = glm::max(hi, pts.back());
  }
  const glm::dvec2 c = (lo + hi) * 0.5;
  const double s = std::max(hi.x - lo.x, hi.y - lo.y) * 20.0 + 1.0;
  const auto n = static_cast<std::uint32_t>(input.size());
  pts.push_back(c + glm::dvec2(-s, -s));
  pts.push_back(c + glm::dvec2(s, -s));
  pts.push_back(c + glm::dvec2(0, s));
  std::vector<Tri> tris{makeTri(pts, n, n + 1, n + 2)};
  std::vector<std::array<std::uint32_t, 2>> edges;
  for (std::uint32_t i = 0; i < n; ++i) {
    const glm::dvec2 p = pts[i];
    edges.clear();
    for (std::size_t k = 0; k < tris.size();) {
      const glm::dvec2 d = p - tris[k].cc;
      if (glm::dot(d, d) < tris[k].r2 * (1.0 - 1e-12)) {
        for (int e = 0; e < 3; ++e) edges.push_back({tris[k].v[e], tris[k].v[(e + 1) % 3]});
        tris[k] = tris.back();
        tris.pop_back();
      } else {
        ++k;
      }
    }
    // Cavity boundary: the edges not shared by two removed triangles.
    for (std::size_t a = 0; a < edges.size(); ++a) {
      bool shared = false;
      for (std::size_t b = 0; b < edges.size(); ++b)
        if (a != b && edges[a][0] == edges[b][1] && edges[a][1] == edges[b][0]) shared = true;
      if (!shared) tris.push_back(makeTri(pts, edges[a][0], edges[a][1], i));
    }
  }
  std::vector<std::array<std::uint32_t, 3>> out;
  for (const Tri& t : tris)
    if (t.v[0] < n && t.v[1] < n && t.v[2] < n) out.push_back({t.v[0], t.v[1], t.v[2]});
  return out;
}

}  // namespace

core::Result<PatternMesh> meshPattern(const Pattern& pattern, const std::vector<Panel>& panels,
                                      float edge_cm) {
  if (!(edge_cm >= 0.5f && edge_cm <= 20.0f))
    return Status::invalidArgument("edge length = " + std::to_string(edge_cm) +
                                   " cm must be in 0.5..20 cm");
  if (panels.size() != pattern.panels.size())
    return Status::invalidArgument("graded panel count does not match the pattern");
  const float h = edge_cm;

  // Outline parameters per panel edge; seam samples fixed first.
  std::vector<std::vector<std::vector<float>>> params(panels.size());
  std::vector<std::vector<std::uint8_t>> seam_edge(panels.size());
  for (std::size_t p = 0; p < panels.size(); ++p) {
    params[p].resize(panels[p].points_cm.size());
    seam_edge[p].assign(panels[p].points_cm.size(), 0);
  }
  struct SideSamples {
    int panel;
    std::vector<EdgeParam> samples;
  };
  std::vector<std::array<SideSamples, 2>> seam_samples;
  for (const Seam& s : pattern.seams) {
    const int pa = pattern.panelIndex(s.a.panel), pb = pattern.panelIndex(s.b.panel);
    const Panel& A = panels[static_cast<std::size_t>(pa)];
    const Panel& B = panels[static_cast<std::size_t>(pb)];
    // Breakpoints: the corners of both sides, in arc-length fractions.
    std::vector<float> br = cornerFractions(s.a, A);
    const std::vector<float> bb = cornerFractions(s.b, B);
    br.insert(br.end(), bb.begin(), bb.end());
    std::sort(br.begin(), br.end());
    const float len = std::max(seamSideLength_cm(s.a, A), seamSideLength_cm(s.b, B));
    // Corners of the two sides closer than the snap distance become one breakpoint (their
    // mean; the path ends stay at 0 and 1), where each side then takes its own corner.
    const float snap_cm = kCornerSnapEdges * h;
    {
      std::vector<float> merged;
      for (float b : br) {
        if (!merged.empty() && (b - merged.back()) * len < snap_cm) {
          if (merged.size() > 1 && b < 1.0f) merged.back() = 0.5f * (merged.back() + b);
          else if (b >= 1.0f) merged.back() = 1.0f;
          continue;
        }
        merged.push_back(b);
      }
      if (merged.size() < 2) merged = {0.0f, 1.0f};
      merged.front() = 0.0f;
      merged.back() = 1.0f;
      br = std::move(merged);
    }
    std::vector<float> fr{0.0f};
    for (std::size_t k = 0; k + 1 < br.size(); ++k) {
      const int m = std::max(1, static_cast<int>(std::lround((br[k + 1] - br[k]) * len / h)));
      for (int q = 1; q <= m; ++q) fr.push_back(br[k] + (br[k + 1] - br[k]) * q / m);
    }
    fr.back() = 1.0f;
    std::array<SideSamples, 2> ss{SideSamples{pa, sideSamples(s.a, A, fr, snap_cm)},
                                  SideSamples{pb, sideSamples(s.b, B, fr, snap_cm)}};
    for (const SideSamples& side : ss) {
      for (const EdgeParam& e : side.samples)
        if (e.t > 0.0f) params[static_cast<std::size_t>(side.panel)][static_cast<std::size_t>(e.edge)].push_back(e.t);
    }
    for (const SeamSide* side : {&s.a, &s.b}) {
      const int k = pattern.panelIndex(side->panel);
      const int n = static_cast<int>(panels[static_cast<std::size_t>(k)].points_cm.size());
      const std::vector<int> idx = seamSidePoints(*side, n);
      for (std::size_t q = 0; q + 1 < idx.size(); ++q)
        seam_edge[static_cast<std::size_t>(k)][static_cast<std::size_t>(side->reversed ? idx[q + 1] : idx[q])] = 1;
    }
    seam_samples.push_back(std::move(ss));
  }

  PatternMesh mesh;
  // Vertex index of (panel, edge, t) outline samples, for the seam pairing.
  std::vector<std::vector<std::vector<std::pair<float, std::uint32_t>>>> outline(panels.size());
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const auto& poly = panels[p].points_cm;
    const std::size_t n = poly.size();
    outline[p].resize(n);
    std::vector<glm::vec2> local;
    std::vector<std::uint32_t> local_ids;
    const auto base = static_cast<std::uint32_t>(mesh.points_cm.size());
    auto add = [&](glm::vec2 q, bool boundary) {
      local_ids.push_back(static_cast<std::uint32_t>(mesh.points_cm.size()));
      local.push_back(q);
      mesh.points_cm.push_back(q);
      mesh.panel.push_back(static_cast<std::uint16_t>(p));
      mesh.on_boundary.push_back(boundary ? 1 : 0);
    };
    for (std::size_t e = 0; e < n; ++e) {
      const glm::vec2 a = poly[e], b = poly[(e + 1) % n];
      std::vector<float>& ts = params[p][e];
      if (!seam_edge[p][e]) {
        const int m = std::max(1, static_cast<int>(std::lround(glm::length(b - a) / h)));
        for (int q = 1; q < m; ++q) ts.push_back(static_cast<float>(q) / m);
      }
      std::sort(ts.begin(), ts.end());
      outline[p][e].push_back({0.0f, static_cast<std::uint32_t>(mesh.points_cm.size())});
      add(a, true);
      for (float t : ts) {
        outline[p][e].push_back({t, static_cast<std::uint32_t>(mesh.points_cm.size())});
        add(a + (b - a) * t, true);
      }
    }
    // Interior: equilateral lattice in the grain frame, kept away from the outline.
    const glm::vec2 g = glm::normalize(panels[p].grain);
    const glm::vec2 gp(g.y, -g.x);
    float u0 = 1e30f, u1 = -1e30f, v0 = 1e30f, v1 = -1e30f;
    for (glm::vec2 q : poly) {
      u0 = std::min(u0, glm::dot(q, gp)); u1 = std::max(u1, glm::dot(q, gp));
      v0 = std::min(v0, glm::dot(q, g)); v1 = std::max(v1, glm::dot(q, g));
    }
    const float row = h * std::sqrt(3.0f) * 0.5f;
    int j = 0;
    for (float v = v0 + row * 0.5f; v < v1; v += row, ++j) {
      for (float u = u0 + (j % 2 ? h * 0.5f : 0.0f); u < u1; u += h) {
        const glm::vec2 q = gp * u + g * v;
        if (insidePolygon(poly, q) && distanceToOutline(poly, q) > 0.55f * h) add(q, false);
      }
    }
    for (const auto& tri : delaunay(local)) {
      const glm::vec2 A = local[tri[0]], B = local[tri[1]], C = local[tri[2]];
      const float area2 = (B.x - A.x) * (C.y - A.y) - (C.x - A.x) * (B.y - A.y);
      if (std::abs(area2) < 1e-6f * h * h) continue;
      if (!insidePolygon(poly, (A + B + C) / 3.0f)) continue;
      std::uint32_t ia = local_ids[tri[0]], ib = local_ids[tri[1]], ic = local_ids[tri[2]];
      if (area2 < 0) std::swap(ib, ic);
      mesh.triangles.insert(mesh.triangles.end(), {ia, ib, ic});
    }
    (void)base;
  }

  auto lookup = [&](int p, const EdgeParam& e) -> std::uint32_t {
    const auto& list = outline[static_cast<std::size_t>(p)][static_cast<std::size_t>(e.edge)];
    std::uint32_t best = list.front().second;
    float bd = 1e30f;
    for (const auto& [t, id] : list)
      if (std::abs(t - e.t) < bd) { bd = std::abs(t - e.t); best = id; }
    return best;
  };
  for (std::size_t s = 0; s < seam_samples.size(); ++s) {
    const auto& ss = seam_samples[s];
    for (std::size_t k = 0; k < ss[0].samples.size(); ++k) {
      mesh.seam_pairs.push_back({lookup(ss[0].panel, ss[0].samples[k]),
                                 lookup(ss[1].panel, ss[1].samples[k])});
      mesh.seam_of_pair.push_back(static_cast<std::uint16_t>(s));
    }
  }
  // A sample that Delaunay left out of every kept triangle (a near-duplicate of a corner, a sliver
  // dropped at a concave corner) would be a massless particle: drop it, and the seam pairs
  // through it (its neighbours on the seam still sew the edge).
  std::vector<std::uint8_t> used(mesh.points_cm.size(), 0);
  for (std::uint32_t v : mesh.triangles) used[v] = 1;
  if (std::find(used.begin(), used.end(), 0) != used.end()) {
    std::vector<std::uint32_t> remap(used.size(), 0);
    PatternMesh out;
    for (std::size_t v = 0; v < used.size(); ++v) {
      if (!used[v]) continue;
      remap[v] = static_cast<std::uint32_t>(out.points_cm.size());
      out.points_cm.push_back(mesh.points_cm[v]);
      out.panel.push_back(mesh.panel[v]);
      out.on_boundary.push_back(mesh.on_boundary[v]);
    }
    for (std::uint32_t v : mesh.triangles) out.triangles.push_back(remap[v]);
    for (std::size_t k = 0; k < mesh.seam_pairs.size(); ++k) {
      const auto& pr = mesh.seam_pairs[k];
      if (!used[pr[0]] || !used[pr[1]]) continue;
      out.seam_pairs.push_back({remap[pr[0]], remap[pr[1]]});
      out.seam_of_pair.push_back(mesh.seam_of_pair[k]);
    }
    mesh = std::move(out);
  }
  return mesh;
}

std::vector<std::uint32_t> weldMap(const PatternMesh& mesh, std::uint32_t* welded_count) {
  std::vector<std::uint32_t> parent(mesh.points_cm.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& pr : mesh.seam_pairs) {
    const std::uint32_t a = find(pr[0]), b = find(pr[1]);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::uint32_t count = 0;
  for (std::uint32_t i = 0; i < parent.size(); ++i) {
    parent[i] = find(i);
    if (parent[i] == i) ++count;
  }
  if (welded_count) *welded_count = count;
  return parent;
}

std::vector<std::array<std::uint32_t, 2>> boundaryEdges(const PatternMesh& mesh,
                                                        const std::vector<std::uint32_t>& weld) {
  std::map<std::array<std::uint32_t, 2>, int> count;
  for (std::size_t t = 0; t + 2 < mesh.triangles.size(); t += 3) {
    for (int e = 0; e < 3; ++e) {
      std::uint32_t a = weld[mesh.triangles[t + static_cast<std::size_t>(e)]];
      std::uint32_t b = weld[mesh.triangles[t + static_cast<std::size_t>((e + 1) % 3)]];
      if (a > b) std::swap(a, b);
      if (a != b) ++count[{a, b}];
    }
  }
  std::vector<std::array<std::uint32_t, 2>> out;
  for (const auto& [e, c] : count)
    if (c == 1) out.push_back(e);
  return out;
}

}  // namespace figurine::garment
