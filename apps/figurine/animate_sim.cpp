// The frame loop of `figurine animate`: clip -> pose -> CPU skinning -> cloth on the moving body
// -> check; animated glTF writing and frame rendering. See animate_sim.hpp.
#include "animate_sim.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <optional>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <nlohmann/json.hpp>

#include "avatar/animation_gltf.hpp"
#include "avatar/bvh.hpp"
#include "avatar/clip_library.hpp"
#include "avatar/retarget.hpp"
#include "avatar/skinning.hpp"
#include "core/file_io.hpp"
#include "core/gltf.hpp"
#include "garment/body_collider.hpp"
#include "garment/layering.hpp"
#include "garment/motion_proxy.hpp"

namespace figurine::app {

using core::Status;

namespace {

using Clock = std::chrono::steady_clock;
std::string num(float v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", static_cast<double>(v));
  return b;
}

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Process CPU time (all threads), milliseconds.
double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

// The moving collider's reach (AnimateRequest::collision_proxy_edge_cm): the body within
// kCoverMarginM of the draped garment is the part it lies on; every body triangle that comes
// within kReachMarginM of that part, carried with the body, in any pose the clip plays (a hand
// swinging past the hip: 4 cm) can meet the garment. Poses are sampled at least every 1/30 s.
constexpr float kCoverMarginM = 0.05f;
constexpr float kReachMarginM = 0.08f;
constexpr float kReachSampleS = 1.0f / 30.0f;

// A garment's moving collider: the proxy, the body vertices it rests on (rest positions and skin
// influences gathered, so only they are skinned per frame) and the scratch they are skinned into.
struct ProxyCollider {
  std::optional<garment::MovingBodyProxy> proxy;  // none: the exact subset (triangles below)
  std::vector<std::uint32_t> exact_triangles;     // into the vertices below (no proxy)
  std::vector<glm::vec3> rest_x, posed_x;
  std::vector<glm::u16vec4> joints;
  std::vector<glm::vec4> weights;
};

// Smooth blend-in weight (cubic smoothstep, C1 at both ends).
float smoothstep01(float x) {
  x = std::clamp(x, 0.0f, 1.0f);
  return x * x * (3.0f - 2.0f * x);
}

struct LoadedClip {
  avatar::Clip clip;
  bool loop = false;
};

core::Result<LoadedClip> loadClip(const std::string& spec, const avatar::Skeleton& skeleton, float fps) {
  LoadedClip lc;
  const std::filesystem::path p(spec);
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".bvh") {
    FIG_ASSIGN_OR_RETURN(avatar::BvhMotion motion, avatar::loadBvh(p));
    avatar::RetargetOptions ro;
    ro.fps = fps;
    ro.name = p.stem().string();
    FIG_ASSIGN_OR_RETURN(lc.clip, avatar::retargetBvh(motion, skeleton, avatar::cmuBoneMap(), ro));
    lc.loop = false;
    return lc;
  }
  auto clip = avatar::makeGeneratedClip(spec);
  if (!clip) return Status::notFound("--clip " + spec + ": neither a .bvh file nor a generated clip (" +
                                     [] {
                                       std::string names;
                                       for (const auto& c : avatar::generatedClips()) names += (names.empty() ? "" : ", ") + c.name;
                                       return names;
                                     }() + ")");
  lc.clip = std::move(*clip);
  for (const auto& info : avatar::generatedClips())
    if (info.name == spec) lc.loop = info.loops;
  return lc;
}

struct Poser {
  const avatar::Pool* pool = nullptr;
  const avatar::Animation* animation = nullptr;
  bool loop = false;
  std::vector<avatar::Transform> rest, sampled, local;
  std::vector<glm::mat4> model, skin;

  Status pose(float t, float blend_w) {
    avatar::SamplingJob sj;
    sj.animation = animation;
    sj.time_s = t;
    sj.loop = loop;
    sj.output = sampled;
    FIG_RETURN_IF_ERROR(sj.run());
    avatar::BlendingJob bj;
    bj.a = rest;
    bj.b = sampled;
    bj.weight = blend_w;
    bj.output = local;
    FIG_RETURN_IF_ERROR(bj.run());
    avatar::LocalToModelJob lm;
    lm.skeleton = &pool->skeleton;
    lm.input = local;
    lm.output = model;
    FIG_RETURN_IF_ERROR(lm.run());
    return avatar::skinningMatrices(pool->skeleton, model, skin);
  }
  Status skinBody(std::span<const glm::vec3> rest_positions, std::span<glm::vec3> out) const {
    avatar::SkinningJob job;
    job.joint_matrices = skin;
    job.in_positions = rest_positions;
    job.joints = pool->mesh.joints;
    job.weights = pool->mesh.weights;
    job.out_positions = out;
    return job.run();
  }
};

}  // namespace

