#version 450
// Shading: a default dielectric/metal (Lambert + GGX specular, Walter et al. 2007 "Microfacet
// models for refraction", Schlick 1994 Fresnel), a skin model with per-channel wrap lighting as a
// subsurface-scattering approximation (Green 2004, GPU Gems ch. 16 "Real-Time Approximations to
// Subsurface Scattering") and a fabric model with the "Charlie" sheen distribution (Estevez & Kulla
// 2017, "Production Friendly Microfacet Sheen BRDF") and the Neubelt & Pettineo 2013 visibility
// term. Shadows: percentage-closer filtering (Reeves et al. 1987) of a light-space depth map.
#extension GL_GOOGLE_include_directive : require
#include "common/frame.glsl"

// Specialisation constants pick the material path per pipeline: lavapipe executes every branch of
// a shader under an execution mask, so run-time flags would pay for all three BRDFs, the texture
// fetch and the ground grid on every pixel.
layout(constant_id = 1) const uint kShading = 0u;  // kShadingDefault .. kShadingWire
layout(constant_id = 2) const bool kTextured = false;
layout(constant_id = 3) const bool kColored = false;
layout(constant_id = 4) const bool kDoubleSided = false;
// ShadowFilter::kSoft: four taps (shadowFactor), chosen per frame where a shadow texel covers
// more than 1.5 pixels, so that large images show a smooth shadow edge instead of the texel
// staircase of one tap.
layout(constant_id = 7) const bool kSoftShadow = false;
// The ground outside the box where a caster's shadow can fall (renderer.cpp groundShadowBox): no
// shadow lookup at all (under lavapipe's masking an early return still pays for it).
layout(constant_id = 0) const bool kUnshadowed = false;
const int kShadowTaps = kSoftShadow ? 4 : 1;

layout(set = 0, binding = 1) uniform sampler2DShadow shadow_map;
layout(set = 1, binding = 1) uniform sampler2D base_texture;

layout(location = 0) in vec3 in_world;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in vec4 in_color;
layout(location = 4) in vec3 in_light;  // light-space shadow coordinates (mesh.vert)
layout(location = 0) out vec4 out_color;

const float kPi = 3.14159265;

// taps = 4: four bilinear compare taps (a 3x3 texel footprint, 16 depth compares); taps = 1: one
// bilinear compare tap (2x2 PCF), a quarter of the cost. Both the ground and the meshes use one
// tap: at the default 1024^2 map a texel is about a pixel at 1280 x 720 (2.3 mm texels, ~2.6 mm
// pixels on a 1.7 m figure), so the wider footprint changed the goldens by < 0.05 / 255 mean and
// cost 8 % of a skinned 100k frame's CPU.
float shadowFactor(vec3 n, vec3 l, const int taps) {
  // Slope-scaled bias against acne (the map is rendered without culling); the normal offset is
  // applied per vertex (mesh.vert: out_light).
  const float texel = frame.ground.z;
  const vec2 uv = in_light.xy;
  // Outside the casters' footprint (frame.shadow_rect, within the map) the map holds the cleared
  // far depth and every tap would pass: most of the ground disc skips the lookup.
  const vec4 r = frame.shadow_rect;
  if (uv.x <= r.x || uv.x >= r.z || uv.y <= r.y || uv.y >= r.w || in_light.z >= 1.0) return 1.0;
  const float bias = 0.0015 + 0.003 * (1.0 - clamp(dot(n, l), 0.0, 1.0));
  const float ref = in_light.z - bias;
  if (taps == 1) return mix(1.0, texture(shadow_map, vec3(uv, ref)), frame.ambient.a);
  float sum = 0.0;
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 2; ++x) {
      sum += texture(shadow_map, vec3(uv + (vec2(x, y) - 0.5) * texel, ref));
    }
  }
  return mix(1.0, sum / 4.0, frame.ambient.a);
}

float ggx(float n_h, float a) {
  const float a2 = a * a;
  const float d = n_h * n_h * (a2 - 1.0) + 1.0;
  return a2 / (kPi * d * d);
}

float smithVisibility(float n_v, float n_l, float a) {
  // Height-correlated Smith visibility, approximated (Karis 2014 / Heitz 2014).
  const float k = a * 0.5;
  return 0.25 / ((n_l * (1.0 - k) + k) * (n_v * (1.0 - k) + k));
}

// (1 - v.h)^5 by multiplication: llvmpipe evaluates pow() as exp2(y * log2(x)).
float schlickWeight(float v_h) {
  const float m = 1.0 - v_h;
  const float m2 = m * m;
  return m2 * m2 * m;
}
vec3 fresnel(float v_h, vec3 f0) { return f0 + (1.0 - f0) * schlickWeight(v_h); }

float charlie(float n_h, float a) {
  const float inv_a = 1.0 / max(a, 1e-3);
  const float sin2 = max(1.0 - n_h * n_h, 0.0);
  return (2.0 + inv_a) * pow(sin2, inv_a * 0.5) / (2.0 * kPi);
}

