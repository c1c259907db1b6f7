#version 450
// Morph targets then linear-blend skinning on the GPU (glTF 2.0 §3.7.2.2 and §3.7.3:
// p' = sum_j w_j * J_j * (p + sum_t m_t * d_t), four influences), for the colour and the shadow pass.
#extension GL_GOOGLE_include_directive : require
#include "common/frame.glsl"

layout(constant_id = 0) const bool kShadowPass = false;

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in vec4 in_color;
layout(location = 4) in uvec4 in_joints;
layout(location = 5) in vec4 in_weights;

// Per mesh: morph deltas, positions of all targets first, then normals: [t * vertex_count + v].
layout(set = 1, binding = 0, std430) readonly buffer MorphDeltas { vec4 deltas[]; } morph;
// Per draw: skinning matrices (joint world * inverse bind) and the active morph weights.
layout(set = 2, binding = 0, std430) readonly buffer Joints { mat4 joints[]; } skin;
layout(set = 2, binding = 1, std430) readonly buffer ActiveMorphs { uvec2 targets[]; } morphs;

layout(location = 0) out vec3 out_world;
layout(location = 1) out vec3 out_normal;
layout(location = 2) out vec2 out_uv;
layout(location = 3) out vec4 out_color;

void main() {
  vec3 p = in_position;
  vec3 n = in_normal;
  const uint vc = draw.flags.w;
  const uint tc = draw.counts.x;
  const uint v = uint(gl_VertexIndex);
  for (uint i = 0u; i < draw.flags.z; ++i) {
    const uint t = morphs.targets[i].x;
    const float w = uintBitsToFloat(morphs.targets[i].y);
    p += w * morph.deltas[t * vc + v].xyz;
    if (!kShadowPass) n += w * morph.deltas[(tc + t) * vc + v].xyz;
  }
  if ((draw.flags.y & kFlagSkinned) != 0u) {
    const mat4 s = in_weights.x * skin.joints[in_joints.x] + in_weights.y * skin.joints[in_joints.y] +
                   in_weights.z * skin.joints[in_joints.z] + in_weights.w * skin.joints[in_joints.w];
    p = (s * vec4(p, 1.0)).xyz;
    if (!kShadowPass) n = mat3(s) * n;
  }
  const vec4 world = draw.model * vec4(p, 1.0);
  if (kShadowPass) {
    gl_Position = frame.light_view_proj * world;
    return;
  }
  gl_Position = frame.view_proj * world;
  out_world = world.xyz;
  out_normal = transpose(inverse(mat3(draw.model))) * n;
  out_uv = in_uv;
  out_color = in_color;
}