std::vector<BoneCapsule> limbCapsules(const avatar::Pool& pool, const garment::Body& rest_body) {
  std::vector<BoneCapsule> out;
  const avatar::Skeleton& sk = pool.skeleton;
  const auto& x = rest_body.positions_m;
  if (pool.mesh.joints.size() != x.size() || pool.mesh.weights.size() != x.size()) return out;
  auto percentile = [](std::vector<float> v, float q) {
    if (v.empty()) return 0.0f;
    const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<float>(v.size() - 1) + 0.5f));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
  };
  for (std::size_t b = 0; b < sk.bones.size(); ++b) {
    const std::string& name = sk.bones[b].name;
    // Upper arms left out: their capsule's shoulder end reaches into the armpit, where it pushed
    // T-shirt cloth lying on the torso into the torso (walk: 18 vertex-frames deeper than the
    // skin offset instead of none).
    if (name.rfind("lowerarm", 0) != 0 && name.rfind("hand", 0) != 0 && name.rfind("thumb", 0) != 0) continue;
    const glm::vec3 head = sk.bones[b].head_m;
    const glm::vec3 axis = sk.bones[b].direction();
    const float len = glm::length(axis);
    if (!(len > 1e-4f)) continue;
    const glm::vec3 u = axis / len;
    // Two directions across the axis.
    const glm::vec3 e1 = glm::normalize(glm::cross(u, std::fabs(u.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0)));
    const glm::vec3 e2 = glm::cross(u, e1);
    std::vector<float> along;
    std::vector<glm::vec2> across;
    for (std::size_t v = 0; v < x.size(); ++v) {
      float w = 0.0f;
      for (int i = 0; i < 4; ++i)
        if (pool.mesh.joints[v][i] == b) w += pool.mesh.weights[v][i];
      if (w < 0.5f) continue;
      const glm::vec3 r = x[v] - head;
      along.push_back(glm::dot(r, u));
      across.emplace_back(glm::dot(r, e1), glm::dot(r, e2));
    }
    if (across.size() < 20) continue;
    // Centroid and principal axes of the offsets across the axis (closed-form eigenvectors of
    // the symmetric 2 x 2 covariance).
    glm::vec2 mean(0.0f);
    for (const glm::vec2& c : across) mean += c;
    mean /= static_cast<float>(across.size());
    float sxx = 0.0f, sxy = 0.0f, syy = 0.0f;
    for (const glm::vec2& c : across) {
      const glm::vec2 d = c - mean;
      sxx += d.x * d.x;
      sxy += d.x * d.y;
      syy += d.y * d.y;
    }
    const float angle = 0.5f * std::atan2(2.0f * sxy, sxx - syy);  // direction of the largest spread
    const glm::vec2 wdir(std::cos(angle), std::sin(angle)), kdir(-wdir.y, wdir.x);
    std::vector<float> aw, ak;
    for (const glm::vec2& c : across) {
      aw.push_back(std::fabs(glm::dot(c - mean, wdir)));
      ak.push_back(std::fabs(glm::dot(c - mean, kdir)));
    }
    const float h = percentile(ak, 0.75f), half_w = std::max(h, percentile(aw, 0.75f));
    if (!(h > 0.002f)) continue;
    float t0 = percentile(along, 0.05f) + h, t1 = percentile(along, 0.95f) - h;
    if (t1 < t0) t0 = t1 = 0.5f * (t0 + t1);
    // Parallel capsules no farther apart than their core radius, so the cores overlap and leave
    // no slit a particle could slip through between two of them.
    const float core = 0.75f * h;
    const int n = 1 + static_cast<int>(std::ceil(2.0f * (half_w - h) / core - 1e-3f));
    const glm::vec3 centre = head + e1 * mean.x + e2 * mean.y;
    const glm::vec3 wv = e1 * wdir.x + e2 * wdir.y;
    for (int i = 0; i < n; ++i) {
      const float off = n == 1 ? 0.0f : (half_w - h) * (2.0f * static_cast<float>(i) / static_cast<float>(n - 1) - 1.0f);
      BoneCapsule bc;
      bc.bone = static_cast<int>(b);
      bc.rest.a = centre + u * t0 + wv * off;
      bc.rest.b = centre + u * t1 + wv * off;
      bc.rest.radius_m = h;
      bc.rest.core_radius_m = core;
      out.push_back(bc);
    }
  }
  return out;
}

void poseCapsules(std::span<const BoneCapsule> capsules, std::span<const glm::mat4> skinning,
                  std::vector<garment::LimbCapsule>& out) {
  out.resize(capsules.size());
  for (std::size_t c = 0; c < capsules.size(); ++c) {
    const glm::mat4& k = skinning[static_cast<std::size_t>(capsules[c].bone)];
    out[c] = capsules[c].rest;
    out[c].a = glm::vec3(k * glm::vec4(capsules[c].rest.a, 1.0f));
    out[c].b = glm::vec3(k * glm::vec4(capsules[c].rest.b, 1.0f));
  }
}

void StageTime::add(double ms, int frames) {
  mean_ms += ms / std::max(1, frames);
  max_ms = std::max(max_ms, ms);
}

std::vector<std::uint32_t> weldedOutputParticles(const garment::DrapedGarment& g) {
  std::vector<std::uint32_t> order;
  std::vector<char> seen(g.positions_m.size(), 0);
  for (std::size_t v = 0; v < g.positions_m.size(); ++v) {
    const std::uint32_t r = g.weld[v];
    if (!seen[r]) {
      seen[r] = 1;
      order.push_back(r);
    }
  }
  return order;
}

