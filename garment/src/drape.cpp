#include "garment/drape.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <unordered_map>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "cloth/constraints.hpp"
#include "cloth/instance.hpp"
#include "cloth/solver.hpp"

namespace figurine::garment {
namespace {

using core::Status;
constexpr float kPi = 3.14159265358979f;

const BodyRegion* findRegion(const Body& body, const std::string& name) {
  for (const BodyRegion& r : body.regions)
    if (r.name == name) return &r;
  return nullptr;
}

glm::vec3 outward(const BodyRegion& r, const std::string& side) {
  const glm::vec3 left = glm::normalize(glm::cross(r.axis, r.front));
  if (side == "back") return -r.front;
  if (side == "left") return left;
  if (side == "right") return -left;
  return r.front;
}

// Uniform grid of body triangles for closest-point queries.
struct TriangleGrid {
  float cell = 0.03f;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
  static std::uint64_t key(int x, int y, int z) {
    return (static_cast<std::uint64_t>(x + 32768) << 40) |
           (static_cast<std::uint64_t>(y + 32768) << 20) | static_cast<std::uint64_t>(z + 32768);
  }
  int c(float v) const { return static_cast<int>(std::floor(v / cell)); }
};

}  // namespace

core::Status DrapeOptions::validate() const {
  auto bad = [](const std::string& f, double v, const char* rule) {
    return Status::invalidArgument(f + " = " + std::to_string(v) + " must be " + rule);
  };
  if (!(edge_cm >= 0.5f && edge_cm <= 20.0f)) return bad("edge_cm", edge_cm, "in 0.5..20 cm");
  if (!(clearance_cm >= 0.0f && clearance_cm <= 30.0f))
    return bad("clearance_cm", clearance_cm, "in 0..30 cm");
  if (sew_frames < 1 || sew_frames > 10000) return bad("sew_frames", sew_frames, "in 1..10000");
  if (max_settle_frames < 0 || max_settle_frames > 100000)
    return bad("max_settle_frames", max_settle_frames, "in 0..100000");
  if (!(rest_speed_m_s > 0.0f)) return bad("rest_speed_m_s", rest_speed_m_s, "> 0");
  if (!(dt_s > 0.0f && dt_s <= 0.1f)) return bad("dt_s", dt_s, "in (0, 0.1] s");
  if (substeps < 1 || substeps > 256) return bad("substeps", substeps, "in 1..256");
  if (threads < 1 || threads > 16) return bad("threads", threads, "in 1..16");
  return Status::ok();
}

core::Result<std::vector<glm::vec3>> placePanels(const Pattern& pattern, const std::string& size,
                                                 const PatternMesh& mesh, const Body& body,
                                                 float clearance_cm) {
  FIG_ASSIGN_OR_RETURN(const std::vector<Panel> panels, pattern.gradedPanels(size));
  // Radius per region: outside the body by the clearance, and large enough that the region's
  // panels, laid side by side at their widest, fit around the circle without overlapping.
  std::map<std::string, float> width_cm;
  std::vector<float> centre_x(panels.size());
  for (std::size_t p = 0; p < panels.size(); ++p) {
    float lo = 1e30f, hi = -1e30f;
    for (glm::vec2 q : panels[p].points_cm) { lo = std::min(lo, q.x); hi = std::max(hi, q.x); }
    centre_x[p] = 0.5f * (lo + hi);
    width_cm[panels[p].placement.region] += hi - lo;
  }
  std::map<std::string, float> radius_m;
  for (const Panel& pn : panels) {
    const BodyRegion* r = findRegion(body, pn.placement.region);
    if (!r)
      return Status::notFound("garment '" + pattern.name + "' cannot be placed on this figurine: panel '" +
                              pn.name + "' needs body region '" + pn.placement.region +
                              "', which the figurine does not have");
    if (!(r->radius_m > 0.0f) || !std::isfinite(r->radius_m))
      return Status::invalidArgument("body region '" + r->name + "': radius_m must be > 0");
    radius_m[r->name] = std::max(r->radius_m + clearance_cm * 0.01f,
                                 width_cm[r->name] * 0.01f / (2.0f * kPi) * 1.02f);
  }
  std::vector<glm::vec3> out(mesh.points_cm.size());
  for (std::size_t v = 0; v < out.size(); ++v) {
    const Panel& pn = panels[mesh.panel[v]];
    const BodyRegion& r = *findRegion(body, pn.placement.region);
    const float rad = radius_m[r.name];
    const glm::vec3 o = outward(r, pn.placement.side);
    const glm::vec3 right = glm::normalize(glm::cross(r.axis, o));
    const glm::vec2 q = mesh.points_cm[v];
    // Wrap: arc length along the circle equals the panel's x distance from its centre line.
    const float theta = (q.x - centre_x[mesh.panel[v]]) * 0.01f / rad;
    out[v] = r.anchor_m + r.axis * ((q.y - pn.placement.anchor_y_cm) * 0.01f) +
             (o * std::cos(theta) + right * std::sin(theta)) * rad;
  }
  return out;
}

std::vector<float> signedDistanceToBody(const Body& body, const std::vector<glm::vec3>& points,
                                        float search_m) {
  TriangleGrid grid;
  grid.cell = std::max(search_m, 0.01f);
  const auto& P = body.positions_m;
  const auto& T = body.triangles;
  for (std::uint32_t t = 0; t + 2 < T.size(); t += 3) {
    glm::vec3 lo = glm::min(glm::min(P[T[t]], P[T[t + 1]]), P[T[t + 2]]);
    glm::vec3 hi = glm::max(glm::max(P[T[t]], P[T[t + 1]]), P[T[t + 2]]);
    for (int x = grid.c(lo.x); x <= grid.c(hi.x); ++x)
      for (int y = grid.c(lo.y); y <= grid.c(hi.y); ++y)
        for (int z = grid.c(lo.z); z <= grid.c(hi.z); ++z)
          grid.cells[TriangleGrid::key(x, y, z)].push_back(t);
  }
  std::vector<float> out(points.size(), search_m);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const glm::vec3 p = points[i];
    float best = search_m * search_m;
    float sign = 1.0f;
    const int cx = grid.c(p.x), cy = grid.c(p.y), cz = grid.c(p.z);
    for (int x = cx - 1; x <= cx + 1; ++x)
      for (int y = cy - 1; y <= cy + 1; ++y)
        for (int z = cz - 1; z <= cz + 1; ++z) {
          const auto it = grid.cells.find(TriangleGrid::key(x, y, z));
          if (it == grid.cells.end()) continue;
          for (std::uint32_t t : it->second) {
            const glm::vec3 a = P[T[t]], b = P[T[t + 1]], c = P[T[t + 2]];
            const glm::vec3 q = cloth::closestPointOnTriangle(p, a, b, c);
            const glm::vec3 d = p - q;
            const float d2 = glm::dot(d, d);
            if (d2 < best) {
              best = d2;
              const glm::vec3 n = glm::cross(b - a, c - a);
              sign = glm::dot(d, n) < 0.0f ? -1.0f : 1.0f;
            }
          }
        }
    if (best < search_m * search_m) out[i] = sign * std::sqrt(best);
  }
  return out;
}

