// make_test_assets: writes the render test assets, deterministically, from code:
//   mannequin.glb  a skinned, morphable stand-in figurine (lathed torso and head, cylinder limbs
//                  in an A-pose, 8 joints, morph target "belly", skin material, cutting planes in
//                  the document extras "figurine_planes")
//   drape.glb      a double-sided textured, vertex-coloured fabric sheet with a fabric material
// Usage: make_test_assets OUTPUT_DIR
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#include "core/gltf.hpp"

namespace {

using namespace figurine::core;
constexpr float kPi = 3.14159265358979f;

struct Builder {
  Mesh mesh;
  // A surface of revolution around `axis` through `base`: rings at heights t (metres along the
  // axis) with radii r, `segments` around; joints/weights per ring from `weight_fn`.
  template <class WeightFn>
  void lathe(glm::vec3 base, glm::vec3 axis, const std::vector<glm::vec2>& profile, int segments,
             glm::vec2 squash, WeightFn weight_fn, bool cap_bottom, bool cap_top) {
    axis = glm::normalize(axis);
    const glm::vec3 ref = std::abs(axis.y) > 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    const glm::vec3 u = glm::normalize(glm::cross(ref, axis));
    const glm::vec3 w = glm::cross(axis, u);
    const std::uint32_t first = static_cast<std::uint32_t>(mesh.positions.size());
    for (size_t i = 0; i < profile.size(); ++i) {
      for (int s = 0; s < segments; ++s) {
        const float a = 2.0f * kPi * static_cast<float>(s) / static_cast<float>(segments);
        const glm::vec3 p = base + axis * profile[i].x +
                            (u * std::cos(a) * squash.x + w * std::sin(a) * squash.y) * profile[i].y;
        mesh.positions.push_back(p);
        mesh.uvs.emplace_back(static_cast<float>(s) / segments, static_cast<float>(i) / (profile.size() - 1));
        glm::u16vec4 j;
        glm::vec4 wt;
        weight_fn(p, j, wt);
        mesh.joints.push_back(j);
        mesh.weights.push_back(wt);
      }
    }
    const std::uint32_t n = static_cast<std::uint32_t>(segments);
    for (std::uint32_t i = 0; i + 1 < profile.size(); ++i) {
      for (std::uint32_t s = 0; s < n; ++s) {
        const std::uint32_t a = first + i * n + s, b = first + i * n + (s + 1) % n;
        const std::uint32_t c = a + n, d = b + n;
        mesh.indices.insert(mesh.indices.end(), {a, c, b, b, c, d});
      }
    }
    auto cap = [&](std::uint32_t ring, bool top) {
      glm::vec3 centre(0.0f);
      for (std::uint32_t s = 0; s < n; ++s) centre += mesh.positions[first + ring * n + s];
      centre /= static_cast<float>(n);
      const std::uint32_t c = static_cast<std::uint32_t>(mesh.positions.size());
      mesh.positions.push_back(centre);
      mesh.uvs.emplace_back(0.5f, top ? 1.0f : 0.0f);
      mesh.joints.push_back(mesh.joints[first + ring * n]);
      mesh.weights.push_back(mesh.weights[first + ring * n]);
      for (std::uint32_t s = 0; s < n; ++s) {
        const std::uint32_t a = first + ring * n + s, b = first + ring * n + (s + 1) % n;
        if (top) mesh.indices.insert(mesh.indices.end(), {a, c, b});
        else mesh.indices.insert(mesh.indices.end(), {a, b, c});
      }
    };
    if (cap_bottom) cap(0, false);
    if (cap_top) cap(static_cast<std::uint32_t>(profile.size() - 1), true);
  }
};

enum Joint : std::uint16_t { kHips, kSpine, kHead, kArmL, kArmR, kLegL, kLegR, kRoot };

std::vector<std::uint8_t> checkerPng() {
  const int n = 32;
  std::vector<std::uint8_t> px(static_cast<size_t>(n * n * 4));
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const bool on = ((x / 4) + (y / 4)) % 2 == 0;
      std::uint8_t* p = &px[static_cast<size_t>((y * n + x) * 4)];
      p[0] = on ? 235 : 60;
      p[1] = on ? 225 : 90;
      p[2] = on ? 200 : 150;
      p[3] = 255;
    }
  }
  std::vector<std::uint8_t> out;
  stbi_write_png_to_func(
      [](void* ctx, void* data, int size) {
        auto* v = static_cast<std::vector<std::uint8_t>*>(ctx);
        v->insert(v->end(), static_cast<std::uint8_t*>(data), static_cast<std::uint8_t*>(data) + size);
      },
      &out, n, n, 4, px.data(), n * 4);
  return out;
}

