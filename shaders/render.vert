#version 450
// Offscreen rendering for `cubist render`: positions through one view-projection matrix; the
// world position goes on to the fragment shader for flat shading.
layout(location = 0) in vec3 position;
layout(location = 0) out vec3 world;
layout(push_constant) uniform Push {
  mat4 view_projection;
  vec4 light;  // xyz: direction toward the light, in world space
} push;

void main() {
  world = position;
  gl_Position = push.view_projection * vec4(position, 1.0);
}
