#version 450
// Measurement-plane rings and other overlay lines: world-space points with a colour.
#extension GL_GOOGLE_include_directive : require
#include "common/frame.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec4 in_color;
layout(location = 0) out vec4 out_color;

void main() {
  gl_Position = frame.view_proj * vec4(in_position, 1.0);
  out_color = vec4(in_color.rgb, in_color.a * draw.params.z);
}
