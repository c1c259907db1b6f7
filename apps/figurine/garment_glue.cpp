#include "garment_glue.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <glm/geometric.hpp>

#include "avatar/hull.hpp"
#include "core/gltf.hpp"

namespace figurine::app {
namespace {

using core::Status;
constexpr float kTwoPi = 6.28318530718f;

}  // namespace

core::Result<garment::Body> bodyFromFigurine(const avatar::Pool& pool, int member) {
  if (member < 0 || member >= static_cast<int>(pool.members.size()))
    return Status::invalidArgument("member " + std::to_string(member) + " is not in the figurine");
  const std::vector<glm::vec3>& X = pool.members[static_cast<std::size_t>(member)].positions;
  garment::Body body;
  body.positions_m = X;
  body.triangles = pool.mesh.indices;
  auto plane = [&](const std::string& n) -> const avatar::CuttingPlane* {
    const int i = pool.findPlane(n);
    return i < 0 ? nullptr : &pool.planes[static_cast<std::size_t>(i)];
  };
  auto landmark = [&](const std::string& n) -> std::optional<glm::vec3> {
    const int i = pool.findLandmark(n);
    if (i < 0) return std::nullopt;
    return X[pool.landmarks[static_cast<std::size_t>(i)].vertex];
  };
  // The rest skeleton frame of a plane moved to this member: the centroid of its near vertices.
  auto centre = [&](const avatar::CuttingPlane& p) {
    glm::vec3 c(0.0f);
    for (std::uint32_t v : p.near) c += X[v];
    return p.near.empty() ? pool.planeFrame(p).origin : c / static_cast<float>(p.near.size());
  };
  auto figures = [&](const avatar::CuttingPlane& p) { return pool.measurePlane(p, X); };

  const avatar::CuttingPlane* chest = plane("chest");
  const avatar::CuttingPlane* waist = plane("waist");
  const avatar::CuttingPlane* hip = plane("hip");
  const auto acr_l = landmark("acromion_l"), acr_r = landmark("acromion_r");
  const auto elb_l = landmark("elbow_l"), elb_r = landmark("elbow_r");
  const auto crotch = landmark("crotch");
  const auto chest_front = landmark("chest_front");
  if (!chest || !waist || !hip || !acr_l || !acr_r || !crotch)
    return Status::notFound(
        "the figurine lacks the chest, waist or hip plane or the acromion_l/_r or crotch landmark "
        "that garment placement needs");
  const glm::vec3 up(0.0f, 1.0f, 0.0f);
  const glm::vec3 c_chest = centre(*chest), c_waist = centre(*waist), c_hip = centre(*hip);
  glm::vec3 front(0.0f, 0.0f, 1.0f);
  if (chest_front && chest_front->z < c_chest.z) front = -front;

  float torso_r = 0.0f;
  for (const avatar::CuttingPlane* p : {chest, waist, hip}) {
    const avatar::HullFigures f = figures(*p);
    torso_r = std::max(torso_r, static_cast<float>(0.5 * std::max(f.width_m, f.depth_m)));
  }
  const float shoulder_y = 0.5f * (acr_l->y + acr_r->y);
  body.regions.push_back({"torso", {c_chest.x, shoulder_y, c_chest.z}, up, front, torso_r});
  body.regions.push_back({"pelvis", {c_waist.x, c_waist.y, c_waist.z}, up, front, torso_r});

  for (int side = 0; side < 2; ++side) {
    const std::string sfx = side == 0 ? "_l" : "_r";
    const std::string name = side == 0 ? "left" : "right";
    const auto acr = side == 0 ? acr_l : acr_r;
    const auto elb = side == 0 ? elb_l : elb_r;
    const avatar::CuttingPlane* ua = plane("upper_arm" + sfx);
    if (acr && elb && ua) {
      const glm::vec3 axis = glm::normalize(*acr - *elb);
      const glm::vec3 f = glm::normalize(front - axis * glm::dot(front, axis));
      const float r = static_cast<float>(figures(*ua).girth_m) / kTwoPi * 1.25f;
      body.regions.push_back({name + "_arm", *acr, axis, f, r});
      if (side == 0)
        body.rings.push_back({"upper_arm", {name + "_arm"}, centre(*ua), axis,
                              static_cast<float>(figures(*ua).girth_m)});
    }
    const avatar::CuttingPlane* th = plane("thigh" + sfx);
    if (th) {
      const glm::vec3 c = centre(*th);
      glm::vec3 axis = glm::normalize(pool.planeFrame(*th).normal);
      if (axis.y < 0) axis = -axis;
      const float t = axis.y > 1e-3f ? (crotch->y - c.y) / axis.y : 0.0f;
      const glm::vec3 f = glm::normalize(front - axis * glm::dot(front, axis));
      const float r = static_cast<float>(figures(*th).girth_m) / kTwoPi * 1.15f;
      body.regions.push_back({name + "_leg", c + axis * t, axis, f, r});
      if (side == 0)
        body.rings.push_back({"thigh", {name + "_leg"}, c, axis, static_cast<float>(figures(*th).girth_m)});
    }
  }
  body.rings.insert(body.rings.begin(),
                    {{"chest", {"torso"}, c_chest, up, static_cast<float>(figures(*chest).girth_m)},
                     {"waist", {"torso", "pelvis", "left_leg", "right_leg"}, c_waist, up,
                      static_cast<float>(figures(*waist).girth_m)},
                     {"hip", {"torso", "pelvis", "left_leg", "right_leg"}, c_hip, up,
                      static_cast<float>(figures(*hip).girth_m)}});
  return body;
}

std::vector<std::string> shippedGarments() {
  std::vector<std::string> out;
  const std::filesystem::path dir = std::filesystem::path(FIGURINE_SOURCE_DIR) / "assets" / "garments";
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".json") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

core::Result<GarmentRequest> resolveGarment(const std::string& spec) {
  const auto colon = spec.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == spec.size())
    return Status::invalidArgument("--garment " + spec + ": expected NAME:SIZE, e.g. tshirt:38");
  const std::string name = spec.substr(0, colon), size = spec.substr(colon + 1);
  std::filesystem::path path = name;
  if (name.find('/') == std::string::npos && name.find(".json") == std::string::npos) {
    path = std::filesystem::path(FIGURINE_SOURCE_DIR) / "assets" / "garments" / (name + ".json");
    if (!std::filesystem::exists(path)) {
      std::string known;
      for (const auto& g : shippedGarments()) known += (known.empty() ? "" : ", ") + g;
      return Status::notFound("--garment " + spec + ": no shipped garment '" + name +
                              "' (shipped: " + known + "; or give a garment file path)");
    }
  }
  FIG_ASSIGN_OR_RETURN(garment::Pattern p, garment::loadPattern(path));
  const auto step = p.sizeStep(size);
  if (!step) return step.status().withContext("--garment " + spec);
  return GarmentRequest{std::move(p), size};
}

