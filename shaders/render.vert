#version 450
#extension GL_GOOGLE_include_directive : require
#include "layout.h"
// Mesh rendering for `cubist render` and the preview window. One vertex per triangle corner, so
// that each corner can carry its barycentric coordinate (the edges on request) next to the
// vertex normal (smooth shading) and its paint (render.frag).
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 barycentric;
layout(location = 3) in float paint;
layout(location = 0) out vec3 world;
layout(location = 1) out vec3 vertex_normal;
layout(location = 2) out vec3 corner;
layout(location = 3) out float corner_paint;
layout(push_constant) uniform Push {
  MeshPush mesh;
} push;

void main() {
  world = position;
  vertex_normal = normal;
  corner = barycentric;
  corner_paint = paint;
  gl_Position = push.mesh.view_projection * vec4(position, 1.0);
}
