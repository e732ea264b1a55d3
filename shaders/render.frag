#version 450
// Flat shading from the screen-space derivatives of the world position: one normal per
// triangle without a normal attribute, and faces show as facets, which is what a cubified shape
// is about. Both sides are lit, so open meshes read too.
layout(location = 0) in vec3 world;
layout(location = 0) out vec4 colour;
layout(push_constant) uniform Push {
  mat4 view_projection;
  vec4 light;
} push;

void main() {
  vec3 n = normalize(cross(dFdx(world), dFdy(world)));
  float diffuse = abs(dot(n, normalize(push.light.xyz)));
  vec3 base = vec3(0.80, 0.78, 0.72);
  colour = vec4(base * (0.25 + 0.75 * diffuse), 1.0);
}