core::Result<DrapedGarment> drape(const Pattern& pattern, const std::string& size, const Body& body,
                                  const DrapeOptions& options) {
  FIG_RETURN_IF_ERROR(options.validate());
  if (body.triangles.empty() || body.triangles.size() % 3 != 0)
    return Status::invalidArgument("body: triangle index count " +
                                   std::to_string(body.triangles.size()) +
                                   " must be a positive multiple of 3");
  for (std::uint32_t i : body.triangles)
    if (i >= body.positions_m.size())
      return Status::invalidArgument("body: triangle index " + std::to_string(i) +
                                     " is out of range");
  FIG_ASSIGN_OR_RETURN(const std::vector<Panel> panels, pattern.gradedPanels(size));
  DrapedGarment g;
  g.garment = pattern.name;
  g.size = size;
  FIG_ASSIGN_OR_RETURN(g.mesh, meshPattern(pattern, panels, options.edge_cm));
  g.weld = weldMap(g.mesh, &g.welded_count);
  FIG_ASSIGN_OR_RETURN(std::vector<glm::vec3> placed,
                       placePanels(pattern, size, g.mesh, body, options.clearance_cm));

  // Rest shape: the flat pattern (metres), panels laid 10 m apart so no two touch at rest.
  cloth::FabricDesc desc;
  desc.rest_positions.resize(g.mesh.points_cm.size());
  for (std::size_t v = 0; v < desc.rest_positions.size(); ++v)
    desc.rest_positions[v] = {g.mesh.points_cm[v].x * 0.01f + 10.0f * g.mesh.panel[v],
                              g.mesh.points_cm[v].y * 0.01f, 0.0f};
  desc.triangles = g.mesh.triangles;
  desc.areal_density_kg_m2 = pattern.fabric.areal_density_g_m2 * 1e-3f;
  FIG_ASSIGN_OR_RETURN(cloth::Fabric fabric, cloth::Fabric::build(desc));
  g.fabric = std::make_shared<const cloth::Fabric>(std::move(fabric));
  FIG_ASSIGN_OR_RETURN(cloth::Instance inst, cloth::Instance::create(g.fabric, placed));

  cloth::SimParams params;
  params.substeps = options.substeps;
  params.stretch_compliance = pattern.fabric.stretch_compliance;
  params.shear_compliance = pattern.fabric.shear_compliance;
  params.bend_compliance = pattern.fabric.bend_compliance;
  params.static_friction = pattern.fabric.friction;
  params.dynamic_friction = pattern.fabric.friction * 0.8f;
  params.skin_offset_m = std::clamp(pattern.fabric.thickness_mm * 1e-3f + 0.002f, 0.0f, 0.05f);
  params.tethers = false;
  params.damping_per_s = 6.0f;
  const glm::vec3 gravity = params.gravity_m_s2;
  params.gravity_m_s2 = glm::vec3(0.0f);  // sewing happens without gravity, then it drapes
  FIG_RETURN_IF_ERROR(inst.setParams(params));
  FIG_RETURN_IF_ERROR(inst.setBodyMesh(body.positions_m, body.triangles));

  std::vector<std::uint32_t> seams;
  std::vector<float> start_len;
  for (const auto& pr : g.mesh.seam_pairs) {
    const float len = glm::length(placed[pr[0]] - placed[pr[1]]);
    FIG_ASSIGN_OR_RETURN(std::uint32_t id, inst.addSeam(pr[0], pr[1], len, 0.0f));
    seams.push_back(id);
    start_len.push_back(len);
  }
  FIG_ASSIGN_OR_RETURN(cloth::Solver solver, cloth::Solver::create({options.threads}));
  const int planned = options.sew_frames + options.max_settle_frames;
  const auto t0 = std::chrono::steady_clock::now();
  // Sewing: each seam's target length shrinks linearly to zero over sew_frames; at zero the two
  // particles are welded (rigid zero-length constraint, merged in the output mesh).
  for (int f = 1; f <= options.sew_frames; ++f) {
    const float k = 1.0f - static_cast<float>(f) / options.sew_frames;
    for (std::size_t s = 0; s < seams.size(); ++s)
      FIG_RETURN_IF_ERROR(inst.setSeamLength(seams[s], start_len[s] * k));
    FIG_RETURN_IF_ERROR(solver.step(inst, options.dt_s).withContext("sewing frame " + std::to_string(f)));
    ++g.frames;
    if (options.progress) options.progress(g.frames, planned);
  }
  params.gravity_m_s2 = options.gravity ? gravity : glm::vec3(0.0f);
  FIG_RETURN_IF_ERROR(inst.setParams(params));
  const auto t1 = std::chrono::steady_clock::now();
  int settle = 0;
  for (; settle < options.max_settle_frames; ++settle) {
    FIG_RETURN_IF_ERROR(solver.step(inst, options.dt_s).withContext("drape frame " + std::to_string(g.frames + 1)));
    ++g.frames;
    if (options.progress) options.progress(g.frames, planned);
    if (settle >= 30 && inst.lastStats().max_speed_m_s < options.rest_speed_m_s) {
      g.settled = true;
      ++settle;
      break;
    }
  }
  const auto t2 = std::chrono::steady_clock::now();
  g.wall_s = std::chrono::duration<double>(t2 - t0).count();
  g.ms_per_frame_draped =
      settle > 0 ? std::chrono::duration<double, std::milli>(t2 - t1).count() / settle : 0.0;
  g.positions_m.assign(inst.positions().begin(), inst.positions().end());
  // Welded vertices share one position: the mean of the pair.
  std::vector<glm::vec3> sum(g.positions_m.size(), glm::vec3(0.0f));
  std::vector<int> cnt(g.positions_m.size(), 0);
  for (std::size_t v = 0; v < g.positions_m.size(); ++v) { sum[g.weld[v]] += g.positions_m[v]; ++cnt[g.weld[v]]; }
  for (std::size_t v = 0; v < g.positions_m.size(); ++v) g.positions_m[v] = sum[g.weld[v]] / static_cast<float>(cnt[g.weld[v]]);
  // Per-vertex stretch: the largest elongation max(0, len/rest − 1) over the vertex's stretch
  // edges. Compression (wrinkles) is not tightness, so it does not count.
  g.strain.assign(g.positions_m.size(), 0.0f);
  for (const cloth::DistanceConstraint& c : g.fabric->constraints(cloth::Phase::kStretch)) {
    if (c.rest_length_m <= 0.0f) continue;
    const float e = glm::length(g.positions_m[c.i] - g.positions_m[c.j]) / c.rest_length_m - 1.0f;
    g.strain[c.i] = std::max(g.strain[c.i], e);
    g.strain[c.j] = std::max(g.strain[c.j], e);
  }
  return g;
}