vec3 shade(uint kind, vec3 base, vec3 n, vec3 v, vec3 l, vec3 light, float rough, float metal) {
  const vec3 h = normalize(l + v);
  const float n_l = dot(n, l);
  const float n_v = max(dot(n, v), 1e-3);
  const float n_h = max(dot(n, h), 0.0);
  const float v_h = max(dot(v, h), 0.0);
  const float cl = max(n_l, 0.0);
  const float a = max(rough * rough, 0.02);
  if (kind == kShadingSkin) {
    // Red light scatters furthest under the skin: wider wrap for red than green and blue.
    const vec3 wrap = vec3(0.2, 0.09, 0.06);
    const vec3 diffuse = clamp((vec3(n_l) + wrap) / (1.0 + wrap), 0.0, 1.0);
    // Skin's F0 = 0.028 is grey: the Fresnel term is a scalar.
    const float spec = ggx(n_h, a) * smithVisibility(n_v, cl, a) * (0.028 + 0.972 * schlickWeight(v_h)) * cl;
    return (base * diffuse + spec) * light;
  }
  if (kind == kShadingFabric) {
    const vec3 sheen_color = mix(base, vec3(1.0), 0.35) * 0.5;
    const float vis = 1.0 / (4.0 * (cl + n_v - cl * n_v) + 1e-4);
    const vec3 sheen = sheen_color * charlie(n_h, a) * vis * cl;
    return (base * cl * (1.0 - 0.25 * max(sheen_color.r, max(sheen_color.g, sheen_color.b))) + sheen) * light;
  }
  const vec3 f0 = mix(vec3(0.04), base, metal);
  const vec3 f = fresnel(v_h, f0);
  const vec3 spec = f * ggx(n_h, a) * smithVisibility(n_v, cl, a) * cl;
  const vec3 diffuse = (1.0 - f) * (1.0 - metal) * base * cl;
  return (diffuse + spec) * light;
}

// The studio terms every view gets, so that side and back views stay readable with the key light
// in front: a soft unshadowed fill from the camera (diffuse, skin keeps its wrap) and a rim that
// brightens grazing angles (Schlick-style (1 - n.v)^3 falloff, Schlick 1994).
vec3 studio(vec3 base, vec3 n, vec3 v) {
  const float n_v = clamp(dot(n, v), 0.0, 1.0);
  float fill = n_v;
  if (kShading == kShadingSkin) fill = (n_v + 0.15) / 1.15;
  const float rim = (1.0 - n_v) * (1.0 - n_v) * (1.0 - n_v);
  return base * (frame.studio.x * fill) * frame.ambient.rgb + frame.studio.y * rim * frame.ambient.rgb;
}

// Filmic tone mapping (Narkowicz 2015, "ACES Filmic Tone Mapping Curve" fit) before the sRGB
// encoding of the render target.
vec3 toneMap(vec3 color) {
  color *= 0.65;
  return clamp((color * (2.51 * color + 0.03)) / (color * (2.43 * color + 0.59) + 0.14), 0.0, 1.0);
}

void main() {
  if (kShading == kShadingWire) {
    out_color = frame.wire_color;
    return;
  }
  if (kShading == kShadingGround) {
    // A light floor with a faint 10 cm grid, Lambert-lit (its normal is +y, so n.l is the
    // light's y), with a one-tap shadow, fading into the background with distance.
    const vec2 g = abs(fract(in_world.xz * 10.0 + 0.5) - 0.5) / fwidth(in_world.xz * 10.0);
    const float line = 1.0 - min(min(g.x, g.y), 1.0);
    const vec3 base = draw.base_color.rgb * (1.0 - 0.12 * line);
    const vec3 up = vec3(0.0, 1.0, 0.0);
    const vec3 l0 = frame.light_dir[0].xyz;  // unit length (normalised on the host)
    const vec3 l1 = frame.light_dir[1].xyz;
    vec3 light = frame.ambient.rgb;
    if (frame.light_dir[0].w > 0.0) {
      light += (kUnshadowed ? 1.0 : shadowFactor(up, l0, kShadowTaps)) * max(l0.y, 0.0) * frame.light_color[0].rgb * frame.light_dir[0].w;
    }
    if (frame.light_dir[1].w > 0.0) light += max(l1.y, 0.0) * frame.light_color[1].rgb * frame.light_dir[1].w;
    // The ground quad carries its local coordinates in [-1, 1] as uv: fade into the background.
    out_color = vec4(mix(toneMap(base * light), frame.background.rgb, smoothstep(0.55, 1.0, length(in_uv))), 1.0);
    return;
  }
  vec3 n = normalize(in_normal);
  const vec3 v = normalize(frame.eye.xyz - in_world);
  if (kDoubleSided && !gl_FrontFacing) n = -n;
  vec4 base = draw.base_color;
  if (kTextured) base *= texture(base_texture, in_uv);
  if (kColored) base *= in_color;
  const float rough = draw.params.x;
  // The first light casts the shadow; the second is unshadowed (written out rather than looped:
  // under lavapipe's masking a loop would take the shadow taps for both).
  vec3 color = vec3(0.0);
  const vec3 l0 = frame.light_dir[0].xyz;  // unit length (normalised on the host)
  if (frame.light_dir[0].w > 0.0) {
    color += shadowFactor(n, l0, kShadowTaps) *
             shade(kShading, base.rgb, n, v, l0, frame.light_color[0].rgb * frame.light_dir[0].w, rough, draw.params.y);
  }
  if (frame.light_dir[1].w > 0.0) {
    const vec3 l1 = frame.light_dir[1].xyz;
    color += shade(kShading, base.rgb, n, v, l1, frame.light_color[1].rgb * frame.light_dir[1].w, rough, draw.params.y);
  }
  // Hemisphere ambient: sky from above, a darker bounce from below.
  const vec3 sky = frame.ambient.rgb;
  const vec3 amb = mix(sky * 0.35, sky, n.y * 0.5 + 0.5);
  color += base.rgb * amb + studio(base.rgb, n, v);
  out_color = vec4(toneMap(color), 1.0);
}
