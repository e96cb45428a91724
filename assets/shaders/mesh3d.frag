#version 330 core
// Two-sided Lambert + Blinn highlight from a headlight, so the translucent wall reads as a tube.
in vec3 v_normal;
in vec4 v_colour;
in vec3 v_pos;
uniform vec3 u_eye;
out vec4 o_colour;
void main() {
  vec3 n = normalize(v_normal);
  vec3 l = normalize(u_eye - v_pos);
  float ndl = abs(dot(n, l));
  float spec = pow(ndl, 24.0);
  vec3 c = v_colour.rgb * (0.28 + 0.72 * ndl) + vec3(0.35 * spec);
  // the wall's rim (grazing) more opaque than its face, as a glass tube looks
  float a = v_colour.a < 1.0 ? clamp(v_colour.a * (1.6 - ndl), 0.0, 1.0) : 1.0;
  o_colour = vec4(c, a);
}
