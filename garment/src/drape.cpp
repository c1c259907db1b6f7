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
#include "garment/body_collider.hpp"
#include "garment/body_proxy.hpp"
#include "pseudonormal.hpp"
#include "ray_triangle.hpp"
#include "triangle_grid.hpp"

namespace figurine::garment {
namespace {

using core::Status;
constexpr float kPi = 3.14159265358979f;
// Height above the crotch over which a leg panel's placement moves from the leg's cylinder onto
// the pelvis's (placePanels).
constexpr float kSeatBlend_m = 0.04f;
// Length of the shoulder seam's inner (neck) end that is not pinned (planAnchors), cm.
constexpr float kNeckFree_cm = 3.0f;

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

using detail::TriangleGrid;

// Nearest ray hit on the body within max_t (metres), or a negative value.
float nearestHit(const Body& body, const glm::vec3& o, const glm::vec3& d, float max_t) {
  float best = -1.0f;
  const auto& P = body.positions_m;
  const auto& T = body.triangles;
  for (std::size_t t = 0; t + 2 < T.size(); t += 3) {
    const float h = detail::rayTriangle(o, d, P[T[t]], P[T[t + 1]], P[T[t + 2]], 1e-12f);
    if (h >= 0.0f && h <= max_t && (best < 0.0f || h < best)) best = h;
  }
  return best;
}

const BodyRing* findRing(const Body& body, const std::string& name) {
  for (const BodyRing& r : body.rings)
    if (r.name == name) return &r;
  return nullptr;
}

// The pinned particles of a garment and where they go (see DrapeOptions::anchor).
struct AnchorPlan {
  std::vector<std::uint32_t> particles;
  std::vector<glm::vec3> targets;
};

// The pin targets of a waistband spread by rest arc length (see planAnchors); one per band
// particle, or empty where the body loop at the band's height is not closed (rays missing it) or
// the band has fewer than 8 distinct vertices.
std::vector<glm::vec3> spreadBand(const Body& body, const BodyRing& waist, const glm::vec3& u, const glm::vec3& w,
                                  const std::vector<std::uint32_t>& band, const std::vector<float>& band_h,
                                  const PatternMesh& mesh, const std::vector<std::uint32_t>& weld,
                                  const std::vector<glm::vec3>& rep_pos, float stand_m) {
  const glm::vec3 nrm = glm::normalize(waist.normal);
  // Distinct welded vertices of the band, in angle order round the ring centre.
  struct Rep { std::uint32_t id; float angle, h; std::vector<std::uint32_t> members; };
  std::vector<Rep> reps;
  std::unordered_map<std::uint32_t, std::size_t> rep_index;
  float h_mean = 0.0f;
  for (std::size_t k = 0; k < band.size(); ++k) {
    const std::uint32_t r = weld[band[k]];
    auto [it, fresh] = rep_index.emplace(r, reps.size());
    if (fresh) {
      const glm::vec3 d = rep_pos[r] - waist.center_m;
      reps.push_back({r, std::atan2(glm::dot(d, w), glm::dot(d, u)), band_h[k], {}});
    }
    reps[it->second].members.push_back(band[k]);
    h_mean += band_h[k];
  }
  if (reps.size() < 8) return {};
  h_mean /= static_cast<float>(band.size());
  std::sort(reps.begin(), reps.end(), [](const Rep& a, const Rep& b) { return a.angle < b.angle; });
  // Rest length between neighbours: the pattern distance of two members on one panel; across an
  // unsewn gap (none on a closed band) the distance where sewing left them.
  std::vector<float> cum(reps.size() + 1, 0.0f);
  for (std::size_t i = 0; i < reps.size(); ++i) {
    const Rep& a = reps[i];
    const Rep& b = reps[(i + 1) % reps.size()];
    float d_m = -1.0f;
    for (std::uint32_t x : a.members)
      for (std::uint32_t y : b.members)
        if (mesh.panel[x] == mesh.panel[y]) {
          const float l = glm::length(mesh.points_cm[x] - mesh.points_cm[y]) * 0.01f;
          d_m = d_m < 0.0f ? l : std::min(d_m, l);
        }
    if (d_m < 0.0f) d_m = glm::length(rep_pos[a.id] - rep_pos[b.id]);
    cum[i + 1] = cum[i] + d_m;
  }
  const float rest_total = cum.back();
  // The body loop at the band's mean height, standing off by stand_m (kLoopRays rays).
  constexpr int kLoopRays = 128;
  const glm::vec3 o = waist.center_m + nrm * h_mean;
  std::vector<glm::vec3> loop;
  std::vector<float> loop_angle;
  for (int j = 0; j < kLoopRays; ++j) {
    const float a = -kPi + 2.0f * kPi * (static_cast<float>(j) + 0.5f) / kLoopRays;
    const glm::vec3 d = u * std::cos(a) + w * std::sin(a);
    const float h = nearestHit(body, o, d, 1.0f);
    if (h < 0.0f) continue;  // a ray through a mesh edge may slip between its two triangles
    loop.push_back(o + d * (h + stand_m));
    loop_angle.push_back(a);
  }
  if (loop.size() < kLoopRays * 3 / 4) return {};
  std::vector<float> arc(loop.size() + 1, 0.0f);
  for (std::size_t j = 0; j < loop.size(); ++j) arc[j + 1] = arc[j] + glm::length(loop[(j + 1) % loop.size()] - loop[j]);
  const float loop_len = arc.back();
  if (!(rest_total > 0.0f) || !(loop_len > 0.0f)) return {};
  // Arc position of an angle on the loop, and the loop point at an arc position.
  auto arcOf = [&](float a) {
    // Loop segment j runs from ray j to ray j + 1 (the last one back round to the first).
    const std::size_t m = loop.size();
    std::size_t j = static_cast<std::size_t>(std::upper_bound(loop_angle.begin(), loop_angle.end(), a) - loop_angle.begin());
    j = (j + m - 1) % m;
    float span = loop_angle[(j + 1) % m] - loop_angle[j];
    float along = a - loop_angle[j];
    if (span <= 0.0f) span += 2.0f * kPi;
    if (along < 0.0f) along += 2.0f * kPi;
    const float s = arc[j] + std::clamp(along / span, 0.0f, 1.0f) * (arc[j + 1] - arc[j]);
    return std::fmod(s + loop_len, loop_len);
  };
  auto pointAt = [&](float s) {
    s = std::fmod(std::fmod(s, loop_len) + loop_len, loop_len);
    const std::size_t j = static_cast<std::size_t>(std::upper_bound(arc.begin(), arc.end(), s) - arc.begin()) - 1;
    const std::size_t jn = (j + 1) % loop.size();
    const float seg = arc[j + 1] - arc[j];
    return glm::mix(loop[j], loop[jn], seg > 0.0f ? (s - arc[j]) / seg : 0.0f);
  };
  // Turn: circular mean of (sewn arc position − spread arc position).
  float cs = 0.0f, sn = 0.0f;
  for (std::size_t i = 0; i < reps.size(); ++i) {
    const float diff = (arcOf(reps[i].angle) - cum[i] / rest_total * loop_len) / loop_len * 2.0f * kPi;
    cs += std::cos(diff);
    sn += std::sin(diff);
  }
  const float turn = std::atan2(sn, cs) / (2.0f * kPi) * loop_len;
  std::unordered_map<std::uint32_t, glm::vec3> target_of;
  for (std::size_t i = 0; i < reps.size(); ++i)
    target_of[reps[i].id] = pointAt(turn + cum[i] / rest_total * loop_len) + nrm * (reps[i].h - h_mean);
  std::vector<glm::vec3> out(band.size());
  for (std::size_t k = 0; k < band.size(); ++k) out[k] = target_of[weld[band[k]]];
  return out;
}

AnchorPlan planAnchors(const Pattern& pattern, const std::string& size, const std::vector<Panel>& panels,
                       const PatternMesh& mesh, const std::vector<std::uint32_t>& weld,
                       const std::vector<glm::vec3>& x, const Body& body, float offset_m) {
  AnchorPlan plan;
  const auto size_step = pattern.sizeStep(size);
  const int step = size_step ? *size_step : 0;
  const std::size_t n = mesh.points_cm.size();
  std::vector<std::uint8_t> sewn(n, 0), shoulder(n, 0);
  for (std::size_t k = 0; k < mesh.seam_pairs.size(); ++k) {
    const bool sh = pattern.seams[mesh.seam_of_pair[k]].name.find("shoulder") != std::string::npos;
    for (std::uint32_t v : mesh.seam_pairs[k]) {
      sewn[v] = 1;
      if (sh) shoulder[v] = 1;
    }
  }
  std::vector<float> lo(panels.size(), 1e30f), hi(panels.size(), -1e30f);
  for (std::size_t v = 0; v < n; ++v) {
    lo[mesh.panel[v]] = std::min(lo[mesh.panel[v]], mesh.points_cm[v].y);
    hi[mesh.panel[v]] = std::max(hi[mesh.panel[v]], mesh.points_cm[v].y);
  }
  // Welded particles share one target: computed once per representative.
  std::vector<std::int64_t> rep_target(n, -1);
  std::vector<glm::vec3> rep_pos(n, glm::vec3(0.0f));
  std::vector<int> rep_cnt(n, 0);
  for (std::size_t v = 0; v < n; ++v) { rep_pos[weld[v]] += x[v]; ++rep_cnt[weld[v]]; }
  for (std::size_t v = 0; v < n; ++v)
    if (rep_cnt[v] > 0) rep_pos[v] /= static_cast<float>(rep_cnt[v]);

  // Waistband: the top edge of pelvis and leg panels, its waist measure line on the waist ring.
  const BodyRing* waist = findRing(body, "waist");
  std::vector<std::uint32_t> band;
  std::vector<float> band_h;  // height of each band particle above the ring plane (m)
  for (std::size_t v = 0; v < n && waist; ++v) {
    const std::size_t p = mesh.panel[v];
    const std::string& region = panels[p].placement.region;
    if (region != "pelvis" && region != "left_leg" && region != "right_leg") continue;
    const float y = mesh.points_cm[v].y;
    if (!mesh.on_boundary[v] || y < 0.5f * (lo[p] + hi[p]) || y < hi[p] - 5.0f) continue;
    if (sewn[v] && y < hi[p] - 1.0f) continue;  // side seams below the band's corners
    float line = hi[p];
    for (const Measure& m : pattern.measures)
      if (m.region == "waist" && std::find(m.panels.begin(), m.panels.end(), panels[p].name) != m.panels.end())
        line = m.y_cm + m.grade_y_cm_per_step * static_cast<float>(step);
    band.push_back(static_cast<std::uint32_t>(v));
    band_h.push_back((y - line) * 0.01f);
  }
  if (!band.empty()) {
    const glm::vec3 nrm = glm::normalize(waist->normal);
    std::vector<float> hit(band.size(), -1.0f);
    std::vector<glm::vec3> dir(band.size());
    std::vector<std::pair<float, glm::vec3>> loop;  // (angle, hit point) for the body perimeter
    const glm::vec3 u = glm::normalize(glm::abs(nrm.x) < 0.9f ? glm::cross(nrm, glm::vec3(1, 0, 0))
                                                              : glm::cross(nrm, glm::vec3(0, 1, 0)));
    const glm::vec3 w = glm::cross(nrm, u);
    for (std::size_t k = 0; k < band.size(); ++k) {
      const glm::vec3 r = rep_pos[weld[band[k]]] - waist->center_m;
      const glm::vec3 rp = r - nrm * glm::dot(r, nrm);
      if (glm::length(rp) < 1e-4f) continue;
      dir[k] = glm::normalize(rp);
      const glm::vec3 o = waist->center_m + nrm * band_h[k];
      hit[k] = nearestHit(body, o, dir[k], 1.0f);
      if (hit[k] >= 0.0f && std::abs(band_h[k]) < 0.02f)
        loop.emplace_back(std::atan2(glm::dot(dir[k], w), glm::dot(dir[k], u)), o + dir[k] * hit[k]);
    }
    // The band's rest girth (its waist measure on the flat pattern, else its edge lengths) against
    // the body's girth at the skin offset: a band with ease stands off by ease / 2π all round.
    float band_rest_m = 0.0f;
    for (const Measure& m : pattern.measures)
      if (m.region == "waist") {
        const auto g = pattern.finishedGirth_cm(m, size);
        if (g) band_rest_m = *g * 0.01f;
        break;
      }
    std::sort(loop.begin(), loop.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    float body_m = 0.0f;
    for (std::size_t k = 0; k < loop.size(); ++k)
      body_m += glm::length(loop[(k + 1) % loop.size()].second - loop[k].second);
    body_m += 2.0f * kPi * offset_m;
    const float stand_off_m = loop.size() >= 8 && band_rest_m > body_m ? (band_rest_m - body_m) / (2.0f * kPi) : 0.0f;
    // Where along the loop each pin goes: by the band's rest length, not by the angle at which
    // sewing left it. Sewing does not close a band evenly round an oval waist, and pins sent
    // radially out from where they were kept that unevenness: the edges between the skirt 38's
    // pins ranged from 26 % compressed to 17 % stretched (orange in the fit map on a waist that
    // fits). The band's welded vertices in angle order, each one's rest arc length from the
    // first (pattern distances within a panel), are spread over a dense loop of the body at the
    // band's mean height, standing off as above, turned to fit their sewn angles best (circular
    // mean of the differences).
    const std::vector<glm::vec3> spread = spreadBand(body, *waist, u, w, band, band_h, mesh, weld, rep_pos,
                                                     offset_m + stand_off_m);
    for (std::size_t k = 0; k < band.size(); ++k) {
      if (!spread.empty()) {
        plan.particles.push_back(band[k]);
        plan.targets.push_back(spread[k]);
        continue;
      }
      if (hit[k] < 0.0f) continue;
      const glm::vec3 o = waist->center_m + nrm * band_h[k];
      plan.particles.push_back(band[k]);
      plan.targets.push_back(o + dir[k] * (hit[k] + offset_m + stand_off_m));
    }
  }

  // Shoulder seams of torso panels: onto the body surface below them (the top-most hit of a
  // vertical ray from 10 cm above, within 15 cm below the seam).
  // The inner kNeckFree_cm of each shoulder seam stays free: pinned there, the side neck point
  // landed high on the neck's slope and the back neckline between the two pins was stretched
  // round the back of the neck (T-shirt 38: 81 %, skin through the band); free, the neckline
  // settles on the neck base under its own tension.
  std::vector<float> inner_x(panels.size(), 1e30f);
  for (std::size_t v = 0; v < n; ++v)
    if (shoulder[v]) inner_x[mesh.panel[v]] = std::min(inner_x[mesh.panel[v]], std::abs(mesh.points_cm[v].x));

  const glm::vec3 up(0.0f, 1.0f, 0.0f);
  for (std::size_t v = 0; v < n; ++v) {
    if (!shoulder[v] || panels[mesh.panel[v]].placement.region != "torso") continue;
    if (std::abs(mesh.points_cm[v].x) < inner_x[mesh.panel[v]] + kNeckFree_cm) continue;
    const std::uint32_t r = weld[v];
    if (rep_target[r] < 0) {
      const glm::vec3 o = rep_pos[r] + up * 0.10f;
      const float h = nearestHit(body, o, -up, 0.25f);
      if (h < 0.0f) continue;
      rep_target[r] = static_cast<std::int64_t>(plan.targets.size());
      plan.targets.push_back(o - up * h + up * offset_m);
      plan.particles.push_back(static_cast<std::uint32_t>(v));
    } else {
      plan.targets.push_back(plan.targets[static_cast<std::size_t>(rep_target[r])]);
      plan.particles.push_back(static_cast<std::uint32_t>(v));
    }
  }
  return plan;
}

// A bend pair across a seam: the vertices opposite a seam edge in the triangles on its two sides.
struct SeamBend {
  std::uint32_t a = 0, b = 0;
  float rest_m = 0.0f;  // their distance with the two triangles unfolded flat across the seam
};

// The fabric's bend pairs (opposite vertices of two triangles sharing an edge, cloth/fabric.cpp)
// stop at a panel's edge, because the solver's mesh is not welded: a sewn seam would be a free
// hinge. Welded, the seam edge (u, v) on one side and (pu, pv) on the other are one edge, so the
// vertices opposite them form the same kind of bend pair; its rest length is their distance with
// both triangles unfolded into one plane across the seam (each opposite vertex at its own
// along-edge fraction and height from its side's flat pattern). Only seams within one body region
// (side seams, a centre back, a leg's inseam) are meant to continue flat; a seam between regions
// (a sleeve into its armhole, the crotch between the legs) is a designed corner and stays a hinge:
// held flat, the sleeve caps were pressed into the arm (T-shirt 36, 39 mm inside the upper arm).
std::vector<SeamBend> seamBendPairs(const PatternMesh& mesh, const std::vector<Panel>& panels) {
  const std::size_t n = mesh.points_cm.size();
  auto key = [](std::uint32_t x, std::uint32_t y) {
    return (static_cast<std::uint64_t>(std::min(x, y)) << 32) | std::max(x, y);
  };
  // Edge -> opposite vertex, or kShared when two triangles use the edge (not a boundary edge).
  constexpr std::uint32_t kShared = 0xffffffffu;
  std::unordered_map<std::uint64_t, std::uint32_t> opposite;
  const auto& T = mesh.triangles;
  for (std::size_t t = 0; t + 2 < T.size(); t += 3)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t u = T[t + static_cast<std::size_t>(e)], v = T[t + static_cast<std::size_t>((e + 1) % 3)];
      const std::uint32_t o = T[t + static_cast<std::size_t>((e + 2) % 3)];
      auto [it, fresh] = opposite.emplace(key(u, v), o);
      if (!fresh) it->second = kShared;
    }
  std::vector<std::vector<std::uint32_t>> partners(n);
  for (const auto& pr : mesh.seam_pairs) {
    partners[pr[0]].push_back(pr[1]);
    partners[pr[1]].push_back(pr[0]);
  }
  // Flat (along-edge fraction, height) of vertex o over edge (u, v), cm.
  auto local = [&](std::uint32_t u, std::uint32_t v, std::uint32_t o) {
    const glm::vec2 e = mesh.points_cm[v] - mesh.points_cm[u];
    const float l = glm::length(e);
    const glm::vec2 d = mesh.points_cm[o] - mesh.points_cm[u];
    if (!(l > 0.0f)) return glm::vec3(0.0f);
    return glm::vec3(glm::dot(d, e) / (l * l), std::abs(e.x * d.y - e.y * d.x) / l, l);
  };
  std::vector<SeamBend> out;
  for (const auto& [k, o] : opposite) {
    if (o == kShared) continue;
    const auto u = static_cast<std::uint32_t>(k >> 32), v = static_cast<std::uint32_t>(k & 0xffffffffu);
    for (const std::uint32_t pu : partners[u])
      for (const std::uint32_t pv : partners[v]) {
        if (pu == pv || key(pu, pv) <= k) continue;  // each welded edge once
        const auto it = opposite.find(key(pu, pv));
        if (it == opposite.end() || it->second == kShared) continue;
        const std::uint32_t po = it->second;
        if (panels[mesh.panel[o]].placement.region != panels[mesh.panel[po]].placement.region) continue;
        if (po == o || partners[o].end() != std::find(partners[o].begin(), partners[o].end(), po)) continue;
        const glm::vec3 la = local(u, v, o), lb = local(pu, pv, po);
        const float len_cm = 0.5f * (la.z + lb.z);
        const float along_cm = (la.x - lb.x) * len_cm;
        const float rest_cm = std::sqrt(along_cm * along_cm + (la.y + lb.y) * (la.y + lb.y));
        if (rest_cm > 0.0f) out.push_back({o, po, rest_cm * 0.01f});
      }
  }
  return out;
}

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
  if (rest_frames < 1 || rest_frames > 100) return bad("rest_frames", rest_frames, "in 1..100");
  if (!(dt_s > 0.0f && dt_s <= 0.1f)) return bad("dt_s", dt_s, "in (0, 0.1] s");
  if (substeps < 1 || substeps > 256) return bad("substeps", substeps, "in 1..256");
  if (threads < 1 || threads > 16) return bad("threads", threads, "in 1..16");
  if (anchor_frames < 1 || anchor_frames > 1000) return bad("anchor_frames", anchor_frames, "in 1..1000");
  if (!(tether_slack >= 0.0f && tether_slack <= 1.0f)) return bad("tether_slack", tether_slack, "in 0..1");
  if (strain_limit_iterations < 0 || strain_limit_iterations > 16)
    return bad("strain_limit_iterations", strain_limit_iterations, "in 0..16");
  if (!(collision_margin_cm >= 1.0f && collision_margin_cm <= 500.0f))
    return bad("collision_margin_cm", collision_margin_cm, "in 1..500 cm");
  if (!(collision_proxy_edge_cm == 0.0f || (collision_proxy_edge_cm >= 0.5f && collision_proxy_edge_cm <= 20.0f)))
    return bad("collision_proxy_edge_cm", collision_proxy_edge_cm, "0 (off) or in 0.5..20 cm");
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
  const BodyRegion* pelvis = findRegion(body, "pelvis");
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
    // A back leg panel above the crotch (the seat of trousers) lies around the pelvis, not the
    // leg: the leg's cylinder crosses the midline there and put the seat inside the buttocks
    // (male shorts: back panels 1 cm inside, caught there, 50 % stretched and the skin showing
    // through). Above the anchor, the point is pushed out radially from the pelvis axis to the
    // pelvis cylinder (radius + clearance), fading in over kSeatBlend_m so the panel stays
    // continuous at the crotch. Front panels stay on the leg (pushed too, the two front rises
    // met on the pelvis cylinder over each other and the male shorts diverged while anchoring).
    if (pelvis && (r.name == "left_leg" || r.name == "right_leg") && pn.placement.side == "back") {
      const float above_m = (q.y - pn.placement.anchor_y_cm) * 0.01f;
      if (above_m > 0.0f) {
        const glm::vec3 c = pelvis->anchor_m + pelvis->axis * glm::dot(out[v] - pelvis->anchor_m, pelvis->axis);
        const glm::vec3 d = out[v] - c;
        const float dist = glm::length(d);
        const float want = pelvis->radius_m + clearance_cm * 0.01f;
        if (dist > 1e-6f && dist < want) {
          const float t = std::min(1.0f, above_m / kSeatBlend_m);
          out[v] = c + d * ((dist + (want - dist) * t) / dist);
        }
      }
    }
  }
  return out;
}

