#version 330 core
// Chord of the pixel's ray through an ellipsoid (or a shell between it and a scaled copy), in the
// unit sphere's space where the ray parameter stays the patient's metres.
flat in vec3 v_c;
flat in mat3 v_inv;
flat in vec2 v_shell;
uniform vec3 u_src;
uniform vec3 u_det, u_du, u_dv;  // detector centre (relative to the origin), its axes times the pixel size
uniform vec2 u_half;             // half the target's size in pixels
uniform int u_pass;               // 0: iodine (R), 1: instruments per energy bin (RGBA), 2: background paths (RG)
uniform vec4 u_shape[16];         // per material: its mu per bin over its mu at 60 keV
uniform vec2 u_class[16];         // per material: soft-tissue and bone path per unit mu t (m per 1/m . m)
out vec4 o_line;
flat in int v_mat;

vec4 Out(float mut) {
  if (u_pass == 1) return u_shape[v_mat] * mut;
  if (u_pass == 2) return vec4(u_class[v_mat] * mut, 0.0, 0.0);
  return vec4(mut, 0.0, 0.0, 0.0);
}
void main() {
  vec2 f = gl_FragCoord.xy - u_half;
  vec3 dir = normalize(u_det + u_du * f.x + u_dv * f.y - u_src);
  vec3 o = v_inv * (u_src + dir * dot(v_c - u_src, dir) - v_c);
  vec3 d = v_inv * dir;
  float A = dot(d, d), B = dot(o, d), oo = dot(o, o);
  float disc = B * B - A * (oo - 1.0);
  if (disc <= 0.0) discard;
  float t = 2.0 * sqrt(disc) / A;
  float k = v_shell.x;
  if (k > 0.0) {
    float di = B * B - A * (oo - k * k);
    if (di > 0.0) t -= 2.0 * sqrt(di) / A;
  }
  o_line = Out(v_shell.y * t);
}
