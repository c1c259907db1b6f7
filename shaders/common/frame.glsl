// Layouts shared by the shaders and engine/src/gpu_layout.hpp (keep both in step).
// set 0: per frame; set 1: per mesh; set 2: per draw (dynamic offsets). std140 / std430 rules.

layout(set = 0, binding = 0, std140) uniform Frame {
  mat4 view_proj;
  mat4 light_view_proj;
  vec4 eye;            // xyz: camera position (m)
  vec4 light_dir[2];   // xyz: unit vector towards the light; w: intensity
  vec4 light_color[2]; // rgb: linear colour
  vec4 ambient;        // rgb: sky ambient; a: shadow strength in [0, 1]
  vec4 ground;         // x: ground height (m); y: ground radius (m); z: shadow texel size; w: unused
  vec4 background;     // rgb: linear background colour
  vec4 wire_color;     // rgba: wireframe overlay colour
  vec4 studio;         // x: camera fill strength; y: rim strength (both x ambient); zw: unused
  vec4 shadow_rect;    // shadow map uv (min xy, max xy) outside which no caster was drawn
} frame;

layout(push_constant, std430) uniform Draw {
  mat4 model;
  vec4 base_color;     // linear rgba factor
  vec4 params;         // x: roughness; y: metallic; z: line alpha; w: unused
  uvec4 flags;         // x: shading (0 default, 1 skin, 2 fabric, 3 ground, 4 wire);
                       // y: bits (1 skinned, 2 texture, 4 vertex colours, 8 double sided);
                       // z: active morph targets; w: vertex count
  uvec4 counts;        // x: morph target count; yzw: unused
} draw;

const uint kShadingDefault = 0u;
const uint kShadingSkin = 1u;
const uint kShadingFabric = 2u;
const uint kShadingGround = 3u;
const uint kShadingWire = 4u;
const uint kFlagSkinned = 1u;
const uint kFlagTexture = 2u;
const uint kFlagColors = 4u;
const uint kFlagDoubleSided = 8u;