std::vector<float> signedDistanceToBody(const Body& body, const std::vector<glm::vec3>& points,
                                        float search_m) {
  TriangleGrid grid;
  grid.cell = std::max(search_m, 0.01f);
  const auto& P = body.positions_m;
  const auto& T = body.triangles;
  grid.insert(P, T);
  const detail::PseudoNormals normals(P, T);
  std::vector<float> out(points.size(), search_m);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const glm::vec3 p = points[i];
    float best = search_m * search_m;
    float sign = 1.0f;
    grid.forEachNear(p, [&](std::uint32_t k) {
      const std::uint32_t t = 3 * k;  // first corner in T
      const glm::vec3 a = P[T[t]], b = P[T[t + 1]], c = P[T[t + 2]];
      const glm::vec3 q = cloth::closestPointOnTriangle(p, a, b, c);
      const glm::vec3 d = p - q;
      const float d2 = glm::dot(d, d);
      if (d2 < best) {
        best = d2;
        sign = glm::dot(d, normals.at(P, T, k, q)) < 0.0f ? -1.0f : 1.0f;
      }
    });
    if (best < search_m * search_m) out[i] = sign * std::sqrt(best);
  }
  return out;
}

cloth::SimParams fabricSimParams(const FabricSpec& fabric, int substeps) {
  cloth::SimParams params;
  params.substeps = substeps;
  params.stretch_compliance = fabric.stretch_compliance;
  params.shear_compliance = fabric.shear_compliance;
  params.bend_compliance = fabric.bend_compliance;
  params.static_friction = fabric.friction;
  params.dynamic_friction = fabric.friction * 0.8f;
  params.skin_offset_m = std::clamp(fabric.thickness_mm * 1e-3f + 0.002f, 0.0f, 0.05f);
  // Cloth-cloth contact thickness: the fabric's own skin offset, not the solver's default of
  // half the mean edge, which ties it to the mesh (1.5 cm at 3 cm edges, 1 cm at 2 cm). Where
  // two parts of one garment hang against each other (the shorts' two legs between the thighs),
  // that held them a mesh-dependent gap apart, and the pair popped in and out of contact: the
  // shorts never came to rest at 1, 2 or 3 cm (bench/garment/garment_diag's rest trace: the
  // legs' inner hems and inseams at the midline drifting 0.02-0.1 m/s after 240 frames). Twice
  // the offset (6 mm) still popped at 1 cm; at the offset every shipped garment rests at
  // 1, 2 and 3 cm on both default figurines (bench/README.md, garment).
  params.self_thickness_m = params.skin_offset_m;
  return params;
}

