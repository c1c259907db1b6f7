// motion_diag: where garments fail on the moving body. Runs the `figurine animate` frame loop
// (apps/figurine/animate_sim.cpp) for one clip with the shipped T-shirt and skirt on the
// default female figurine, then re-checks every frame with garment::MotionCheck and prints, per
// garment and frame, the penetrating and tunnelled vertices with the body bone they are nearest
// now and were anchored to one frame before (bone of a triangle = the largest skin weight of its
// first corner). Run: build-animd/bench/animation/motion_diag [CLIP] [SECONDS] [FPS] [EDGE_CM]
// [BODY_POINT_CONTACTS 0|1] [CLOTH_STEPS_PER_S] [SUBSTEPS] [PER_SUBSTEP 0|1] [PINCH_GUARD 0|1]
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "animate_sim.hpp"
#include "avatar/skinning.hpp"
#include "cloth/constraints.hpp"

namespace {

using namespace figurine;

struct Nearest {
  std::uint32_t tri = 0;
  float dist = 1e30f;
  glm::vec3 q{0.0f};
};

Nearest nearestTri(const std::vector<glm::vec3>& x, const std::vector<std::uint32_t>& tris, const glm::vec3& p) {
  Nearest n;
  for (std::size_t t = 0; t < tris.size() / 3; ++t) {
    const glm::vec3 q = cloth::closestPointOnTriangle(p, x[tris[3 * t]], x[tris[3 * t + 1]], x[tris[3 * t + 2]]);
    const float d = glm::length(q - p);
    if (d < n.dist) {
      n.dist = d;
      n.tri = static_cast<std::uint32_t>(t);
      n.q = q;
    }
  }
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  app::AnimateRequest rq;
  rq.figurine = std::string(FIGURINE_SOURCE_DIR) + "/assets/pools/female.glb";
  rq.clip = argc > 1 ? argv[1] : "walk";
  rq.seconds = argc > 2 ? std::strtof(argv[2], nullptr) : 1.1f;
  rq.fps = argc > 3 ? std::strtof(argv[3], nullptr) : 15.0f;
  rq.edge_cm = argc > 4 ? std::strtof(argv[4], nullptr) : 5.0f;
  rq.threads = 1;
  if (argc > 5) rq.motion.body_point_contacts = std::atoi(argv[5]) != 0;
  if (argc > 6) rq.motion.max_step_s = 1.0f / std::strtof(argv[6], nullptr);
  if (argc > 7) rq.motion.substeps = std::atoi(argv[7]);
  if (argc > 8) rq.motion.body_point_contacts_per_substep = std::atoi(argv[8]) != 0;
  if (argc > 9) rq.motion.body_point_pinch_guard = std::atoi(argv[9]) != 0;
  // Environment switches for experiments: PINCH=0|1 (MotionOptions::resolve_pinches),
  // PINS=0|1 (pin_waistband), CAPS=0|1 (AnimateRequest::limb_capsules), LAYERS=0|1, FIGURINE=path, GARMENTS="tshirt:38,skirt:38".
  if (const char* e = std::getenv("PINCH")) rq.motion.resolve_pinches = std::atoi(e) != 0;
  if (const char* e = std::getenv("PINS")) rq.motion.pin_waistband = std::atoi(e) != 0;
  if (const char* e = std::getenv("FIGURINE")) rq.figurine = e;
  if (const char* e = std::getenv("CAPS")) rq.limb_capsules = std::atoi(e) != 0;
  if (const char* e = std::getenv("LAYERS")) rq.layers = std::atoi(e) != 0;
  // PROXY=cm (AnimateRequest::collision_proxy_edge_cm; 0: the whole skinned body as collider).
  if (const char* e = std::getenv("PROXY")) rq.collision_proxy_edge_cm = std::strtof(e, nullptr);
  // SUBSET=0|1 (AnimateRequest::collision_subset: with PROXY=0, the exact reachable part or the whole body).
  if (const char* e = std::getenv("SUBSET")) rq.collision_subset = std::atoi(e) != 0;
  std::vector<std::string> garments = {"tshirt:38", "skirt:38"};
  if (const char* e = std::getenv("GARMENTS")) {
    garments.clear();
    std::string list = e;
    for (std::size_t b = 0; b < list.size();) {
      std::size_t c = list.find(',', b);
      if (c == std::string::npos) c = list.size();
      garments.push_back(list.substr(b, c - b));
      b = c + 1;
    }
  }
  for (const std::string& g : garments) {
    auto r = app::resolveGarment(g);
    if (!r) return std::fprintf(stderr, "%s\n", r.status().message().c_str()), 1;
    rq.garments.push_back(std::move(*r));
  }
  // The collider each garment met at each frame's end (for the deep vertices below).
  std::map<std::pair<int, std::size_t>, std::pair<std::vector<glm::vec3>, std::vector<std::uint32_t>>> colliders;
  rq.observe_collider = [&](int k, std::size_t g, std::span<const glm::vec3> x, std::span<const std::uint32_t> t) {
    colliders[{k, g}] = {std::vector<glm::vec3>(x.begin(), x.end()), std::vector<std::uint32_t>(t.begin(), t.end())};
  };
  auto an = app::simulateAnimation(rq);
  if (!an) return std::fprintf(stderr, "simulate: code %d: %s\n", static_cast<int>(an.status().code()), an.status().message().c_str()), 1;
  const avatar::Pool& pool = an->pool;
  const auto& tris = an->rest_body.triangles;
  auto boneOf = [&](std::uint32_t t) {
    const std::uint32_t v = tris[3 * t];
    int best = 0;
    for (int i = 1; i < 4; ++i)
      if (pool.mesh.weights[v][i] > pool.mesh.weights[v][best]) best = i;
    return pool.skeleton.bones[pool.mesh.joints[v][best]].name;
  };
  std::vector<std::vector<glm::vec3>> bodies(static_cast<std::size_t>(an->frames));
  for (int k = 0; k < an->frames; ++k) {
    bodies[k].resize(an->rest_body.positions_m.size());
    avatar::SkinningJob job;
    job.joint_matrices = an->skinning[k];
    job.in_positions = an->rest_body.positions_m;
    job.joints = pool.mesh.joints;
    job.weights = pool.mesh.weights;
    job.out_positions = bodies[k];
    if (!job.run()) return 1;
  }
  // How close the hands come to the hips and thighs: per frame, the signed distance of the hand
  // and thumb vertices (skin weight >= 0.5) to the body made of the pelvis, spine and thigh
  // triangles only (negative: the hand is inside the hip or thigh, so no cloth fits between).
  {
    garment::Body hips;
    hips.triangles.clear();
    for (std::size_t t = 0; t < tris.size() / 3; ++t) {
      const std::string b = boneOf(static_cast<std::uint32_t>(t));
      if (b == "pelvis" || b.rfind("spine", 0) == 0 || b.rfind("thigh", 0) == 0)
        hips.triangles.insert(hips.triangles.end(), {tris[3 * t], tris[3 * t + 1], tris[3 * t + 2]});
    }
    std::vector<std::uint32_t> hand;
    for (std::size_t v = 0; v < pool.mesh.joints.size(); ++v) {
      float w = 0.0f;
      for (int i = 0; i < 4; ++i) {
        const std::string& n = pool.skeleton.bones[pool.mesh.joints[v][i]].name;
        if (n.rfind("hand", 0) == 0 || n.rfind("thumb", 0) == 0) w += pool.mesh.weights[v][i];
      }
      if (w >= 0.5f) hand.push_back(static_cast<std::uint32_t>(v));
    }
    for (int k = 0; k < an->frames; ++k) {
      hips.positions_m = bodies[k];
      std::vector<glm::vec3> pts;
      for (std::uint32_t v : hand) pts.push_back(bodies[k][v]);
      const std::vector<float> sd = garment::signedDistanceToBody(hips, pts, 0.1f);
      float lo = 1.0f;
      int inside = 0, close = 0;
      for (float d : sd) {
        lo = std::min(lo, d);
        inside += d < 0.0f ? 1 : 0;
        close += d >= 0.0f && d < 0.006f ? 1 : 0;
      }
      std::printf("hands vs hips/thighs f%2d: nearest %+.1f mm, %d of %zu hand vertices inside, %d within 6 mm\n", k, lo * 1e3f,
                  inside, hand.size(), close);
    }
  }
  // Bit hashes (FNV-1a) of the draped and the last simulated positions: equal runs, equal hashes.
  auto hash = [](const std::vector<glm::vec3>& x) {
    std::uint64_t h = 1469598103934665603ull;
    const auto* b = reinterpret_cast<const unsigned char*>(x.data());
    for (std::size_t i = 0; i < x.size() * sizeof(glm::vec3); ++i) h = (h ^ b[i]) * 1099511628211ull;
    return static_cast<unsigned long long>(h);
  };
  std::printf("ms per frame (wall): sampling %.3f, skinning %.3f, collider %.2f (incl. pinch/pin/point selection), cloth %.1f\n",
              an->sampling.mean_ms, an->skinning_cpu.mean_ms, an->collider.mean_ms, an->cloth.mean_ms);
  std::printf("CPU ms per frame (process, those stages together): %.2f mean, %.2f worst\n", an->frame_cpu.mean_ms,
              an->frame_cpu.max_ms);
  for (const app::GarmentMotionFigures& f : an->figures)
    std::printf("collider %s: %zu triangles on %zu skinned body vertices, proxy gap %.1f mm, solver offset %.1f mm\n",
                f.garment.c_str(), f.collider_triangles, f.collider_body_vertices, f.collider_mean_gap_mm,
                f.solver_skin_offset_mm);
  std::printf("limb capsules: %zu\n", an->capsules.size());
  for (const app::BoneCapsule& c : an->capsules)
    std::printf("  %-12s length %.0f mm, radius %.1f mm\n", pool.skeleton.bones[static_cast<std::size_t>(c.bone)].name.c_str(),
                glm::length(c.rest.b - c.rest.a) * 1e3f, c.rest.radius_m * 1e3f);
  for (std::size_t g = 0; g < an->draped.size(); ++g)
    std::printf("hash %s: draped %016llx, frame 1 %016llx, last %016llx\n", an->figures[g].garment.c_str(),
                hash(an->draped[g].positions_m), hash(an->garment_frames[g][1]), hash(an->garment_frames[g].back()));
  for (std::size_t g = 0; g < an->draped.size(); ++g) {
    const app::GarmentMotionFigures& f = an->figures[g];
    std::printf("== %s: max pen %.1f mm, deep %d, tunnelled %d of %d vertex-frames, edge %.2f, capsule pushes %d\n",
                f.garment.c_str(), f.max_penetration_mm, f.penetrating_vertex_frames, f.tunnelled_vertex_frames,
                f.vertex_frames, f.max_edge_ratio, f.capsule_pushes);
    garment::MotionCheckOptions co;
    auto mc = garment::MotionCheck::create(tris, an->draped[g].fabric, co);
    if (!mc || !mc->begin(bodies[0], an->garment_frames[g][0])) return 1;
    std::map<std::string, int> pairs;
    for (int k = 1; k < an->frames; ++k) {
      const auto& x = an->garment_frames[g][k];
      auto fc = mc->check(bodies[k], x);
      if (!fc) return 1;
      for (std::uint32_t v : fc->tunnelled_vertices) {
        const Nearest before = nearestTri(bodies[k - 1], tris, an->garment_frames[g][k - 1][v]);
        const Nearest now = nearestTri(bodies[k], tris, x[v]);
        const glm::vec3 moved = x[v] - an->garment_frames[g][k - 1][v];
        // The previous closest point carried along with the body (barycentric), against the new
        // closest point: the angle between the body normals there, and the deepest point of the
        // straight path between them (20 samples, signed distance on the posed body).
        auto corner = [&](const std::vector<glm::vec3>& b, std::uint32_t t, int c) { return b[tris[3 * t + c]]; };
        const glm::vec3 a0 = corner(bodies[k - 1], before.tri, 0), b0 = corner(bodies[k - 1], before.tri, 1),
                        c0 = corner(bodies[k - 1], before.tri, 2);
        const glm::vec3 e1 = b0 - a0, e2 = c0 - a0, fq = before.q - a0;
        const float d00 = glm::dot(e1, e1), d01 = glm::dot(e1, e2), d11 = glm::dot(e2, e2);
        const float d20 = glm::dot(fq, e1), d21 = glm::dot(fq, e2), den = d00 * d11 - d01 * d01;
        const float bv = (d11 * d20 - d01 * d21) / den, bw = (d00 * d21 - d01 * d20) / den;
        const glm::vec3 a1 = corner(bodies[k], before.tri, 0), b1 = corner(bodies[k], before.tri, 1),
                        c1 = corner(bodies[k], before.tri, 2);
        const glm::vec3 carried = a1 * (1.0f - bv - bw) + b1 * bv + c1 * bw;
        const glm::vec3 n_then = glm::normalize(glm::cross(b1 - a1, c1 - a1));
        const glm::vec3 q0 = corner(bodies[k], now.tri, 0), q1 = corner(bodies[k], now.tri, 1), q2 = corner(bodies[k], now.tri, 2);
        const glm::vec3 n_now = glm::normalize(glm::cross(q1 - q0, q2 - q0));
        std::vector<glm::vec3> samples;
        for (int i = 0; i <= 20; ++i) samples.push_back(carried + n_then * 0.001f + (x[v] - carried - n_then * 0.001f) * (i / 20.0f));
        garment::Body posed;
        posed.positions_m = bodies[k];
        posed.triangles = tris;
        const std::vector<float> sd = garment::signedDistanceToBody(posed, samples, 0.2f);
        float deepest = 0.0f;
        for (float d : sd) deepest = std::min(deepest, d);
        std::printf("   normals %.2f  path %.0f mm  deepest %.1f mm\n", glm::dot(n_then, n_now),
                    glm::length(x[v] - carried) * 1e3f, -deepest * 1e3f);
        ++pairs["tunnel " + boneOf(before.tri) + " -> " + boneOf(now.tri)];
        std::printf("f%2d T v%4u  %s(%.0fmm) -> %s(%.0fmm) moved %.0f mm\n", k, v, boneOf(before.tri).c_str(),
                    before.dist * 1e3f, boneOf(now.tri).c_str(), now.dist * 1e3f, glm::length(moved) * 1e3f);
      }
      for (std::uint32_t v : fc->penetrating_vertices) {
        const Nearest now = nearestTri(bodies[k], tris, x[v]);
        ++pairs["deep " + boneOf(now.tri)];
        // Pinch diagnosis: from the vertex along the closest triangle's outward normal, the first
        // body surface it meets (a second body part pressed onto the first leaves a gap there).
        const glm::vec3 a = bodies[k][tris[3 * now.tri]], b = bodies[k][tris[3 * now.tri + 1]],
                        c = bodies[k][tris[3 * now.tri + 2]];
        const glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
        const float depth = glm::dot(a - x[v], n);
        float best = 1e30f;
        std::uint32_t hit = 0;
        for (std::size_t t = 0; t < tris.size() / 3; ++t) {
          if (t == now.tri) continue;
          const glm::vec3 p0 = bodies[k][tris[3 * t]], p1 = bodies[k][tris[3 * t + 1]], p2 = bodies[k][tris[3 * t + 2]];
          const glm::vec3 e1 = p1 - p0, e2 = p2 - p0, pv = glm::cross(n, e2);
          const float det = glm::dot(e1, pv);
          if (std::fabs(det) < 1e-12f) continue;
          const glm::vec3 tv = x[v] - p0;
          const float u = glm::dot(tv, pv) / det;
          const glm::vec3 qv = glm::cross(tv, e1);
          const float w = glm::dot(n, qv) / det;
          const float th = glm::dot(e2, qv) / det;
          if (u < 0 || w < 0 || u + w > 1 || th < -0.02f || th > 0.05f) continue;
          if (std::fabs(th) < std::fabs(best)) {
            best = th;
            hit = static_cast<std::uint32_t>(t);
          }
        }
        const glm::vec3 h0 = bodies[k][tris[3 * hit]];
        const glm::vec3 hn = glm::normalize(glm::cross(bodies[k][tris[3 * hit + 1]] - h0, bodies[k][tris[3 * hit + 2]] - h0));
        std::printf("f%2d D v%4u  %s depth %.1f mm (plane %.1f); along its normal %s at %+.1f mm, normals %.2f, moved %.0f mm\n", k, v,
                    boneOf(now.tri).c_str(), now.dist * 1e3f, depth * 1e3f, best < 1e29f ? boneOf(hit).c_str() : "-",
                    best * 1e3f, glm::dot(n, hn), glm::length(x[v] - an->garment_frames[g][k - 1][v]) * 1e3f);
        // Where the collider was: the vertex's signed distance to it (closest triangle, sign by
        // its normal) and that of the real body's closest point (positive: the body pokes out).
        const auto it = colliders.find({k, g});
        if (it != colliders.end()) {
          const Nearest cv = nearestTri(it->second.first, it->second.second, x[v]);
          const Nearest cb = nearestTri(it->second.first, it->second.second, now.q);
          auto sideOf = [&](const Nearest& nn, const glm::vec3& p) {
            const auto& cx = it->second.first;
            const auto& ct = it->second.second;
            const glm::vec3 c0 = cx[ct[3 * nn.tri]];
            const glm::vec3 cn = glm::cross(cx[ct[3 * nn.tri + 1]] - c0, cx[ct[3 * nn.tri + 2]] - c0);
            return glm::dot(p - nn.q, cn) >= 0.0f ? nn.dist : -nn.dist;
          };
          std::printf("   collider: vertex %+.1f mm, body's closest point %+.1f mm from it (collider triangle %u)\n",
                      sideOf(cv, x[v]) * 1e3f, sideOf(cb, now.q) * 1e3f, cv.tri);
        }
      }
    }
    for (const auto& [k, n] : pairs) std::printf("  %-40s %d\n", k.c_str(), n);
  }
  return 0;
}
