// Morph targets then linear-blend skinning (glTF 2.0 §3.7.2.2 and §3.7.3:
// p' = sum_j w_j * J_j * (p + sum_t m_t * d_t), four influences), shared by mesh.vert and
// shadow.vert. Specialisation constants remove the unused paths: lavapipe runs every branch of a
// shader under an execution mask, so a run-time flag would cost the skinned path on static meshes.
layout(constant_id = 5) const bool kSkinned = false;
layout(constant_id = 6) const bool kMorphed = false;

// Per mesh: morph deltas, positions of all targets first, then normals: [t * vertex_count + v].
layout(set = 1, binding = 0, std430) readonly buffer MorphDeltas { vec4 deltas[]; } morph;
// Per draw: skinning matrices (joint world * inverse bind) and the active morph weights.
layout(set = 2, binding = 0, std430) readonly buffer Joints { mat4 joints[]; } skin;
layout(set = 2, binding = 1, std430) readonly buffer ActiveMorphs { uvec2 targets[]; } morphs;

// Adds the weighted morph deltas of vertex `v` to p (and to n when `normals`).
void applyMorphs(uint v, inout vec3 p, inout vec3 n, bool normals) {
  if (!kMorphed) return;
  const uint vc = draw.flags.w;
  const uint tc = draw.counts.x;
  for (uint i = 0u; i < draw.flags.z; ++i) {
    const uint t = morphs.targets[i].x;
    const float w = uintBitsToFloat(morphs.targets[i].y);
    p += w * morph.deltas[t * vc + v].xyz;
    if (normals) n += w * morph.deltas[(tc + t) * vc + v].xyz;
  }
}

// The blended skinning matrix of four influences.
mat4 skinMatrix(uvec4 j, vec4 w) {
  return w.x * skin.joints[j.x] + w.y * skin.joints[j.y] + w.z * skin.joints[j.z] + w.w * skin.joints[j.w];
}