GarmentShell garmentShell(const DrapedGarment& g, float offset_m) {
  GarmentShell sh;
  const std::size_t n = g.positions_m.size();
  std::vector<std::uint32_t> remap(n, 0xffffffffu);
  for (std::size_t t = 0; t + 2 < g.mesh.triangles.size(); t += 3) {
    const std::uint32_t r[3] = {g.weld[g.mesh.triangles[t]], g.weld[g.mesh.triangles[t + 1]], g.weld[g.mesh.triangles[t + 2]]};
    if (r[0] == r[1] || r[1] == r[2] || r[0] == r[2]) continue;  // welding made it degenerate
    for (std::uint32_t v : r) {
      if (remap[v] == 0xffffffffu) {
        remap[v] = static_cast<std::uint32_t>(sh.positions_m.size());
        sh.positions_m.push_back(g.positions_m[v]);
      }
      sh.triangles.push_back(remap[v]);
    }
  }
  // Offset along the area-weighted vertex normals of the (outward-facing) triangles.
  std::vector<glm::vec3> nrm(sh.positions_m.size(), glm::vec3(0.0f));
  const auto& X = sh.positions_m;
  for (std::size_t t = 0; t + 2 < sh.triangles.size(); t += 3) {
    const glm::vec3 c = glm::cross(X[sh.triangles[t + 1]] - X[sh.triangles[t]], X[sh.triangles[t + 2]] - X[sh.triangles[t]]);
    for (int k = 0; k < 3; ++k) nrm[sh.triangles[t + static_cast<std::size_t>(k)]] += c;
  }
  for (std::size_t v = 0; v < nrm.size(); ++v) {
    const float l = glm::length(nrm[v]);
    if (l > 0.0f) sh.positions_m[v] += nrm[v] * (offset_m / l);
  }
  return sh;
}