gltf::Document mannequin() {
  Builder b;
  const int seg = 20;
  // Torso from crotch (0.82 m) to neck (1.45 m): radius profile (height above 0.82, radius).
  auto torso_w = [](glm::vec3 p, glm::u16vec4& j, glm::vec4& w) {
    const float t = std::clamp((p.y - 1.0f) / 0.15f, 0.0f, 1.0f);  // blend hips -> spine at the waist
    j = {kHips, kSpine, 0, 0};
    w = {1.0f - t, t, 0, 0};
  };
  b.lathe({0, 0.80f, 0}, {0, 1, 0},
          {{0.0f, 0.13f}, {0.08f, 0.17f}, {0.16f, 0.175f}, {0.24f, 0.15f}, {0.30f, 0.14f},
           {0.40f, 0.165f}, {0.50f, 0.17f}, {0.58f, 0.15f}, {0.63f, 0.07f}, {0.70f, 0.055f}},
          seg, {1.0f, 0.68f}, torso_w, true, false);
  auto head_w = [](glm::vec3, glm::u16vec4& j, glm::vec4& w) { j = {kHead, 0, 0, 0}; w = {1, 0, 0, 0}; };
  std::vector<glm::vec2> head;
  for (int i = 0; i <= 10; ++i) {
    const float a = kPi * static_cast<float>(i) / 10.0f;
    head.emplace_back(0.11f * (1.0f - std::cos(a)), 0.095f * std::sin(a) + 0.001f);
  }
  b.lathe({0, 1.50f, 0}, {0, 1, 0}, head, seg, {1.0f, 1.1f}, head_w, true, true);
  for (int side = 0; side < 2; ++side) {
    const float sx = side == 0 ? 1.0f : -1.0f;  // +X is the figurine's left
    const std::uint16_t arm = side == 0 ? kArmL : kArmR, leg = side == 0 ? kLegL : kLegR;
    auto arm_w = [arm](glm::vec3, glm::u16vec4& j, glm::vec4& w) { j = {arm, 0, 0, 0}; w = {1, 0, 0, 0}; };
    auto leg_w = [leg](glm::vec3 p, glm::u16vec4& j, glm::vec4& w) {
      const float t = std::clamp((p.y - 0.70f) / 0.12f, 0.0f, 1.0f);
      j = {leg, kHips, 0, 0};
      w = {1.0f - t, t, 0, 0};
    };
    // Arms hang 40 degrees out from vertical (A-pose), from the shoulder down to the wrist.
    const glm::vec3 dir = glm::normalize(glm::vec3(sx * std::sin(glm::radians(40.0f)), -std::cos(glm::radians(40.0f)), 0));
    b.lathe({sx * 0.17f, 1.34f, 0}, dir, {{0.0f, 0.05f}, {0.28f, 0.04f}, {0.55f, 0.03f}, {0.62f, 0.035f}}, 12,
            {1, 1}, arm_w, true, true);
    b.lathe({sx * 0.09f, 0.84f, 0}, glm::normalize(glm::vec3(sx * 0.06f, -1, 0)),
            {{0.0f, 0.085f}, {0.35f, 0.06f}, {0.45f, 0.05f}, {0.78f, 0.04f}, {0.82f, 0.045f}}, 14, {1, 1}, leg_w,
            false, true);
  }
  computeVertexNormals(b.mesh);

  gltf::Document doc;
  gltf::MeshData md;
  md.name = "mannequin";
  md.mesh = b.mesh;
  md.material = 0;
  gltf::MorphTarget belly;
  belly.name = "belly";
  for (size_t v = 0; v < md.mesh.positions.size(); ++v) {
    const glm::vec3 p = md.mesh.positions[v];
    const float k = std::abs(p.x) < 0.2f ? std::exp(-std::pow((p.y - 1.05f) / 0.12f, 2.0f)) : 0.0f;
    belly.position_deltas.push_back(p.z > 0 ? glm::vec3(0, 0, 0.08f * k) : glm::vec3(0.0f));
    belly.normal_deltas.emplace_back(0.0f);
  }
  md.targets.push_back(belly);
  md.default_weights = {0.0f};
  doc.meshes.push_back(md);
  gltf::Material skin;
  skin.name = "skin";
  skin.base_color = glm::vec4(0.80f, 0.56f, 0.44f, 1.0f);
  skin.roughness = 0.55f;
  skin.shading = gltf::Shading::kSkin;
  doc.materials.push_back(skin);

  // Joints (positions in metres); the rest pose has identity rotations so IBM = inverse(translate).
  const glm::vec3 jp[8] = {{0, 0.90f, 0}, {0, 1.10f, 0}, {0, 1.45f, 0}, {0.17f, 1.34f, 0},
                           {-0.17f, 1.34f, 0}, {0.09f, 0.84f, 0}, {-0.09f, 0.84f, 0}, {0, 0, 0}};
  const int parent[8] = {7, 0, 1, 1, 1, 0, 0, -1};
  const char* names[8] = {"hips", "spine", "head", "upperarm_l", "upperarm_r", "thigh_l", "thigh_r", "root"};
  for (int i = 0; i < 8; ++i) {
    gltf::Node n;
    n.name = names[i];
    n.parent = parent[i];
    n.translation = parent[i] >= 0 ? jp[i] - jp[parent[i]] : jp[i];
    doc.nodes.push_back(n);
  }
  for (int i = 0; i < 8; ++i) {
    if (parent[i] >= 0) doc.nodes[static_cast<size_t>(parent[i])].children.push_back(i);
  }
  gltf::Node body;
  body.name = "body";
  body.mesh = 0;
  body.skin = 0;
  doc.nodes.push_back(body);
  doc.scene_roots = {7, 8};
  gltf::Skin s;
  s.name = "rig";
  s.skeleton = 7;
  for (int i = 0; i < 8; ++i) {
    s.joints.push_back(i);
    s.inverse_bind.push_back(glm::translate(glm::mat4(1.0f), -jp[i]));
  }
  doc.skins.push_back(s);
  doc.extras_json = R"({"figurine_planes":[
    {"name":"chest","origin":[0,1.25,0],"normal":[0,1,0]},
    {"name":"waist","origin":[0,1.10,0],"normal":[0,1,0]},
    {"name":"hip","origin":[0,0.94,0],"normal":[0,1,0]}]})";
  doc.generator = "figurine make_test_assets";
  return doc;
}

