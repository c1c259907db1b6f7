// cloth_demo: drapes a cloth and writes the result as .glb (body mesh + cloth mesh).
//   cloth_demo --scene sphere --out drape64.glb [--n 64] [--frames 180]
//       the bench scene drape64: a 2 m cloth dropped 0.25 m onto a sphere of radius 0.5 m
//   cloth_demo --scene figurine --pool assets/pools/female.glb --out drape.glb [--n 64]
//       a 1.4 m square cloth dropped onto the shoulders of the pool's first mesh (rest pose)
// Exit 2 with one line on stderr for bad arguments or input; the file is written atomically.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "cloth/fabric.hpp"
#include "cloth/instance.hpp"
#include "cloth/solver.hpp"
#include "core/gltf.hpp"
#include "core/mesh.hpp"

namespace fc = figurine::cloth;
namespace core = figurine::core;

namespace {

int fail(const std::string& msg) {
  std::cerr << "cloth_demo: " << msg << "\n";
  return 2;
}

// Unit icosphere-like sphere by subdividing an octahedron, scaled to `radius`.
core::Mesh sphereMesh(float radius, int levels) {
  core::Mesh m;
  m.positions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.indices = {0, 2, 4, 4, 2, 1, 1, 2, 5, 5, 2, 0, 4, 3, 0, 1, 3, 4, 5, 3, 1, 0, 3, 5};
  for (int l = 0; l < levels; ++l) {
    std::vector<std::uint32_t> out;
    for (std::size_t k = 0; k < m.indices.size(); k += 3) {
      std::uint32_t mid[3];
      for (int e = 0; e < 3; ++e) {
        m.positions.push_back(
            glm::normalize(m.positions[m.indices[k + e]] + m.positions[m.indices[k + (e + 1) % 3]]));
        mid[e] = static_cast<std::uint32_t>(m.positions.size() - 1);
      }
      out.insert(out.end(), {m.indices[k], mid[0], mid[2], mid[0], m.indices[k + 1], mid[1], mid[2],
                             mid[1], m.indices[k + 2], mid[0], mid[1], mid[2]});
    }
    m.indices.swap(out);
  }
  for (auto& p : m.positions) p = glm::normalize(p) * radius;
  core::computeVertexNormals(m);
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene = "sphere", out, pool;
  int n = 64, frames = 180;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto value = [&](const char* name) -> const char* {
      if (a + 1 >= argc) return nullptr;
      (void)name;
      return argv[++a];
    };
    const char* v = nullptr;
    if (arg == "--scene" && (v = value("--scene"))) scene = v;
    else if (arg == "--out" && (v = value("--out"))) out = v;
    else if (arg == "--pool" && (v = value("--pool"))) pool = v;
    else if (arg == "--n" && (v = value("--n"))) n = std::atoi(v);
    else if (arg == "--frames" && (v = value("--frames"))) frames = std::atoi(v);
    else return fail("unknown or incomplete argument '" + arg + "'");
  }
  if (out.empty()) return fail("--out FILE.glb is required");
  if (n < 4 || n > 256) return fail("--n " + std::to_string(n) + ": must be within [4, 256]");
  if (frames < 1 || frames > 10000)
    return fail("--frames " + std::to_string(frames) + ": must be within [1, 10000]");
  if (scene != "sphere" && scene != "figurine")
    return fail("--scene " + scene + ": must be sphere or figurine");

  core::Mesh body;
  float size = 2.0f, height = 0.75f;
  glm::vec3 centre(0.0f);
  if (scene == "sphere") {
    body = sphereMesh(0.5f, 5);
  } else {
    if (pool.empty()) return fail("--scene figurine needs --pool FILE.glb");
    auto doc = core::gltf::load(pool);
    if (!doc.isOk()) return fail(doc.status().message());
    if (doc->meshes.empty()) return fail(pool + ": has no mesh");
    body = doc->meshes[0].mesh;
    if (body.normals.size() != body.positions.size()) core::computeVertexNormals(body);
    glm::vec3 lo(1e9f), hi(-1e9f);
    for (const auto& p : body.positions) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    size = 1.4f;
    centre = glm::vec3(0.5f * (lo.x + hi.x), 0.0f, 0.5f * (lo.z + hi.z));
    height = hi.y + 0.05f;  // just above the head, so it falls over head and shoulders
  }

  auto fabric = fc::Fabric::build(fc::gridFabricDesc(n, n, size, size, 0.2f));
  if (!fabric.isOk()) return fail(fabric.status().message());
  auto shared = std::make_shared<const fc::Fabric>(std::move(fabric).value());
  std::vector<glm::vec3> start(shared->restPositions().begin(), shared->restPositions().end());
  for (auto& p : start) p += centre + glm::vec3(0, height, 0);
  auto inst = fc::Instance::create(shared, start);
  if (!inst.isOk()) return fail(inst.status().message());
  if (scene == "sphere") {
    const fc::Sphere s{glm::vec3(0.0f), 0.5f};
    if (auto st = inst->setSpheres(std::span(&s, 1)); !st.isOk()) return fail(st.message());
  } else if (auto st = inst->setBodyMesh(body.positions, body.indices); !st.isOk()) {
    return fail(st.message());
  }
  auto solver = fc::Solver::create({1});
  if (!solver.isOk()) return fail(solver.status().message());
  for (int f = 0; f < frames; ++f)
    if (auto st = solver->step(*inst, 1.0f / 60.0f); !st.isOk()) return fail(st.message());

  core::gltf::Document doc;
  core::gltf::Material skin;
  skin.name = "body";
  skin.base_color = glm::vec4(0.80f, 0.62f, 0.52f, 1.0f);
  skin.shading = core::gltf::Shading::kSkin;
  core::gltf::Material cloth;
  cloth.name = "cloth";
  cloth.base_color = glm::vec4(0.15f, 0.30f, 0.65f, 1.0f);
  cloth.roughness = 0.9f;
  cloth.double_sided = true;
  cloth.shading = core::gltf::Shading::kFabric;
  doc.materials = {skin, cloth};
  core::gltf::MeshData body_data;
  body_data.name = "body";
  body_data.mesh.positions = body.positions;
  body_data.mesh.normals = body.normals;
  body_data.mesh.indices = body.indices;
  body_data.material = 0;
  core::gltf::MeshData cloth_data;
  cloth_data.name = "cloth";
  cloth_data.mesh.positions.assign(inst->positions().begin(), inst->positions().end());
  cloth_data.mesh.indices.assign(shared->triangles().begin(), shared->triangles().end());
  core::computeVertexNormals(cloth_data.mesh);
  cloth_data.material = 1;
  doc.meshes = {body_data, cloth_data};
  core::gltf::Node nb, nc;
  nb.name = "body";
  nb.mesh = 0;
  nc.name = "cloth";
  nc.mesh = 1;
  doc.nodes = {nb, nc};
  doc.scene_roots = {0, 1};
  if (auto st = core::gltf::save(doc, out); !st.isOk()) return fail(st.message());
  std::printf("%s: %zu cloth particles after %d frames, max speed %.3f m/s\n", out.c_str(),
              inst->particleCount(), frames, static_cast<double>(inst->lastStats().max_speed_m_s));
  return 0;
}