core::Result<AnimatedFigurine> simulateAnimation(const AnimateRequest& rq) {
  if (!(rq.seconds > 0.0f && rq.seconds <= 60.0f))
    return Status::invalidArgument("--seconds " + num(rq.seconds) + ": must be in (0, 60]");
  if (!(rq.fps >= 1.0f && rq.fps <= 120.0f))
    return Status::invalidArgument("--fps " + num(rq.fps) + ": must be in 1..120");
  if (!(rq.collision_proxy_edge_cm == 0.0f || (rq.collision_proxy_edge_cm >= 0.5f && rq.collision_proxy_edge_cm <= 20.0f)))
    return Status::invalidArgument("collision_proxy_edge_cm = " + num(rq.collision_proxy_edge_cm) +
                                   " must be 0 (no proxy) or in 0.5..20 cm");
  AnimatedFigurine an;
  an.fps = rq.fps;
  an.frames = static_cast<int>(std::floor(rq.seconds * rq.fps + 0.5f)) + 1;
  if (an.frames < 2)
    return Status::invalidArgument("--seconds " + num(rq.seconds) + " at --fps " + num(rq.fps) +
                                   " gives no frame after the first: at least 1 / fps seconds");
  FIG_ASSIGN_OR_RETURN(an.pool, avatar::loadPool(rq.figurine));
  FIG_ASSIGN_OR_RETURN(an.rest_body, bodyFromFigurine(an.pool, an.pool.base_member));
  an.figurine_path = rq.figurine;
  FIG_ASSIGN_OR_RETURN(LoadedClip lc, loadClip(rq.clip, an.pool.skeleton, rq.fps));
  an.clip_name = lc.clip.name;
  avatar::AnimationBuildOptions bo;
  bo.ignore_unknown_bones = true;
  FIG_ASSIGN_OR_RETURN(const avatar::Animation animation, avatar::buildAnimation(lc.clip, an.pool.skeleton, bo));

  const std::size_t bones = an.pool.skeleton.bones.size();
  Poser poser;
  poser.pool = &an.pool;
  poser.animation = &animation;
  poser.loop = lc.loop;
  poser.rest.resize(bones);
  poser.sampled.resize(bones);
  poser.local.resize(bones);
  poser.model.resize(bones);
  poser.skin.resize(bones);
  FIG_RETURN_IF_ERROR(avatar::restLocalPose(an.pool.skeleton, poser.rest));
  an.rest_pose = poser.rest;
  const std::vector<glm::vec3>& rest_x = an.rest_body.positions_m;
  std::vector<glm::vec3> body_x(rest_x.size());

  // Blend in from the rest pose (where the garments were draped) when the clip's first frame
  // moves the body by more than 1 cm.
  FIG_RETURN_IF_ERROR(poser.pose(0.0f, 1.0f));
  FIG_RETURN_IF_ERROR(poser.skinBody(rest_x, body_x));
  float first_move = 0.0f;
  for (std::size_t v = 0; v < rest_x.size(); ++v) first_move = std::max(first_move, glm::length(body_x[v] - rest_x[v]));
  an.blended_in = first_move > 0.01f && rq.blend_in_s > 0.0f;

  // Body-point contacts (cloth::MotionContact) for the thin, fast parts only: the vertices mostly
  // skinned to a hand, a finger or a forearm (what slips between cloth particles).
  garment::MotionOptions motion = rq.motion;
  motion.threads = rq.threads;
  if (motion.body_point_contacts && motion.body_point_vertices.empty()) {
    std::vector<char> thin(bones, 0);
    for (std::size_t b = 0; b < bones; ++b) {
      const std::string& n = an.pool.skeleton.bones[b].name;
      thin[b] = n.rfind("hand", 0) == 0 || n.rfind("lowerarm", 0) == 0 || n.rfind("thumb", 0) == 0 ||
                n.rfind("index", 0) == 0 || n.rfind("middle", 0) == 0 || n.rfind("ring", 0) == 0 ||
                n.rfind("pinky", 0) == 0;
    }
    for (std::size_t v = 0; v < an.pool.mesh.joints.size(); ++v) {
      float w = 0.0f;
      for (int i = 0; i < 4; ++i)
        if (an.pool.mesh.joints[v][i] < bones && thin[an.pool.mesh.joints[v][i]]) w += an.pool.mesh.weights[v][i];
      if (w >= 0.5f) motion.body_point_vertices.push_back(static_cast<std::uint32_t>(v));
    }
  }

  // The pre-roll (see below): its length is fixed here, so the colliders' reach is taken over
  // every pose the loop will play.
  int blend_frames = 0, hold_frames = 0;
  if (an.blended_in) {
    blend_frames = std::max(1, static_cast<int>(std::ceil(std::max(rq.blend_in_s, first_move / 0.5f) * rq.fps)));
    hold_frames = static_cast<int>(std::ceil(0.25f * rq.fps));
  }
  const float dt = 1.0f / rq.fps;
  // Every pose the loop plays, in order: the pre-roll's blend (clip time 0, weight w) and hold,
  // then the clip's frames.
  auto poseOf = [&](int i, float& t, float& w) {
    if (i < blend_frames + hold_frames) {
      t = 0.0f;
      w = smoothstep01(static_cast<float>(i + 1) / static_cast<float>(blend_frames));
    } else {
      t = static_cast<float>(i - blend_frames - hold_frames) * dt;
      w = 1.0f;
    }
  };
  const int poses_played = blend_frames + hold_frames + an.frames;

  // Drape every garment at rest, by layer from the skin outwards (equal layers in the order
  // given; the outputs keep the order given): with layers, each garment is draped over those
  // before it (garment::drape with `under`) and on the moving body collides with the body and
  // their shells (garmentShell: the welded surface offset by the fabric's thickness), rebuilt
  // every frame from their simulated positions, so the T-shirt hem rides over the skirt.
  const std::vector<std::size_t> order =
      garment::layerOrder(rq.garments, [](const GarmentRequest& g) { return g.pattern.layer; });
  std::vector<std::size_t> unders;  // per garment (in draping order): how many garments lie under it
  for (const std::size_t gk : order) {
    const GarmentRequest& g = rq.garments[gk];
    const std::string label = g.pattern.name + ":" + g.size;
    garment::DrapeOptions dopt;
    dopt.edge_cm = rq.edge_cm;
    dopt.threads = rq.threads;
    if (rq.progress) dopt.progress = [&](int f, int total) { rq.progress("drape " + label, f, total); };
    const std::span<const garment::DrapedGarment> under =
        rq.layers ? std::span<const garment::DrapedGarment>(an.draped) : std::span<const garment::DrapedGarment>();
    auto draped = garment::drape(g.pattern, g.size, an.rest_body, dopt, under);
    if (!draped) return draped.status().withContext(label);
    unders.push_back(under.size());
    an.draped.push_back(std::move(*draped));
  }

  // The moving colliders (collision_proxy_edge_cm > 0): per garment the part of the body it can
  // reach over the clip, as a proxy that follows the body.
  std::vector<std::optional<ProxyCollider>> proxies(an.draped.size());
  const int stride = std::max(1, static_cast<int>(std::floor(kReachSampleS * rq.fps)));
  std::vector<int> sampled{-1};  // -1: the rest pose the garments were draped in
  for (int i = 0; i < poses_played; i += stride) sampled.push_back(i);
  if (sampled.back() != poses_played - 1) sampled.push_back(poses_played - 1);
  if (rq.collision_proxy_edge_cm > 0.0f || rq.collision_subset) {
    std::vector<garment::BodySubsetSelector> selectors;
    std::vector<std::vector<std::uint32_t>> covered(an.draped.size());
    for (std::size_t g = 0; g < an.draped.size(); ++g) {
      FIG_ASSIGN_OR_RETURN(const garment::BodySubset cover,
                           garment::selectBodySubset(rest_x, an.rest_body.triangles, an.draped[g].positions_m, kCoverMarginM));
      covered[g] = cover.vertices;
      FIG_ASSIGN_OR_RETURN(garment::BodySubsetSelector sel,
                           garment::BodySubsetSelector::create(rest_x.size(), an.rest_body.triangles));
      selectors.push_back(std::move(sel));
    }
    // The carried points: every covered vertex, thinned to at most ~3,000 (the margin is 8 cm;
    // body vertices are ~1 cm apart, so a few centimetres between points loses nothing).
    for (std::vector<std::uint32_t>& c : covered) {
      const std::size_t keep_every = std::max<std::size_t>(1, c.size() / 3000);
      std::size_t n = 0;
      for (std::size_t i = 0; i < c.size(); i += keep_every) c[n++] = c[i];
      c.resize(n);
    }
    std::vector<glm::vec3> carried;
    for (const int i : sampled) {
      if (i < 0) {
        body_x = rest_x;
      } else {
        float t = 0.0f, w = 1.0f;
        poseOf(i, t, w);
        FIG_RETURN_IF_ERROR(poser.pose(t, w));
        FIG_RETURN_IF_ERROR(poser.skinBody(rest_x, body_x));
      }
      for (std::size_t g = 0; g < selectors.size(); ++g) {
        carried.resize(covered[g].size());
        for (std::size_t k = 0; k < carried.size(); ++k) carried[k] = body_x[covered[g][k]];
        FIG_RETURN_IF_ERROR(selectors[g].addPose(body_x, carried, kReachMarginM));
      }
    }
    for (std::size_t g = 0; g < selectors.size(); ++g) {
      const garment::BodySubset sub = selectors[g].subset();
      ProxyCollider pc;
      std::span<const std::uint32_t> vertices = sub.vertices;
      if (rq.collision_proxy_edge_cm > 0.0f) {
        std::vector<std::uint32_t> tris;
        tris.reserve(sub.triangles.size());
        for (const std::uint32_t i : sub.triangles) tris.push_back(sub.vertices[i]);
        garment::MovingProxyOptions po;
        po.proxy.target_edge_m = rq.collision_proxy_edge_cm * 0.01f;
        auto mp = garment::MovingBodyProxy::create(rest_x, tris, po);
        if (!mp) return mp.status().withContext(an.draped[g].garment + ":" + an.draped[g].size + " collision proxy");
        pc.proxy.emplace(std::move(*mp));
        vertices = pc.proxy->bodyVertices();
      } else {
        pc.exact_triangles = sub.triangles;
      }
      for (const std::uint32_t v : vertices) {
        pc.rest_x.push_back(rest_x[v]);
        pc.joints.push_back(an.pool.mesh.joints[v]);
        pc.weights.push_back(an.pool.mesh.weights[v]);
      }
      pc.posed_x.resize(pc.rest_x.size());
      proxies[g] = std::move(pc);
    }
  }

  std::vector<garment::GarmentMotion> motions;
  std::vector<garment::MotionCheck> checks;
  std::vector<std::vector<std::uint32_t>> collider_triangles;  // for observe_collider
  for (std::size_t g = 0; g < an.draped.size(); ++g) {
    const GarmentRequest& req = rq.garments[order[g]];
    const garment::DrapedGarment& d = an.draped[g];
    const std::string label = req.pattern.name + ":" + req.size;
    // The collider: the body (or its proxy), then each under garment's shell (vertices appended).
    garment::Body collider;
    garment::MotionOptions mo = motion;
    const float fabric_offset_m = garment::fabricSimParams(req.pattern.fabric, mo.substeps).skin_offset_m;
    GarmentMotionFigures fig;
    if (proxies[g] && proxies[g]->proxy) {
      collider.positions_m = proxies[g]->proxy->restPositions();
      collider.triangles = proxies[g]->proxy->triangles();
      mo.skin_offset_m = std::max(fabric_offset_m - proxies[g]->proxy->meanGapM(), 0.5f * fabric_offset_m);
      fig.collider_body_vertices = proxies[g]->rest_x.size();
      fig.collider_mean_gap_mm = proxies[g]->proxy->meanGapM() * 1e3f;
    } else if (proxies[g]) {
      collider.positions_m = proxies[g]->rest_x;
      collider.triangles = proxies[g]->exact_triangles;
      fig.collider_body_vertices = proxies[g]->rest_x.size();
    } else {
      collider.positions_m = an.rest_body.positions_m;
      collider.triangles = an.rest_body.triangles;
      fig.collider_body_vertices = rest_x.size();
    }
    fig.collider_triangles = collider.triangles.size() / 3;
    for (std::size_t u = 0; u < unders[g]; ++u)
      garment::appendGarmentShell(an.draped[u], collider.positions_m, collider.triangles);
    if (rq.observe_collider) collider_triangles.push_back(collider.triangles);
    auto gm = garment::GarmentMotion::create(d, req.pattern, collider, mo);
    if (!gm) return gm.status().withContext(label);
    // The check measures against the whole skinned body at the fabric's own skin offset, whatever
    // collider the solver used.
    garment::MotionCheckOptions co;
    co.allowed_depth_m = fabric_offset_m;
    auto mc = garment::MotionCheck::create(an.rest_body.triangles, d.fabric, co);
    if (!mc) return mc.status().withContext(label);
    FIG_RETURN_IF_ERROR(mc->begin(rest_x, gm->positions()));
    fig.garment = req.pattern.name;
    fig.size = req.size;
    fig.skin_offset_mm = fabric_offset_m * 1e3f;
    fig.solver_skin_offset_mm = gm->skinOffsetM() * 1e3f;
    an.figures.push_back(fig);
    an.garment_frames.emplace_back();
    an.garment_frames.back().reserve(static_cast<std::size_t>(an.frames));
    an.garment_frames.back().emplace_back(d.positions_m);
    motions.push_back(std::move(*gm));
    checks.push_back(std::move(*mc));
  }

  if (rq.limb_capsules) an.capsules = limbCapsules(an.pool, an.rest_body);
  std::vector<garment::LimbCapsule> posed_capsules;
  std::vector<glm::vec3> collider_x, proxy_x, shell_scratch;
  // Per garment: its shell for the garments over it, at the rest pose until it first moves.
  std::vector<garment::GarmentShell> shells(motions.size());
  if (rq.layers)
    for (std::size_t g = 0; g + 1 < an.draped.size(); ++g)
      shells[g] = garment::garmentShell(an.draped[g], an.draped[g].thickness_mm * 1e-3f);
  // The colliders' body vertices for the pose in poser.skin: with proxies only those are skinned
  // (the whole body is skinned for the check and the render's bounds, outside the frame's stages).
  auto skinColliders = [&]() -> Status {
    for (std::optional<ProxyCollider>& pc : proxies) {
      if (!pc) continue;
      avatar::SkinningJob job;
      job.joint_matrices = poser.skin;
      job.in_positions = pc->rest_x;
      job.joints = pc->joints;
      job.weights = pc->weights;
      job.out_positions = pc->posed_x;
      FIG_RETURN_IF_ERROR(job.run());
    }
    return Status::ok();
  };
  auto advanceGarments = [&](int k, float t) -> Status {
    poseCapsules(an.capsules, poser.skin, posed_capsules);
    for (std::size_t g = 0; g < motions.size(); ++g) {
      if (proxies[g]) {
        if (proxies[g]->proxy) {
          FIG_RETURN_IF_ERROR(proxies[g]->proxy->place(proxies[g]->posed_x, proxy_x));
          collider_x.assign(proxy_x.begin(), proxy_x.end());
        } else {
          collider_x.assign(proxies[g]->posed_x.begin(), proxies[g]->posed_x.end());
        }
      } else {
        collider_x.assign(body_x.begin(), body_x.end());
      }
      // Inner garments were advanced first: their shells at this frame's end (the shell of a
      // garment's current positions, built once per frame for every garment over it).
      for (std::size_t u = 0; u < unders[g]; ++u) {
        const garment::GarmentShell& sh = shells[u];
        collider_x.insert(collider_x.end(), sh.positions_m.begin(), sh.positions_m.end());
      }
      const Status s = motions[g].advance(collider_x, dt, posed_capsules);
      if (rq.observe_collider && k >= 1) rq.observe_collider(k, order[g], collider_x, collider_triangles[g]);
      an.figures[g].capsule_pushes += motions[g].lastTimings().capsule_pushes;
      if (!s) return s.withContext(an.figures[g].garment + ":" + an.figures[g].size + " at frame " + std::to_string(k) +
                                   " (t = " + num(t) + " s)");
      if (g + 1 < motions.size() && rq.layers) {
        garment::DrapedGarment& src = an.draped[g];
        // garmentShell reads the draped garment's positions: the simulated ones for this frame,
        // the rest positions put back after.
        shell_scratch.assign(motions[g].positions().begin(), motions[g].positions().end());
        src.positions_m.swap(shell_scratch);
        shells[g] = garment::garmentShell(src, src.thickness_mm * 1e-3f);
        src.positions_m.swap(shell_scratch);
      }
    }
    return Status::ok();
  };
  const bool skin_whole_body_in_stage = std::none_of(proxies.begin(), proxies.end(), [](const auto& p) { return p.has_value(); });
  // Pre-roll (not part of the result): when the clip's first frame is far from the rest pose the
  // garments were draped in, the body is blended from rest to that frame (slerp per bone, the
  // hands moving at most ~0.5 m/s, at least over blend_in_s) and held for 0.25 s so the cloth
  // follows and settles; the result then starts on the clip's own first frame and loops cleanly.
  if (an.blended_in) {
    for (int i = 0; i < blend_frames + hold_frames; ++i) {
      float t = 0.0f, w = 1.0f;
      poseOf(i, t, w);
      FIG_RETURN_IF_ERROR(poser.pose(t, w));
      FIG_RETURN_IF_ERROR(poser.skinBody(rest_x, body_x));
      FIG_RETURN_IF_ERROR(skinColliders());
      FIG_RETURN_IF_ERROR(advanceGarments(i + 1 - blend_frames - hold_frames, 0.0f).withContext("blend-in from the rest pose"));
      if (rq.progress) rq.progress("blend in", i + 1, blend_frames + hold_frames);
    }
    an.preroll_s = static_cast<float>(blend_frames + hold_frames) / rq.fps;
    for (std::size_t g = 0; g < motions.size(); ++g) {
      an.garment_frames[g][0].assign(motions[g].positions().begin(), motions[g].positions().end());
      FIG_RETURN_IF_ERROR(checks[g].begin(body_x, motions[g].positions()));
    }
  }
  for (int k = 0; k < an.frames; ++k) {
    float t = 0.0f, w = 1.0f;
    poseOf(blend_frames + hold_frames + k, t, w);
    const double cpu0 = cpuMs();
    auto t0 = Clock::now();
    FIG_RETURN_IF_ERROR(poser.pose(t, w).withContext("frame " + std::to_string(k)));
    an.sampling.add(msSince(t0), an.frames);
    t0 = Clock::now();
    if (skin_whole_body_in_stage) {
      FIG_RETURN_IF_ERROR(poser.skinBody(rest_x, body_x));
    } else {
      FIG_RETURN_IF_ERROR(skinColliders());
    }
    an.skinning_cpu.add(msSince(t0), an.frames);
    double cpu_frame = cpuMs() - cpu0;
    auto t_inst = Clock::now();
    double instrument_ms = 0.0;
    if (!skin_whole_body_in_stage) FIG_RETURN_IF_ERROR(poser.skinBody(rest_x, body_x));  // the check's body
    an.poses.push_back(poser.local);
    an.skinning.push_back(poser.skin);
    for (const glm::vec3& p : body_x) {
      an.body_min = glm::min(an.body_min, p);
      an.body_max = glm::max(an.body_max, p);
    }
    instrument_ms += msSince(t_inst);
    if (k > 0) {
      double coll = 0.0, cl = 0.0;
      const double cpu1 = cpuMs();
      FIG_RETURN_IF_ERROR(advanceGarments(k, t));
      cpu_frame += cpuMs() - cpu1;
      an.frame_cpu.add(cpu_frame, an.frames - 1);
      t_inst = Clock::now();
      for (std::size_t g = 0; g < motions.size(); ++g) {
        // The collider stage: moving the body collider, and the per-step selections of the
        // pinch pass (with the waistband pins) and of the body-point pass.
        const garment::MotionTimings& mt = motions[g].lastTimings();
        coll += mt.collider_ms + mt.pinch_ms + mt.contact_ms;
        cl += motions[g].lastTimings().cloth_ms;
        FIG_ASSIGN_OR_RETURN(const garment::FrameCheck fc, checks[g].check(body_x, motions[g].positions()));
        GarmentMotionFigures& f = an.figures[g];
        f.max_penetration_mm = std::max(f.max_penetration_mm, fc.max_penetration_m * 1e3f);
        f.penetrating_vertex_frames += fc.penetrating;
        f.tunnelled_vertex_frames += fc.tunnelled;
        f.max_edge_ratio = std::max(f.max_edge_ratio, fc.max_edge_ratio);
        f.exploded = f.exploded || fc.exploded;
        f.max_buried_triangles = std::max(f.max_buried_triangles, fc.buried_triangles);
        f.vertex_frames += static_cast<int>(motions[g].positions().size());
        an.garment_frames[g].emplace_back(motions[g].positions().begin(), motions[g].positions().end());
      }
      an.collider.add(coll, an.frames - 1);
      an.cloth.add(cl, an.frames - 1);
      instrument_ms += msSince(t_inst);
    }
    an.last_instrument_ms = instrument_ms;
    if (rq.on_frame) FIG_RETURN_IF_ERROR(rq.on_frame(k, an));
    if (rq.progress) rq.progress("animate", k + 1, an.frames);
  }
  // Back to the order given.
  std::vector<GarmentMotionFigures> figures(order.size());
  std::vector<garment::DrapedGarment> draped(order.size());
  std::vector<std::vector<std::vector<glm::vec3>>> frames(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    figures[order[i]] = std::move(an.figures[i]);
    draped[order[i]] = std::move(an.draped[i]);
    frames[order[i]] = std::move(an.garment_frames[i]);
  }
  an.figures = std::move(figures);
  an.draped = std::move(draped);
  an.garment_frames = std::move(frames);
  return an;
}