std::size_t appendGarmentShell(const DrapedGarment& garment, std::vector<glm::vec3>& positions_m,
                               std::vector<std::uint32_t>& triangles) {
  const GarmentShell sh = garmentShell(garment, garment.thickness_mm * 1e-3f);
  const auto base = static_cast<std::uint32_t>(positions_m.size());
  positions_m.insert(positions_m.end(), sh.positions_m.begin(), sh.positions_m.end());
  for (const std::uint32_t i : sh.triangles) triangles.push_back(base + i);
  return sh.triangles.size() / 3;
}

LayerPenetration layerPenetration(const DrapedGarment& outer, const DrapedGarment& inner, float thickness_m,
                                  float search_m) {
  LayerPenetration out;
  const GarmentShell surf = garmentShell(inner, 0.0f);
  // Open edges of inner: edges of the welded surface used by one triangle.
  std::unordered_map<std::uint64_t, int> edge_use;
  auto ekey = [](std::uint32_t a, std::uint32_t b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
  };
  for (std::size_t t = 0; t + 2 < surf.triangles.size(); t += 3)
    for (int e = 0; e < 3; ++e)
      ++edge_use[ekey(surf.triangles[t + static_cast<std::size_t>(e)], surf.triangles[t + static_cast<std::size_t>((e + 1) % 3)])];
  TriangleGrid grid;
  grid.cell = std::max(search_m, 0.005f);
  const auto& P = surf.positions_m;
  const auto& T = surf.triangles;
  grid.insert(P, T);
  const detail::PseudoNormals normals(P, T);
  auto onSegment = [](const glm::vec3& q, const glm::vec3& a, const glm::vec3& b) {
    const glm::vec3 ab = b - a;
    const float l2 = glm::dot(ab, ab);
    const float u = l2 > 0.0f ? std::clamp(glm::dot(q - a, ab) / l2, 0.0f, 1.0f) : 0.0f;
    const glm::vec3 d = q - (a + ab * u);
    return glm::dot(d, d) < 1e-12f;  // within 1 µm
  };
  for (std::size_t v = 0; v < outer.positions_m.size(); ++v) {
    if (outer.weld[v] != v) continue;
    const glm::vec3 p = outer.positions_m[v];
    float best = search_m * search_m;
    std::uint32_t best_t = 0xffffffffu;
    glm::vec3 best_q(0.0f);
    grid.forEachNear(p, [&](std::uint32_t k) {
      const std::uint32_t t = 3 * k;  // first corner in T
      const glm::vec3 q = cloth::closestPointOnTriangle(p, P[T[t]], P[T[t + 1]], P[T[t + 2]]);
      const float d2 = glm::dot(p - q, p - q);
      if (d2 < best) { best = d2; best_t = t; best_q = q; }
    });
    if (best_t == 0xffffffffu) continue;
    bool open_edge = false;
    for (int e = 0; e < 3 && !open_edge; ++e) {
      const std::uint32_t a = T[best_t + static_cast<std::size_t>(e)], b = T[best_t + static_cast<std::size_t>((e + 1) % 3)];
      open_edge = edge_use[ekey(a, b)] == 1 && onSegment(best_q, P[a], P[b]);
    }
    if (open_edge) continue;
    ++out.checked;
    // Sign by the angle-weighted pseudonormal of the feature the closest point lies on
    // (Bærentzen & Aanæs 2005; pseudonormal.hpp), not by the one face that was found first.
    const glm::vec3 n = normals.at(P, T, best_t / 3, best_q);
    const float d = glm::dot(p - best_q, n) < 0.0f ? -std::sqrt(best) : std::sqrt(best);
    if (d < thickness_m) {
      ++out.inside;
      if ((thickness_m - d) * 1000.0f > out.max_depth_mm) {
        out.max_depth_mm = (thickness_m - d) * 1000.0f;
        out.deepest_vertex = static_cast<std::uint32_t>(v);
      }
    }
  }
  return out;
}

