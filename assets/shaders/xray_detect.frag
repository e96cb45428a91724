#version 330 core
// The detector: I = I0 exp(-(background + instruments + iodine)), quantum noise for the quanta
// a pixel gets per pulse (Poisson, as a Gaussian of variance N: N is tens to thousands), then
// the log transform back to line integrals. Collimator blades stop the beam outside the field.
uniform sampler2D u_bg;     // R: background line integral, at half the size (interpolated)
uniform sampler2D u_line;   // R: instruments, G: iodine
uniform sampler2D u_paths;  // a CT's DRR: R soft-tissue, G bone-equivalent path length (m)
uniform vec2 u_paths_mu;    // their mu (1/m); 0 without a CT
uniform float u_iodine;     // weight of the iodine channel (0 for a mask without contrast)
uniform float u_quanta;     // quanta per pixel per pulse with no patient; 0: no noise
uniform uint u_key;        // Hash(frame + Hash(seed)), once per pulse
uniform vec2 u_open;        // collimator opening, half-widths in pixels from the centre
uniform vec2 u_centre;      // image centre in pixels
uniform vec2 u_size;        // target size in pixels
out vec4 o_log;

uint Hash(uint x) {  // lowbias32 (C. Wellons)
  x ^= x >> 16; x *= 0x7feb352du; x ^= x >> 15; x *= 0x846ca68bu; x ^= x >> 16;
  return x;
}

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec2 line = texelFetch(u_line, p, 0).rg;
  float L = texture(u_bg, gl_FragCoord.xy / u_size).r + line.r + u_iodine * line.g +
            dot(u_paths_mu, texture(u_paths, gl_FragCoord.xy / u_size).rg);
  vec2 off = abs(gl_FragCoord.xy - u_centre);
  if (off.x > u_open.x || off.y > u_open.y) L += 12.0;  // lead blades
  if (u_quanta > 0.0) {
    float n = u_quanta * exp(-L);
    // a near-Gaussian deviate from one hash: the sum of its four bytes (Irwin-Hall, variance
    // 4 x (256^2 - 1) / 12), cheaper on a software rasteriser than Box-Muller's log and cos
    uint h = Hash(uint(p.x) + Hash(uint(p.y) + u_key));
    float sum = float(h & 255u) + float((h >> 8) & 255u) + float((h >> 16) & 255u) + float(h >> 24);
    float g = (sum - 510.0) / 147.8;
    L = -log(max(n + sqrt(n) * g, 0.5) / u_quanta);
  }
  o_log = vec4(L, 0.0, 0.0, 0.0);
}