Status writeAnimatedGltf(const AnimatedFigurine& an, const std::filesystem::path& out) {
  // The dressed figurine as `figurine drape` writes it, read back to add the animation.
  std::filesystem::path tmp = core::tempPathFor(out);
  tmp += ".dressed.glb";
  const Status ws = writeDressedGltf(an.figurine_path, an.draped, false, tmp);
  auto loaded = ws ? core::gltf::load(tmp) : core::Result<core::gltf::Document>(ws);
  std::error_code ec;
  std::filesystem::remove(tmp, ec);
  FIG_ASSIGN_OR_RETURN(core::gltf::Document doc, std::move(loaded));

  // Skeletal animation: the poses as played (blend-in included), one linear key per frame.
  const avatar::Skeleton& sk = an.pool.skeleton;
  avatar::Clip baked;
  baked.name = an.clip_name;
  baked.duration_s = static_cast<float>(an.frames - 1) / an.fps;
  std::vector<float> times(static_cast<std::size_t>(an.frames));
  for (int k = 0; k < an.frames; ++k) times[static_cast<std::size_t>(k)] = static_cast<float>(k) / an.fps;
  for (std::size_t b = 0; b < sk.bones.size(); ++b) {
    avatar::BoneTrack bt;
    bt.bone = sk.bones[b].name;
    bool rotates = false, moves = false;
    for (int k = 0; k < an.frames; ++k) {
      const avatar::Transform& tr = an.poses[static_cast<std::size_t>(k)][b];
      rotates = rotates || std::fabs(std::fabs(tr.rotation.w) - 1.0f) > 1e-7f;
      moves = moves || glm::length(tr.translation - an.rest_pose[b].translation) > 1e-6f;
    }
    if (rotates) {
      bt.rotation.times_s = times;
      for (int k = 0; k < an.frames; ++k) bt.rotation.values.push_back(an.poses[static_cast<std::size_t>(k)][b].rotation);
    }
    if (moves) {
      bt.translation.times_s = times;
      for (int k = 0; k < an.frames; ++k)
        bt.translation.values.push_back(an.poses[static_cast<std::size_t>(k)][b].translation - an.rest_pose[b].translation);
    }
    if (rotates || moves) baked.tracks.push_back(std::move(bt));
  }
  FIG_RETURN_IF_ERROR(avatar::appendClipToGltf(baked, sk, doc));
  core::gltf::Animation& anim = doc.animations.back();

  // Garments: one morph target per frame, in bind space so that skinning (applied after morphing,
  // glTF 2.0 §3.7.3) lands each vertex exactly where the cloth solver put it.
  const std::size_t G = an.draped.size();
  if (doc.meshes.size() < G + 1) return Status::internal("dressed glTF lacks the garment meshes");
  const std::size_t frames = static_cast<std::size_t>(an.frames);
  for (std::size_t g = 0; g < G; ++g) {
    const int mesh_index = static_cast<int>(doc.meshes.size() - G + g);
    core::gltf::MeshData& md = doc.meshes[static_cast<std::size_t>(mesh_index)];
    const std::vector<std::uint32_t> order = weldedOutputParticles(an.draped[g]);
    if (md.mesh.positions.size() != order.size() || md.mesh.joints.size() != order.size())
      return Status::internal("garment mesh '" + md.name + "' does not match its draped particles");
    int node = -1;
    for (std::size_t n = 0; n < doc.nodes.size(); ++n)
      if (doc.nodes[n].mesh == mesh_index) node = static_cast<int>(n);
    if (node < 0) return Status::internal("garment mesh '" + md.name + "' has no node");
    md.targets.clear();
    md.targets.reserve(frames);
    core::Mesh bind;
    bind.indices = md.mesh.indices;
    bind.positions.resize(order.size());
    for (std::size_t k = 0; k < frames; ++k) {
      const std::vector<glm::mat4>& K = an.skinning[k];
      const std::vector<glm::vec3>& x = an.garment_frames[g][k];
      for (std::size_t o = 0; o < order.size(); ++o) {
        glm::mat4 m(0.0f);
        for (int i = 0; i < 4; ++i) m += K[md.mesh.joints[o][i]] * md.mesh.weights[o][i];
        // A blended matrix that cannot be inverted (opposed rotations at equal weights) keeps the
        // vertex where skinning puts it.
        const float det = glm::determinant(glm::mat3(m));
        bind.positions[o] = std::fabs(det) > 1e-6f ? glm::vec3(glm::inverse(m) * glm::vec4(x[order[o]], 1.0f))
                                                   : md.mesh.positions[o];
      }
      core::computeVertexNormals(bind);
      core::gltf::MorphTarget mt;
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04zu", k);
      mt.name = name;
      mt.position_deltas.resize(order.size());
      mt.normal_deltas.resize(order.size());
      for (std::size_t o = 0; o < order.size(); ++o) {
        mt.position_deltas[o] = bind.positions[o] - md.mesh.positions[o];
        mt.normal_deltas[o] = bind.normals[o] - md.mesh.normals[o];
      }
      md.targets.push_back(std::move(mt));
    }
    md.default_weights.assign(frames, 0.0f);
    md.default_weights[0] = 1.0f;
    core::gltf::AnimChannel ch;
    ch.node = node;
    ch.path = core::gltf::AnimPath::kWeights;
    ch.interpolation = core::gltf::AnimInterpolation::kStep;
    ch.times_s = times;
    ch.values.assign(frames * frames, 0.0f);
    for (std::size_t k = 0; k < frames; ++k) ch.values[k * frames + k] = 1.0f;
    anim.channels.push_back(std::move(ch));
  }
  doc.extras_json = "{\"figurine_dressed\": true, \"figurine_animation\": {\"clip\": \"" + an.clip_name +
                    "\", \"fps\": " + std::to_string(an.fps) + ", \"frames\": " + std::to_string(an.frames) +
                    ", \"garments\": \"one morph target per frame, step-animated weights\"}}";
  return core::gltf::save(doc, out);
}

