#version 330 core
// An ellipsoid's screen-space bounding quad (round its box's 8 corners), for the ray chord in
// xray_ellipsoid.frag.
layout(location = 0) in vec2 a_corner;  // [0,1]^2
layout(location = 1) in vec3 a_c;
layout(location = 2) in vec3 a_ax;
layout(location = 3) in vec3 a_ay;
layout(location = 4) in vec3 a_az;
layout(location = 5) in vec2 a_shell;   // inner scale, mu (1/m at 60 keV)
layout(location = 6) in float a_mat;    // material id (sim::xray::Material; < 0: soft tissue)
uniform mat4 u_clip;
uniform vec3 u_origin;
flat out vec3 v_c;
flat out mat3 v_inv;      // patient -> unit sphere
flat out vec2 v_shell;
flat out vec4 v_scale;   // per unit mu t into each channel: by pass and material (Scale)
uniform int u_pass;       // 0: iodine at 60 keV (R), 1: per energy bin (RGBA), 2: background paths (RG)
uniform vec4 u_shape[16]; // per material: its mu per bin over its mu at 60 keV
uniform vec2 u_class[16]; // per material: soft-tissue and bone path per unit mu t (m per 1/m . m)
vec4 Scale(int m) {
  if (u_pass == 1) return u_shape[m];
  if (u_pass == 2) return vec4(u_class[m], 0.0, 0.0);
  return vec4(1.0, 0.0, 0.0, 0.0);
}
void main() {
  vec3 c = a_c - u_origin;
  vec2 lo = vec2(1e9), hi = vec2(-1e9);
  for (int k = 0; k < 8; ++k) {
    vec3 q = c + a_ax * ((k & 1) != 0 ? 1.0 : -1.0) + a_ay * ((k & 2) != 0 ? 1.0 : -1.0) + a_az * ((k & 4) != 0 ? 1.0 : -1.0);
    vec4 h = u_clip * vec4(q, 1.0);
    vec2 n = h.xy / max(h.w, 1e-6);
    lo = min(lo, n);
    hi = max(hi, n);
  }
  v_c = c;
  v_inv = inverse(mat3(a_ax, a_ay, a_az));
  v_shell = a_shell;
  v_scale = Scale(int(max(a_mat, 0.0)));
  gl_Position = vec4(mix(max(lo, vec2(-1.0)), min(hi, vec2(1.0)), a_corner), 0.5, 1.0);
}