gltf::Document drape() {
  gltf::Document doc;
  gltf::MeshData md;
  md.name = "drape";
  const int n = 24;
  Mesh& m = md.mesh;
  for (int y = 0; y <= n; ++y) {
    for (int x = 0; x <= n; ++x) {
      const float u = static_cast<float>(x) / n, v = static_cast<float>(y) / n;
      // A hanging sheet with folds: z = 0.06 sin(3 * 2 pi u) growing towards the hem.
      m.positions.emplace_back(u - 0.5f, 1.5f - 1.2f * v, 0.06f * v * std::sin(6.0f * kPi * u));
      m.uvs.emplace_back(2.0f * u, 2.0f * v);
      m.colors.emplace_back(1.0f - 0.5f * v, 0.8f + 0.2f * v, 0.7f + 0.3f * u, 1.0f);
    }
  }
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const std::uint32_t a = static_cast<std::uint32_t>(y * (n + 1) + x), b = a + 1,
                          c = a + static_cast<std::uint32_t>(n + 1), d = c + 1;
      m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
    }
  }
  computeVertexNormals(m);
  md.material = 0;
  doc.meshes.push_back(md);
  gltf::Material fabric;
  fabric.name = "fabric";
  fabric.base_color = glm::vec4(0.55f, 0.2f, 0.25f, 1.0f);
  fabric.roughness = 0.7f;
  fabric.double_sided = true;
  fabric.shading = gltf::Shading::kFabric;
  fabric.base_color_image = 0;
  doc.materials.push_back(fabric);
  doc.images.push_back({"checker", "image/png", checkerPng()});
  gltf::Node node;
  node.name = "drape";
  node.mesh = 0;
  node.rotation = glm::angleAxis(glm::radians(20.0f), glm::vec3(0, 1, 0));
  doc.nodes.push_back(node);
  doc.scene_roots = {0};
  doc.generator = "figurine make_test_assets";
  return doc;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_test_assets OUTPUT_DIR\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  for (const auto& [name, doc] : {std::make_pair("mannequin.glb", mannequin()), std::make_pair("drape.glb", drape())}) {
    const Status s = gltf::save(doc, dir / name);
    if (!s) {
      std::fprintf(stderr, "make_test_assets: %s\n", s.message().c_str());
      return 1;
    }
    std::printf("wrote %s\n", (dir / name).string().c_str());
  }
  return 0;
}
