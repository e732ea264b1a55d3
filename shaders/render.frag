#version 450
#extension GL_GOOGLE_include_directive : require
#include "layout.h"
// Flat shading takes the normal from the screen-space derivatives of the world position: one
// normal per triangle without an attribute, so faces show as facets, which is what a cubified
// shape is about. Smooth shading takes the interpolated vertex normal. Both sides are lit, so
// open meshes read too. Edges: dark where a barycentric coordinate nears 0, about a pixel wide
// at any distance (fwidth). Paint (the preview's overlays): below 0 none, 0 .. 1 a ramp from
// blue (round) through the plain colour (0.5) to orange (cubic) for the painted lambda, above 1 a marker's red.
layout(location = 0) in vec3 world;
layout(location = 1) in vec3 vertex_normal;
layout(location = 2) in vec3 corner;
layout(location = 3) in float paint;
layout(location = 0) out vec4 colour;
layout(push_constant) uniform Push {
  MeshPush mesh;
} push;

void main() {
  vec3 flat_normal = cross(dFdx(world), dFdy(world));
  vec3 n = push.mesh.flags.x == 1u && dot(vertex_normal, vertex_normal) > 0.0 ? normalize(vertex_normal)
                                                                        : normalize(flat_normal);
  float diffuse = abs(dot(n, normalize(push.mesh.light.xyz)));
  vec3 base = vec3(0.80, 0.78, 0.72);
  if (paint > 1.5)
    base = vec3(0.85, 0.10, 0.10);
  else if (paint >= 0.0)
    base = paint < 0.5 ? mix(vec3(0.20, 0.40, 0.90), base, 2.0 * paint)
                       : mix(base, vec3(0.95, 0.50, 0.10), 2.0 * paint - 1.0);
  vec3 shaded = base * (0.25 + 0.75 * diffuse);
  if (push.mesh.flags.y == 1u) {
    vec3 width = fwidth(corner);
    vec3 inside = smoothstep(0.25 * width, 1.0 * width, corner);
    shaded = mix(0.35 * shaded, shaded, min(inside.x, min(inside.y, inside.z)));
  }
  colour = vec4(shaded, 1.0);
}
