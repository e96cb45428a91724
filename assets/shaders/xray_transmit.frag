#version 330 core
// The patient's share of the detector signal per energy bin, T_b = s_b exp(-L_b) with
// L_b = mu_soft,b L_soft + mu_bone,b L_bone (sim/xray_beam.h: the background's path lengths, the
// procedural patient's or a CT's DRR added into the same target) and the collimator's lead blades
// outside the field. The patient is static while the C-arm holds its pose: drawn once per pose,
// technique and size, so a pulse multiplies it by its instruments' and iodine's exp(-L) only.
uniform sampler2D u_bg;     // RG: soft-tissue and bone path lengths (m), at half the size (interpolated)
uniform sampler2D u_paths;  // a CT's DRR: R soft-tissue, G bone path length (m), instead of u_bg
uniform float u_paths_on;   // 1 with a CT, 0 for the procedural patient
uniform vec4 u_mu_soft;     // per bin (1/m)
uniform vec4 u_mu_bone;     // per bin (1/m), absolute cortical bone
uniform vec4 u_signal;      // s_b
uniform vec2 u_open;        // collimator opening, half-widths in pixels from the centre
uniform vec2 u_centre;      // image centre in pixels
uniform vec2 u_size;        // target size in pixels
out vec4 o_t;

void main() {
  vec2 uv = gl_FragCoord.xy / u_size;
  vec2 paths = texture(u_bg, uv).rg + u_paths_on * texture(u_paths, uv).rg;
  vec4 L = u_mu_soft * paths.r + u_mu_bone * paths.g;
  vec2 off = abs(gl_FragCoord.xy - u_centre);
  if (off.x > u_open.x || off.y > u_open.y) L += vec4(12.0);  // lead blades
  o_t = u_signal * exp(-L);
}
