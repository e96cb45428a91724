#version 330 core
// The detector, per energy bin b (sim/xray_beam.h): the patient's share of the signal T_b =
// s_b exp(-L_patient,b) (xray_transmit.frag, once per pose) times exp(-L_objects,b), the
// instruments' and the iodine's line integral in bin b; the CsI signal S = sum_b T_b
// exp(-L_objects,b), quantum noise for the quanta a pixel absorbs per pulse (energy-weighted
// Poisson, as a Gaussian: its variance sum_b q_b exp(-L_b) / N, q_b / s_b per bin times the same
// terms), then the log transform back to an effective line integral.
uniform sampler2D u_patient;  // RGBA: T_b
uniform sampler2D u_line;     // RGBA: instruments' and iodine's line integral per energy bin
uniform vec4 u_q_over_s;      // q_b / s_b
uniform float u_quanta;       // quanta absorbed per pixel per pulse with no patient; 0: no noise
uniform uint u_key;           // Hash(frame + Hash(seed)), once per pulse
uniform vec2 u_size;          // target size in pixels
uniform sampler2D u_prev;     // R: the last pulse's filtered log image (the recursive filter's history)
uniform float u_k;            // the recursive filter's weight of this pulse; 1: none
out vec4 o_log;

uint Hash(uint x) {  // lowbias32 (C. Wellons)
  x ^= x >> 16; x *= 0x7feb352du; x ^= x >> 15; x *= 0x846ca68bu; x ^= x >> 16;
  return x;
}

// the instruments' and the iodine's line integrals per bin at readout pixel q (clamped)
vec4 Objects(ivec2 q) {
  return texelFetch(u_line, clamp(q, ivec2(0), ivec2(u_size) - 1), 0);
}

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  // the CsI's light spread and the focal spot's penumbra (~0.2 mm, GK) over the instruments and
  // the iodine (the patient's background is smooth already): the centre 0.6 and its four
  // neighbours 0.1 each, so a thin-walled band reads as one band (a spread of the line integral,
  // cheaper than of the signal, the same where the object is thin)
  vec4 objects = 0.6 * Objects(p) + 0.1 * (Objects(p + ivec2(1, 0)) + Objects(p - ivec2(1, 0)) +
                                          Objects(p + ivec2(0, 1)) + Objects(p - ivec2(0, 1)));
  vec4 e = texelFetch(u_patient, p, 0) * exp(-objects);
  float S = e.x + e.y + e.z + e.w;
  if (u_quanta > 0.0) {
    // a near-Gaussian deviate from one hash: the sum of its four bytes (Irwin-Hall, variance
    // 4 x (256^2 - 1) / 12), cheaper on a software rasteriser than Box-Muller's log and cos
    uint h = Hash(uint(p.x) + Hash(uint(p.y) + u_key));
    float sum = float(h & 255u) + float((h >> 8) & 255u) + float((h >> 16) & 255u) + float(h >> 24);
    float g = (sum - 510.0) / 147.8;
    float sd = sqrt(dot(u_q_over_s, e) / u_quanta);
    S = max(S + sd * g, 0.5 / u_quanta);
    float x = -log(S);
    if (u_k < 1.0) {
      // the recursive filter (xray_renderer.h): full weight where the pixel moved by more than
      // four of its noise's sigmas (the log's: sd / S), the filter's k below two
      float y = texelFetch(u_prev, p, 0).r;
      float sig = sd / max(S, 1e-30);
      float k = mix(u_k, 1.0, clamp((abs(x - y) - 2.0 * sig) / (2.0 * sig), 0.0, 1.0));
      x = y + k * (x - y);
    }
    o_log = vec4(x, 0.0, 0.0, 0.0);
    return;
  }
  o_log = vec4(-log(max(S, 1e-30)), 0.0, 0.0, 0.0);
}