core::Status writeDressedGltf(const std::filesystem::path& figurine_glb,
                              const std::vector<garment::DrapedGarment>& garments, bool fit_map,
                              const std::filesystem::path& out) {
  FIG_ASSIGN_OR_RETURN(core::gltf::Document doc, core::gltf::load(figurine_glb));
  int body_node = -1;
  for (std::size_t n = 0; n < doc.nodes.size(); ++n)
    if (doc.nodes[n].mesh >= 0) { body_node = static_cast<int>(n); break; }
  if (body_node < 0) return Status::invalidArgument(figurine_glb.string() + ": no mesh node");
  const int body_mesh = doc.nodes[static_cast<std::size_t>(body_node)].mesh;
  core::gltf::MeshData& bm = doc.meshes[static_cast<std::size_t>(body_mesh)];
  bm.name = "body";
  // The pool metadata (planes, landmarks, members) describes the bare figurine only; a dressed
  // figurine is a plain scene, so it does not claim to be a pool file.
  doc.extras_json = "{\"figurine_dressed\": true}";
  bm.targets.clear();
  bm.default_weights.clear();
  bm.extras_json.clear();
  // Morph targets of a pool file belong to the body alone; the garments are draped on its rest
  // shape as stored.
  const core::Mesh body = bm.mesh;  // a copy: doc.meshes grows below
  const bool skinned = !body.joints.empty() && body.joints.size() == body.positions.size();

  // Nearest body vertex by a uniform grid (2 cm cells).
  const float cell = 0.02f;
  std::map<std::tuple<int, int, int>, std::vector<std::uint32_t>> grid;
  auto key = [&](const glm::vec3& p) {
    return std::make_tuple(static_cast<int>(std::floor(p.x / cell)), static_cast<int>(std::floor(p.y / cell)),
                           static_cast<int>(std::floor(p.z / cell)));
  };
  for (std::uint32_t v = 0; v < body.positions.size(); ++v) grid[key(body.positions[v])].push_back(v);
  auto nearest = [&](const glm::vec3& p) {
    std::uint32_t best = 0;
    float bd = 1e30f;
    for (int radius = 1; radius <= 8 && bd > 1e29f; radius *= 2) {
      const auto [kx, ky, kz] = key(p);
      for (int x = kx - radius; x <= kx + radius; ++x)
        for (int y = ky - radius; y <= ky + radius; ++y)
          for (int z = kz - radius; z <= kz + radius; ++z) {
            const auto it = grid.find({x, y, z});
            if (it == grid.end()) continue;
            for (std::uint32_t v : it->second) {
              const glm::vec3 d = body.positions[v] - p;
              const float d2 = glm::dot(d, d);
              if (d2 < bd) { bd = d2; best = v; }
            }
          }
    }
    if (bd > 1e29f)
      for (std::uint32_t v = 0; v < body.positions.size(); ++v) {
        const glm::vec3 d = body.positions[v] - p;
        if (glm::dot(d, d) < bd) { bd = glm::dot(d, d); best = v; }
      }
    return best;
  };

  for (const garment::DrapedGarment& g : garments) {
    core::gltf::MeshData md;
    md.name = g.garment;
    // Welded output: one vertex per welded representative.
    std::vector<std::int64_t> remap(g.positions_m.size(), -1);
    for (std::size_t v = 0; v < g.positions_m.size(); ++v) {
      const std::uint32_t r = g.weld[v];
      if (remap[r] < 0) {
        remap[r] = static_cast<std::int64_t>(md.mesh.positions.size());
        md.mesh.positions.push_back(g.positions_m[r]);
        md.mesh.uvs.push_back(g.mesh.points_cm[r] * 0.01f);
        if (fit_map) {
          // Stretch round the body (fit strain), coloured by the verdict's girth-strain threshold.
          const float s = g.fit_strain.size() == g.strain.size() ? g.fit_strain[r] : g.strain[r];
          md.mesh.colors.emplace_back(garment::fitMapColour(s), 1.0f);
        }
        if (skinned) {
          const std::uint32_t nb = nearest(g.positions_m[r]);
          md.mesh.joints.push_back(body.joints[nb]);
          md.mesh.weights.push_back(body.weights[nb]);
        }
      }
    }
    for (std::uint32_t idx : g.mesh.triangles)
      md.mesh.indices.push_back(static_cast<std::uint32_t>(remap[g.weld[idx]]));
    // Drop triangles that welding made degenerate.
    std::vector<std::uint32_t> kept;
    for (std::size_t t = 0; t + 2 < md.mesh.indices.size(); t += 3) {
      const std::uint32_t a = md.mesh.indices[t], b = md.mesh.indices[t + 1], c = md.mesh.indices[t + 2];
      if (a != b && b != c && a != c) kept.insert(kept.end(), {a, b, c});
    }
    md.mesh.indices = std::move(kept);
    core::computeVertexNormals(md.mesh);
    core::gltf::Material mat;
    mat.name = g.garment;
    mat.base_color = fit_map ? glm::vec4(1.0f) : glm::vec4(0.55f, 0.62f, 0.75f, 1.0f);
    mat.double_sided = true;
    mat.roughness = 0.9f;
    mat.shading = core::gltf::Shading::kFabric;
    md.material = static_cast<int>(doc.materials.size());
    doc.materials.push_back(mat);
    doc.meshes.push_back(std::move(md));
    core::gltf::Node node;
    node.name = g.garment;
    node.mesh = static_cast<int>(doc.meshes.size()) - 1;
    node.skin = skinned ? doc.nodes[static_cast<std::size_t>(body_node)].skin : -1;
    node.parent = doc.nodes[static_cast<std::size_t>(body_node)].parent;
    doc.nodes.push_back(node);
    if (node.parent < 0) doc.scene_roots.push_back(static_cast<int>(doc.nodes.size()) - 1);
  }
  return core::gltf::save(doc, out);
}

}  // namespace figurine::app
