#version 450
// Shadow-map pass: positions only (morphs and skinning as in mesh.vert), projected by the light.
// Its own shader so the pass fetches 3 of the 6 vertex attributes.
#extension GL_GOOGLE_include_directive : require
#include "common/frame.glsl"
#include "common/skin.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 4) in uvec4 in_joints;
layout(location = 5) in vec4 in_weights;

void main() {
  vec3 p = in_position;
  vec3 unused = vec3(0.0);
  applyMorphs(uint(gl_VertexIndex), p, unused, false);
  if (kSkinned) p = (skinMatrix(in_joints, in_weights) * vec4(p, 1.0)).xyz;
  gl_Position = frame.light_view_proj * (draw.model * vec4(p, 1.0));
}