namespace {

float cross2(glm::vec2 o, glm::vec2 a, glm::vec2 b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Perimeter of the convex hull by Andrew's monotone chain (Andrew 1979).
float hullPerimeter(std::vector<glm::vec2> p) {
  if (p.size() < 3) return 0.0f;
  std::sort(p.begin(), p.end(), [](glm::vec2 a, glm::vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  std::vector<glm::vec2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross2(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross2(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  float per = 0.0f;
  for (std::size_t i = 0; i < h.size(); ++i) per += glm::length(h[(i + 1) % h.size()] - h[i]);
  return per;
}

}  // namespace

FitReport measureFit(const DrapedGarment& draped, const Pattern& pattern, const Body& body,
                     const FitThresholds& th) {
  FitReport rep;
  rep.garment = draped.garment;
  rep.size = draped.size;
  const auto& X = draped.positions_m;
  const auto& tri = draped.mesh.triangles;
  for (const BodyRing& ring : body.rings) {
    const glm::vec3 n = glm::normalize(ring.normal);
    const glm::vec3 u = glm::normalize(glm::abs(n.x) < 0.9f ? glm::cross(n, glm::vec3(1, 0, 0))
                                                            : glm::cross(n, glm::vec3(0, 1, 0)));
    const glm::vec3 w = glm::cross(n, u);
    std::vector<glm::vec2> cut;
    float max_strain = 0.0f;
    std::vector<float> near_strain;
    bool covered = false;
    for (std::size_t t = 0; t + 2 < tri.size(); t += 3) {
      const std::uint32_t v[3] = {tri[t], tri[t + 1], tri[t + 2]};
      const std::string& reg = pattern.panels[draped.mesh.panel[v[0]]].placement.region;
      if (std::find(ring.regions.begin(), ring.regions.end(), reg) == ring.regions.end()) continue;
      float d[3];
      for (int e = 0; e < 3; ++e) d[e] = glm::dot(X[v[e]] - ring.center_m, n);
      for (int e = 0; e < 3; ++e) {
        const int f = (e + 1) % 3;
        if ((d[e] < 0) != (d[f] < 0)) {
          const glm::vec3 p = X[v[e]] + (X[v[f]] - X[v[e]]) * (d[e] / (d[e] - d[f]));
          cut.emplace_back(glm::dot(p - ring.center_m, u), glm::dot(p - ring.center_m, w));
          covered = true;
        }
      }
      for (int e = 0; e < 3; ++e)
        if (std::abs(d[e]) < 0.03f) {
          max_strain = std::max(max_strain, draped.strain[v[e]]);
          near_strain.push_back(draped.strain[v[e]]);
        }
    }
    if (!covered) continue;
    RegionFit rf;
    rf.region = ring.name;
    rf.garment_girth_cm = hullPerimeter(cut) * 100.0f;
    rf.body_girth_cm = ring.girth_m * 100.0f;
    rf.ease_cm = rf.garment_girth_cm - rf.body_girth_cm;
    rf.max_strain = max_strain;
    const bool torso = std::find(ring.regions.begin(), ring.regions.end(), "torso") != ring.regions.end() ||
                       std::find(ring.regions.begin(), ring.regions.end(), "pelvis") != ring.regions.end();
    const float loose = torso ? th.loose_ease_torso_cm : th.loose_ease_limb_cm;
    // The verdict uses the 90th percentile of the strain near the ring: single spikes at seam
    // ends and welded corners do not make a garment tight, a stretched band does.
    float p90 = 0.0f;
    if (!near_strain.empty()) {
      const std::size_t k = near_strain.size() * 9 / 10;
      std::nth_element(near_strain.begin(), near_strain.begin() + static_cast<std::ptrdiff_t>(k), near_strain.end());
      p90 = near_strain[k];
    }
    rf.verdict = (p90 > th.tight_strain || rf.ease_cm < th.tight_ease_cm) ? "too_tight"
                 : rf.ease_cm > loose                                            ? "loose"
                                                                                 : "fits";
    rep.regions.push_back(rf);
  }
  const std::vector<float> sd = signedDistanceToBody(body, X);
  float deepest = 0.0f;
  for (float s : sd) deepest = std::min(deepest, s);
  rep.max_penetration_mm = deepest < 0.0f ? -deepest * 1000.0f : 0.0f;
  return rep;
}

std::string fitReportJson(const std::vector<FitReport>& reports) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  auto r1 = [](float v) { return std::round(static_cast<double>(v) * 10.0) / 10.0; };
  for (const FitReport& r : reports) {
    nlohmann::ordered_json g;
    g["garment"] = r.garment;
    g["size"] = r.size;
    g["regions"] = nlohmann::ordered_json::array();
    for (const RegionFit& f : r.regions) {
      nlohmann::ordered_json j;
      j["region"] = f.region;
      j["garment_girth_cm"] = r1(f.garment_girth_cm);
      j["body_girth_cm"] = r1(f.body_girth_cm);
      j["ease_cm"] = r1(f.ease_cm);
      j["max_strain"] = std::round(static_cast<double>(f.max_strain) * 1000.0) / 1000.0;
      j["verdict"] = f.verdict;
      g["regions"].push_back(j);
    }
    g["max_penetration_mm"] = r1(r.max_penetration_mm);
    out.push_back(g);
  }
  return out.dump(2) + "\n";
}

}  // namespace figurine::garment
