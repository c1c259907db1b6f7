#version 450
// Colour pass vertex shader: morph targets, then linear-blend skinning on the GPU
// (common/skin.glsl), then the model and view-projection transforms.
#extension GL_GOOGLE_include_directive : require
#include "common/frame.glsl"
#include "common/skin.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in vec4 in_color;
layout(location = 4) in uvec4 in_joints;
layout(location = 5) in vec4 in_weights;

// The fragment shader's material path (mesh.frag, same constant ids): attributes it does not read
// are neither fetched nor passed on, which saves lavapipe's single-threaded vertex stage work.
layout(constant_id = 1) const uint kShading = 0u;  // kShadingGround fades by its uv
layout(constant_id = 2) const bool kTextured = false;
layout(constant_id = 3) const bool kColored = false;

layout(location = 0) out vec3 out_world;
layout(location = 1) out vec3 out_normal;
layout(location = 2) out vec2 out_uv;
layout(location = 3) out vec4 out_color;
// Light-space shadow coordinates (xy: map uv, z: depth) of the normal-offset position. The light
// projection is orthographic (affine), so interpolating them is exact; only the normal offset uses
// the vertex normal instead of the pixel's (a 2-texel offset: no visible difference).
layout(location = 4) out vec3 out_light;

void main() {
  vec3 p = in_position;
  vec3 n = in_normal;
  applyMorphs(uint(gl_VertexIndex), p, n, true);
  if (kSkinned) {
    const mat4 s = skinMatrix(in_joints, in_weights);
    p = (s * vec4(p, 1.0)).xyz;
    n = mat3(s) * n;
  }
  const vec4 world = draw.model * vec4(p, 1.0);
  gl_Position = frame.view_proj * world;
  out_world = world.xyz;
  // Normal matrix: the cofactor matrix of the model's 3x3, columns (m1 x m2, m2 x m0, m0 x m1),
  // equals det(M) * transpose(inverse(M)); the fragment shader normalises, so only det's sign is
  // kept. Three cross products instead of a per-vertex matrix inverse.
  const mat3 m = mat3(draw.model);
  const mat3 cofactor = mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1]));
  out_normal = (dot(m[0], cofactor[0]) < 0.0 ? -1.0 : 1.0) * (cofactor * n);
  out_uv = kTextured || kShading == kShadingGround ? in_uv : vec2(0.0);
  out_color = kColored ? in_color : vec4(1.0);
  // Normal-offset shadow lookup (offset of 2 shadow texels along the normal against acne).
  const vec3 nw = normalize(out_normal);
  const vec4 lp = frame.light_view_proj * vec4(world.xyz + nw * (frame.ground.z * 2.0), 1.0);
  out_light = vec3(lp.xy / lp.w * 0.5 + 0.5, lp.z / lp.w);
}
