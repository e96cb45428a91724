#version 330 core
// The detector, per energy bin b (sim/xray_beam.h): L_b = mu_soft,b L_soft + mu_bone,b L_bone
// (the background's path lengths: the procedural patient, or a CT's DRR added into the same
// target) + the instruments' bin b + the iodine's line integral x its bin shape; the CsI signal
// S = sum_b s_b exp(-L_b) (s_b: each bin's share of the open beam's absorbed energy), quantum
// noise for the quanta a pixel absorbs per pulse (energy-weighted Poisson, as a Gaussian: its
// variance sum_b q_b exp(-L_b) / N), then the log transform back to an effective line integral.
// Collimator blades stop the beam outside the field.
uniform sampler2D u_bg;     // RG: soft-tissue and bone path lengths (m), at half the size (interpolated)
uniform sampler2D u_line;   // RGBA: instruments' line integral per energy bin
uniform sampler2D u_iod;    // R: iodine line integral at 60 keV
uniform sampler2D u_paths;  // a CT's DRR: R soft-tissue, G bone path length (m), instead of u_bg
uniform float u_paths_on;   // 1 with a CT, 0 for the procedural patient
uniform float u_iodine;     // weight of the iodine (0 for a mask without contrast)
uniform vec4 u_mu_soft;     // per bin (1/m)
uniform vec4 u_mu_bone;     // per bin (1/m), absolute cortical bone
uniform vec4 u_iod_shape;   // iodine's mu per bin over its mu at 60 keV
uniform vec4 u_signal;      // s_b
uniform vec4 u_signal_sq;   // q_b
uniform float u_quanta;     // quanta absorbed per pixel per pulse with no patient; 0: no noise
uniform uint u_key;        // Hash(frame + Hash(seed)), once per pulse
uniform vec2 u_open;        // collimator opening, half-widths in pixels from the centre
uniform vec2 u_centre;      // image centre in pixels
uniform vec2 u_size;        // target size in pixels
out vec4 o_log;

uint Hash(uint x) {  // lowbias32 (C. Wellons)
  x ^= x >> 16; x *= 0x7feb352du; x ^= x >> 15; x *= 0x846ca68bu; x ^= x >> 16;
  return x;
}

// the instruments' and the iodine's line integrals per bin at readout pixel q (clamped)
vec4 Objects(ivec2 q) {
  q = clamp(q, ivec2(0), ivec2(u_size) - 1);
  return texelFetch(u_line, q, 0) + u_iod_shape * (u_iodine * texelFetch(u_iod, q, 0).r);
}

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec2 paths = texture(u_bg, gl_FragCoord.xy / u_size).rg + u_paths_on * texture(u_paths, gl_FragCoord.xy / u_size).rg;
  // the CsI's light spread and the focal spot's penumbra (~0.2 mm, GK) over the instruments and
  // the iodine (the patient's background is smooth already): the centre 0.6 and its four
  // neighbours 0.1 each, so a thin-walled band reads as one band (a spread of the line integral,
  // cheaper than of the signal, the same where the object is thin)
  vec4 objects = 0.6 * Objects(p) + 0.1 * (Objects(p + ivec2(1, 0)) + Objects(p - ivec2(1, 0)) +
                                          Objects(p + ivec2(0, 1)) + Objects(p - ivec2(0, 1)));
  vec4 L = u_mu_soft * paths.r + u_mu_bone * paths.g + objects;
  vec2 off = abs(gl_FragCoord.xy - u_centre);
  if (off.x > u_open.x || off.y > u_open.y) L += vec4(12.0);  // lead blades
  vec4 e = exp(-L);
  float S = dot(u_signal, e);
  if (u_quanta > 0.0) {
    // a near-Gaussian deviate from one hash: the sum of its four bytes (Irwin-Hall, variance
    // 4 x (256^2 - 1) / 12), cheaper on a software rasteriser than Box-Muller's log and cos
    uint h = Hash(uint(p.x) + Hash(uint(p.y) + u_key));
    float sum = float(h & 255u) + float((h >> 8) & 255u) + float((h >> 16) & 255u) + float(h >> 24);
    float g = (sum - 510.0) / 147.8;
    S = max(S + sqrt(dot(u_signal_sq, e) / u_quanta) * g, 0.5 / u_quanta);
  }
  o_log = vec4(-log(max(S, 1e-30)), 0.0, 0.0, 0.0);
}