core::Result<DrapedGarment> drape(const Pattern& pattern, const std::string& size, const Body& body,
                                  const DrapeOptions& options) {
  return drape(pattern, size, body, options, {});
}

core::Result<DrapedGarment> drape(const Pattern& pattern, const std::string& size, const Body& body,
                                  const DrapeOptions& options, std::span<const DrapedGarment> under) {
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
  for (std::size_t k = 0; k < under.size(); ++k)
    if (under[k].positions_m.size() != under[k].weld.size() || under[k].mesh.points_cm.size() != under[k].weld.size())
      return Status::invalidArgument("under[" + std::to_string(k) + "] ('" + under[k].garment +
                                     "'): positions, weld map and mesh must have one entry per particle");
  DrapedGarment g;
  g.garment = pattern.name;
  g.size = size;
  g.thickness_mm = pattern.fabric.thickness_mm;
  g.layer = pattern.layer;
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

  cloth::SimParams params = fabricSimParams(pattern.fabric, options.substeps);
  params.tethers = true;  // they act only once anchors are pinned
  params.tether_slack = options.tether_slack;
  params.strain_limit_iterations = options.strain_limit_iterations;
  params.damping_per_s = 6.0f;
  params.self_collision = options.self_collision;
  const glm::vec3 gravity = params.gravity_m_s2;
  // The fabric's skin offset from the real body (pins stand off by it; the collider's may be less
  // with a proxy that stands off itself).
  const float fabric_offset_m = params.skin_offset_m;
  params.gravity_m_s2 = glm::vec3(0.0f);  // sewing happens without gravity, then it drapes
  FIG_RETURN_IF_ERROR(inst.setParams(params));

  // Collision body: only the triangles within the margin of where the panels go (BodySubset); the
  // rest of the body is out of the garment's reach. For a static body this saves the solver's
  // hashing of the far triangles; for a moving one (GarmentMotion) the per-step rehash.
  // Sewing pulls the panels in from their placement cylinder towards the region's axis (a
  // neckline travels from the cylinder to the neck), so the cloth can be anywhere on the radial
  // segment from its placed point in to the axis: those segments, sampled at the margin, are the
  // points the subset is taken around.
  {
    const float margin_m = options.collision_margin_cm * 0.01f;
    std::vector<glm::vec3> reach;
    reach.reserve(placed.size() * 4);
    for (std::size_t v = 0; v < placed.size(); ++v) {
      const BodyRegion& r = *findRegion(body, panels[g.mesh.panel[v]].placement.region);
      const glm::vec3 a = r.anchor_m + r.axis * glm::dot(placed[v] - r.anchor_m, r.axis);
      const int steps = 1 + static_cast<int>(glm::length(a - placed[v]) / margin_m);
      for (int k = 0; k <= steps; ++k)
        reach.push_back(glm::mix(placed[v], a, static_cast<float>(k) / static_cast<float>(steps)));
    }
    FIG_ASSIGN_OR_RETURN(const BodySubset sub, selectBodySubset(body.positions_m, body.triangles, reach, margin_m));
    std::vector<glm::vec3> collider_x;
    std::vector<std::uint32_t> collider_t;
    std::vector<glm::vec3> sub_x;
    sub.gather(body.positions_m, sub_x);
    if (options.collision_proxy_edge_cm > 0.0f) {
      // A few large triangles instead of many small ones in every substep's collider pass and
      // every frame's candidate search; conservative, so the real body stays behind the cloth.
      BodyProxyOptions po;
      po.target_edge_m = options.collision_proxy_edge_cm * 0.01f;
      FIG_ASSIGN_OR_RETURN(const BodyProxy proxy, buildBodyProxy(sub_x, sub.triangles, po));
      g.collision_triangles = proxy.triangleCount();
      g.collision_proxy_mean_gap_mm = proxy.mean_gap_m * 1000.0f;
      g.collision_proxy_max_gap_mm = proxy.max_gap_m * 1000.0f;
      params.skin_offset_m = std::max(params.skin_offset_m - proxy.mean_gap_m, 0.5f * params.skin_offset_m);
      FIG_RETURN_IF_ERROR(inst.setParams(params));
      collider_x = proxy.positions_m;
      collider_t = proxy.triangles;
    } else {
      g.collision_triangles = sub.triangleCount();
      collider_x = std::move(sub_x);
      collider_t = sub.triangles;
    }
    // Layering: the shells of the garments under this one join the collider, offset outward by
    // their fabric's thickness; the solver keeps this garment its skin offset above them.
    for (const DrapedGarment& u : under)
      g.under_triangles += appendGarmentShell(u, collider_x, collider_t);
    FIG_RETURN_IF_ERROR(inst.setBodyMesh(collider_x, collider_t));
    g.collision_skin_offset_mm = params.skin_offset_m * 1000.0f;
  }

  std::vector<std::uint32_t> seams;
  std::vector<float> start_len;
  for (const auto& pr : g.mesh.seam_pairs) {
    const float len = glm::length(placed[pr[0]] - placed[pr[1]]);
    FIG_ASSIGN_OR_RETURN(std::uint32_t id, inst.addSeam(pr[0], pr[1], len, 0.0f));
    seams.push_back(id);
    start_len.push_back(len);
  }
  // Bending across the seams (seamBendPairs), at the fabric's bend compliance; their targets go
  // from the placed distance to the flat one as the seams close.
  std::vector<std::uint32_t> bend_seams;
  std::vector<float> bend_start, bend_rest;
  if (options.seam_bending)
    for (const SeamBend& sb : seamBendPairs(g.mesh, panels)) {
      const float len = std::min(glm::length(placed[sb.a] - placed[sb.b]), 10.0f);
      FIG_ASSIGN_OR_RETURN(std::uint32_t id, inst.addSeam(sb.a, sb.b, len, params.bend_compliance));
      bend_seams.push_back(id);
      bend_start.push_back(len);
      bend_rest.push_back(sb.rest_m);
    }
  FIG_ASSIGN_OR_RETURN(cloth::Solver solver, cloth::Solver::create({options.threads}));
  const int anchor_frames = options.anchor ? options.anchor_frames : 0;
  const int planned = options.sew_frames + anchor_frames + options.max_settle_frames;
  // Frame speed: each particle's displacement over the frame / dt (see DrapeOptions::rest_speed_m_s).
  std::vector<glm::vec3> x_before(inst.particleCount());
  float frame_speed = 0.0f;
  auto stepFrame = [&](const char* what) -> Status {
    std::copy(inst.positions().begin(), inst.positions().end(), x_before.begin());
    FIG_RETURN_IF_ERROR(solver.step(inst, options.dt_s).withContext(std::string(what) + " frame " +
                                                                   std::to_string(g.frames + 1)));
    float d2 = 0.0f;
    const auto x_now = inst.positions();
    for (std::size_t k = 0; k < x_before.size(); ++k) d2 = std::max(d2, glm::dot(x_now[k] - x_before[k], x_now[k] - x_before[k]));
    frame_speed = std::sqrt(d2) / options.dt_s;
    ++g.frames;
    if (options.progress) options.progress(g.frames, planned);
    if (options.observe) options.observe(g.frames, inst.positions());
    return Status::ok();
  };
  const auto t0 = std::chrono::steady_clock::now();
  // Sewing: each seam's target length shrinks linearly to zero over sew_frames; at zero the two
  // particles are welded (rigid zero-length constraint, merged in the output mesh).
  for (int f = 1; f <= options.sew_frames; ++f) {
    const float k = 1.0f - static_cast<float>(f) / options.sew_frames;
    for (std::size_t s = 0; s < seams.size(); ++s)
      FIG_RETURN_IF_ERROR(inst.setSeamLength(seams[s], start_len[s] * k));
    for (std::size_t s = 0; s < bend_seams.size(); ++s)
      FIG_RETURN_IF_ERROR(inst.setSeamLength(bend_seams[s], bend_rest[s] + (bend_start[s] - bend_rest[s]) * k));
    FIG_RETURN_IF_ERROR(stepFrame("sewing"));
  }
  params.gravity_m_s2 = options.gravity ? gravity : glm::vec3(0.0f);
  FIG_RETURN_IF_ERROR(inst.setParams(params));
  // Anchoring: pins move from where sewing left them to their targets on the body; pinning
  // rebuilds the long-range attachments from every free particle to its nearest pins.
  if (options.anchor) {
    const std::vector<glm::vec3> sewn_x(inst.positions().begin(), inst.positions().end());
    const AnchorPlan plan = planAnchors(pattern, size, panels, g.mesh, g.weld, sewn_x, body, fabric_offset_m);
    if (!plan.particles.empty()) {
      FIG_RETURN_IF_ERROR(inst.setPinned(plan.particles));
      g.anchors = plan.particles;
    }
    for (int f = 1; f <= anchor_frames; ++f) {
      const float k = static_cast<float>(f) / static_cast<float>(anchor_frames);
      for (std::size_t a = 0; a < plan.particles.size(); ++a)
        FIG_RETURN_IF_ERROR(inst.movePinned(plan.particles[a], glm::mix(sewn_x[plan.particles[a]], plan.targets[a], k)));
      FIG_RETURN_IF_ERROR(stepFrame("anchoring"));
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  // Rest: over a window of rest_frames frames, no particle drifted faster than rest_speed_m_s
  // (displacement between the window's ends / its duration). Measured over a window rather than
  // one frame: a few contact particles flicker by ~1-2 mm from frame to frame in a two-frame limit
  // cycle of the solver's contact and strain-limiting corrections while the garment hangs still.
  std::vector<glm::vec3> window_start(inst.positions().begin(), inst.positions().end());
  float drift_speed = std::numeric_limits<float>::infinity();
  int settle = 0;
  for (; settle < options.max_settle_frames; ++settle) {
    FIG_RETURN_IF_ERROR(stepFrame("drape"));
    if ((settle + 1) % options.rest_frames == 0) {
      float d2 = 0.0f;
      const auto x_now = inst.positions();
      for (std::size_t k = 0; k < window_start.size(); ++k)
        d2 = std::max(d2, glm::dot(x_now[k] - window_start[k], x_now[k] - window_start[k]));
      drift_speed = std::sqrt(d2) / (options.dt_s * static_cast<float>(options.rest_frames));
      std::copy(x_now.begin(), x_now.end(), window_start.begin());
    }
    const bool still = (settle + 1) % options.rest_frames == 0 && drift_speed < options.rest_speed_m_s;
    if (settle + 1 >= 30 && still) {
      g.settled = true;
      ++settle;
      break;
    }
  }
  g.settle_frames = settle;
  g.final_frame_speed_m_s = frame_speed;
  g.final_drift_speed_m_s = drift_speed;
  const auto t2 = std::chrono::steady_clock::now();
  g.final_max_speed_m_s = inst.lastStats().max_speed_m_s;
  g.final_speed_m_s.resize(inst.particleCount());
  for (std::size_t v = 0; v < g.final_speed_m_s.size(); ++v)
    g.final_speed_m_s[v] = glm::length(inst.positions()[v] - x_before[v]) / options.dt_s;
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
  g.cross_strain.assign(g.positions_m.size(), 0.0f);
  std::vector<float> fit_sum(g.positions_m.size(), 0.0f);
  std::vector<int> fit_n(g.positions_m.size(), 0);
  for (const cloth::DistanceConstraint& c : g.fabric->constraints(cloth::Phase::kStretch)) {
    if (c.rest_length_m <= 0.0f) continue;
    const float e = glm::length(g.positions_m[c.i] - g.positions_m[c.j]) / c.rest_length_m - 1.0f;
    g.strain[c.i] = std::max(g.strain[c.i], e);
    g.strain[c.j] = std::max(g.strain[c.j], e);
    const glm::vec2 d = g.mesh.points_cm[c.i] - g.mesh.points_cm[c.j];
    if (std::abs(d.x) >= std::abs(d.y)) {
      g.cross_strain[c.i] = std::max(g.cross_strain[c.i], e);
      g.cross_strain[c.j] = std::max(g.cross_strain[c.j], e);
      for (const std::uint32_t v : {g.weld[c.i], g.weld[c.j]}) {
        fit_sum[v] += e;
        ++fit_n[v];
      }
    }
  }
  // Two smoothing passes over the welded mesh (each vertex: the mean of itself and its stretch
  // neighbours), so the map shows the stretch of a region rather than one edge's solver error.
  std::vector<float> fit(g.positions_m.size(), 0.0f), next(g.positions_m.size(), 0.0f);
  for (std::size_t v = 0; v < fit.size(); ++v) fit[v] = fit_n[v] > 0 ? fit_sum[v] / static_cast<float>(fit_n[v]) : 0.0f;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<int> nb(fit.size(), 1);
    next = fit;
    for (const cloth::DistanceConstraint& c : g.fabric->constraints(cloth::Phase::kStretch)) {
      const std::uint32_t a = g.weld[c.i], b = g.weld[c.j];
      if (a == b) continue;
      next[a] += fit[b];
      next[b] += fit[a];
      ++nb[a];
      ++nb[b];
    }
    for (std::size_t v = 0; v < fit.size(); ++v) fit[v] = next[v] / static_cast<float>(nb[v]);
  }
  g.fit_strain.resize(g.positions_m.size());
  for (std::size_t v = 0; v < g.fit_strain.size(); ++v) g.fit_strain[v] = fit[g.weld[v]];
  return g;
}

FitReport measureFit(const DrapedGarment& draped, const Pattern& pattern, const Body& body,
                     const FitThresholds& th) {
  FitReport rep;
  rep.garment = draped.garment;
  rep.size = draped.size;
  const auto& X = draped.positions_m;
  const auto& R = draped.mesh.points_cm;
  const auto& tri = draped.mesh.triangles;
  for (const BodyRing& ring : body.rings) {
    const glm::vec3 n = glm::normalize(ring.normal);
    const glm::vec3 u = glm::normalize(glm::abs(n.x) < 0.9f ? glm::cross(n, glm::vec3(1, 0, 0))
                                                            : glm::cross(n, glm::vec3(0, 1, 0)));
    const glm::vec3 w = glm::cross(n, u);
    auto inRegion = [&](std::uint32_t v) {
      const std::string& reg = pattern.panels[draped.mesh.panel[v]].placement.region;
      return std::find(ring.regions.begin(), ring.regions.end(), reg) != ring.regions.end();
    };
    // The cut of the region's triangles by the plane at `offset_m` along the normal: its length
    // on the draped cloth and on the flat pattern (the same edge parameters), and whether it goes
    // all the way round the ring centre (no angular gap over 45°).
    struct Cut { float draped_m = 0.0f, rest_cm = 0.0f; bool closed = false; };
    auto cutAt = [&](float offset_m) {
      Cut c;
      const glm::vec3 o = ring.center_m + n * offset_m;
      std::vector<float> angles;
      for (std::size_t t = 0; t + 2 < tri.size(); t += 3) {
        const std::uint32_t v[3] = {tri[t], tri[t + 1], tri[t + 2]};
        if (!inRegion(v[0])) continue;
        float d[3];
        for (int e = 0; e < 3; ++e) d[e] = glm::dot(X[v[e]] - o, n);
        glm::vec3 p[2];
        glm::vec2 r[2];
        int k = 0;
        for (int e = 0; e < 3 && k < 2; ++e) {
          const int f = (e + 1) % 3;
          if ((d[e] < 0) != (d[f] < 0)) {
            const float s = d[e] / (d[e] - d[f]);
            p[k] = X[v[e]] + (X[v[f]] - X[v[e]]) * s;
            r[k] = R[v[e]] + (R[v[f]] - R[v[e]]) * s;
            angles.push_back(std::atan2(glm::dot(p[k] - o, w), glm::dot(p[k] - o, u)));
            ++k;
          }
        }
        if (k == 2) {
          c.draped_m += glm::length(p[1] - p[0]);
          c.rest_cm += glm::length(r[1] - r[0]);
        }
      }
      if (angles.size() >= 3) {
        std::sort(angles.begin(), angles.end());
        float gap = angles.front() + 2.0f * kPi - angles.back();
        for (std::size_t i = 1; i < angles.size(); ++i) gap = std::max(gap, angles[i] - angles[i - 1]);
        c.closed = gap < kPi / 4.0f;
      }
      return c;
    };
    // The ring plane itself, else the nearest plane within ±3 cm (0.5 cm steps) that cuts the
    // garment all the way round: a waistband sewn at the waist line may end just below the plane.
    Cut cut;
    float offset_cm = 0.0f;
    for (int k = 0; k <= 12 && !cut.closed; ++k) {
      const float o = 0.5f * static_cast<float>((k + 1) / 2) * (k % 2 == 1 ? -1.0f : 1.0f);
      const Cut c = cutAt(o * 0.01f);
      if (c.closed) { cut = c; offset_cm = o; }
    }
    if (!cut.closed || !(cut.rest_cm > 0.0f)) continue;
    // Vertex strain near the (used) plane, for max_strain.
    float max_strain = 0.0f;
    std::vector<float> near_strain;
    const glm::vec3 o = ring.center_m + n * (offset_cm * 0.01f);
    for (std::size_t v = 0; v < X.size(); ++v)
      if (inRegion(static_cast<std::uint32_t>(v)) && std::abs(glm::dot(X[v] - o, n)) < 0.03f) {
        max_strain = std::max(max_strain, draped.strain[v]);
        near_strain.push_back(draped.strain[v]);
      }
    RegionFit rf;
    rf.region = ring.name;
    rf.garment_girth_cm = cut.draped_m * 100.0f;
    rf.rest_girth_cm = cut.rest_cm;
    rf.girth_strain = cut.draped_m * 100.0f / cut.rest_cm - 1.0f;
    rf.body_girth_cm = ring.girth_m * 100.0f;
    rf.ease_cm = rf.garment_girth_cm - rf.body_girth_cm;
    rf.rest_ease_cm = rf.rest_girth_cm - rf.body_girth_cm;
    rf.max_strain = max_strain;
    rf.plane_offset_cm = offset_cm;
    for (const Measure& m : pattern.measures)
      if (m.region == ring.name && !m.design_ease_cm.empty()) { rf.design_ease_cm = m.designEase_cm(pattern.sizes, draped.size); break; }
    const bool torso = std::find(ring.regions.begin(), ring.regions.end(), "torso") != ring.regions.end() ||
                       std::find(ring.regions.begin(), ring.regions.end(), "pelvis") != ring.regions.end();
    const float loose = torso ? th.loose_ease_torso_cm : th.loose_ease_limb_cm;
    // The 90th percentile of the vertex strain near the ring: single spikes at seam ends and
    // welded corners do not make a garment tight, a stretched band does.
    float p90 = 0.0f;
    if (!near_strain.empty()) {
      const std::size_t k = near_strain.size() * 9 / 10;
      std::nth_element(near_strain.begin(), near_strain.begin() + static_cast<std::ptrdiff_t>(k), near_strain.end());
      p90 = near_strain[k];
    }
    // Too tight: the fabric is stretched round the body there, or the ease - draped, or of the
    // garment as cut (which no mesh resolution or drape changes: a garment whose cut is within
    // the least wearing ease of the body is tight however the solver stretched it) - is below the
    // least wearing ease. Loose: the ease exceeds the pattern's intended ease for this size by
    // more than two size steps (absolute thresholds where the pattern gives none).
    const bool stretched = rf.girth_strain > th.tight_girth_strain || p90 > th.tight_strain ||
                           rf.rest_ease_cm < th.tight_ease_cm;
    const bool too_loose = std::isfinite(rf.design_ease_cm)
                               ? rf.ease_cm - rf.design_ease_cm > th.loose_above_design_cm
                               : rf.ease_cm > loose;
    rf.verdict = (stretched || rf.ease_cm < th.tight_ease_cm) ? "too_tight" : too_loose ? "loose" : "fits";
    rep.regions.push_back(rf);
  }
  const std::vector<float> sd = signedDistanceToBody(body, X);
  float deepest = 0.0f;
  for (float s : sd) deepest = std::min(deepest, s);
  rep.max_penetration_mm = deepest < 0.0f ? -deepest * 1000.0f : 0.0f;
  return rep;
}

glm::vec3 fitMapColour(float s, const FitThresholds& th) {
  const glm::vec3 blue(0.1f, 0.3f, 1.0f), green(0.1f, 0.85f, 0.2f), orange(1.0f, 0.55f, 0.05f),
      red(0.9f, 0.05f, 0.05f);
  const float t = std::max(th.tight_girth_strain, 1e-4f);
  if (!(s > 0.0f)) return blue;  // also NaN
  if (s < 0.5f * t) return glm::mix(blue, green, s / (0.5f * t));
  if (s <= t) return green;
  return glm::mix(orange, red, std::min(1.0f, (s - t) / t));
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
      j["girth_strain"] = std::round(static_cast<double>(f.girth_strain) * 1000.0) / 1000.0;
      j["rest_girth_cm"] = r1(f.rest_girth_cm);
      j["rest_ease_cm"] = r1(f.rest_ease_cm);
      if (std::isfinite(f.design_ease_cm)) j["design_ease_cm"] = r1(f.design_ease_cm);
      j["plane_offset_cm"] = r1(f.plane_offset_cm);
      g["regions"].push_back(j);
    }
    g["max_penetration_mm"] = r1(r.max_penetration_mm);
    if (r.layered) g["under_penetration_mm"] = r1(r.under_penetration_mm);
    out.push_back(g);
  }
  return out.dump(2) + "\n";
}

}  // namespace figurine::garment