std::string animationReportJson(const AnimatedFigurine& an, double render_ms) {
  nlohmann::json j;
  j["clip"] = an.clip_name;
  j["fps"] = an.fps;
  j["frames"] = an.frames;
  j["seconds"] = static_cast<double>(an.frames - 1) / an.fps;
  j["blended_in"] = an.blended_in;
  j["preroll_s"] = an.preroll_s;
  j["body_vertices"] = an.rest_body.positions_m.size();
  j["body_triangles"] = an.rest_body.triangles.size() / 3;
  j["limb_capsules"] = an.capsules.size();
  nlohmann::json gs = nlohmann::json::array();
  for (std::size_t g = 0; g < an.figures.size(); ++g) {
    const GarmentMotionFigures& f = an.figures[g];
    gs.push_back({{"garment", f.garment},
                  {"size", f.size},
                  {"particles", an.draped[g].positions_m.size()},
                  {"skin_offset_mm", f.skin_offset_mm},
                  {"max_penetration_mm", f.max_penetration_mm},
                  {"penetrating_vertex_frames", f.penetrating_vertex_frames},
                  {"tunnelled_vertex_frames", f.tunnelled_vertex_frames},
                  {"max_edge_ratio", f.max_edge_ratio},
                  {"exploded", f.exploded},
                  {"vertex_frames", f.vertex_frames},
                  {"max_buried_body_triangles", f.max_buried_triangles},
                  {"capsule_pushes", f.capsule_pushes},
                  {"collider_triangles", f.collider_triangles},
                  {"collider_body_vertices", f.collider_body_vertices},
                  {"collider_mean_gap_mm", f.collider_mean_gap_mm},
                  {"solver_skin_offset_mm", f.solver_skin_offset_mm}});
  }
  j["garments"] = gs;
  auto st = [](const StageTime& s) { return nlohmann::json{{"mean", s.mean_ms}, {"max", s.max_ms}}; };
  j["timings_ms"] = {{"sampling", st(an.sampling)},
                     {"skinning", st(an.skinning_cpu)},
                     {"collider", st(an.collider)},
                     {"cloth", st(an.cloth)},
                     {"frame_cpu", st(an.frame_cpu)},
                     {"render", render_ms}};
  return j.dump(2) + "\n";
}

}  // namespace figurine::app
