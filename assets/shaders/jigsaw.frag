#version 330 core
// Two-sided Lambert + Blinn highlight from a headlight (as mesh3d.frag), opaque.
in vec3 v_normal;
in vec3 v_pos;
uniform vec3 u_eye;
uniform vec4 u_colour;
out vec4 o_colour;
void main() {
  vec3 n = normalize(v_normal);
  vec3 l = normalize(u_eye - v_pos);
  float ndl = abs(dot(n, l));
  float spec = pow(ndl, 24.0);
  o_colour = vec4(u_colour.rgb * (0.3 + 0.7 * ndl) + vec3(0.25 * spec), 1.0);
}
